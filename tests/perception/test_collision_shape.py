"""``outside_distances``: how far each observed point lies outside an object's collision
shape, the one measurement behind ``covering_shape`` and ``shape_mismatch``."""

import numpy as np

from bidemosyn.geometry import make_T, rot_z
from bidemosyn.perception.collision_shape import outside_distances, outside_share
from bidemosyn.perception.collision_shape import shape_mismatch
from bidemosyn.perception.collision_shape import OUTSIDE_SHARE
from bidemosyn.perception.collision_shape import collision_shape
from bidemosyn.perception.collision_shape import covering_shape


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


def _square_wall(half: float, height: float, n: int = 40) -> np.ndarray:
    """Points (N, 3) on the four faces of an upright square prism centred at the origin."""
    t = np.linspace(-half, half, n)
    z = np.linspace(-height / 2, height / 2, 8)
    faces = [np.stack([np.full_like(t, s * half), t], 1) for s in (-1, 1)]
    faces += [np.stack([t, np.full_like(t, s * half)], 1) for s in (-1, 1)]
    xy = np.concatenate(faces)
    return np.array([[x, y, h] for x, y in xy for h in z])


def _mug_points(T_world_mug: np.ndarray, r: float = 0.047, handle: float = 0.032, h: float = 0.085) -> np.ndarray:
    """A mug's cup wall and handle (N, 3) in the world; the mug frame is its box centre
    (handle included) with x toward the handle, the cup axis at x = -(box half length) + r."""
    half_x = (2 * r + handle) / 2
    axis_x = -half_x + r
    a = np.linspace(0, 2 * np.pi, 72, endpoint=False)
    z = np.linspace(-h / 2, h / 2, 8)
    cup = np.array([[axis_x + r * np.cos(t), r * np.sin(t), zz] for t in a for zz in z])
    hx = np.linspace(axis_x + r, half_x, 8)
    grip = np.array([[x, 0.0, zz] for x in hx for zz in z])
    p = np.concatenate([cup, grip])
    return p @ T_world_mug[:3, :3].T + T_world_mug[:3, 3]


def test_round_points_keep_the_cylinder():
    T = make_T(p=[0.1, 0.0, 0.09])
    a = np.linspace(0, 2 * np.pi, 90)
    pts = np.array([[0.1 + 0.03 * np.cos(t), 0.03 * np.sin(t), 0.09 + z] for t in a for z in (-0.05, 0.0, 0.05)])
    shape = collision_shape("cylinder", "upright", T, np.array([0.06, 0.06, 0.18]))
    assert covering_shape(*shape, pts)[2] == "cylinder"
    assert outside_share(*shape, pts) == 0.0


def test_round_bottle_fitted_off_centre_stays_round_on_its_footprint():
    T_est = make_T(p=[0.005, 0.0, 0.09])  # the circle fit 5 mm off, its radius 27 mm for 30 mm
    a = np.linspace(0, 2 * np.pi, 90)
    pts = np.array([[0.03 * np.cos(t), 0.03 * np.sin(t), 0.09 + z] for t in a for z in (-0.05, 0.0, 0.05)])
    shape = collision_shape("cylinder", "upright", T_est, np.array([0.054, 0.054, 0.18]))
    T, size, kind = covering_shape(*shape, pts)
    assert kind == "cylinder" and np.allclose(T[:2, 3], 0.0, atol=1e-3) and 0.06 < size[0] < 0.066
    assert outside_share(T, size, kind, pts) == 0.0


def test_square_bottle_seen_as_circle_becomes_its_footprint_box():
    # the estimator's circle (radius 22.7 mm) sits 8.8 mm off the square's centre (half width 24 mm)
    T_est = make_T(p=[0.0088, 0.0, 0.086])
    pts = _square_wall(0.024, 0.172) + [0.0, 0.0, 0.086]
    shape = collision_shape("cylinder", "upright", T_est, np.array([0.0454, 0.0454, 0.172]))
    assert shape[2] == "cylinder" and outside_share(*shape, pts) > OUTSIDE_SHARE  # the corners stick out
    T, size, kind = covering_shape(*shape, pts)
    assert kind == "box"
    assert np.allclose(T[:2, 3], 0.0, atol=1e-3)  # the square's own centre, not the circle's
    assert np.allclose(np.sort(size[:2]), [0.052, 0.052], atol=1.5e-3)  # grown by the fit margin
    assert outside_share(T, size, kind, pts) == 0.0


def test_mug_with_a_wrong_handle_direction_is_a_shape_mismatch():
    size = np.array([0.126, 0.094, 0.085])
    T_true = make_T(p=[0.06, -0.25, 0.0425])
    pts = _mug_points(T_true)
    right = collision_shape("mug", "upright", T_true, size)
    assert outside_share(*right, pts) == 0.0
    # the estimate turned 60 degrees about the cup's axis: the real handle lies beside the handle block
    axis = T_true[:3, 3] + T_true[:3, 0] * (-0.063 + 0.047)
    T_wrong = make_T(rot_z(np.deg2rad(60)), axis) @ make_T(p=[0.063 - 0.047, 0.0, 0.0])
    wrong = collision_shape("mug", "upright", T_wrong, size)
    assert outside_share(*wrong, pts) > OUTSIDE_SHARE

    assert shape_mismatch("mug", right, pts) is None
    msg = shape_mismatch("mug", wrong, pts)
    assert msg is not None and "'mug'" in msg and "collision shape (mug)" in msg


def test_square_cup_boxed_at_the_demo_yaw_is_refitted_to_its_footprint():
    # an axially symmetric object's yaw follows the demo: the box turned 30 degrees off the square
    pts = _square_wall(0.03, 0.08) + [0.0, 0.0, 0.04]
    shape = collision_shape("box", "upright", make_T(rot_z(np.deg2rad(30)), [0.0, 0.0, 0.04]), np.array([0.06, 0.06, 0.08]))
    assert outside_share(*shape, pts) > OUTSIDE_SHARE
    T, size, kind = covering_shape(*shape, pts)
    assert kind == "box" and outside_share(T, size, kind, pts) == 0.0


def _square_mug_points(T_world_mug: np.ndarray, half: float = 0.042, handle: float = 0.03, h: float = 0.095) -> np.ndarray:
    """A square cup's wall and its handle (N, 3) in the world (frame as in :func:`_mug_points`)."""
    half_x = (2 * half + handle) / 2
    cup = _square_wall(half, h) + [-half_x + half, 0.0, 0.0]
    hx = np.linspace(-half_x + 2 * half, half_x, 8)
    grip = np.array([[x, 0.0, zz] for x in hx for zz in np.linspace(-h / 2, h / 2, 8)])
    p = np.concatenate([cup, grip])
    return p @ T_world_mug[:3, :3].T + T_world_mug[:3, 3]


def test_square_mug_gets_a_square_cup():
    """The twin's square mug (pouring's ood instance): its corners stick out of the round
    cup by 41 % of its half width, which made every such capture a shape mismatch."""
    T = make_T(rot_z(0.3), [0.1, 0.05, 0.0475])
    pts = _square_mug_points(T)
    shape = collision_shape("mug", "upright", T, np.array([0.114, 0.084, 0.095]))
    assert outside_share(*shape, pts) > OUTSIDE_SHARE
    T2, size2, kind = covering_shape(*shape, pts)
    assert kind == "mug_box" and np.allclose(T2, shape[0]) and np.allclose(size2, shape[1])
    assert shape_mismatch("mug", (T2, size2, kind), pts) is None


def test_a_wrong_handle_direction_stays_a_mismatch_with_a_square_cup():
    size = np.array([0.126, 0.094, 0.085])
    T_true = make_T(p=[0.06, -0.25, 0.0425])
    pts = _mug_points(T_true)
    axis = T_true[:3, 3] + T_true[:3, 0] * (-0.063 + 0.047)
    T_wrong = make_T(rot_z(np.deg2rad(60)), axis) @ make_T(p=[0.063 - 0.047, 0.0, 0.0])
    covered = covering_shape(*collision_shape("mug", "upright", T_wrong, size), pts)
    assert shape_mismatch("mug", covered, pts) is not None


def test_a_pump_bottle_collides_as_its_body_column():
    """The box of a pump bottle spans the empty space under its spout, where pressing holds
    the cup; it collides as the body's column, a cylinder."""
    from bidemosyn.geometry import make_T, rot_z
    from bidemosyn.perception.collision_shape import ROUND_MARGIN, collision_shape

    T = make_T(rot_z(0.5), [0.2, 0.1, 0.095])  # x towards the spout
    size = np.array([0.12, 0.064, 0.19])
    T_box, box, kind = collision_shape("spout", "upright", T, size)
    assert kind == "cylinder" and np.allclose(box, [0.064 + 2 * ROUND_MARGIN] * 2 + [0.19])
    assert np.allclose(T_box[:3, 3], T[:3, 3] - T[:3, 0] * 0.028) and np.allclose(T_box[:3, :3], T[:3, :3])


def test_collision_shapes_follow_the_shape_model():
    """Round upright objects are cylinders, mugs a cup and a handle; prisms (unequal footprint sides) and lying objects keep their box."""
    from bidemosyn.geometry import make_T
    from bidemosyn.perception.collision_shape import ROUND_MARGIN, collision_shape

    T = make_T(p=[0.2, 0.1, 0.05])
    assert collision_shape("cylinder", "upright", T, np.array([0.06, 0.06, 0.15]))[2] == "cylinder"
    assert collision_shape("cylinder", "upright", T, np.array([0.061, 0.058, 0.15]))[2] == "box"
    assert collision_shape("cylinder", "lying", T, np.array([0.12, 0.016, 0.016]))[2] == "box"
    assert collision_shape("cylinder", "any", T, np.array([0.12, 0.016, 0.016]))[2] == "box"
    T_mug, size, kind = collision_shape("mug", "upright", T, np.array([0.124, 0.094, 0.085]))
    assert kind == "mug" and np.isclose(size[1] / 2, 0.047 + ROUND_MARGIN)
    # the cup grows about its own axis
    axis = T[:3, 3] - T[:3, 0] * (0.124 - 0.094) / 2
    assert np.allclose(T_mug[:3, 3] - T[:3, 0] * (size[0] - size[1]) / 2, axis)
    assert collision_shape("box", "upright", T, np.array([0.1, 0.05, 0.05]))[2] == "box"
    # a frame at the contact point (on the table): the shape is centred half the height up
    T_c, _, _ = collision_shape("cylinder", "upright", make_T(p=[0.2, 0.1, 0.0]), np.array([0.06, 0.06, 0.15]),
                                "contact")
    assert np.allclose(T_c[:3, 3], [0.2, 0.1, 0.075])


def test_collision_boxes_are_typed_shapes_and_mismatches():
    from types import SimpleNamespace

    from bidemosyn.perception.collision_shape import CollisionBoxes, CollisionShape, collision_boxes
    from bidemosyn.perception.spec import ObjectSpec

    T_true = make_T(rot_z(0.0), [0.0, 0.0, 0.0425])
    size = np.array([0.126, 0.094, 0.085])
    spec = ObjectSpec(name="mug", prompt="mug", category="mug", rests="upright")
    boxes = collision_boxes([spec], {"mug": SimpleNamespace(T_world_obj=T_true, size=size)}, {"mug": _mug_points(T_true)})
    assert isinstance(boxes, CollisionBoxes) and isinstance(boxes.shapes["mug"], CollisionShape)
    T, box, kind = boxes.shapes["mug"]  # still a tuple
    assert kind == boxes.shapes["mug"].shape and boxes.mismatch == {"mug": None}


def test_stray_points_of_noisy_depth_are_no_mismatch():
    """Under depth noise, flying pixels and noisy table points left in a mask lie alone
    outside the shape; a real piece of the object outside it (a turned handle) is a patch."""
    T = make_T(p=[0.0, 0.0, 0.09])
    a = np.linspace(0, 2 * np.pi, 120, endpoint=False)
    pts = np.array([[0.03 * np.cos(t), 0.03 * np.sin(t), 0.09 + z] for t in a for z in np.linspace(-0.08, 0.08, 30)])
    rng = np.random.default_rng(0)
    n = int(0.04 * len(pts))  # alone: one every 2 degrees, 1-6 cm out, at any height
    ang = np.linspace(0.0, np.pi, n)
    reach = 0.03 + rng.uniform(0.01, 0.06, n)
    stray = np.stack([reach * np.cos(ang), reach * np.sin(ang), rng.uniform(0.01, 0.17, n)], axis=1)
    cloud = np.concatenate([pts, stray])
    shape = collision_shape("cylinder", "upright", T, np.array([0.06, 0.06, 0.18]))
    assert shape_mismatch("bottle", shape, cloud) is not None  # noise-free depth: every point counts
    assert shape_mismatch("bottle", shape, cloud, depth_sigma=0.0015) is None
    assert covering_shape(*shape, cloud, depth_sigma=0.0015) == shape

    size = np.array([0.126, 0.094, 0.085])
    T_true = make_T(p=[0.06, -0.25, 0.0425])
    axis = T_true[:3, 3] + T_true[:3, 0] * (-0.063 + 0.047)
    T_wrong = make_T(rot_z(np.deg2rad(60)), axis) @ make_T(p=[0.063 - 0.047, 0.0, 0.0])
    wrong = collision_shape("mug", "upright", T_wrong, size)
    assert shape_mismatch("mug", wrong, _mug_points(T_true), depth_sigma=0.0015) is not None


def test_a_lying_objects_box_is_not_refitted_to_its_footprint():
    """A lying marker's box is z-up like an upright one's, but its footprint is its side: a
    circle around it would be as wide as the marker is long (135 mm across a 17 mm marker,
    in the open fingers' path beside it). Its noisy points stick out of the box by more
    than ``COVER_TOL``; the box stays the estimate's."""
    from types import SimpleNamespace

    from bidemosyn.perception.collision_shape import collision_boxes
    from bidemosyn.perception.spec import ObjectSpec

    r, length = 0.0085, 0.135
    T = make_T(p=[0.0, 0.0, r])
    size = np.array([length, 2 * r, 2 * r])
    rng = np.random.default_rng(0)
    t = rng.uniform(-length / 2, length / 2, 400)
    ang = rng.uniform(0.0, np.pi, 400)
    pts = np.stack([t, r * np.cos(ang), r + r * np.sin(ang)], axis=1) + rng.normal(0.0, 0.003, (400, 3))
    for rests in ("lying", "any"):
        spec = ObjectSpec(name="marker", prompt="marker", category="marker", rests=rests)
        boxes = collision_boxes([spec], {"marker": SimpleNamespace(T_world_obj=T, size=size)}, {"marker": pts})
        kind = boxes.shapes["marker"].shape
        assert kind == "box" and np.allclose(boxes.shapes["marker"].size, size), rests
    # the same points and box, upright (a box standing on its end is seen from above): refitted
    spec = ObjectSpec(name="block", prompt="block", category="box", rests="upright")
    boxes = collision_boxes([spec], {"block": SimpleNamespace(T_world_obj=T, size=size)}, {"block": pts})
    assert not np.allclose(boxes.shapes["block"].size, size)


def test_points_behind_an_objects_edge_on_its_viewing_rays_are_hidden_not_outside():
    """Flying pixels along a cup's far rim edge lie on rays that graze the rim: below it and
    outside the cup, but the cup stands in front of them as the camera looks. A surface
    sticking out on the camera's side is seen on a ray that stays clear of the shape."""
    from bidemosyn.perception.collision_shape import hidden_points, outside_distances

    T = np.eye(4)
    T[:3, 3] = [0.0, 0.0, 0.045]  # a 90 mm cup of radius 46 mm on the table
    size = np.array([0.092, 0.092, 0.09])
    cam = np.array([0.0, -0.1, 1.0])  # above, a little toward -y
    rim = np.array([0.0, 0.046, 0.09])  # the rim's far edge
    ray = (rim - cam) / np.linalg.norm(rim - cam)
    behind = np.array([rim + t * ray for t in (0.07, 0.08, 0.09)])  # on past the edge, down toward the table
    near = np.array([[0.0, -0.062, 0.03], [0.0, -0.065, 0.06]])  # outside on the camera's side
    pts = np.concatenate([behind, near])
    out = outside_distances(T, size, "cylinder", pts)
    tol = 0.009
    assert np.all(out > tol)
    hidden = hidden_points(T, size, "cylinder", pts, out, tol, cam)
    assert hidden.tolist() == [True, True, True, False, False]
    assert not hidden_points(T, size, "cylinder", pts, out, tol, None).any()
