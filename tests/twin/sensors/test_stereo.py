"""The stereo model: SGBM depth on textured planes and on the twin's rendered pair."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.errors import ConfigError
from bidemosyn.twin.render import camera_model, render_capture
from bidemosyn.twin.sensors import make_sensor, sense_capture
from bidemosyn.twin.sensors.stereo import StereoConfig, match_pair, right_consistent
from bidemosyn.twin.sensors.stereo_pair import StereoPair, render_pair

from .conftest import pinhole_K


@pytest.mark.parametrize("disparity_px", [20, 33])
def test_sgbm_depth_of_a_textured_plane_is_f_b_over_d(disparity_px):
    # a fronto-parallel textured plane: the right image is the left shifted by the disparity
    H, W, f = 120, 240, 300.0
    cfg = StereoConfig(projector=False, read_noise_e=0.0, min_depth_m=0.3, max_depth_m=2.0)
    rng = np.random.default_rng(0)
    texture = (rng.random((H, W + disparity_px)) * 255).astype(np.uint8)
    import cv2

    texture = cv2.GaussianBlur(texture, (0, 0), 1.0)
    left, right = texture[:, :W], texture[:, disparity_px:]  # left(u) = right(u - d)
    rgb_l, rgb_r = (np.repeat(im[..., None], 3, axis=-1) for im in (left, right))
    z = f * cfg.baseline_m / disparity_px
    depth = np.full((H, W), z, np.float32)
    res = match_pair(StereoPair(rgb_l, depth, rgb_r, depth), pinhole_K(W, H, f), cfg, np.random.default_rng(1))
    inner = res.depth[10:-10, 90:-10]  # SGBM leaves the first minDisparity + numDisparities columns empty
    assert np.mean(np.isfinite(inner)) > 0.95
    assert np.nanmedian(np.abs(inner - z)) < 0.01 * z


def test_stereo_capture_matches_the_ideal_depth_on_the_table(pouring_scene):
    clean = render_capture(pouring_scene)
    cap = sense_capture(pouring_scene, make_sensor("stereo"), {"seed": 0, "index": 0})
    assert cap.meta["sensor"]["name"] == "stereo" and cap.meta["sensor"]["params"]["baseline_m"] == 0.063
    # table pixels: the clean render's points within 2 mm of the table top (z = 0) inside its extent
    T = clean.camera.T_world_camera
    v, u = np.mgrid[0:clean.camera.height, 0:clean.camera.width]
    K = clean.camera.K
    rays = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones(u.shape)], -1) * clean.depth[..., None]
    world = rays @ T[:3, :3].T + T[:3, 3]
    table = (np.abs(world[..., 2]) < 0.002) & (np.abs(world[..., 0]) < 0.5) & (np.abs(world[..., 1]) < 0.3)
    table[:, :80] = False  # the left columns no right-eye pixel overlaps
    assert table.sum() > 50000
    ok = table & np.isfinite(cap.depth)
    assert ok.sum() / table.sum() > 0.9
    # the error in disparity pixels: |dz| * f * B / z^2 (one disparity pixel is z^2 / (f B) of depth)
    fb = K[0, 0] * cap.meta["sensor"]["params"]["baseline_m"]
    err_px = np.abs(cap.depth[ok] - clean.depth[ok]) * fb / clean.depth[ok] ** 2
    assert np.median(err_px) < 0.2 and np.percentile(err_px, 95) < 0.5
    assert np.median(err_px) > 0.01  # the matcher's own noise, not the render's depth


def test_right_eye_sees_the_scene_shifted_by_f_b_over_z(pouring_scene):
    pair = render_pair(pouring_scene, 0.1)
    K = camera_model(pouring_scene).K
    v, u = 400, 480  # a table pixel
    z = float(pair.depth_left[v, u])
    d = K[0, 0] * 0.1 / z
    ur = int(round(u - d))
    assert pair.depth_right[v, ur] == pytest.approx(z, abs=0.003)
    assert not np.array_equal(pair.rgb_left, pair.rgb_right)
    assert np.array_equal(camera_model(pouring_scene).T_world_camera, render_capture(pouring_scene).camera.T_world_camera)


def test_baseline_outside_50_to_120_mm_is_an_error():
    with pytest.raises(ConfigError, match="baseline_m"):
        StereoConfig(baseline_m=0.2)
    assert StereoConfig(baseline_m=0.12).disparity_range(500.0)[1] % 16 == 0


def test_right_consistent_keeps_pairs_that_agree_and_drops_the_rest():
    disp_left = np.array([[np.nan, 2.0, 2.0, 2.0, 2.0, 2.0]], np.float32)
    disp_right = np.full((1, 6), 2.0, np.float32)
    disp_right[0, 1] = 4.0  # left pixel 3 matched right pixel 1, which matches elsewhere
    ok = right_consistent(disp_left, disp_right, 1.0)
    assert ok.tolist() == [[False, False, True, False, True, True]]  # pixel 1 matches outside the image


def _square_pair(cfg: StereoConfig, f: float, d_back: int, d_front: int):
    """A textured background plane at disparity ``d_back`` and a textured square in front of
    it at ``d_front`` (px); the left and right images and the true left disparity."""
    import cv2

    H, W = 160, 320
    rng = np.random.default_rng(3)
    back = cv2.GaussianBlur((rng.random((H, W + 64)) * 255).astype(np.uint8), (0, 0), 1.0)
    front = cv2.GaussianBlur((rng.random((H, W + 64)) * 255).astype(np.uint8), (0, 0), 1.0)
    u0, u1, v0, v1 = 170, 250, 40, 120  # the square in the left image
    left, right = back[:, 32:32 + W].copy(), back[:, 32 + d_back:32 + d_back + W].copy()
    left[v0:v1, u0:u1] = front[v0:v1, u0:u1]
    right[v0:v1, u0 - d_front:u1 - d_front] = front[v0:v1, u0:u1]
    truth = np.full((H, W), float(d_back))
    truth[v0:v1, u0:u1] = d_front
    rgb_l, rgb_r = (np.repeat(im[..., None], 3, axis=-1) for im in (left, right))
    depth = np.full((H, W), f * cfg.baseline_m / d_back, np.float32)
    return StereoPair(rgb_l, depth, rgb_r, depth), truth


def test_right_view_check_turns_fattened_foreground_into_holes():
    # SGBM's block straddles the square's edge and gives background pixels beside it the
    # square's disparity; the right view's own disparity there is the background's
    f = 300.0
    base = dict(projector=False, read_noise_e=0.0, min_depth_m=0.3, max_depth_m=2.0)
    fattened = {}
    for check in (-1.0, 1.0):
        cfg = StereoConfig(right_check_px=check, **base)
        pair, truth = _square_pair(cfg, f, 12, 28)
        res = match_pair(pair, pinhole_K(*truth.shape[::-1], f), cfg, np.random.default_rng(1))
        wrong = np.isfinite(res.disparity) & (truth == 12) & (np.abs(res.disparity - 28) < 3)
        fattened[check] = int(wrong.sum())
        if check > 0:  # what stays lies within the block's half width of the square (both views fatten it)
            near = np.zeros_like(wrong)
            near[40 - 2:120 + 2, 170 - 2:250 + 2] = True
            assert not np.any(wrong & ~near)
    assert fattened[-1.0] > 40  # the matcher alone fattens the square
    assert fattened[1.0] < 0.75 * fattened[-1.0]


def test_the_pouring_demos_mug_perceives_on_its_stereo_observation(pouring_scene, monkeypatch):
    """The demo's observation through ``stereo``: under its 5-7 mm of depth noise the mug's
    top (the 99.5th percentile of its heights) sits above its rim, and a 6 mm top band held
    a few of the rim's noisiest points, whose circle put the mug 11 mm toward the camera
    and its handle's direction, read from that centre, 10.7 degrees off. The band
    ``NOISE_SIGMAS`` sigma deep (``pose.top_band_depth``) holds the rim, and the colour
    outline's circle (``pose.with_outline``) holds the cup's axis even with the 6 mm band."""
    from scipy.spatial.transform import Rotation

    import bidemosyn.perception.pose as pose
    from bidemosyn.perception import ObjectSpec, perceive
    from bidemosyn.twin.groundtruth import ground_truth
    from bidemosyn.workcell import load_workcell

    cap = sense_capture(pouring_scene, make_sensor("stereo"), {})
    gt = ground_truth(pouring_scene)["objects"]["mug"]["pose"]
    x_true = Rotation.from_quat([gt[4], gt[5], gt[6], gt[3]]).as_matrix()[:, 0]
    specs = [ObjectSpec("bottle", "bottle", "bottle", arm="left", symmetry="axial"),
             ObjectSpec("mug", "mug", "mug", arm="right")]

    def mug_errors():
        e = perceive(cap, specs, workcell=load_workcell("primary"))["mug"]
        x = e.T_world_obj[:3, 0]
        yaw = np.degrees(abs(np.arctan2(x[1], x[0]) - np.arctan2(x_true[1], x_true[0])))
        return 1000 * float(np.linalg.norm(e.T_world_obj[:2, 3] - np.asarray(gt[:2]))), float(yaw)

    pos_mm, yaw_deg = mug_errors()
    assert pos_mm < 5.0 and yaw_deg < 3.0, (pos_mm, yaw_deg)
    monkeypatch.setattr(pose, "top_band_depth", lambda sigma: pose.TOP_BAND)
    pos_mm, yaw_deg = mug_errors()
    assert pos_mm < 5.0 and yaw_deg < 3.0, (pos_mm, yaw_deg)
    monkeypatch.setattr(pose, "with_outline", lambda fit, *a, **k: pose.OutlineBlend(fit.c, fit.r, 0.0, fit.footprint))
    pos_mm, yaw_deg = mug_errors()  # the depth fit alone, on the 6 mm band
    assert pos_mm > 8.0 and yaw_deg > 6.0, (pos_mm, yaw_deg)
