"""The RealSense source: an Intel RealSense depth camera over pyrealsense2 (extra ``realsense``).

Each read takes one frameset (depth Z16 + colour RGB8), aligns the depth to the colour
stream (``rs.align(rs.stream.color)``: every depth pixel is deprojected with the depth
intrinsics, moved by the depth-to-colour extrinsics and projected into the colour image) and
converts it: depth units times the depth sensor's scale (``get_depth_scale()``, m per unit)
give (H, W) float32 metres, 0 -> NaN. The capture's camera is the colour stream's pinhole
(fx, fy, ppx, ppy read from its stream profile) posed by the calibration file's
``T_world_camera``. A colour stream with non-zero distortion coefficients is refused, not
undistorted: a capture's camera is a pinhole (docs/formats.md).

Frames come through a :class:`FrameReader`: :class:`PipelineReader` (``rs.pipeline`` on a
plugged-in device) or :class:`SyncerReader` (the device's sensors started into an
``rs.syncer``; this is how an ``rs.software_device``, which ``rs.pipeline`` cannot use,
feeds the source frames without hardware).

The feed ``version`` changes when the colour image changed by more than
``RealSenseConfig.change_diff`` grey levels (mean absolute difference of 8 x 8 block means)
since the frame that started the current version; a grab is a fresh frame, tagged with the
version it shows.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, NamedTuple, Protocol

import numpy as np

from ...capture import Camera, Capture
from ...errors import BiDemoSynError, ConfigError, InputError, MissingExtraError, SystemSetupError
from .base import Frame, Grab

DISTORTION_TOL = 1e-6
"""Largest absolute distortion coefficient of the colour stream taken as no distortion."""
ROTATION_TOL = 1e-4
"""Largest absolute element of ``R.T @ R - I`` (and of the bottom row's deviation from
``[0, 0, 0, 1]``) a calibration's ``T_world_camera`` may have."""
CALIBRATION_KEYS = ("T_world_camera", "serial", "method", "note")
CHANGE_BLOCK_PX = 8
"""Side (pixels) of the blocks whose grey means are compared to detect a changed scene."""


def _rs() -> Any:
    """pyrealsense2, or an error naming the pip extra (or libusb when that is what is missing)."""
    try:
        import pyrealsense2 as rs
    except ImportError as exc:
        if "libusb" in str(exc):
            raise SystemSetupError(f"pyrealsense2 needs libusb-1.0 (Debian: apt-get install libusb-1.0-0): {exc}") \
                from None
        raise MissingExtraError("pyrealsense2", "realsense", "the station's realsense source") from None
    return rs


@dataclass(frozen=True)
class RealSenseConfig:
    """Stream settings of the RealSense source.

    Attributes:
        width, height: pixels of both streams (the station asks for the workcell camera's size).
        fps: frames per second of both streams.
        timeout_s: seconds to wait for a frameset holding both a depth and a colour frame.
        change_diff: mean absolute change (grey levels, 0-255) of the colour image's 8 x 8
            block means above which the feed is a new scene version.
    """

    width: int = 640
    height: int = 480
    fps: int = 30
    timeout_s: float = 5.0
    change_diff: float = field(default=2.0)

    def __post_init__(self) -> None:
        for name, low, high in (("width", 1, 10000), ("height", 1, 10000), ("fps", 1, 1000)):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or not low <= v <= high:
                raise ConfigError(f"RealSenseConfig.{name} must be an integer from {low} to {high}, got {v!r}", name)
        for name, low, high in (("timeout_s", 0.01, 600.0), ("change_diff", 0.0, 255.0)):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or not low <= v <= high:
                raise ConfigError(f"RealSenseConfig.{name} must be a number from {low:g} to {high:g}, got {v!r}", name)


# ---------------------------------------------------------------------- calibration file
class Calibration(NamedTuple):
    """A calibration file: the colour camera's pose ``T_world_camera`` (4, 4) in the
    workcell's world frame (metres, OpenCV camera axes), the ``serial`` of the device it
    belongs to (None: any) and the file's ``path``."""

    T_world_camera: np.ndarray
    serial: str | None
    path: Path


def load_calibration(path: str | Path) -> Calibration:
    """Read and validate a calibration file (YAML or JSON, docs/station.md). Raises
    :class:`InputError` naming the file and the field."""
    from ...readers import check_keys, read_text

    p = Path(path)
    if not p.is_file():
        raise InputError("calibration file not found", p, "--calibration")
    import yaml

    try:
        doc = yaml.safe_load(read_text(p))
    except yaml.YAMLError as exc:
        raise InputError(f"not valid YAML or JSON: {exc}", p) from None
    if not isinstance(doc, dict):
        raise InputError("expected a mapping with the key T_world_camera", p)
    check_keys(doc, CALIBRATION_KEYS, p, "")
    if "T_world_camera" not in doc:
        raise InputError("missing required key", p, "T_world_camera")
    T = _as_pose(doc["T_world_camera"], p)
    serial = doc.get("serial")
    if serial is not None:
        if isinstance(serial, int) and not isinstance(serial, bool):
            raise InputError(f"write the serial as a quoted string (a leading 0 is lost as a number), got {serial!r}",
                             p, "serial")
        if not isinstance(serial, str) or not serial.strip():
            raise InputError(f"expected the device's serial number as a string, got {serial!r}", p, "serial")
        serial = serial.strip()
    return Calibration(T, serial, p)


def _as_pose(value: Any, path: Path) -> np.ndarray:
    field_ = "T_world_camera"
    try:
        T = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError("expected a 4x4 array of numbers (rows of metres)", path, field_) from None
    if T.shape != (4, 4):
        raise InputError(f"expected a 4x4 array (a list of 4 rows of 4 numbers), got shape {T.shape}", path, field_)
    if not np.all(np.isfinite(T)):
        raise InputError("expected finite numbers", path, field_)
    if np.max(np.abs(T[3] - [0, 0, 0, 1])) > ROTATION_TOL:
        raise InputError(f"the bottom row must be [0, 0, 0, 1], got {T[3].tolist()}", path, f"{field_}[3]")
    R = T[:3, :3]
    err = float(np.max(np.abs(R.T @ R - np.eye(3))))
    if err > ROTATION_TOL:
        raise InputError(f"the rotation (upper-left 3x3) is not orthonormal: max |R^T R - I| = {err:.2g} "
                         f"> {ROTATION_TOL:g}", path, field_)
    if np.linalg.det(R) < 0:
        raise InputError("the rotation (upper-left 3x3) is a reflection (determinant -1)", path, field_)
    if np.max(np.abs(T[:3, 3])) > 100.0:
        raise InputError(f"the translation {T[:3, 3].tolist()} is over 100 m: expected metres", path, field_)
    return T


# ---------------------------------------------------------------------- device and streams
class StreamIntrinsics(NamedTuple):
    """A video stream's intrinsics as its profile states them: ``width``, ``height`` (px),
    ``fx``, ``fy``, ``ppx``, ``ppy`` (px), the distortion ``model`` name and ``coeffs``."""

    width: int
    height: int
    fx: float
    fy: float
    ppx: float
    ppy: float
    model: str
    coeffs: tuple[float, ...]

    @property
    def K(self) -> np.ndarray:
        """The pinhole intrinsics (3, 3)."""
        return np.array([[self.fx, 0.0, self.ppx], [0.0, self.fy, self.ppy], [0.0, 0.0, 1.0]])


def stream_intrinsics(profile: Any) -> StreamIntrinsics:
    """The intrinsics of a video stream profile (``rs.video_stream_profile``)."""
    i = profile.as_video_stream_profile().get_intrinsics()
    return StreamIntrinsics(int(i.width), int(i.height), float(i.fx), float(i.fy), float(i.ppx), float(i.ppy),
                            str(i.model).split(".")[-1], tuple(float(c) for c in i.coeffs))


def check_pinhole(intr: StreamIntrinsics, device: str) -> None:
    """Refuse a colour stream with distortion (any coefficient over :data:`DISTORTION_TOL`)."""
    if intr.model != "none" and max((abs(c) for c in intr.coeffs), default=0.0) > DISTORTION_TOL:
        raise InputError(f"the colour stream of RealSense {device} has distortion ({intr.model}, coefficients "
                         f"{list(intr.coeffs)}); this source takes only a stream without distortion "
                         f"(a capture's camera is a pinhole)", field="colour stream")


def device_serial(device: Any) -> str:
    """The device's serial number (``"unknown"`` when it states none)."""
    rs = _rs()
    if device.supports(rs.camera_info.serial_number):
        return str(device.get_info(rs.camera_info.serial_number))
    return "unknown"


def device_name(device: Any) -> str:
    """``"<name> <serial>"`` of a device, for messages."""
    rs = _rs()
    name = device.get_info(rs.camera_info.name) if device.supports(rs.camera_info.name) else "device"
    return f"{name} (serial {device_serial(device)})"


class StreamChoice(NamedTuple):
    """The depth and colour sensors of a device and the profiles they stream."""

    depth_sensor: Any
    depth_profile: Any
    colour_sensor: Any
    colour_profile: Any


def choose_streams(device: Any, config: RealSenseConfig) -> StreamChoice:
    """The device's depth Z16 and colour RGB8 profiles at ``config``'s size and rate (a
    profile of another rate when none has it). Raises :class:`InputError` naming the device
    when it has no depth or no colour stream, or none of that size."""
    rs = _rs()
    want = {rs.stream.depth: (rs.format.z16, "depth (Z16)"), rs.stream.color: (rs.format.rgb8, "colour (RGB8)")}
    found: dict[Any, tuple[Any, Any]] = {}
    seen: dict[Any, list[str]] = {rs.stream.depth: [], rs.stream.color: []}
    for sensor in device.query_sensors():
        for prof in sensor.get_stream_profiles():
            st = prof.stream_type()
            if st not in want or prof.format() != want[st][0] or not prof.is_video_stream_profile():
                continue
            v = prof.as_video_stream_profile()
            seen[st].append(f"{v.width()}x{v.height()}@{prof.fps()}")
            if (v.width(), v.height()) != (config.width, config.height):
                continue
            best = found.get(st)
            if best is None or (prof.fps() == config.fps and best[1].fps() != config.fps):
                found[st] = (sensor, prof)
    for st, (_, label) in want.items():
        if st not in found:
            if not seen[st]:
                raise InputError(f"RealSense {device_name(device)} has no {label} stream", field="--serial")
            raise InputError(f"RealSense {device_name(device)} has no {label} stream of {config.width}x"
                             f"{config.height}; it has {', '.join(sorted(set(seen[st])))}", field="--serial")
    (ds, dp), (cs, cp) = found[rs.stream.depth], found[rs.stream.color]
    if not ds.is_depth_sensor():
        raise InputError(f"RealSense {device_name(device)}: the sensor of its depth stream states no depth scale",
                         field="--serial")
    return StreamChoice(ds, dp, cs, cp)


def find_device(serial: str | None = None, context: Any = None) -> Any:
    """The plugged-in RealSense device with ``serial`` (None: the only one). Raises
    :class:`InputError` when none is found, the serial is not among them, or several are
    plugged in and no serial picks one."""
    rs = _rs()
    ctx = context if context is not None else rs.context()
    devices = list(ctx.query_devices())
    serials = [device_serial(d) for d in devices]
    if not devices:
        raise InputError("no RealSense device found (plugged in, over USB 3, and readable by this user?)",
                         field="--serial")
    if serial is None:
        if len(devices) > 1:
            raise InputError(f"{len(devices)} RealSense devices found ({', '.join(serials)}); pick one with --serial "
                             f"or the calibration file's serial", field="--serial")
        return devices[0]
    if serial not in serials:
        raise InputError(f"no RealSense device with serial {serial!r}; found {', '.join(serials)}", field="--serial")
    return devices[serials.index(serial)]


# ---------------------------------------------------------------------- frame readers
class FrameReader(Protocol):
    """Where the source's framesets come from."""

    serial: str
    """The device's serial number."""
    depth_scale_m: float
    """Metres per depth unit of the depth sensor."""

    def read(self, timeout_s: float) -> Any:
        """The next frameset (``rs.composite_frame``), or None when none came within ``timeout_s``."""

    def close(self) -> None:
        """Stop the streams."""


class PipelineReader:
    """A plugged-in device streamed through ``rs.pipeline``."""

    def __init__(self, config: RealSenseConfig = RealSenseConfig(), serial: str | None = None, context: Any = None):
        rs = _rs()
        ctx = context if context is not None else rs.context()
        device = find_device(serial, ctx)
        choice = choose_streams(device, config)
        self.serial = device_serial(device)
        cfg = rs.config()
        cfg.enable_device(self.serial)
        for st, fmt, prof in ((rs.stream.depth, rs.format.z16, choice.depth_profile),
                              (rs.stream.color, rs.format.rgb8, choice.colour_profile)):
            cfg.enable_stream(st, config.width, config.height, fmt, prof.fps())
        self.pipeline = rs.pipeline(ctx)
        try:
            profile = self.pipeline.start(cfg)
        except RuntimeError as exc:
            raise InputError(f"RealSense {device_name(device)} did not start depth Z16 + colour RGB8 at "
                             f"{config.width}x{config.height}: {exc}", field="--serial") from None
        self.depth_scale_m = float(profile.get_device().first_depth_sensor().get_depth_scale())

    def read(self, timeout_s: float) -> Any:
        ok, frames = self.pipeline.try_wait_for_frames(max(1, int(timeout_s * 1000)))
        return frames if ok else None

    def close(self) -> None:
        self.pipeline.stop()


class SyncerReader:
    """A device's depth and colour sensors opened on ``config``'s profiles and started into
    an ``rs.syncer``: works for any ``rs.device``, and is how an ``rs.software_device``
    (which ``rs.pipeline`` cannot use) feeds frames."""

    def __init__(self, device: Any, config: RealSenseConfig = RealSenseConfig()):
        rs = _rs()
        self.choice = choose_streams(device, config)
        self.serial = device_serial(device)
        self.depth_scale_m = float(self.choice.depth_sensor.as_depth_sensor().get_depth_scale())
        self.syncer = rs.syncer()
        c = self.choice
        self._sensors = [c.depth_sensor, c.colour_sensor]
        c.depth_sensor.open(c.depth_profile)
        c.colour_sensor.open(c.colour_profile)
        c.depth_sensor.start(self.syncer)
        c.colour_sensor.start(self.syncer)

    def read(self, timeout_s: float) -> Any:
        ok, frames = self.syncer.try_wait_for_frames(max(1, int(timeout_s * 1000)))
        return frames if ok else None

    def close(self) -> None:
        for s in self._sensors:
            try:
                s.stop()
                s.close()
            except RuntimeError:
                pass


# ---------------------------------------------------------------------- robot joints
JointReader = Callable[[], Mapping[str, Any]]
"""Returns the arms' joint positions now: arm name -> joint angles (rad)."""


def joints_from_file(path: str | Path) -> JointReader:
    """A :data:`JointReader` over a ``robot_state.json`` (docs/formats.md) that the robot's
    driver keeps current (rewritten atomically); read again at every grab. A missing or
    malformed file is an :class:`InputError` naming it and the field."""
    from ...readers import as_array, read_json, require

    p = Path(path)

    def read() -> dict[str, np.ndarray]:
        data = require(read_json(p), "joints", p, "")
        if not isinstance(data, dict) or not data:
            raise InputError("expected an object mapping arm name to joint list (rad)", p, "joints")
        return {str(k): as_array(v, (None,), p, f"joints.{k}") for k, v in data.items()}

    return read


# ---------------------------------------------------------------------- the source
class RGBD(NamedTuple):
    """One aligned frame: ``rgb`` (H, W, 3) uint8, ``depth_units`` (H, W) uint16 (the depth
    sensor's units, aligned to the colour pixels, 0 = no depth), ``depth_m`` (H, W) float32
    metres (NaN = no depth), the colour stream's ``intrinsics``, ``frame_number`` and
    ``timestamp_ms`` of the colour frame."""

    rgb: np.ndarray
    depth_units: np.ndarray
    depth_m: np.ndarray
    intrinsics: StreamIntrinsics
    frame_number: int
    timestamp_ms: float


def _blocks(rgb: np.ndarray) -> np.ndarray:
    grey = rgb.astype(np.float32).mean(axis=2)
    b = CHANGE_BLOCK_PX
    h, w = (grey.shape[0] // b) * b, (grey.shape[1] // b) * b
    if h == 0 or w == 0:
        return grey
    return grey[:h, :w].reshape(h // b, b, w // b, b).mean(axis=(1, 3))


class RealSenseSource:
    """A RealSense device posed by the calibration file ``calibration`` (a path or a
    :class:`Calibration`). ``serial`` picks the device (default: the calibration's serial,
    else the only one plugged in); ``reader`` replaces the device's pipeline (tests feed a
    :class:`SyncerReader` over an ``rs.software_device``); ``joints`` reads the arms' joint
    angles (rad) at each grab (the robot's driver; None: captures record no joints, and the
    pipeline then takes the arms at rest, which puts their real bodies into the clutter)."""

    kind = "realsense"

    def __init__(self, calibration: str | Path | Calibration, config: RealSenseConfig = RealSenseConfig(),
                 serial: str | None = None, reader: FrameReader | None = None, joints: JointReader | None = None):
        rs = _rs()
        self.joints = joints
        self.calibration = calibration if isinstance(calibration, Calibration) else load_calibration(calibration)
        self.config = config
        cal = self.calibration
        if serial is not None and cal.serial is not None and serial != cal.serial:
            raise InputError(f"the calibration belongs to serial {cal.serial!r}, but --serial is {serial!r}",
                             cal.path, "serial")
        self.reader = reader if reader is not None else PipelineReader(config, serial or cal.serial)
        if cal.serial is not None and self.reader.serial != cal.serial:
            self.reader.close()
            raise InputError(f"the calibration belongs to serial {cal.serial!r}, but the device is "
                             f"{self.reader.serial!r}", cal.path, "serial")
        self.serial = self.reader.serial
        self.depth_scale_m = float(self.reader.depth_scale_m)
        if not (math.isfinite(self.depth_scale_m) and self.depth_scale_m > 0):
            raise InputError(f"RealSense {self.serial} states depth scale {self.depth_scale_m!r} m per unit",
                             field="depth scale")
        self._align = rs.align(rs.stream.color)
        self._lock = threading.Lock()
        self._version = 0
        self._ref: np.ndarray | None = None

    def read(self) -> RGBD:
        """The next aligned frame (waits up to ``config.timeout_s`` for one with depth and colour)."""
        deadline = time.monotonic() + self.config.timeout_s
        while True:
            left = deadline - time.monotonic()
            frames = self.reader.read(left) if left > 0 else None
            if frames is None:
                raise BiDemoSynError(f"RealSense {self.serial} gave no frame with both depth and colour within "
                                     f"{self.config.timeout_s:g} s")
            aligned = self._align.process(frames)
            depth, colour = aligned.get_depth_frame(), aligned.get_color_frame()
            if depth and colour:
                return self._convert(depth, colour)

    def _convert(self, depth: Any, colour: Any) -> RGBD:
        intr = stream_intrinsics(colour.get_profile())
        check_pinhole(intr, self.serial)
        rgb = np.array(np.asanyarray(colour.get_data()), dtype=np.uint8, copy=True)
        units = np.array(np.asanyarray(depth.get_data()), dtype=np.uint16, copy=True)
        if rgb.shape != (intr.height, intr.width, 3) or units.shape != (intr.height, intr.width):
            raise InputError(f"RealSense {self.serial}: colour {rgb.shape} and aligned depth {units.shape} do not "
                             f"match the colour stream's {intr.width}x{intr.height} RGB8", field="colour stream")
        depth_m = units.astype(np.float32) * np.float32(self.depth_scale_m)
        depth_m[units == 0] = np.nan
        return RGBD(rgb, units, depth_m, intr, int(colour.get_frame_number()), float(colour.get_timestamp()))

    def _next(self) -> tuple[RGBD, int]:
        with self._lock:
            f = self.read()
            small = _blocks(f.rgb)
            if self._ref is None or self._ref.shape != small.shape or \
                    float(np.mean(np.abs(small - self._ref))) > self.config.change_diff:
                self._ref, self._version = small, self._version + 1
            return f, self._version

    def camera(self, intr: StreamIntrinsics) -> Camera:
        """The capture camera: the colour stream's pinhole at the calibration's pose."""
        return Camera(intr.width, intr.height, intr.K, self.calibration.T_world_camera.copy())

    # ------------------------------------------------------------------ the source protocol
    def frame(self) -> Frame:
        """The latest colour image."""
        f, version = self._next()
        return Frame(f.rgb, version)

    def grab(self) -> Grab:
        """A fresh aligned frame as a capture, with the arms' joints read right after it."""
        f, version = self._next()
        joints = None
        if self.joints is not None:
            joints = {str(k): np.asarray(v, dtype=np.float64) for k, v in self.joints().items()}
        meta = {"realsense": {"serial": self.serial, "frame_number": f.frame_number, "timestamp_ms": f.timestamp_ms,
                              "depth_scale_m": self.depth_scale_m, "calibration": self.calibration.path.name}}
        return Grab(Capture(f.rgb, f.depth_m, self.camera(f.intrinsics), meta, joints), version)

    def close(self) -> None:
        self.reader.close()

    def describe(self) -> dict[str, Any]:
        return {"kind": self.kind, "serial": self.serial, "depth_scale_m": self.depth_scale_m,
                "calibration": str(self.calibration.path), "width": self.config.width,
                "height": self.config.height, "fps": self.config.fps}
