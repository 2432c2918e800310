from dataclasses import replace

import numpy as np
import pytest

from bidemosyn.errors import ConfigError, InputError, UnknownNameError
from bidemosyn.perception import ObjectSpec, make_segmenter, perceive, scene_cloud, segmenter_names
from bidemosyn.perception.segment.classic import ClassicConfig, ClassicSegmenter
from bidemosyn.perception.synthetic import SceneObject

from tests.perception.perception_scenes import BLUE, GREEN, plugpen, pouring


def _iou(a, b):
    return (a & b).sum() / max((a | b).sum(), 1)


def test_registry_lists_valid_names():
    assert {"classic", "masks", "florence2-sam2", "yoloe"} <= set(segmenter_names())
    with pytest.raises(UnknownNameError, match="classic.*masks"):
        make_segmenter("sam9")


@pytest.mark.parametrize("scene,specs", [("pouring", "pouring_specs"), ("plugpen", "plugpen_specs")])
def test_classic_masks_match_ground_truth(render, request, scene, specs):
    objects = pouring() if scene == "pouring" else plugpen()
    cap = render(objects)
    specs = request.getfixturevalue(specs)
    est = perceive(cap, specs)
    for s in specs:
        assert _iou(est[s.name].mask, cap.meta["gt"][s.name]["mask"]) > 0.85, s.name
        assert np.linalg.norm(est[s.name].T_world_obj[:3, 3] - cap.meta["gt"][s.name]["T_world_obj"][:3, 3]) < 0.003


def test_zone_decides_between_two_alike_objects(render):
    objs = (SceneObject("a", "bottle", (-0.15, 0.0), 0.0, BLUE), SceneObject("b", "bottle", (0.15, 0.0), 0.0, GREEN))
    cap = render(objs)
    specs = [ObjectSpec("right_one", "bottle", "bottle", arm="right", symmetry="axial"),
             ObjectSpec("left_one", "bottle", "bottle", arm="left", symmetry="axial")]
    est = perceive(cap, specs)
    assert est["left_one"].T_world_obj[0, 3] < 0 < est["right_one"].T_world_obj[0, 3]


def test_colour_word_decides_without_zones(render):
    objs = (SceneObject("a", "bottle", (-0.15, 0.0), 0.0, BLUE), SceneObject("b", "bottle", (0.15, 0.0), 0.0, GREEN))
    cap = render(objs)
    specs = [ObjectSpec("g", "green bottle", "bottle", symmetry="axial"),
             ObjectSpec("b", "blue bottle", "bottle", symmetry="axial")]
    est = perceive(cap, specs)
    assert est["b"].T_world_obj[0, 3] < 0 < est["g"].T_world_obj[0, 3]


def test_touching_objects_are_split(render):
    objs = (SceneObject("b", "bottle", (-0.02, 0.0), 0.0, BLUE), SceneObject("m", "mug", (0.056, 0.0), 0.0, GREEN))
    cap = render(objs)
    specs = [ObjectSpec("b", "bottle", "bottle", symmetry="axial"), ObjectSpec("m", "mug", "mug")]
    seg = ClassicSegmenter()
    clusters, _ = seg.clusters(cap, scene_cloud(cap))
    assert len(clusters) == 1  # they touch
    est = perceive(cap, specs)
    for s in specs:
        assert _iou(est[s.name].mask, cap.meta["gt"][s.name]["mask"]) > 0.75
        assert np.linalg.norm(est[s.name].T_world_obj[:2, 3] - cap.meta["gt"][s.name]["T_world_obj"][:2, 3]) < 0.006


def test_missing_object_error_names_it(render):
    cap = render(plugpen())
    specs = [ObjectSpec("marker", "marker", "marker", rests="lying"),
             ObjectSpec("bottle", "bottle", "bottle", symmetry="axial")]
    with pytest.raises(InputError, match="'bottle'"):
        perceive(cap, specs)


def test_robot_arms_are_masked_out(render, tmp_path):
    from bidemosyn.perception.robot_mask import RobotMasker
    from bidemosyn.perception.synthetic import robot_xml

    joints = {"left": [0.0, -0.12], "right": [0.0, -0.12]}  # grippers low over the table
    cap = render(pouring(), joints)
    model = tmp_path / "robot.xml"
    model.write_text(robot_xml())
    masker = RobotMasker(model, {"left": ["left_j1", "left_j2"], "right": ["right_j1", "right_j2"]})
    scene = scene_cloud(cap)
    plain = ClassicSegmenter()
    masked = ClassicSegmenter(robot=masker)
    n_plain, _ = plain.clusters(cap, scene)
    n_masked, _ = masked.clusters(cap, scene)
    assert len(n_plain) > len(n_masked) == 2  # the grippers were clusters
    first = masker.render(cap.camera, cap.robot_joints, 2)
    assert masker.render(cap.camera, cap.robot_joints, 2) is first  # cached per joint state
    specs = [ObjectSpec("bottle", "bottle", "bottle", arm="left", symmetry="axial"),
             ObjectSpec("mug", "mug", "mug", arm="right")]
    est = perceive(cap, specs, masked)
    for s in specs:
        assert _iou(est[s.name].mask, cap.meta["gt"][s.name]["mask"]) > 0.85
    masker.close()


def test_config_validation():
    with pytest.raises(ValueError, match="cell"):
        ClassicConfig(cell=0)


def _wall(centre, radius, top, n_h=30, n_a=60):
    """Points (N, 3) of an upright cylinder's wall and top, world metres."""
    a = np.linspace(0, 2 * np.pi, n_a, endpoint=False)
    h = np.linspace(0.004, top, n_h)
    A, H = np.meshgrid(a, h)
    wall = np.stack([centre[0] + radius * np.cos(A).ravel(), centre[1] + radius * np.sin(A).ravel(), H.ravel()], 1)
    r = np.linspace(0, radius, 8)
    R, A2 = np.meshgrid(r, a)
    cap = np.stack([centre[0] + (R * np.cos(A2)).ravel(), centre[1] + (R * np.sin(A2)).ravel(),
                    np.full(R.size, top)], 1)
    return np.concatenate([wall, cap])


def test_one_colour_cluster_of_two_bodies_joined_low_splits_above_the_foot():
    """A bottle and a mug of one colour 15 mm apart, joined by low noise points between them
    (a depth camera's veil near the table), split into the two bodies; one body whose parts
    join high up (a cup with its handle) stays whole."""
    from bidemosyn.perception.segment.classic import _describe, _split_above_foot

    rng = np.random.default_rng(0)
    bottle, mug = _wall((0.0, 0.0), 0.033, 0.16), _wall((0.093, 0.0), 0.045, 0.09)
    bridge = np.column_stack([rng.uniform(0.033, 0.048, 40), rng.uniform(-0.01, 0.01, 40), rng.uniform(0.004, 0.015, 40)])
    pts = np.concatenate([bottle, mug, bridge])
    lab = np.zeros((len(pts), 3), np.float32)
    c = _describe(np.arange(len(pts)), pts, pts[:, 2], lab)
    parts = _split_above_foot(c, pts, lab, pts[:, 2], 20, 0.004)
    assert len(parts) == 2
    by_x = sorted(parts, key=lambda p: p.xy[0])
    assert abs(by_x[0].xy[0]) < 0.005 and abs(by_x[1].xy[0] - 0.093) < 0.005
    assert by_x[0].size[2] > 0.15 and by_x[1].size[2] < 0.1
    bar = np.column_stack([np.full(200, 0.06), rng.uniform(-0.01, 0.01, 200), rng.uniform(0.03, 0.075, 200)])
    arms = np.column_stack([rng.uniform(0.045, 0.06, 100), rng.uniform(-0.01, 0.01, 100),
                            np.repeat([0.03, 0.075], 50)])  # where the handle joins the cup
    handle = np.concatenate([bar, arms])
    cup = np.concatenate([_wall((0.0, 0.0), 0.045, 0.09), handle])
    one = _describe(np.arange(len(cup)), cup, cup[:, 2], np.zeros((len(cup), 3), np.float32))
    assert _split_above_foot(one, cup, np.zeros((len(cup), 3), np.float32), cup[:, 2], 20, 0.004) == [one]


def test_two_candidates_alike_for_one_object_are_an_ambiguous_capture():
    """A cluster no other object takes, elsewhere on the table, that matches an object within
    ``ambiguity_margin`` of its chosen one (a same-colour can beside a partly hidden bottle)
    makes the capture ambiguous; a clearly worse one, or one at the same place, does not."""
    from bidemosyn.errors import AmbiguousObjectError
    from types import SimpleNamespace

    from bidemosyn.perception.segment.classic import Cluster

    seg = ClassicSegmenter()
    cap = SimpleNamespace(path=None)
    spec = ObjectSpec("bottle", "bottle", "bottle", size=(0.066, 0.066, 0.16))
    lab = np.zeros(3, np.float32)

    def cluster(x, size):
        return Cluster(np.arange(3), np.array([x, 0.0]), np.array(size, float), lab)

    bottle = cluster(0.0, (0.07, 0.07, 0.15))
    alike = cluster(0.3, (0.063, 0.063, 0.172))  # another reading of the same sizes, 30 cm away
    seg._check_unambiguous([spec], [bottle, cluster(0.3, (0.066, 0.066, 0.09))], {0: 0}, cap)  # a can: clearly worse
    seg._check_unambiguous([spec], [bottle, cluster(0.01, (0.066, 0.066, 0.16))], {0: 0}, cap)  # the same place
    with pytest.raises(AmbiguousObjectError, match="two candidates"):
        seg._check_unambiguous([spec], [bottle, alike], {0: 0}, cap)
    with pytest.raises(ConfigError, match="ambiguity_margin"):
        ClassicConfig(ambiguity_margin=-1)


def test_seen_size_of_an_upright_cylinder_is_its_visible_half():
    """A cluster holds the visible surface: the front half of an upright cylinder is its
    diameter wide and about its radius deep, whatever its fitted box says."""
    from bidemosyn.perception.seen_size import seen_size

    r, height = 0.03, 0.2
    a = np.linspace(np.pi, 2 * np.pi, 200)  # the half facing a camera on -y
    z = np.linspace(0.0, height, 50)
    A, Z = np.meshgrid(a, z)
    xy = np.stack([r * np.cos(A).ravel(), r * np.sin(A).ravel()], axis=1)
    size = seen_size(xy, Z.ravel())
    assert size[0] == pytest.approx(2 * r, abs=0.003) and size[1] == pytest.approx(r, abs=0.003)
    assert size[2] == pytest.approx(height, abs=0.003)


def test_clusters_are_ranked_against_what_the_demo_saw_of_the_object():
    """A tall ood bottle (its cluster 5.2 x 3.7 x 21.7 cm: the front half of a 5.6 cm
    cylinder) against a same-size can (6.3 x 6.4 x 11.7 cm: its top face seen) for a demo
    bottle fitted as 6.2 x 6.2 x 18.2 cm, whose own visible points spanned 5.8 x 5.3 x 18 cm:
    against the fitted box the can is the nearer, against the demo's view the bottle."""
    from bidemosyn.perception.segment.classic import Cluster

    bottle, can = (Cluster(np.arange(3), np.zeros(2), np.array(s), np.zeros(3))
                   for s in ((0.052, 0.037, 0.217), (0.063, 0.064, 0.117)))
    spec = ObjectSpec("bottle", "bottle", "capped bottle", size=(0.062, 0.062, 0.182))
    seg = ClassicSegmenter()
    box = seg._reference_costs([spec], [bottle, can])[0]
    assert box[1] < box[0]
    seen = seg._reference_costs([replace(spec, seen_size=(0.058, 0.053, 0.18))], [bottle, can])[0]
    assert seen[0] < seen[1]


def test_a_low_choice_with_a_taller_candidate_is_an_ambiguous_capture():
    """An object whose chosen cluster is lower than ``min_height_share`` of its demo height
    (a cup taken for a bottle, or a bottle whose top is hidden) while another cluster is
    nearer that height makes the capture ambiguous, whatever the costs: one no other object
    takes (a can chosen over a taller bottle half hidden beside an arm) or one another
    object takes but that is larger than that object (a bottle and a mug of one paint in
    one cluster). A low choice with no such candidate, or one not that low, is kept."""
    from bidemosyn.errors import AmbiguousObjectError
    from types import SimpleNamespace

    from bidemosyn.perception.segment.classic import Cluster

    seg = ClassicSegmenter()
    cap = SimpleNamespace(path=None)
    bottle = ObjectSpec("bottle", "bottle", "bottle", size=(0.066, 0.066, 0.16))
    mug = ObjectSpec("mug", "mug", "mug", size=(0.128, 0.088, 0.088))
    lab = np.zeros(3, np.float32)

    def cluster(x, size):
        return Cluster(np.arange(3), np.array([x, 0.0]), np.array(size, float), lab)

    cup = cluster(-0.25, (0.075, 0.073, 0.089))
    merged = cluster(0.0, (0.195, 0.092, 0.158))  # the bottle beside the mug, one cluster
    with pytest.raises(AmbiguousObjectError, match="'bottle'.*cluster of 'mug'"):
        seg._check_unambiguous([bottle, mug], [cup, merged], {0: 0, 1: 1}, cap)
    seg._check_unambiguous([bottle, mug], [cup, cluster(0.0, (0.125, 0.09, 0.087))], {0: 0, 1: 1}, cap)  # the mug alone
    tall = cluster(0.3, (0.052, 0.039, 0.217))  # a taller bottle, half of it hidden
    can = cluster(-0.1, (0.064, 0.063, 0.105))
    with pytest.raises(AmbiguousObjectError, match="no other object takes"):
        seg._check_unambiguous([bottle], [can, tall], {0: 0}, cap)
    seg._check_unambiguous([bottle], [can], {0: 0}, cap)  # no other candidate: a partly hidden bottle
    seg._check_unambiguous([bottle], [cluster(-0.1, (0.066, 0.066, 0.13)), tall], {0: 0}, cap)  # 0.81 of it
    # a lying cap half a disparity pixel high: its cluster's height (below its relief
    # limit) is not observed, and a taller screwdriver beside it is no evidence
    pen_cap = ObjectSpec("cap", "cap", "cap", rests="lying", size=(0.05, 0.022, 0.022))
    low = Cluster(np.arange(3), np.array([0.05, 0.2]), np.array([0.05, 0.03, 0.014]), lab, relief=0.02)
    tool = cluster(0.2, (0.04, 0.03, 0.03))
    seg._check_unambiguous([pen_cap], [low, tool], {0: 0}, cap)
    with pytest.raises(AmbiguousObjectError, match="'cap'"):  # where its height is observed it is judged
        seg._check_unambiguous([pen_cap], [low._replace(relief=0.0), tool], {0: 0}, cap)
    with pytest.raises(ConfigError, match="min_height_share"):
        ClassicConfig(min_height_share=0.0)


def test_pieces_that_together_match_an_object_are_an_ambiguous_capture():
    """A cup whose rim an occluder cuts into arcs leaves pieces no object takes, each too
    small for it; a smaller cup elsewhere is then chosen. The pieces together match the
    demo's cup better: the capture is ambiguous. Pieces of nothing like it (too far apart
    to be one object, or together no better) keep the choice."""
    from bidemosyn.errors import AmbiguousObjectError
    from types import SimpleNamespace

    from bidemosyn.perception.segment.classic import _describe

    seg = ClassicSegmenter()
    cap = SimpleNamespace(path=None)
    mug = ObjectSpec("mug", "mug", "mug", size=(0.119, 0.09, 0.102), seen_size=(0.104, 0.089, 0.101))
    rng = np.random.default_rng(0)

    def ring(centre, radius, height, a0, a1, n=300):
        a = rng.uniform(a0, a1, n)
        return np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a),
                                rng.uniform(0.0, height, n)])

    arcs = [ring((0.06, -0.25), 0.045, 0.1, a0, a0 + np.radians(80)) for a0 in np.radians([0, 120, 240])]
    small = ring((0.27, -0.1), 0.03, 0.075, 0.0, 2 * np.pi)
    pts = np.concatenate(arcs + [small])
    lab = np.zeros((len(pts), 3), np.float32)
    height = pts[:, 2]
    bounds = np.cumsum([0] + [len(p) for p in arcs + [small]])
    clusters = [_describe(np.arange(bounds[k], bounds[k + 1]), pts, height, lab) for k in range(4)]
    grid = (pts, height, lab)
    with pytest.raises(AmbiguousObjectError, match="3 pieces"):
        seg._check_unambiguous([mug], clusters, {0: 3}, cap, grid)
    seg._check_unambiguous([mug], clusters, {0: 3}, cap)  # without the grid: not looked for
    far = [clusters[3]] + [c._replace(xy=c.xy + 0.3 * k) for k, c in enumerate(clusters[:3])]
    seg._check_unambiguous([mug], far, {0: 0}, cap, grid)  # no two pieces together
