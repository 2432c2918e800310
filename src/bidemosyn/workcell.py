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
    camera: {name: main_cam, width: 960, height: 540}   # + pos, look_at, fovy: added to the model
    table: {center: [0, 0, 0], size: [1.1, 0.7]}         # top-surface centre, x/y extents (m)
    workspace: {center: [0, 0], size: [0.675, 0.615]}    # world x/y rectangle on the table
    validation: {min_singular_value: 0.005, check_sweep: 0.06}   # optional; unitless, metres

Built-in workcells are addressed by name: the twin's (``primary``, ``humanoid``) and those
built from other installed packages' robot descriptions (:mod:`bidemosyn.builtin_robots`,
e.g. ``panda-pair``); any other value is taken as a path.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .builtin_robots import WORKCELLS as GENERATED
from .builtin_robots.packages import cache_dir
from .errors import ConfigError, InputError, UnknownNameError
from .readers import as_number, read_yaml_document, write_text_atomic

WORKCELL_FORMAT = "bidemosyn.workcell/1"
MAX_IMAGE_SIDE = 16384
"""Largest camera width or height (pixels) a workcell may give: a render buffer of that
size already takes 1 GiB."""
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
class ValidationLimits:
    """The validator's thresholds that a user may tune per robot, each in its own units
    (the ``validation:`` section; every key optional). The defaults fit any arm size,
    because each figure is either unitless or about the objects, not the arm.

    Attributes:
        min_singular_value: unitless. An IK solution is ``singular`` when the smallest
            singular value of its (6, n) TCP Jacobian, position rows divided by the arm's
            reach (:attr:`~bidemosyn.robot.model.ArmModel.reach`), is below this. The
            measure does not change when the whole robot is scaled.
        check_sweep: metres. Straight joint-space motions are checked at steps of at most
            2 degrees per joint and at most ``check_sweep / reach`` radians, so that no point
            of a long arm moves much farther than this between two checked states.
        plan_clearance: metres. A planned detour keeps this far from the perceived objects'
            shapes (unless its ends are closer): a perceived shape can be a few millimetres
            smaller than the object.
        contact_depth: metres. How far a finger's inner face pressed into an object puts the
            contact point into the finger (the contact solver's depth at a grasp): the
            open-finger gap region reaches this far into each finger.
        place_depth: metres. How far a carried object may sink into the table (every fixed
            body of the scene): a grasp or a placing keypose sets a perceived object down
            within perception's resting-height error; a path that takes it deeper carries it
            through the table.
        arm_clearance: metres. How far a link of one arm keeps from any body of the other
            on every checked state (hand to hand excepted: a bimanual task brings the hands
            close on purpose): the links of a position-controlled arm follow its joint path
            only to within its servo lag, and a grasp or a twist pushes both arms through
            the object they hold, so an arm that passes the other closer than this touches it.
        ik_rot_weight: metres per radian. Weights the orientation error against the position
            error inside the IK descent; it shapes the path to a solution, never which poses
            count as solved (the IK tolerances decide).
    """

    min_singular_value: float = 0.005
    check_sweep: float = 0.06
    plan_clearance: float = 0.005
    contact_depth: float = 0.001
    place_depth: float = 0.005
    arm_clearance: float = 0.005
    ik_rot_weight: float = 0.3

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not np.isfinite(v) or v <= 0:
                raise ConfigError(f"validation.{f.name} must be a positive number, got {v}", f.name)


# keys that workcell files may still carry but that nothing reads: a warning, not an error
OBSOLETE_KEYS = {
    "min_manipulability": "the singularity threshold is the unitless validation.min_singular_value "
                          "(smallest singular value of the reach-normalised Jacobian)",
    "validation.min_manipulability": "the singularity threshold is the unitless validation.min_singular_value "
                                     "(smallest singular value of the reach-normalised Jacobian)",
    "arms.*.finger_gap": "the open finger gap is measured from the finger geoms of the model",
    "arms.*.finger_length": "the finger length is measured from the finger geoms of the model",
}


@dataclass(frozen=True)
class CameraConfig:
    """The capture camera. ``pos`` and ``look_at`` (world, m) with ``fovy`` (deg) place a
    camera that the robot model lacks (:mod:`bidemosyn.robot.loading` adds it)."""

    name: str
    width: int = 960
    height: int = 540
    pos: tuple[float, float, float] | None = None
    look_at: tuple[float, float, float] | None = None
    fovy: float = 60.0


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
    validation: ValidationLimits = field(default_factory=ValidationLimits)


def builtin_workcells() -> dict[str, Path]:
    """Names of the workcells shipped with the package, mapped to their files."""
    return {p.parent.name: p for p in sorted(_ASSETS.glob("*/workcell.yaml"))}


def workcell_names() -> list[str]:
    """Every built-in workcell name: the twin's and the generated ones."""
    return sorted({*builtin_workcells(), *GENERATED})


def generated_workcell(name: str) -> Path:
    """The workcell file of the generated built-in ``name``, (re)written into
    ``cache_dir()/workcells/<name>/`` when its content differs (atomically)."""
    doc = {"format": WORKCELL_FORMAT, **GENERATED[name]()}
    text = "# generated by bidemosyn from installed robot descriptions; rewritten when they change\n"
    text += yaml.safe_dump(doc, sort_keys=False)
    path = cache_dir() / "workcells" / name / "workcell.yaml"
    if not path.is_file() or path.read_text() != text:
        write_text_atomic(path, text)
    return path


def resolve_workcell(name_or_path: str | Path) -> Path:
    """Path of a workcell given by built-in name or by path."""
    builtin = builtin_workcells()
    if str(name_or_path) in builtin:
        return builtin[str(name_or_path)]
    if str(name_or_path) in GENERATED:
        return generated_workcell(str(name_or_path))
    p = Path(name_or_path)
    if p.is_dir() and (p / "workcell.yaml").is_file():
        return p / "workcell.yaml"
    if p.is_file():
        return p
    raise UnknownNameError("workcell (built-in name or path to a workcell.yaml)", str(name_or_path), workcell_names())


def load_named_workcell(name_or_path: str | Path, named_in: Path | None, field: str = "workcell") -> Workcell:
    """The workcell a file names (a demo's ``demo.json`` field ``workcell``): a name that is
    neither built in nor a path is an :class:`InputError` naming that file and field and
    listing the built-in names; an error inside the workcell file names the workcell file."""
    try:
        return load_workcell(name_or_path)
    except UnknownNameError:
        raise InputError(f"no workcell {str(name_or_path)!r}: expected a built-in name "
                         f"({', '.join(workcell_names())}) or the path of a workcell.yaml (or of its folder)",
                         named_in, field) from None


def load_workcell(name_or_path: str | Path) -> Workcell:
    """Load and validate a workcell file."""
    path = resolve_workcell(name_or_path)
    data = read_yaml_document(path, WORKCELL_FORMAT)
    model = path.parent / _name(_get(data, "model", path, ""), path, "model")
    if not model.is_file():
        raise InputError(f"robot model file not found: {model}", path, "model")
    arms_raw = _get(data, "arms", path, "")
    if not isinstance(arms_raw, dict) or set(arms_raw) != {"left", "right"}:
        raise InputError("expected exactly the arms 'left' and 'right'", path, "arms")
    arms = {name: _arm(arms_raw[name], path, f"arms.{name}") for name in ("left", "right")}
    cam = _get(data, "camera", path, "")
    if not isinstance(cam, dict):
        raise InputError(f"expected a mapping (name, width, height, ...), got {cam!r}", path, "camera")
    placed = {}
    if "pos" in cam or "look_at" in cam:
        placed = {"pos": _floats(_get(cam, "pos", path, "camera"), 3, path, "camera.pos"),
                  "look_at": _floats(_get(cam, "look_at", path, "camera"), 3, path, "camera.look_at"),
                  "fovy": as_number(cam.get("fovy", 60.0), path, "camera.fovy", low=1.0, high=179.0, unit="degrees")}
        if np.allclose(placed["pos"], placed["look_at"]):
            raise InputError("camera pos and look_at coincide", path, "camera.look_at")
    size = {k: as_number(cam.get(k, d), path, f"camera.{k}", integer=True, low=1, high=MAX_IMAGE_SIDE, unit="pixels")
            for k, d in (("width", 960), ("height", 540))}
    camera = CameraConfig(_name(_get(cam, "name", path, "camera"), path, "camera.name"), size["width"],
                          size["height"], **placed)
    table_raw = _get(data, "table", path, "")
    center = _floats(_get(table_raw, "center", path, "table"), 3, path, "table.center")
    table = Rect((center[0], center[1]), _sizes(_get(table_raw, "size", path, "table"), path, "table.size"))
    ws_raw = _get(data, "workspace", path, "")
    workspace = Rect(
        _floats(_get(ws_raw, "center", path, "workspace"), 2, path, "workspace.center"),
        _sizes(_get(ws_raw, "size", path, "workspace"), path, "workspace.size"),
    )
    _warn_obsolete(data, path)
    validation = _validation(data.get("validation", {}), path)
    known = {"format", "name", "model", "arms", "camera", "table", "workspace", "validation"} | set(OBSOLETE_KEYS)
    return Workcell(
        name=_name(data.get("name", path.parent.name), path, "name"),
        model_path=model.resolve(),
        arms=arms,
        camera=camera,
        table=table,
        table_height=center[2],
        workspace=workspace,
        path=path,
        extra={k: v for k, v in data.items() if k not in known},
        validation=validation,
    )


def _warn_obsolete(data: dict, path: Path) -> None:
    """A ``UserWarning`` naming the file and the key for every key in :data:`OBSOLETE_KEYS`."""
    found = []
    for key in OBSOLETE_KEYS:
        parts = key.split(".")
        if parts[0] == "arms":
            found += [(f"arms.{n}.{parts[2]}", key) for n, a in (data.get("arms") or {}).items()
                      if isinstance(a, dict) and parts[2] in a]
        elif len(parts) == 1 and key in data:
            found.append((key, key))
        elif len(parts) == 2 and isinstance(data.get(parts[0]), dict) and parts[1] in data[parts[0]]:
            found.append((key, key))
    for name, key in found:
        warnings.warn(f"{path}: key '{name}' is no longer used and is ignored: {OBSOLETE_KEYS[key]}", UserWarning, stacklevel=3)


def _validation(raw: Any, path: Path) -> ValidationLimits:
    if not isinstance(raw, dict):
        raise InputError("expected a mapping of thresholds", path, "validation")
    fields = {k: v for k, v in raw.items() if k in ValidationLimits.__dataclass_fields__}
    unknown = sorted(set(raw) - set(fields) - {"min_manipulability"})
    if unknown:
        raise InputError(f"unknown key(s) {unknown}; valid: {sorted(ValidationLimits.__dataclass_fields__)}", path, "validation")
    values = {k: as_number(v, path, f"validation.{k}") for k, v in fields.items()}
    try:
        return ValidationLimits(**values)
    except ConfigError as exc:
        raise InputError(str(exc), path, f"validation.{exc.setting}" if exc.setting else "validation") from None


def _get(obj: Any, key: str, path: Path, field: str) -> Any:
    name = f"{field}.{key}" if field else key
    if not isinstance(obj, dict) or key not in obj:
        raise InputError("missing required key", path, name)
    return obj[key]


def _sizes(value: Any, path: Path, field: str) -> tuple[float, float]:
    """An x/y extent: 2 positive numbers (m)."""
    vals = _floats(value, 2, path, field)
    if min(vals) <= 0:
        raise InputError(f"expected 2 positive extents in metres, got {value!r}", path, field)
    return vals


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
    fingers = raw.get("gripper_joints", [])
    if not isinstance(fingers, list) or not all(isinstance(j, str) for j in fingers):
        raise InputError(f"expected a list of finger joint names, got {fingers!r}", path, f"{field}.gripper_joints")
    try:
        return ArmConfig(
            joints=tuple(joints),
            tcp_site=_name(_get(raw, "tcp_site", path, field), path, f"{field}.tcp_site"),
            gripper_actuator=_name(_get(raw, "gripper_actuator", path, field), path, f"{field}.gripper_actuator"),
            base_body=_name(_get(raw, "base_body", path, field), path, f"{field}.base_body"),
            home=home,
            gripper_joints=tuple(fingers),
            gripper_max_opening=as_number(raw.get("gripper_max_opening", 0.08), path, f"{field}.gripper_max_opening",
                                          unit="m"),
        )
    except ConfigError as exc:
        raise InputError(str(exc), path, f"{field}.{exc.setting}" if exc.setting else field) from None


def _name(value: Any, path: Path, field: str) -> str:
    """A model element's name: a non-empty string."""
    if not isinstance(value, str) or not value:
        raise InputError(f"expected a name (a non-empty string), got {value!r}", path, field)
    return value
