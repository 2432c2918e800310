"""The station's RealSense source without hardware: an ``rs.software_device`` with a depth
(Z16) and a colour (RGB8) sensor, their intrinsics and extrinsics, fed known frames through
the source's syncer reader; and the calibration file's validation."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from bidemosyn.errors import InputError
from bidemosyn.geometry import make_T
from bidemosyn.station.sources.realsense import (Calibration, RealSenseConfig, RealSenseSource, SyncerReader,
                                                 load_calibration)

W, H = 64, 48
T_WC = make_T(np.array([[1.0, 0, 0], [0, -1, 0], [0, 0, -1]]), [0.1, -0.2, 1.2])


@pytest.fixture(scope="module")
def rs():
    try:
        import pyrealsense2
    except ImportError as exc:
        pytest.skip(f"pyrealsense2 cannot import (pip install 'bidemosyn[realsense]'; it needs libusb-1.0): {exc}")
    return pyrealsense2


def _intrinsics(rs, w, h, fx, fy, ppx, ppy, model=None, coeffs=(0, 0, 0, 0, 0)):
    i = rs.intrinsics()
    i.width, i.height, i.fx, i.fy, i.ppx, i.ppy = w, h, fx, fy, ppx, ppy
    i.model = model if model is not None else rs.distortion.inverse_brown_conrady
    i.coeffs = list(coeffs)
    return i


class Rig:
    """A software device: depth sensor (Z16, ``depth_unit_m``) and colour sensor (RGB8),
    ``T_colour_depth`` the depth-to-colour extrinsic (4, 4)."""

    def __init__(self, rs, depth_K, colour_K, size=(W, H), depth_unit_m=0.0005, T_colour_depth=np.eye(4),
                 serial="012345678901", colour=True, colour_coeffs=(0, 0, 0, 0, 0)):
        self.rs, (w, h) = rs, size
        self.size, self.depth_unit_m = size, depth_unit_m
        self.dev = rs.software_device()
        self.dev.register_info(rs.camera_info.name, "Software D400")
        self.dev.register_info(rs.camera_info.serial_number, serial)
        self.ds = self.dev.add_sensor("Stereo Module")
        vs = rs.video_stream()
        vs.type, vs.index, vs.uid, vs.width, vs.height, vs.fps, vs.bpp = rs.stream.depth, 0, 0, w, h, 30, 2
        vs.fmt = rs.format.z16
        vs.intrinsics = _intrinsics(rs, w, h, depth_K[0, 0], depth_K[1, 1], depth_K[0, 2], depth_K[1, 2],
                                    rs.distortion.brown_conrady)
        self.dp = self.ds.add_video_stream(vs)
        self.ds.add_read_only_option(rs.option.depth_units, depth_unit_m)
        self.cs = self.cp = None
        if colour:
            self.cs = self.dev.add_sensor("RGB Camera")
            cv = rs.video_stream()
            cv.type, cv.index, cv.uid, cv.width, cv.height, cv.fps, cv.bpp = rs.stream.color, 0, 1, w, h, 30, 3
            cv.fmt = rs.format.rgb8
            cv.intrinsics = _intrinsics(rs, w, h, colour_K[0, 0], colour_K[1, 1], colour_K[0, 2], colour_K[1, 2],
                                        coeffs=colour_coeffs)
            self.cp = self.cs.add_video_stream(cv)
            ext = rs.extrinsics()
            ext.rotation = np.asarray(T_colour_depth[:3, :3]).T.ravel().tolist()  # column-major
            ext.translation = np.asarray(T_colour_depth[:3, 3]).tolist()
            self.dp.register_extrinsics_to(self.cp, ext)
        self.dev.create_matcher(rs.matchers.default)
        self.n = 0

    def inject(self, depth_units: np.ndarray, rgb: np.ndarray, times: int = 3) -> None:
        """``times`` framesets of the same images (the syncer pairs them from the second on)."""
        rs, (w, _) = self.rs, self.size
        self._keep = (np.ascontiguousarray(depth_units, np.uint16), np.ascontiguousarray(rgb, np.uint8))
        for _ in range(times):
            self.n += 1
            for sensor, prof, pixels, bpp in ((self.ds, self.dp, self._keep[0], 2), (self.cs, self.cp, self._keep[1], 3)):
                f = rs.software_video_frame()
                f.pixels, f.bpp, f.stride = pixels, bpp, bpp * w
                f.timestamp, f.domain, f.frame_number = self.n * 33.0, rs.timestamp_domain.hardware_clock, self.n
                f.profile = prof.as_video_stream_profile()
                if bpp == 2:
                    f.depth_units = self.depth_unit_m
                sensor.on_video_frame(f)

    def source(self, calibration=None, size=None, **kw) -> RealSenseSource:
        w, h = size or self.size
        cfg = RealSenseConfig(width=w, height=h, timeout_s=2.0)
        cal = calibration or Calibration(T_WC, None, Path("calibration.yaml"))
        return RealSenseSource(cal, cfg, reader=SyncerReader(self.dev, cfg), **kw)


def _K(fx, fy, cx, cy):
    return np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])


def test_intrinsics_and_depth_scale_come_from_the_streams(rs):
    K = _K(50.0, 51.0, 31.5, 23.5)
    rig = Rig(rs, K, K, depth_unit_m=0.0005)
    units = np.tile(np.arange(1000, 1000 + W, dtype=np.uint16), (H, 1))
    units[:, :4] = 0
    units[10:12, 30:33] = 0
    rgb = np.zeros((H, W, 3), np.uint8)
    rgb[..., 0], rgb[..., 1] = np.arange(W)[None] * 3, np.arange(H)[:, None] * 5
    src = rig.source()
    try:
        rig.inject(units, rgb)
        assert src.depth_scale_m == pytest.approx(0.0005, rel=1e-6)
        g = src.grab()
        cam = g.capture.camera
        assert (cam.width, cam.height) == (W, H)
        assert np.allclose(cam.K, K, atol=1e-5)
        assert np.array_equal(cam.T_world_camera, T_WC)
        assert np.array_equal(g.capture.rgb, rgb)
        d = g.capture.depth
        assert d.dtype == np.float32 and d.shape == (H, W)
        # same intrinsics, identity extrinsic: the aligned depth is the injected depth
        assert np.array_equal(np.isnan(d), units == 0)
        ok = units > 0
        assert np.allclose(d[ok], units[ok] * np.float32(src.depth_scale_m), rtol=1e-6)
        assert g.capture.meta["realsense"]["serial"] == "012345678901"
        rig.inject(units, rgb)
        assert np.array_equal(src.frame().rgb, rgb)
    finally:
        src.close()


def test_the_aligned_depth_lands_on_the_colour_pixels(rs):
    """A depth patch at 1 m seen through different intrinsics and a translated colour camera
    lands where the pinhole model puts it."""
    Kd, Kc = _K(45.0, 45.0, 32.0, 24.0), _K(60.0, 58.0, 30.0, 25.0)
    T_cd = make_T(np.eye(3), [0.1, 0.04, 0.01])
    rig = Rig(rs, Kd, Kc, depth_unit_m=0.001, T_colour_depth=T_cd)
    units = np.zeros((H, W), np.uint16)
    ud, vd = 44, 36
    units[vd - 1:vd + 2, ud - 1:ud + 2] = 1000  # 1 m
    src = rig.source()
    try:
        rig.inject(units, np.full((H, W, 3), 90, np.uint8))
        d = src.grab().capture.depth
    finally:
        src.close()
    p_d = np.array([(ud - Kd[0, 2]) / Kd[0, 0], (vd - Kd[1, 2]) / Kd[1, 1], 1.0]) * 1.0
    p_c = T_cd[:3, :3] @ p_d + T_cd[:3, 3]
    uc, vc = (Kc @ (p_c / p_c[2]))[:2]
    vs, us = np.nonzero(np.isfinite(d))
    assert abs(uc - ud) > 4 and abs(vc - vd) > 2  # the extrinsic and intrinsics move it
    # align fills each depth pixel's projected rectangle, its corners rounded: within a pixel
    assert abs(us.mean() - uc) <= 1.0 and abs(vs.mean() - vc) <= 1.0, (us, vs, uc, vc)
    # rs.align copies the depth sensor's Z to the colour pixels (it does not re-measure z
    # along the colour camera's axis): 1 m, not p_c[2] = 1.01 m
    assert np.allclose(d[vs, us], 1.0, atol=1e-6)


def test_a_device_without_colour_or_with_distortion_is_refused(rs):
    K = _K(50.0, 50.0, 32.0, 24.0)
    with pytest.raises(InputError, match=r"Software D400 \(serial 012345678901\) has no colour \(RGB8\) stream"):
        SyncerReader(Rig(rs, K, K, colour=False).dev, RealSenseConfig(width=W, height=H))
    with pytest.raises(InputError, match="no depth .* of 640x480; it has 64x48@30"):
        SyncerReader(Rig(rs, K, K).dev, RealSenseConfig())
    rig = Rig(rs, K, K, colour_coeffs=(0.1, 0, 0, 0, 0))
    src = rig.source()
    try:
        rig.inject(np.full((H, W), 900, np.uint16), np.zeros((H, W, 3), np.uint8))
        with pytest.raises(InputError, match="has distortion"):
            src.grab()
    finally:
        src.close()


def test_the_calibration_serial_must_match_the_device(rs, tmp_path):
    K = _K(50.0, 50.0, 32.0, 24.0)
    rig = Rig(rs, K, K)
    cal = Calibration(T_WC, "999", tmp_path / "cal.yaml")
    with pytest.raises(InputError) as exc:
        rig.source(cal)
    assert exc.value.field == "serial" and "cal.yaml" in str(exc.value) and "012345678901" in str(exc.value)
    with pytest.raises(InputError, match="--serial is '1'"):
        rig.source(cal, serial="1")


def test_a_bad_robot_state_file_names_its_field(tmp_path):
    from bidemosyn.station.sources.realsense import joints_from_file

    p = tmp_path / "robot_state.json"
    read = joints_from_file(p)
    with pytest.raises(InputError):
        read()
    p.write_text(json.dumps({"joints": {"left": [0.1, "x"]}}))
    with pytest.raises(InputError) as exc:
        read()
    assert exc.value.field == "joints.left" and exc.value.path == p
    p.write_text(json.dumps({"joints": {"left": [0.1, 0.2]}}))
    assert np.allclose(read()["left"], [0.1, 0.2])


def test_no_device_plugged_in_is_an_error_naming_serial(rs):
    from bidemosyn.station.sources.realsense import find_device

    class Empty:
        def query_devices(self):
            return []

    with pytest.raises(InputError, match="no RealSense device found") as exc:
        find_device(None, Empty())
    assert exc.value.field == "--serial"


GOOD = {"T_world_camera": T_WC.tolist(), "serial": "012345678901", "method": "board"}


@pytest.mark.parametrize("doc, field, match", [
    ({"serial": "1"}, "T_world_camera", "missing"),
    ({"T_world_camera": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}, "T_world_camera", "4x4"),
    ({"T_world_camera": (T_WC + np.diag([0, 0, 0, 1.0])).tolist()}, "T_world_camera[3]", "bottom row"),
    ({"T_world_camera": (T_WC @ np.diag([1.01, 1, 1, 1])).tolist()}, "T_world_camera", "not orthonormal"),
    ({"T_world_camera": (T_WC @ np.diag([-1.0, 1, 1, 1])).tolist()}, "T_world_camera", "reflection"),
    ({"T_world_camera": make_T(np.eye(3), [0, 0, 1200.0]).tolist()}, "T_world_camera", "metres"),
    ({**GOOD, "serial": 12345}, "serial", "quoted string"),
    ({**GOOD, "Serial": "1"}, "Serial", "unknown key"),
])
def test_a_bad_calibration_file_names_its_field(tmp_path, doc, field, match):
    p = tmp_path / "cal.json"
    p.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=match) as exc:
        load_calibration(p)
    assert exc.value.field == field and exc.value.path == p


def test_a_calibration_file_reads_as_yaml_or_json(tmp_path):
    import yaml

    (tmp_path / "c.yaml").write_text(yaml.safe_dump(GOOD))
    (tmp_path / "c.json").write_text(json.dumps({"T_world_camera": T_WC.tolist()}))
    a, b = load_calibration(tmp_path / "c.yaml"), load_calibration(tmp_path / "c.json")
    assert np.allclose(a.T_world_camera, T_WC) and a.serial == "012345678901"
    assert np.allclose(b.T_world_camera, T_WC) and b.serial is None
    with pytest.raises(InputError, match="not found"):
        load_calibration(tmp_path / "none.yaml")
    (tmp_path / "bad.yaml").write_text("T_world_camera: [1, 2\n")
    with pytest.raises(InputError, match="not valid YAML"):
        load_calibration(tmp_path / "bad.yaml")


def test_a_station_cycle_on_an_injected_twin_capture(rs, twin_pouring, tmp_path):
    """A twin capture's rgb and depth (as Z16 units of 0.1 mm) through the software device:
    the station's cycle writes a capture dir that loads and that perceive reads."""
    from bidemosyn.capture import load_capture
    from bidemosyn.station.config import StationConfig
    from bidemosyn.station.cycle import run_cycle
    from bidemosyn.station.dataset_run import DatasetRun

    demo, captures = twin_pouring
    twin = load_capture(sorted(captures.iterdir())[0])
    unit = 0.0001
    units = np.where(np.isfinite(twin.depth), np.round(twin.depth / unit), 0).astype(np.uint16)
    rig = Rig(rs, twin.camera.K, twin.camera.K, size=(twin.camera.width, twin.camera.height), depth_unit_m=unit)
    from bidemosyn.station.sources.realsense import joints_from_file

    state = sorted(captures.iterdir())[0] / "robot_state.json"
    src = rig.source(Calibration(twin.camera.T_world_camera, None, tmp_path / "cal.yaml"),
                     joints=joints_from_file(state))
    try:
        rig.inject(units, twin.rgb)
        grab = src.grab()
    finally:
        src.close()
    cam = grab.capture.camera
    assert np.allclose(cam.K, twin.camera.K, atol=1e-4)
    ok = units > 0
    assert np.array_equal(np.isnan(grab.capture.depth), ~ok)
    assert np.allclose(grab.capture.depth[ok], twin.depth[ok], atol=unit)
    run = DatasetRun(demo, tmp_path / "run", StationConfig(source="realsense", calibration=str(tmp_path / "cal.yaml"),
                                                           formats=("zarr",)))
    try:
        res = run_cycle(run, grab, src.kind)
    finally:
        run.finalize()
    path = tmp_path / "run" / "captures" / res.capture
    back = load_capture(path)
    assert back.meta["station"] == {"source": "realsense"} and back.meta["realsense"]["serial"] == "012345678901"
    assert np.array_equal(back.rgb, twin.rgb)
    assert np.allclose(back.depth[ok], twin.depth[ok], atol=0.0006)  # depth.png holds millimetres
    assert back.robot_joints.keys() == twin.robot_joints.keys()
    assert all(np.allclose(back.robot_joints[a], twin.robot_joints[a]) for a in twin.robot_joints)
    line = json.loads((tmp_path / "run" / "episodes.jsonl").read_text().splitlines()[0])
    assert res.accepted, res  # the folder source's cycle accepts this capture too
    assert line["capture"] == res.capture
    from typer.testing import CliRunner

    from bidemosyn.cli import app

    out = CliRunner().invoke(app, ["perceive", str(path), "--demo", str(demo), "--json"])
    assert out.exit_code == 0, out.output


def test_the_command_needs_a_calibration_for_realsense(tmp_path):
    from typer.testing import CliRunner

    from bidemosyn.cli import app

    res = CliRunner().invoke(app, ["station", "--demo", str(tmp_path / "none"), "--out", str(tmp_path / "run"),
                                   "--source", "realsense"])
    assert res.exit_code == 2, res.output
    assert "--calibration" in res.output


def test_the_command_checks_the_calibration_and_the_device_before_any_work(rs, tmp_path):
    from typer.testing import CliRunner

    from bidemosyn.cli import app

    if len(rs.context().query_devices()):
        pytest.skip("a RealSense device is plugged in")
    base = ["station", "--demo", str(tmp_path / "none"), "--out", str(tmp_path / "run"), "--source", "realsense"]
    res = CliRunner().invoke(app, [*base, "--calibration", str(tmp_path / "cal.yaml")])
    assert res.exit_code == 2 and "cal.yaml" in res.output and "not found" in res.output, res.output
    (tmp_path / "cal.yaml").write_text(json.dumps(GOOD))
    res = CliRunner().invoke(app, [*base, "--calibration", str(tmp_path / "cal.yaml")])
    assert res.exit_code == 2 and "no RealSense device found" in res.output, res.output
    assert not (tmp_path / "run").exists()


def test_the_feed_version_changes_with_the_scene_only(rs):
    K = _K(50.0, 50.0, 32.0, 24.0)
    rig = Rig(rs, K, K)
    units = np.full((H, W), 1500, np.uint16)
    a = np.full((H, W, 3), 100, np.uint8)
    b = a.copy()
    b[:, : W // 2] = 200  # half the image changes
    src = rig.source()
    try:
        versions = []
        for rgb in (a, a + 1, b):  # one grey level of noise is the same scene
            rig.inject(units, rgb)
            versions.append(src.frame().version)
        rig.inject(units, b)
        grab = src.grab()
    finally:
        src.close()
    assert versions[0] == versions[1] and versions[2] == versions[1] + 1
    assert grab.version == versions[2] and grab.capture.robot_joints is None


def test_a_missing_pyrealsense2_names_the_extra(monkeypatch):
    import sys

    from bidemosyn.errors import MissingExtraError
    from bidemosyn.station.sources.realsense import _rs

    monkeypatch.setitem(sys.modules, "pyrealsense2", None)
    with pytest.raises(MissingExtraError, match=r"bidemosyn\[realsense\]"):
        _rs()
