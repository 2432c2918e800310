from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from bidemosyn.capture import Camera, Capture, load_capture, save_capture
from bidemosyn.errors import InputError


def make_capture(h=24, w=32):
    K = np.array([[30.0, 0, w / 2], [0, 30.0, h / 2], [0, 0, 1]])
    T = np.eye(4)
    T[2, 3] = 1.0
    depth = np.full((h, w), 0.8, np.float32)
    depth[0, 0] = np.nan
    rgb = np.random.default_rng(0).integers(0, 255, (h, w, 3), dtype=np.uint8)
    return Capture(rgb, depth, Camera(w, h, K, T), meta={"cell": 3}, robot_joints={"left": np.zeros(6)})


@pytest.mark.parametrize("fmt, level", [("png", None), ("npy", None), ("png", 1)])
def test_round_trip(tmp_path, fmt, level):
    cap = make_capture()
    d = save_capture(cap, tmp_path / "c", depth_format=fmt, png_level=level)
    back = load_capture(d)
    assert np.array_equal(back.rgb, cap.rgb)
    assert np.isnan(back.depth[0, 0]) and np.allclose(back.depth[1:, 1:], 0.8, atol=1e-3)
    assert back.meta == {"cell": 3} and np.allclose(back.robot_joints["left"], 0)
    assert np.allclose(back.camera.K, cap.camera.K)


def test_bad_captures(tmp_path):
    d = save_capture(make_capture(), tmp_path / "c")
    cam = json.loads((d / "camera.json").read_text())
    (d / "camera.json").write_text(json.dumps({**cam, "K": [[1, 0], [0, 1]]}))
    with pytest.raises(InputError, match=r"camera.json: field 'K': expected shape \(3, 3\)"):
        load_capture(d)
    bad_T = np.eye(4)
    bad_T[0, 0] = 2
    (d / "camera.json").write_text(json.dumps({**cam, "T_world_camera": bad_T.tolist()}))
    with pytest.raises(InputError, match="T_world_camera.*rotation"):
        load_capture(d)
    (d / "camera.json").write_text(json.dumps(cam))
    (d / "rgb.png").write_bytes(b"garbage")
    with pytest.raises(InputError, match="rgb.png: not a readable PNG"):
        load_capture(d)
    Image.fromarray(np.zeros((10, 10, 3), np.uint8)).save(d / "rgb.png")
    with pytest.raises(InputError, match="rgb.png: image is 10x10, camera.json says 32x24"):
        load_capture(d)
    Image.fromarray(np.zeros((24, 32, 3), np.uint8)).save(d / "rgb.png")
    Image.fromarray(np.zeros((24, 32), np.uint16)).save(d / "depth.png")
    with pytest.raises(InputError, match="depth.png: depth has no valid pixel"):
        load_capture(d)
    (d / "depth.png").unlink()
    with pytest.raises(InputError, match="missing depth"):
        load_capture(d)


def test_nan_depth_npy_is_invalid_not_error(tmp_path):
    cap = make_capture()
    cap.depth[5:10] = np.nan
    back = load_capture(save_capture(cap, tmp_path / "c", depth_format="npy"))
    assert np.isnan(back.depth[5:10]).all() and np.isfinite(back.depth[12:]).all()


@pytest.mark.parametrize("mode", ["RGB", "RGBA", "L", "P"])
def test_rgb_decoders_agree(tmp_path, mode):
    """The fast PNG path (imagecodecs, when installed) gives OpenCV's RGB array for every
    PNG layout, or leaves the image to OpenCV."""
    import cv2

    from bidemosyn.capture import _imread

    rgb = np.random.default_rng(1).integers(0, 255, (12, 16, 3), dtype=np.uint8)
    img = Image.fromarray(rgb).convert(mode)
    img.save(tmp_path / "x.png")
    ref = cv2.imread(str(tmp_path / "x.png"), cv2.IMREAD_COLOR_RGB)
    out = _imread(tmp_path / "x.png", cv2.IMREAD_COLOR_RGB)
    assert out.shape == (12, 16, 3) and out.dtype == np.uint8 and np.array_equal(out, ref)


@pytest.mark.parametrize("fast", [True, False])
def test_depth_decoders_agree(tmp_path, monkeypatch, fast):
    import sys

    import cv2

    if not fast:
        monkeypatch.setitem(sys.modules, "imagecodecs", None)  # not installed: OpenCV alone

    from bidemosyn.capture import _imread

    mm = np.random.default_rng(2).integers(0, 65535, (12, 16), dtype=np.uint16)
    Image.fromarray(mm).save(tmp_path / "d.png")
    out = _imread(tmp_path / "d.png", cv2.IMREAD_UNCHANGED)
    assert out.dtype == np.uint16 and np.array_equal(out, cv2.imread(str(tmp_path / "d.png"), cv2.IMREAD_UNCHANGED))
    (tmp_path / "n.png").write_bytes(b"not a png")
    with pytest.raises(InputError, match="not a readable PNG"):
        _imread(tmp_path / "n.png", cv2.IMREAD_UNCHANGED)


def test_pixel_rays_invert_project():
    """A world point's pixel (``project``) and its camera depth give the point back along
    ``pixel_rays``; the rays have unit camera z and their unit form unit length."""
    from bidemosyn.capture import pixel_rays, project

    cam = Camera(640, 480, np.array([[600.0, 0, 320], [0, 610.0, 240], [0, 0, 1]]), _T_world_camera_tilted())
    rng = np.random.default_rng(0)
    p_world = rng.uniform([-0.3, -0.3, 0.0], [0.3, 0.3, 0.2], (50, 3))
    proj = project(cam, p_world)
    rays = pixel_rays(cam.K, cam.T_world_camera, proj.uv[:, 1], proj.uv[:, 0])
    np.testing.assert_allclose(rays.origin + proj.z[:, None] * rays.d_world, p_world, atol=1e-9)
    z_cam = rays.d_world @ np.asarray(cam.T_world_camera)[:3, 2]
    np.testing.assert_allclose(z_cam, 1.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(rays.unit, axis=1), 1.0, atol=1e-12)


def _T_world_camera_tilted() -> np.ndarray:
    """A camera 1 m above the origin looking down and tilted 30 degrees about x."""
    a = np.radians(30.0)
    R_down = np.array([[1.0, 0, 0], [0, -1, 0], [0, 0, -1]])
    R_tilt = np.array([[1.0, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    T = np.eye(4)
    T[:3, :3] = R_tilt @ R_down
    T[:3, 3] = [0.0, -0.3, 1.0]
    return T
