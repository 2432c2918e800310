"""The workcell file: how the rest of the pipeline sees a user's dual-arm robot.

A YAML file (format ``bidemosyn.workcell/1``), documented in docs/formats.md::

    format: bidemosyn.workcell/1
    name: primary
    model: primary.xml            # MJCF or URDF, relative to this file
    arms:
      left:
        joints: [left_j1, ..., left_j6]
        tcp_site: left_tcp        # a site (MJCF) or a body (URDF) at the TCP
        gripper_actuator: left_gripper
        gripper_joints: [left_finger_l, left_finger_r]   # optional, for the measured opening
        gripper_max_opening: 0.08  # metres
        base_body: left_base
        home: [0, -0.3, 1.5, 0, 1.57, 0]                 # radians
      right: {...}
    camera: {name: main_cam, width: 960, height: 540}
    table: {center: [0, 0, 0], size: [1.1, 0.7]}         # top-surface centre, x/y extents (m)
    workspace: {center: [0, 0], size: [0.675, 0.615]}    # world x/y rectangle on the table

Built-in workcells are addressed by name (``primary``, ``humanoid``); any other value is
taken as a path.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from .readers import read_yaml_document
from .errors import ConfigError, InputError, UnknownNameError

WORKCELL_FORMAT = "bidemosyn.workcell/1"
_ASSETS = Path(__file__).parent / "twin" / "assets"


@dataclass(frozen=True)
class ArmConfig:
    """One arm of a workcell; names refer to elements of the robot model."""

    joints: tuple[str, ...]
    tcp_site: str
    gripper_actuator: str
    base_body: str
    home: tuple[float, ...]
    gripper_joints: tuple[str, ...] = ()
    gripper_max_opening: float = 0.08

    def __post_init__(self) -> None:
        if len(self.home) != len(self.joints):
            raise ConfigError(
                f"home has {len(self.home)} values but the arm has {len(self.joints)} joints; "
                "give one home angle (rad) per joint", "home"
            )
        if self.gripper_max_opening <= 0:
            raise ConfigError(f"gripper_max_opening must be a positive distance in metres, got {self.gripper_max_opening}",
                              "gripper_max_opening")


@dataclass(frozen=True)
class CameraConfig:
    name: str
    width: int = 960
    height: int = 540


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle in the world x/y plane: ``center`` (2,), ``size`` (2,) metres."""

    center: tuple[float, float]
    size: tuple[float, float]

    def contains(self, xy: np.ndarray, margin: float = 0.0) -> np.ndarray:
        xy = np.asarray(xy, float)
        half = np.asarray(self.size) / 2 + margin
        return np.all(np.abs(xy[..., :2] - np.asarray(self.center)) <= half, axis=-1)


@dataclass(frozen=True)
class Workcell:
    """A parsed workcell file. ``model_path`` is absolute; ``table_height`` is the z of the
    table top in the world frame."""

    name: str
    model_path: Path
    arms: dict[str, ArmConfig]
    camera: CameraConfig
    table: Rect
    table_height: float
    workspace: Rect
    path: Path
    extra: dict[str, Any]


def builtin_workcells() -> dict[str, Path]:
    """Names of the workcells shipped with the package, mapped to their files."""
    return {p.parent.name: p for p in sorted(_ASSETS.glob("*/workcell.yaml"))}


def resolve_workcell(name_or_path: str | Path) -> Path:
    """Path of a workcell given by built-in name or by path."""
    builtin = builtin_workcells()
    if str(name_or_path) in builtin:
        return builtin[str(name_or_path)]
    p = Path(name_or_path)
    if p.is_dir() and (p / "workcell.yaml").is_file():
        return p / "workcell.yaml"
    if p.is_file():
        return p
    raise UnknownNameError("workcell (built-in name or path to a workcell.yaml)", str(name_or_path), builtin)


def load_workcell(name_or_path: str | Path) -> Workcell:
    """Load and validate a workcell file."""
    path = resolve_workcell(name_or_path)
    data = read_yaml_document(path, WORKCELL_FORMAT)
    model = path.parent / _get(data, "model", path, "")
    if not model.is_file():
        raise InputError(f"robot model file not found: {model}", path, "model")
    arms_raw = _get(data, "arms", path, "")
    if not isinstance(arms_raw, dict) or set(arms_raw) != {"left", "right"}:
        raise InputError("expected exactly the arms 'left' and 'right'", path, "arms")
    arms = {name: _arm(arms_raw[name], path, f"arms.{name}") for name in ("left", "right")}
    cam = _get(data, "camera", path, "")
    camera = CameraConfig(str(_get(cam, "name", path, "camera")), int(cam.get("width", 960)), int(cam.get("height", 540)))
    table_raw = _get(data, "table", path, "")
    center = _floats(_get(table_raw, "center", path, "table"), 3, path, "table.center")
    table = Rect((center[0], center[1]), _floats(_get(table_raw, "size", path, "table"), 2, path, "table.size"))
    ws_raw = _get(data, "workspace", path, "")
    workspace = Rect(
        _floats(_get(ws_raw, "center", path, "workspace"), 2, path, "workspace.center"),
        _floats(_get(ws_raw, "size", path, "workspace"), 2, path, "workspace.size"),
    )
    known = {"format", "name", "model", "arms", "camera", "table", "workspace"}
    return Workcell(
        name=str(data.get("name", path.parent.name)),
        model_path=model.resolve(),
        arms=arms,
        camera=camera,
        table=table,
        table_height=center[2],
        workspace=workspace,
        path=path,
        extra={k: v for k, v in data.items() if k not in known},
    )


def _get(obj: Any, key: str, path: Path, field: str) -> Any:
    name = f"{field}.{key}" if field else key
    if not isinstance(obj, dict) or key not in obj:
        raise InputError("missing required key", path, name)
    return obj[key]


def _floats(value: Any, n: int, path: Path, field: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        vals = ()
    if len(vals) != n or not all(np.isfinite(vals)):
        raise InputError(f"expected {n} finite numbers, got {value!r}", path, field)
    return vals


def _arm(raw: Any, path: Path, field: str) -> ArmConfig:
    joints = _get(raw, "joints", path, field)
    if not isinstance(joints, list) or not joints or not all(isinstance(j, str) for j in joints):
        raise InputError("expected a non-empty list of joint names", path, f"{field}.joints")
    home = _floats(_get(raw, "home", path, field), len(joints), path, f"{field}.home")
    try:
        return ArmConfig(
            joints=tuple(joints),
            tcp_site=str(_get(raw, "tcp_site", path, field)),
            gripper_actuator=str(_get(raw, "gripper_actuator", path, field)),
            base_body=str(_get(raw, "base_body", path, field)),
            home=home,
            gripper_joints=tuple(raw.get("gripper_joints", ())),
            gripper_max_opening=float(raw.get("gripper_max_opening", 0.08)),
        )
    except ValueError as exc:
        raise InputError(str(exc), path, field) from None
