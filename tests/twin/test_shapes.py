"""The twin's shape builders: a tube's bottom disc covers its whole bore polygon, corners
included, and ``in_bore`` is the bore polygon."""


from bidemosyn.twin.shapes import bore_covered_by_disc, in_bore


def test_in_bore_is_the_bore_polygon():
    corner = [[0.035, 0.035]]                      # r = 49.5 mm, inside a 38 mm square bore
    assert in_bore(corner, 4, 0.038).all()
    assert not in_bore([[0.039, 0.0]], 4, 0.038).any()
    assert not in_bore(corner, 8, 0.038).any()     # outside the octagon (corner at 41.1 mm)
    assert in_bore([[0.0, 0.0], [0.0, -0.037]], 16, 0.040).all()
    assert not bore_covered_by_disc(4, 0.038, 0.040)   # mug_square: corners 53.7 mm > 40 mm
    assert bore_covered_by_disc(16, 0.040, 0.042)      # mug_round keeps its disc


