"""``outside_distances``: how far each observed point lies outside an object's collision
shape, the one measurement behind ``covering_shape`` and ``shape_mismatch``."""

import numpy as np

from bidemosyn.geometry import make_T, rot_z
from bidemosyn.perception.collision_shape import outside_distances, outside_share
from bidemosyn.perception.collision_shape import shape_mismatch


def test_box_distances_are_zero_inside_and_euclidean_outside():
    T = make_T(rot_z(np.pi / 2), [0.2, 0.1, 0.05])  # box x along world y
    size = np.array([0.10, 0.04, 0.10])
    local = np.array([[0.0, 0.0, 0.0], [0.06, 0.0, 0.0], [0.0, 0.03, 0.0], [0.06, 0.03, 0.0]])
    d = outside_distances(T, size, "box", local @ T[:3, :3].T + T[:3, 3])
    assert np.allclose(d, [0.0, 0.01, 0.01, np.hypot(0.01, 0.01)])


def test_cylinder_distance_is_radial_and_share_thresholds_it():
    T = make_T(p=[0.0, 0.0, 0.05])
    size = np.array([0.06, 0.06, 0.10])  # radius 3 cm
    pts = np.array([[0.02, 0.0, 0.05], [0.034, 0.0, 0.05], [0.0, 0.04, 0.05], [0.0, 0.0, 0.11]])
    d = outside_distances(T, size, "cylinder", pts)
    assert np.allclose(d, [0.0, 0.004, 0.01, 0.01])
    assert outside_share(T, size, "cylinder", pts, tol=0.005) == np.mean(d > 0.005) == 0.5


def test_mug_distance_takes_the_nearer_primitive():
    T = make_T(p=[0.0, 0.0, 0.05])
    size = np.array([0.12, 0.08, 0.10])  # cup radius 4 cm at x = -2 cm, handle block toward +x
    d = outside_distances(T, size, "mug", np.array([[-0.02, 0.0, 0.05], [0.05, 0.0, 0.05], [-0.02, 0.06, 0.05]]))
    assert d[0] == 0.0 and d[1] == 0.0 and np.isclose(d[2], 0.02)


def test_shape_mismatch_with_given_distances_matches_its_own_measurement():
    T = make_T(p=[0.0, 0.0, 0.05])
    box = (T, np.array([0.06, 0.06, 0.10]), "cylinder")
    rng = np.random.default_rng(0)
    pts = rng.uniform(-0.05, 0.05, size=(200, 3)) + [0.0, 0.0, 0.05]
    given = shape_mismatch("cup", box, pts, outside_distances(*box, pts))
    assert given is not None and given == shape_mismatch("cup", box, pts)
