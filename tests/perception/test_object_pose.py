import numpy as np
import pytest

from bidemosyn.geometry import rotation_angle
from bidemosyn.perception import ObjectSpec, estimate_pose, object_points, scene_cloud
from bidemosyn.perception.synthetic import SceneObject

from tests.perception.perception_scenes import plugpen, pouring


def _estimate(capture, name, spec, ref=None):
    scene = scene_cloud(capture)
    pts = object_points(capture, scene, capture.meta["gt"][name]["mask"]).points
    return estimate_pose(pts, spec, scene.plane, capture.camera.T_world_camera[:3, 3], ref)


def _err(T, T_true):
    return 1000 * np.linalg.norm(T[:3, 3] - T_true[:3, 3]), np.degrees(rotation_angle(T[:3, :3].T @ T_true[:3, :3]))


def test_upright_cylinder_removes_the_visible_surface_bias(render):
    cap = render(pouring(bottle_xy=(-0.25, 0.2)))
    spec = ObjectSpec("bottle", "bottle", "bottle", symmetry="axial")
    res = _estimate(cap, "bottle", spec)
    gt = cap.meta["gt"]["bottle"]
    pos, _ = _err(res.T_world_obj, gt["T_world_obj"])
    assert pos < 1.5
    assert np.allclose(res.size, gt["size"], atol=0.004)
    # the plain centroid of the visible points is off by about 2r/pi toward the camera
    scene = scene_cloud(cap)
    pts = object_points(cap, scene, gt["mask"]).points
    bias = np.linalg.norm(pts.mean(axis=0)[:2] - gt["T_world_obj"][:2, 3])
    assert bias > 0.015


def test_mug_x_axis_points_to_the_handle(render):
    for yaw in (0.6, 2.5):
        cap = render(pouring(mug_yaw=yaw))
        res = _estimate(cap, "mug", ObjectSpec("mug", "mug", "mug"))
        pos, rot = _err(res.T_world_obj, cap.meta["gt"]["mug"]["T_world_obj"])
        assert pos < 2.0 and rot < 3.0 and res.axis_confident


def test_lying_marker_axis_sign_follows_its_tip(render):
    spec = ObjectSpec("marker", "marker", "marker", rests="lying")
    for yaw in (0.4, 0.4 + np.pi):
        cap = render(plugpen(marker=((-0.12, -0.1), yaw)))
        res = _estimate(cap, "marker", spec)
        pos, rot = _err(res.T_world_obj, cap.meta["gt"]["marker"]["T_world_obj"])
        assert pos < 1.5 and rot < 1.5, (yaw, pos, rot)
        assert res.axis_confident


def test_symmetric_yaw_follows_the_reference(render):
    cap = render(pouring())
    spec = ObjectSpec("bottle", "bottle", "bottle", symmetry="axial")
    ref = np.eye(4)
    ref[:3, :3] = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])  # yaw 90 deg
    res = _estimate(cap, "bottle", spec, ref)
    assert np.allclose(res.T_world_obj[:3, :3], ref[:3, :3], atol=1e-3)
    no_ref = _estimate(cap, "bottle", spec)
    assert np.allclose(no_ref.T_world_obj[:3, 0], [1, 0, 0], atol=1e-3)


def test_contact_origin_sits_on_the_table(render):
    cap = render(pouring())
    spec = ObjectSpec("bottle", "bottle", "bottle", symmetry="axial", origin="contact")
    res = _estimate(cap, "bottle", spec)
    assert abs(res.T_world_obj[2, 3]) < 0.001
    assert np.linalg.norm(res.T_world_obj[:2, 3] - cap.meta["gt"]["bottle"]["T_world_obj"][:2, 3]) < 0.0015


def test_box_and_generic_shapes(render):
    cap = render((SceneObject("box", "box", (0.05, 0.05), 0.5, (0.5, 0.3, 0.6)),))
    gt = cap.meta["gt"]["box"]
    res = _estimate(cap, "box", ObjectSpec("box", "box", "box"))
    pos, rot = _err(res.T_world_obj, gt["T_world_obj"])
    assert pos < 1.5 and min(rot, 180 - rot) < 1.0
    assert np.allclose(res.size, gt["size"], atol=0.003)
    gen = _estimate(cap, "box", ObjectSpec("box", "thing", "thing"))  # unknown category: Eq. 8-9 + extents
    assert np.linalg.norm(gen.T_world_obj[:3, 3] - gt["T_world_obj"][:3, 3]) < 0.012
    assert abs(abs(gen.T_world_obj[:3, 0] @ gt["T_world_obj"][:3, 0]) - 1) < 0.01


def test_too_few_points_is_an_error():
    from bidemosyn.perception.cloud import Plane

    with pytest.raises(ValueError, match="'tiny'"):
        estimate_pose(np.zeros((5, 3)), ObjectSpec("tiny", "cup", "cup"), Plane(np.array([0, 0, 1.0]), 0.0),
                      np.array([0, -0.4, 1.0]))


def test_spec_validation_names_the_object():
    with pytest.raises(ValueError, match="'m'.*symmetry"):
        ObjectSpec("m", "mug", "mug", symmetry="radial")
    with pytest.raises(ValueError, match="contact"):
        ObjectSpec("m", "marker", "marker", rests="lying", origin="contact")


def test_generic_flat_object_is_level_and_stands_on_the_table(render):
    """A flat object of unknown category (a spoon lying on the table): plain PCA of its
    visible top tilts it by a few degrees; resting on the table, it is level, and its height
    runs from the table up."""
    cap = render((SceneObject("slab", "box", (0.12, -0.15), 0.7, (0.8, 0.4, 0.1), (0.20, 0.05, 0.016)),))
    gt = cap.meta["gt"]["slab"]
    res = _estimate(cap, "slab", ObjectSpec("slab", "thing", "thing", rests="lying"))
    normal = scene_cloud(cap).plane.normal
    assert abs(abs(res.T_world_obj[:3, 2] @ normal) - 1) < 1e-9  # one axis exactly the table normal
    assert abs(res.size[2] - 0.016) < 0.002
    assert abs(res.T_world_obj[2, 3] - gt["T_world_obj"][2, 3]) < 0.002


def test_mug_below_the_camera_keeps_its_axis_and_handle(render):
    """Seen steeply from above, a round mug shows little wall and much floor through its
    opening: its axis comes from the rim, so the handle's direction holds."""
    cap = render(pouring(bottle_xy=(-0.2, 0.1), mug_xy=(0.04, -0.26), mug_yaw=0.0))
    res = _estimate(cap, "mug", ObjectSpec("mug", "mug", "mug"))
    gt = cap.meta["gt"]["mug"]
    pos, rot = _err(res.T_world_obj, gt["T_world_obj"])
    assert pos < 3.0 and rot < 5.0, (pos, rot)
    assert np.allclose(res.size[:2], gt["size"][:2], atol=0.006)
