from typing import NamedTuple

import numpy as np
import pytest

from bidemosyn.geometry import rotation_angle
from bidemosyn.perception import ObjectSpec, estimate_pose, object_points, scene_cloud
from bidemosyn.perception.synthetic import SceneObject

from tests.perception.perception_scenes import plugpen, pouring
import json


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


@pytest.mark.parametrize("turn_deg", [10, 80, 100, 190, -100])
def test_a_square_box_takes_the_quarter_turn_nearest_the_reference(render, turn_deg):
    """A square footprint looks the same turned by 90 degrees: of its four equal yaws, the
    estimate keeps the one nearest the reference's (the demo's estimate)."""
    from bidemosyn.geometry import make_T, rot_z

    yaw = 0.3
    cap = render((SceneObject("box", "box", (0.05, 0.05), yaw, (0.5, 0.3, 0.6), (0.05, 0.05, 0.05)),))
    gt = cap.meta["gt"]["box"]
    ref_yaw = yaw + np.radians(turn_deg)
    res = _estimate(cap, "box", ObjectSpec("box", "box", "box"), make_T(rot_z(ref_yaw), gt["T_world_obj"][:3, 3]))
    est_yaw = np.arctan2(res.T_world_obj[1, 0], res.T_world_obj[0, 0])
    expected = yaw + np.radians(90 * round(turn_deg / 90))
    assert abs(np.angle(np.exp(1j * (est_yaw - expected)))) < np.radians(3)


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


@pytest.mark.parametrize("instance,xy", [("pump_round", (0.058, -0.255)), ("pump_square", (0.058, -0.255)),
                                         ("pump_square", (0.167, 0.05)), ("pump_square", (0.286, 0.154)),
                                         ("pump_octo", (0.25, -0.2))])
def test_pump_bottle_pose_matches_the_truth(tmp_path, instance, xy):
    from bidemosyn.capture import load_capture
    from bidemosyn.geometry import pose7_to_T
    from bidemosyn.perception import ObjectSpec, perceive
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.scene import ObjectPlacement, build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    task = get_task("pressing")
    scene = build_scene(task, {"cup": "tumbler_round", "bottle": instance},
                        {"cup": ObjectPlacement(-0.17, 0.03, 0.0), "bottle": ObjectPlacement(xy[0], xy[1], 0.0)})
    write_capture_dir(scene, tmp_path / "cap", {})
    specs = [ObjectSpec("cup", "cup", "cup", "left", "axial"), ObjectSpec("bottle", "shampoo bottle", "pump_bottle", "right")]
    est = perceive(load_capture(tmp_path / "cap"), specs, "classic", workcell=load_workcell("primary"))["bottle"]
    T_true = pose7_to_T(np.array(json.loads((tmp_path / "cap" / "gt.json").read_text())["objects"]["bottle"]["pose"]))
    # the object frame's convention differs (x to the spout): compare axis position and spout direction
    axis_est = est.T_world_obj[:2, 3] - est.T_world_obj[:2, 0] * (est.size[0] / 2 - est.size[1] / 2)
    from bidemosyn.twin.objects import get_instance

    b = get_instance(instance)
    axis_true = (T_true @ np.array([b.axis_x, 0, 0, 1.0]))[:2]
    assert np.linalg.norm(axis_est - axis_true) < 0.002
    spout_true = -T_true[:3, 0]  # the spout points along object -x
    assert np.degrees(np.arccos(np.clip(est.T_world_obj[:3, 0] @ spout_true, -1, 1))) < 2.0
    assert abs(est.size[2] - b.size[2]) < 0.004


def _perceive_twin(tmp_path, task_name, instances, placements, specs):
    from bidemosyn.capture import load_capture
    from bidemosyn.perception import perceive
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    from bidemosyn.geometry import pose7_to_T

    scene = build_scene(get_task(task_name), instances, placements)
    write_capture_dir(scene, tmp_path / "cap", {})
    est = perceive(load_capture(tmp_path / "cap"), specs, "classic", workcell=load_workcell("primary"))
    gt = json.loads((tmp_path / "cap" / "gt.json").read_text())["objects"]
    return est, {n: pose7_to_T(np.array(g["pose"])) for n, g in gt.items()}


def test_lying_bottle_and_capped_flask_use_cylinder_models(tmp_path):
    """reorient+unscrew's lying bottle and unscrew+pouring's capped flask are cylinders
    (Eq. 8-9's PCA left a lying bottle's roll about its axis arbitrary, and an upright
    flask's frame had its x axis up)."""
    from bidemosyn.perception import ObjectSpec
    from bidemosyn.twin.scene import ObjectPlacement

    spec = ObjectSpec("bottle", "bottle", "lying_bottle", "left", "axial", "lying")
    est, gt = _perceive_twin(tmp_path / "a", "reorient+unscrew", {"bottle": "lbottle_round"},
                             {"bottle": ObjectPlacement(-0.15, 0.05, 0.4)}, [spec])
    T, T_true = est["bottle"].T_world_obj, gt["bottle"]
    assert np.linalg.norm(T[:3, 3] - T_true[:3, 3]) < 0.003
    assert T[:3, 0] @ T_true[:3, 0] > np.cos(np.radians(3))  # the axis, towards the cap
    assert T[2, 2] > 0.9999  # no roll about the axis
    spec = ObjectSpec("bottle", "bottle", "capped_flask", "left", "axial", "upright")
    mug = ObjectSpec("mug", "mug", "mug", "right")
    est, gt = _perceive_twin(tmp_path / "b", "unscrew+pouring", {"bottle": "flask_octo", "mug": "mug_round"},
                             {"bottle": ObjectPlacement(-0.2, 0.1, 0.0), "mug": ObjectPlacement(0.19, 0.03, 0.0)},
                             [spec, mug])
    T, T_true = est["bottle"].T_world_obj, gt["bottle"]
    assert np.linalg.norm(T[:3, 3] - T_true[:3, 3]) < 0.002 and T[2, 2] > 0.9999


@pytest.mark.parametrize("category", ["box", "gadget"])
def test_a_top_face_alone_gives_the_full_height(category):
    """Seen from straight above, a box shows only its top face: its height is that face's
    height above the plane and its centre half that (the bottom is the plane), on a
    tilted, raised table too."""
    from bidemosyn.geometry import axis_angle_to_R
    from bidemosyn.perception.cloud import Plane

    R = axis_angle_to_R(np.radians(8.0) * np.array([1.0, 0.0, 0.0]))
    n, z0 = R[:, 2], 0.2
    rng = np.random.default_rng(0)
    top = np.c_[rng.uniform(-0.025, 0.025, 500), rng.uniform(-0.015, 0.015, 500), np.full(500, 0.03)]
    pts = top @ R.T + [0.0, 0.0, z0]
    res = estimate_pose(pts, ObjectSpec("peg", "peg", category), Plane(n, float(n @ [0, 0, z0])),
                        np.array([0.0, 0.0, z0 + 0.8]))
    up = int(np.argmax(np.abs(n @ res.T_world_obj[:3, :3])))
    assert res.size[up] == pytest.approx(0.03, abs=1e-3)
    centre = np.array([0.0, 0.0, 0.015]) @ R.T + [0.0, 0.0, z0]
    assert np.linalg.norm(res.T_world_obj[:3, 3] - centre) < 1e-3


def test_mug_with_its_handle_toward_an_overhead_camera():
    """Its wall lies within its rim: the handle on the camera's side took a third of the
    wall's points and the circle came out 2.5 cm wide, the mug 8-13 mm off."""
    from bidemosyn.perception import perceive
    from bidemosyn.perception.synthetic import CONDITIONS, SceneObject, SceneRenderer

    cap = SceneRenderer(setup=CONDITIONS["aloha_640x480_overhead"]).render(
        [SceneObject("mug", "mug", (0.1598, 0.0456), 2.556, (0.15, 0.65, 0.2))])
    e = perceive(cap, [ObjectSpec("mug", "mug", "mug", arm="right")])["mug"]
    gt = cap.meta["gt"]["mug"]
    assert np.linalg.norm(e.T_world_obj[:3, 3] - gt["T_world_obj"][:3, 3]) <= 0.002
    assert np.allclose(e.size[:2], gt["size"][:2], atol=0.004), (e.size, gt["size"])


def test_horizontal_faces_are_found_from_heights_alone():
    """A shoulder ring (many points at one height) is a face; a wall's points spread over
    its height are not."""
    from bidemosyn.perception.pose import horizontal_faces

    rng = np.random.default_rng(0)
    wall = rng.uniform(0.0, 0.15, 300)
    shoulder = np.full(600, 0.15) + rng.normal(0.0, 1e-4, 600)
    face = horizontal_faces(np.concatenate([wall, shoulder]), 0.19)
    assert face[300:].all()
    assert face[:300].mean() < 0.05  # only the wall points next to the shoulder's height


def test_mug_handle_direction_survives_a_veil_of_stray_points(render):
    """Flying pixels and noise left behind a cup's far rim scatter thinly over a wide arc
    beyond its wall; the handle packs its points into one direction."""
    cap = render(pouring(mug_yaw=0.3))
    scene = scene_cloud(cap)
    gt = cap.meta["gt"]["mug"]
    pts = object_points(cap, scene, gt["mask"]).points
    T = gt["T_world_obj"]
    axis = T[:3, 3] - T[:3, 0] * (gt["size"][0] - gt["size"][1]) / 2  # the cup's axis
    rng = np.random.default_rng(0)
    n = len(pts) // 12
    ang = 0.3 + rng.uniform(np.radians(25), np.radians(130), n)
    reach = gt["size"][1] / 2 + rng.uniform(0.01, 0.045, n)
    veil = np.stack([axis[0] + reach * np.cos(ang), axis[1] + reach * np.sin(ang),
                     rng.uniform(0.01, gt["size"][2] * 0.9, n)], axis=1)
    res = estimate_pose(np.concatenate([pts, veil]), ObjectSpec("mug", "mug", "mug"), scene.plane,
                        cap.camera.T_world_camera[:3, 3], noise_k=0.0015)
    yaw = np.degrees(np.arctan2(res.T_world_obj[1, 0], res.T_world_obj[0, 0]))
    assert abs(yaw - np.degrees(0.3)) < 4.0 and res.axis_confident


def test_prism_fit_tells_an_octagon_from_a_circle():
    """``prism_fit``: an octagon's wall fits its outline far better than a circle, and the
    fit finds its width across the faces and the faces' yaw; a circle's wall does not."""
    from bidemosyn.perception.pose import PRISM_FIT_RATIO, _prism_inradius, prism_fit

    rng = np.random.default_rng(0)
    a, yaw = 0.026, np.radians(15.0)
    t = np.linspace(-np.pi / 2, np.pi / 2, 400)  # the half facing the camera
    rho = a / np.cos((t - yaw + np.pi / 8) % (np.pi / 4) - np.pi / 8)  # the octagon's outline
    c = np.array([0.1, -0.2])
    octagon = c + np.stack([rho * np.cos(t), rho * np.sin(t)], 1) + rng.normal(0, 1e-4, (len(t), 2))
    fit = prism_fit(octagon, c, 8)
    assert fit.inradius == pytest.approx(a, abs=3e-4)
    assert abs((fit.yaw - yaw + np.pi / 8) % (np.pi / 4) - np.pi / 8) < np.radians(1.5)
    circle_r = float(np.median(np.linalg.norm(octagon - c, axis=1)))
    band = np.zeros(len(t), int)
    assert _prism_inradius(octagon, c, circle_r, np.array([circle_r]), band) == pytest.approx(a, abs=3e-4)
    round_ = c + 0.027 * np.stack([np.cos(t), np.sin(t)], 1) + rng.normal(0, 1e-4, (len(t), 2))
    assert prism_fit(round_, c, 8).residual > PRISM_FIT_RATIO * 1e-4
    assert _prism_inradius(round_, c, 0.027, np.array([0.027]), band) is None


def test_an_octagonal_bottle_is_as_wide_as_across_its_faces(tmp_path):
    """An octagonal capped bottle, which a circle fits within ``ROUND_TOL``, is perceived as
    wide as across its faces (a side pinch's width), a round one as its diameter."""
    from bidemosyn.perception import ObjectSpec
    from bidemosyn.twin.objects import get_instance
    from bidemosyn.twin.scene import ObjectPlacement

    spec = ObjectSpec("bottle", "bottle", "capped_bottle", "left", "axial", "upright")
    for name in ("cbottle_octo", "cbottle_round"):
        est, _ = _perceive_twin(tmp_path / name, "unscrew", {"bottle": name},
                                {"bottle": ObjectPlacement(0.15, -0.01, 0.0)}, [spec])
        width = 2 * get_instance(name).radius  # the inradius: across the faces
        assert est["bottle"].size[0] == pytest.approx(width, abs=0.0015), name


@pytest.mark.parametrize("mug_xy,yaw", [((0.16, -0.04), 0.0), ((0.2, 0.15), 0.0), ((0.16, -0.04), 2.5)])
def test_mug_handle_direction_on_millimetre_depth(render, mug_xy, yaw):
    """A depth image in whole millimetres (a capture's depth.png) measures a depth noise of
    its quantization (k about 0.3 mm/m^2), below ``PerceptionConfig.denoise_k``: no sensor's
    veil. The handle's direction is then the middle of its points' angular extent; their
    median follows the side of the handle the camera sees (1.2-3 deg off)."""
    from dataclasses import replace

    from bidemosyn.perception.config import DEFAULT_CONFIG

    cap = render(pouring(mug_xy=mug_xy, mug_yaw=yaw))
    cap = replace(cap, depth=(np.round(cap.depth * 1000) / 1000).astype(np.float32))
    scene = scene_cloud(cap)
    assert 0 < scene.noise_k < DEFAULT_CONFIG.denoise_k
    pts = object_points(cap, scene, cap.meta["gt"]["mug"]["mask"]).points
    res = estimate_pose(pts, ObjectSpec("mug", "mug", "mug"), scene.plane, cap.camera.T_world_camera[:3, 3],
                        noise_k=scene.noise_k, clean_k=DEFAULT_CONFIG.denoise_k)
    err = np.degrees(np.arctan2(res.T_world_obj[1, 0], res.T_world_obj[0, 0])) - np.degrees(yaw)
    assert abs((err + 180) % 360 - 180) < 1.0 and res.axis_confident


class _HalfTop(NamedTuple):
    """A twin square bottle's points with the far half of its top left out."""

    kept: np.ndarray  # (N, 3) world
    T_true: np.ndarray  # (4, 4)
    plane: object
    cam: np.ndarray  # (3,)
    away: np.ndarray  # (2,) unit, from the camera toward the bottle, seen from above
    spec: object


def _square_bottle_half_top(tmp_path) -> _HalfTop:
    from bidemosyn.capture import load_capture
    from bidemosyn.perception import ObjectSpec
    from bidemosyn.perception.cloud import scene_cloud
    from bidemosyn.twin.scene import ObjectPlacement

    bottle = ObjectSpec("bottle", "bottle", "bottle", "left", "axial")
    mug = ObjectSpec("mug", "mug", "mug", "right")
    est, gt = _perceive_twin(tmp_path, "pouring", {"bottle": "bottle_square", "mug": "mug_round"},
                             {"bottle": ObjectPlacement(-0.2, 0.1, np.radians(30)),
                              "mug": ObjectPlacement(0.19, 0.03, 0.0)}, [bottle, mug])
    e, T_true = est["bottle"], gt["bottle"]
    cap = load_capture(tmp_path / "cap")
    cam = cap.camera.T_world_camera[:3, 3]
    pts = e.points
    top = pts[:, 2] > np.percentile(pts[:, 2], 99.5) - 0.006
    away = T_true[:2, 3] - cam[:2]
    away = away / np.linalg.norm(away)
    far = (pts[:, :2] - T_true[:2, 3]) @ away > 0
    return _HalfTop(pts[~(top & far)], T_true, scene_cloud(cap).plane, cam, away, bottle)


def test_square_bottle_with_half_its_top_hidden_keeps_its_footprint(tmp_path):
    """A square bottle whose rim shows only on the camera's side (the far half hidden, as
    by a gripper above it or seen from afar at 3 mm a pixel) gives a rim outline half the
    bottle wide; the bottle's own points stick out of that outline, so the footprint of all
    its points is the square (the outline alone gave a 47 mm box 7 mm off, or a circle)."""
    b = _square_bottle_half_top(tmp_path)
    res = estimate_pose(b.kept, b.spec, b.plane, b.cam)
    assert np.linalg.norm(res.T_world_obj[:2, 3] - b.T_true[:2, 3]) < 0.002
    assert np.all(np.abs(np.sort(res.size[:2]) - 0.06) < 0.003)


def test_square_bottle_footprint_leaves_out_the_table_behind_its_foot(tmp_path):
    """Near the table, depth noise and flying pixels of the table behind an object pass for its
    points, out where their rays meet the table (a d435 capture: 2 % of a square bottle's
    points, 5-10 mm high, 70 mm behind it). The footprint of all its points comes from its body
    above the foot (``FOOT_BODY``): still the 60 mm square, not a 100 x 75 mm box 20 mm off."""
    b = _square_bottle_half_top(tmp_path)  # the top outline partial: the all-points footprint decides
    rng = np.random.default_rng(0)
    n = int(0.02 * len(b.kept)) + 1
    side = np.array([-b.away[1], b.away[0]])
    stray = b.T_true[:2, 3] + 0.07 * b.away + rng.uniform(-0.04, 0.02, (n, 1)) * side
    table_z = float(np.percentile(b.kept[:, 2], 0.5)) - 0.005  # about the table's height under the bottle
    stray = np.column_stack([stray, table_z + rng.uniform(0.005, 0.010, n)])
    res = estimate_pose(np.concatenate([b.kept, stray]), b.spec, b.plane, b.cam)
    assert np.linalg.norm(res.T_world_obj[:2, 3] - b.T_true[:2, 3]) < 0.003
    assert np.all(np.abs(np.sort(res.size[:2]) - 0.06) < 0.004)


@pytest.mark.parametrize("xy,yaw", [((0.17, 0.055), 0.0), ((0.2, -0.02), 0.5), ((0.25, 0.0), 2.0)])
def test_square_mug_under_d435_noise_keeps_its_box(tmp_path, xy, yaw):
    """A square mug (84 mm cup, handle to 114 mm) in a d435 capture: the rim's rectangle is
    taken around the rim's own circle (the near wall's circle, fitted to a flat face, sits
    7-9 mm toward the camera and cut the far side of the rim off: an 87 x 58 mm outline), and
    the handle is what sticks out of one of its sides above the foot (near the table, the
    table's flying pixels behind the cup reach 70-96 mm out). The box is the mug's within a
    few mm, x toward the handle."""
    from bidemosyn.capture import load_capture
    from bidemosyn.perception import perceive
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.scene import ObjectPlacement, build_scene
    from bidemosyn.twin.sensors import make_sensor
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    from bidemosyn.geometry import pose7_to_T

    scene = build_scene(get_task("pouring"), {"bottle": "bottle_round", "mug": "mug_square"},
                        {"bottle": ObjectPlacement(-0.2, 0.1, 0.0), "mug": ObjectPlacement(xy[0], xy[1], yaw)})
    write_capture_dir(scene, tmp_path / "cap", {}, make_sensor("d435"))
    specs = [ObjectSpec("bottle", "bottle", "bottle", "left", "axial"), ObjectSpec("mug", "mug", "mug", "right")]
    est = perceive(load_capture(tmp_path / "cap"), specs, "classic", workcell=load_workcell("primary"))["mug"]
    gt = json.loads((tmp_path / "cap" / "gt.json").read_text())["objects"]["mug"]
    T_true = pose7_to_T(np.array(gt["pose"]))
    assert np.linalg.norm(est.T_world_obj[:2, 3] - T_true[:2, 3]) < 0.004
    assert np.all(np.abs(est.size - np.array(gt["size"])) < 0.005), est.size
    assert est.T_world_obj[:3, 0] @ T_true[:3, 0] > np.cos(np.radians(5)) and est.axis_confident


def _capped_bottle_cloud(rng: np.random.Generator, sigma: float, open_top: bool = False) -> np.ndarray:
    """(N, 3) points of an upright bottle at the origin as a camera in front and above sees
    it: the near half of a 31 mm body wall up to 150 mm, its shoulder ring, a 15 mm neck
    and cap up to 185 mm whose top is a filled disc (``open_top``: a 12 mm opening whose
    inside shows 60 mm down), heights with Gaussian noise ``sigma`` (m)."""
    def ring(n, r0, r1, z0, z1, near=False):
        a = rng.uniform(-np.pi, 0.0, n) if near else rng.uniform(-np.pi, np.pi, n)
        r = np.sqrt(rng.uniform(r0 ** 2, r1 ** 2, n))
        return np.c_[r * np.cos(a), r * np.sin(a), rng.uniform(z0, z1, n)]

    parts = [ring(900, 0.031, 0.031, 0.002, 0.150, near=True), ring(300, 0.015, 0.031, 0.150, 0.150),
             ring(200, 0.015, 0.015, 0.150, 0.185, near=True)]
    if open_top:
        parts += [ring(120, 0.012, 0.015, 0.185, 0.185), ring(150, 0.0, 0.012, 0.125, 0.125)]
    else:
        parts.append(ring(400, 0.0, 0.015, 0.185, 0.185))
    pts = np.concatenate(parts)
    pts[:, 2] += rng.normal(0.0, sigma, len(pts))
    return pts


def test_a_closed_top_under_noise_is_measured_on_its_face_not_the_noise_tail():
    """Under 5 mm of depth noise a capped bottle's top comes from its cap's face (within one
    sigma of 185 mm, the cap's wall in the band pulling it a little down), not from the
    99.5th percentile 2.6 sigma above it; an open neck keeps
    the percentile (its rim is no face over the axis), and so does depth whose noise lies
    within the top band."""
    from bidemosyn.perception.cloud import Plane
    from bidemosyn.perception.pose import closed_top

    rng = np.random.default_rng(0)
    spec = ObjectSpec("bottle", "capped_bottle", "capped bottle", symmetry="axial")
    plane, cam = Plane(np.array([0.0, 0.0, 1.0]), 0.0), np.array([0.0, -0.6, 0.8])
    sigma = 0.005
    pts = _capped_bottle_cloud(rng, sigma)

    def noise_k(cloud: np.ndarray, s: float) -> float:  # sigma(z) = k z^2 that is s at the points' median distance
        return s / float(np.median(np.sum((cloud - cam) ** 2, axis=1)))

    k = noise_k(pts, sigma)
    assert closed_top(pts[:, :2], pts[:, 2], sigma)
    assert np.percentile(pts[:, 2], 99.5) > 0.185 + 2 * sigma
    res = estimate_pose(pts, spec, plane, cam, noise_k=k)
    top = res.T_world_obj[2, 3] + res.size[2] / 2
    assert abs(top - 0.185) < sigma
    opened = _capped_bottle_cloud(rng, sigma, open_top=True)
    assert not closed_top(opened[:, :2], opened[:, 2], sigma)
    assert not closed_top(pts[:, :2], pts[:, 2], 0.0)
    quiet = _capped_bottle_cloud(rng, 0.0015)  # 3 sigma within the 6 mm top band: the percentile
    res = estimate_pose(quiet, spec, plane, cam, noise_k=noise_k(quiet, 0.0015))
    assert res.T_world_obj[2, 3] + res.size[2] / 2 == pytest.approx(np.percentile(quiet[:, 2], 99.5), abs=1e-6)


def test_a_capture_measures_its_top_as_its_demo_did():
    """``ref_closed`` (the demo's top, :func:`reference_closed_top` of its estimate) decides
    for a capture: a closed demo makes a capture's face count even under a tail of
    fattened depth above its cap that fails the capture's own test, an open demo keeps
    the percentile for a capture whose own points look closed."""
    from bidemosyn.perception.cloud import Plane
    from bidemosyn.perception.pose import closed_top, reference_closed_top

    rng = np.random.default_rng(1)
    spec = ObjectSpec("bottle", "capped_bottle", "capped bottle", symmetry="axial")
    plane, cam, sigma = Plane(np.array([0.0, 0.0, 1.0]), 0.0), np.array([0.0, -0.6, 0.8]), 0.005
    pts = _capped_bottle_cloud(rng, sigma)
    k = sigma / float(np.median(np.sum((pts - cam) ** 2, axis=1)))
    demo = estimate_pose(pts, spec, plane, cam, noise_k=k)
    assert reference_closed_top(demo.T_world_obj, demo.size, pts, sigma)
    tail = np.c_[rng.uniform(-0.012, 0.012, (150, 2)), 0.185 + rng.uniform(0.005, 0.03, 150)]  # above the cap
    fattened = np.concatenate([pts, tail])
    assert not closed_top(fattened[:, :2], fattened[:, 2], sigma)

    def top(res) -> float:
        return float(res.T_world_obj[2, 3] + res.size[2] / 2)

    own = top(estimate_pose(fattened, spec, plane, cam, demo.T_world_obj, noise_k=k))
    followed = top(estimate_pose(fattened, spec, plane, cam, demo.T_world_obj, noise_k=k, ref_closed=True))
    assert followed < own - 0.01
    opened = top(estimate_pose(pts, spec, plane, cam, demo.T_world_obj, noise_k=k, ref_closed=False))
    assert opened == pytest.approx(float(np.percentile(pts[:, 2], 99.5)), abs=1e-6)


def test_capped_square_bottle_with_its_cap_cut_keeps_its_footprint(tmp_path):
    """An occluder that cuts a capped square bottle's cap from the side leaves the cap's top
    next to it: the hidden-top rule then gives the bottle the demo's taller height, but the
    top band, the faces and the foot are measured from the highest points seen (the top band
    measured from the demo's height held no point, and the footprint collapsed to the cap's
    18 mm)."""
    from bidemosyn.capture import load_capture
    from bidemosyn.perception import ObjectSpec
    from bidemosyn.perception.cloud import scene_cloud
    from bidemosyn.twin.scene import ObjectPlacement

    spec = ObjectSpec("bottle", "bottle", "capped_bottle", "left", "axial", "upright")
    est, gt = _perceive_twin(tmp_path, "unscrew", {"bottle": "cbottle_square"},
                             {"bottle": ObjectPlacement(0.15, -0.01, 0.0)}, [spec])
    e, T_true = est["bottle"], gt["bottle"]
    cap = load_capture(tmp_path / "cap")
    plane = scene_cloud(cap).plane
    cam = cap.camera.T_world_camera[:3, 3]
    h = plane.height(e.points)
    top = float(np.percentile(h, 99.5))
    side = np.array([-(T_true[1, 3] - cam[1]), T_true[0, 3] - cam[0]])  # across the view, seen from above
    rel = (e.points[:, :2] - T_true[:2, 3]) @ (side / np.linalg.norm(side))
    occ = (h > top - 0.01) & (rel > 0.002)  # the cap's side away from the cut
    res = estimate_pose(e.points[~((h > top - 0.01) & (rel < -0.002))], spec, plane, cam, e.T_world_obj,
                        occluded=occ[~((h > top - 0.01) & (rel < -0.002))], ref_size=np.array([0.062, 0.062, top + 0.01]))
    assert res.size[2] == pytest.approx(top + 0.01, abs=0.002)  # the hidden-top rule took the demo's height
    assert np.all(np.abs(res.size[:2] - 0.048) < 0.004), res.size
    assert np.linalg.norm(res.T_world_obj[:2, 3] - T_true[:2, 3]) < 0.004


def test_cup_with_outline_takes_the_heavier_sources_shape():
    from bidemosyn.perception.pose import OutlineBlend, UprightFit, cup_with_outline
    round_fit = UprightFit(np.array([0.0, 0.0]), 0.05, 0.0, 0.1, np.array([0.1, 0.1]))
    square = OutlineBlend(np.array([0.001, 0.0]), 0.042, 0.9, np.array([0.084, 0.084]), 0.3)
    out = cup_with_outline(round_fit, square)
    assert out.yaw == pytest.approx(0.3) and np.allclose(out.footprint, 0.084)  # a stereo camera's outline wins
    light = cup_with_outline(round_fit, square._replace(weight=0.3))
    assert np.isnan(light.yaw)  # the depth fit's round shape wins
    rect_fit = round_fit._replace(yaw=0.05, footprint=np.array([0.084, 0.082]))
    both = cup_with_outline(rect_fit, square._replace(yaw=1.55))  # 1.55 rad: -0.021 rad a quarter turn on
    assert both.yaw == pytest.approx(0.05 + 0.9 * (1.55 - np.pi / 2 - 0.05))
    assert cup_with_outline(round_fit, square._replace(weight=0.0)) is round_fit


def test_a_square_cups_handle_is_the_side_its_points_pack_densest_across():
    """The depth a stereo matcher fills in between a cup and an object in front of it sticks
    out of the front side over its width; the handle is a bar, its points packed across."""
    from bidemosyn.perception.pose import UprightFit, _prism_handle
    rng = np.random.default_rng(0)
    fit = UprightFit(np.array([0.0, 0.0]), 0.042, 0.0, 0.095, np.array([0.084, 0.084]), 0.0)
    cup = np.c_[rng.uniform(-0.042, 0.042, (400, 2)), rng.uniform(0.0, 0.095, 400)]
    bar = np.c_[rng.uniform(0.062, 0.072, 60), rng.uniform(-0.006, 0.006, 60), rng.uniform(0.03, 0.09, 60)]
    fill = np.c_[rng.uniform(-0.03, 0.03, 80), rng.uniform(-0.075, -0.055, 80), rng.uniform(0.03, 0.09, 80)]
    hd = _prism_handle(np.concatenate([cup, bar, fill]), fit, 0.01, veil=False)
    assert hd is not None and hd.x @ np.array([1.0, 0.0]) > 0.99  # toward the bar, not the wider, fuller fill
    assert hd.length == pytest.approx(0.084 + 0.03, abs=0.004)
