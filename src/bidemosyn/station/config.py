"""The collection station's settings: the one source of its defaults and of its CLI help."""

from __future__ import annotations

import ipaddress
import math
from dataclasses import dataclass, field

from ..errors import ConfigError

SOURCES = ("twin", "folder", "realsense")
SENSORS = ("ideal", "d435", "stereo")


@dataclass(frozen=True)
class StationConfig:
    """Settings of a station run (``bidemosyn station``).

    Attributes:
        source: where captures come from: ``twin`` (the MuJoCo twin's scene), ``folder`` or
            ``realsense`` (an Intel RealSense camera).
        host, port: the address the web page is served on (loopback unless ``--host`` says otherwise).
        sensor: the twin source's sensor model.
        watch: the folder source's folder of capture dirs.
        calibration: the RealSense source's calibration file (``T_world_camera``, m).
        serial: the RealSense source's device serial number (default: the calibration's, else
            the only device plugged in).
        robot_state: the RealSense source's ``robot_state.json`` that the robot's driver keeps
            current; each capture records its joints (rad).
        grid: cells of each object's zone, ``ROWSxCOLS`` (rows along world y).
        yaws: yaw offsets (degrees from the demo's yaw) collected in every cell, comma-separated
            (default: the twin task's orientations, else the demo's yaw only); an axially
            symmetric object keeps the demo's yaw.
        feed_fps: frames per second pushed to the page.
        still_s: seconds the scene must stand still before auto mode runs a cycle.
        still_diff: mean absolute change (0-255 grey levels) between two feed frames below
            which the scene stands still.
        poll_s: seconds between two looks at the watched folder.
        jpeg_quality: JPEG quality of the feed frames (1-100).
        formats: dataset formats built when the station stops.
    """

    source: str = field(default="twin", metadata={
        "help": "Capture source: twin (the MuJoCo twin's scene), folder or realsense (a RealSense camera)."})
    host: str = field(default="127.0.0.1", metadata={
        "help": "Address to serve the page on; anything but 127.0.0.1 must be given explicitly."})
    port: int = field(default=8765, metadata={"help": "TCP port of the page, 1-65535 (0: any free port)."})
    sensor: str = field(default="d435", metadata={"help": "Twin source's sensor model: ideal, d435 or stereo."})
    watch: str | None = field(default=None, metadata={
        "help": "Folder source: the folder another driver writes capture dirs into (default: RUN_DIR/incoming)."})
    calibration: str | None = field(default=None, metadata={
        "help": "RealSense source: the calibration file (YAML or JSON) with the camera's T_world_camera (m)."})
    serial: str | None = field(default=None, metadata={
        "help": "RealSense source: the device's serial number (default: the calibration's, else the only one)."})
    robot_state: str | None = field(default=None, metadata={
        "help": "RealSense source: a robot_state.json the robot's driver keeps current; each capture records "
                "its joints."})
    grid: str | None = field(default=None, metadata={
        "help": "Cells of each object's zone, ROWSxCOLS (rows along world y); default: the twin task's grid, "
                "else 4x3."})
    yaws: str | None = field(default=None, metadata={
        "help": "Yaw offsets (degrees from the demo's yaw) to collect in every cell, comma-separated, e.g. "
                "-30,0,30; default: the twin task's orientations, else the demo's yaw only."})
    feed_fps: float = field(default=10.0, metadata={"help": "Feed frames per second pushed to the page, 1-30."})
    still_s: float = field(default=1.0, metadata={
        "help": "Seconds the scene must stand still before auto mode runs a cycle, 0-60."})
    still_diff: float = field(default=2.0, metadata={
        "help": "Mean absolute change between two feed frames (grey levels, 0-255) below which the scene is still."})
    poll_s: float = field(default=0.2, metadata={"help": "Seconds between two looks at the watched folder, 0.01-10."})
    jpeg_quality: int = field(default=80, metadata={"help": "JPEG quality of the feed frames, 1-100."})
    formats: tuple[str, ...] = field(default=("zarr", "lerobot", "hdf5"), metadata={
        "help": "Dataset formats built when the station stops: zarr, lerobot, hdf5."})

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise ConfigError(f"--source must be one of {', '.join(SOURCES)}, got {self.source!r}", "source")
        if self.source == "realsense" and not self.calibration:
            raise ConfigError("--source realsense needs --calibration FILE (the camera's T_world_camera; "
                              "docs/station.md)", "calibration")
        if self.sensor not in SENSORS:
            raise ConfigError(f"--sensor must be one of {', '.join(SENSORS)}, got {self.sensor!r}", "sensor")
        try:
            ipaddress.ip_address(self.host)
        except ValueError:
            if self.host != "localhost":
                raise ConfigError(f"--host must be an IP address or localhost, got {self.host!r}", "host") from None
        _number(self.port, "port", 0, 65535, integer=True)
        _number(self.feed_fps, "feed_fps", 1, 30)
        _number(self.still_s, "still_s", 0, 60)
        _number(self.still_diff, "still_diff", 0, 255)
        _number(self.poll_s, "poll_s", 0.01, 10)
        _number(self.jpeg_quality, "jpeg_quality", 1, 100, integer=True)
        if self.grid is not None:
            grid_shape(self.grid)
        if self.yaws is not None:
            yaw_set(self.yaws)
        from ..dataset.writer import WriterConfig

        WriterConfig(formats=self.formats)  # an unknown or empty format is an error naming the field


def grid_shape(text: str) -> tuple[int, int]:
    """``"6x3"`` -> ``(6, 3)``; anything else is a :class:`ConfigError` naming ``--grid``."""
    parts = str(text).lower().split("x")
    try:
        rows, cols = (int(p) for p in parts)
    except ValueError:
        raise ConfigError(f"--grid must be ROWSxCOLS (for example 6x3), got {text!r}", "grid") from None
    if not (1 <= rows <= 64 and 1 <= cols <= 64):
        raise ConfigError(f"--grid rows and columns must be 1 to 64, got {text!r}", "grid")
    return rows, cols


MAX_YAWS = 36
"""Most yaw offsets ``--yaws`` may list."""


def yaw_set(text: str) -> tuple[float, ...]:
    """``"-30,0,30"`` -> ``(-30.0, 0.0, 30.0)`` (degrees, each in [-180, 180], distinct, at most
    :data:`MAX_YAWS`); anything else is a :class:`ConfigError` naming ``--yaws``."""
    try:
        yaws = tuple(float(p) for p in str(text).split(","))
    except ValueError:
        raise ConfigError(f"--yaws must be degrees separated by commas (for example -30,0,30), got {text!r}",
                          "yaws") from None
    if not all(math.isfinite(y) and -180.0 <= y <= 180.0 for y in yaws):
        raise ConfigError(f"--yaws: every yaw must be degrees from -180 to 180, got {text!r}", "yaws")
    if len(set(yaws)) != len(yaws) or len(yaws) > MAX_YAWS:
        raise ConfigError(f"--yaws: at most {MAX_YAWS} distinct yaws, got {text!r}", "yaws")
    return yaws


def _number(value: object, name: str, low: float, high: float, integer: bool = False) -> None:
    flag = "--" + name.replace("_", "-")
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok and integer:
        ok = value == int(value)
    if not ok or not low <= value <= high:
        kind = "an integer" if integer else "a number"
        raise ConfigError(f"{flag} (StationConfig.{name}) must be {kind} from {low:g} to {high:g}, got {value!r}", name)
