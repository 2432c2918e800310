"""The demo dir: a one-shot bimanual demonstration as keyposes.

``demo.json`` (format ``bidemosyn.demo/1``)::

    {"format": "bidemosyn.demo/1", "task": "pouring", "workcell": "primary",
     "objects": [{"name": "bottle", "prompt": "bottle", "arm": "left"}, ...],
     "keyposes": [{"t": 0.0,
                   "left":  {"pose": [x, y, z, qw, qx, qy, qz], "gripper": 0, "joints": [...]},
                   "right": {"pose": [...], "gripper": 0}}, ...]}

Poses are TCP poses in the workcell's world frame. ``joints`` is optional. Extra top-level
keys are kept in :attr:`Demonstration.extra`. Optional ``stream.npz`` holds the continuous
log, and ``observation/`` the first frame as a capture dir.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np

from .readers import as_array, as_choice, as_pose7, read_json, require, write_json_atomic
from .errors import InputError, UnknownNameError
from .geometry import T_to_pose7, pose7_to_T

DEMO_FORMAT = "bidemosyn.demo/1"
POSITION_LIMIT_M = 100.0
"""No TCP of a workcell lies this far (m) from its world origin: a larger coordinate is in
other units or corrupt. The tighter check, each TCP within its arm's reach, needs the robot
(:func:`bidemosyn.deconstruct.inputs.check_reach`)."""


class Arm(str, Enum):
    """The two arms. The value is the key used in files."""

    LEFT = "left"
    RIGHT = "right"

    @property
    def other(self) -> "Arm":
        return Arm.RIGHT if self is Arm.LEFT else Arm.LEFT


ARMS = (Arm.LEFT, Arm.RIGHT)


@dataclass(frozen=True)
class ArmState:
    """One arm at one keypose.

    Attributes:
        T_world_tcp: TCP pose (4, 4) in the world frame.
        gripper: binary command, 0 open, 1 closed.
        joints: joint positions (rad), if known.
    """

    T_world_tcp: np.ndarray
    gripper: int
    joints: np.ndarray | None = None

    @property
    def position(self) -> np.ndarray:
        return self.T_world_tcp[:3, 3]

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"pose": T_to_pose7(self.T_world_tcp).tolist(), "gripper": int(self.gripper)}
        if self.joints is not None:
            out["joints"] = np.asarray(self.joints, float).tolist()
        return out


@dataclass(frozen=True)
class Keypose:
    """Both arms at one pause of kinesthetic teaching (``t`` in seconds)."""

    t: float
    left: ArmState
    right: ArmState

    def arm(self, arm: Arm | str) -> ArmState:
        if arm is Arm.LEFT:  # the members first: this runs hundreds of times per capture
            return self.left
        if arm is Arm.RIGHT:
            return self.right
        return self.left if Arm(arm) is Arm.LEFT else self.right


@dataclass(frozen=True)
class DemoObject:
    """A task object: ``name`` is its key everywhere, ``prompt`` a category-level text
    prompt (e.g. "bottle"), ``arm`` the arm that first grasps or acts on it."""

    name: str
    prompt: str
    arm: Arm


@dataclass
class Stream:
    """A continuous log of both arms (10 Hz or more).

    Attributes:
        t: (N,) seconds, strictly increasing.
        left_pose, right_pose: (N, 7) TCP poses ``[x, y, z, qw, qx, qy, qz]``.
        left_gripper, right_gripper: (N,) binary gripper commands.
    """

    t: np.ndarray
    left_pose: np.ndarray
    left_gripper: np.ndarray
    right_pose: np.ndarray
    right_gripper: np.ndarray

    KEYS = ("t", "left_pose", "left_gripper", "right_pose", "right_gripper")

    def pose(self, arm: Arm) -> np.ndarray:
        return self.left_pose if arm is Arm.LEFT else self.right_pose

    def gripper(self, arm: Arm) -> np.ndarray:
        return self.left_gripper if arm is Arm.LEFT else self.right_gripper


@dataclass
class Demonstration:
    """A one-shot demonstration: objects, keyposes and optional stream and observation."""

    task: str
    workcell: str
    objects: list[DemoObject]
    keyposes: list[Keypose]
    stream: Stream | None = None
    path: Path | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def observation_dir(self) -> Path | None:
        """The ``observation/`` capture dir when it exists."""
        if self.path is None:
            return None
        obs = self.path / "observation"
        return obs if obs.is_dir() else None

    def object(self, name: str) -> DemoObject:
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise UnknownNameError("object", name, [o.name for o in self.objects])

    def to_json(self) -> dict[str, Any]:
        return {
            "format": DEMO_FORMAT,
            "task": self.task,
            "workcell": self.workcell,
            "objects": [{"name": o.name, "prompt": o.prompt, "arm": o.arm.value} for o in self.objects],
            "keyposes": [
                {"t": float(k.t), "left": k.left.to_json(), "right": k.right.to_json()} for k in self.keyposes
            ],
            **self.extra,
        }


def load_demo(directory: str | Path) -> Demonstration:
    """Load and validate a demo dir (``demo.json`` and, if present, ``stream.npz``)."""
    d = Path(directory)
    path = d / "demo.json"
    if not d.is_dir():
        raise InputError("demo directory not found", d)
    data = read_json(path)
    fmt = require(data, "format", path, "")
    if fmt != DEMO_FORMAT:
        raise InputError(f"expected '{DEMO_FORMAT}', got {fmt!r}", path, "format")
    task = _string(require(data, "task", path, ""), path, "task")
    workcell = _string(require(data, "workcell", path, ""), path, "workcell")
    objects = _objects(require(data, "objects", path, ""), path)
    raw = require(data, "keyposes", path, "")
    if not isinstance(raw, list) or len(raw) < 2:
        raise InputError("expected a list of at least 2 keyposes", path, "keyposes")
    keyposes = [_keypose(k, path, f"keyposes[{i}]") for i, k in enumerate(raw)]
    times = [k.t for k in keyposes]
    if any(b < a for a, b in zip(times, times[1:])):
        raise InputError("keypose times must not decrease", path, "keyposes[].t")
    known = {"format", "task", "workcell", "objects", "keyposes"}
    extra = {k: v for k, v in data.items() if k not in known}
    stream = load_stream(d / "stream.npz") if (d / "stream.npz").exists() else None
    return Demonstration(task, workcell, objects, keyposes, stream=stream, path=d, extra=extra)


def save_demo(demo: Demonstration, directory: str | Path) -> Path:
    """Write ``demo.json`` (and ``stream.npz`` if the demo has one) atomically."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    write_json_atomic(d / "demo.json", demo.to_json())
    if demo.stream is not None:
        s = demo.stream
        tmp = d / ".stream.tmp.npz"
        np.savez(tmp, **{k: getattr(s, k) for k in Stream.KEYS})
        tmp.replace(d / "stream.npz")
    demo.path = d
    return d


def load_stream(path: str | Path) -> Stream:
    """Load and validate ``stream.npz``."""
    import zipfile

    path = Path(path)
    expected = f"expected numpy.savez's archive of the numeric arrays {', '.join(Stream.KEYS)}"
    if not zipfile.is_zipfile(path):
        raise InputError(f"not a .npz (zip) archive; {expected}", path)
    try:
        npz = np.load(path, allow_pickle=False)
    except (ValueError, OSError, zipfile.BadZipFile):
        raise InputError(f"a damaged .npz archive; {expected}", path) from None
    with npz:
        for key in Stream.KEYS:
            if key not in npz.files:
                raise InputError("missing array", path, key)
        t = as_array(_member(npz, "t", path), (None,), path, "t")
        n = len(t)
        if n < 2 or np.any(np.diff(t) <= 0):
            raise InputError("expected at least 2 strictly increasing times", path, "t")
        arrays = {"t": t}
        for arm in ("left", "right"):
            pose = as_array(_member(npz, f"{arm}_pose", path), (n, 7), path, f"{arm}_pose")
            bad = np.flatnonzero(np.abs(pose[:, :3]) > POSITION_LIMIT_M)
            if bad.size:
                raise InputError(f"position at row {bad[0] // 3} is more than {POSITION_LIMIT_M:g} m from the "
                                 "world origin; expected metres", path, f"{arm}_pose")
            norms = np.linalg.norm(pose[:, 3:], axis=1)
            bad = np.flatnonzero(np.abs(norms - 1) > 1e-3)
            if bad.size:
                raise InputError(f"quaternion at row {bad[0]} is not unit length", path, f"{arm}_pose")
            pose[:, 3:] /= norms[:, None]
            grip = as_array(_member(npz, f"{arm}_gripper", path), (n,), path, f"{arm}_gripper")
            if not np.all(np.isin(grip, (0, 1))):
                raise InputError("gripper commands must be 0 (open) or 1 (closed)", path, f"{arm}_gripper")
            arrays[f"{arm}_pose"], arrays[f"{arm}_gripper"] = pose, grip.astype(int)
    return Stream(**arrays)


def _member(npz: Any, key: str, path: Path) -> np.ndarray:
    """One array of an open ``.npz``; a damaged member or one of Python objects is an error
    naming it."""
    import zipfile

    try:
        return npz[key]
    except (ValueError, OSError, EOFError, zipfile.BadZipFile):
        raise InputError("a damaged array or one of Python objects; expected numbers", path, key) from None


def _check_position(p: np.ndarray, path: Path, field: str) -> None:
    if np.any(np.abs(p) > POSITION_LIMIT_M):
        raise InputError(f"position {p.tolist()} is more than {POSITION_LIMIT_M:g} m from the world origin; "
                         "expected metres in the workcell's world frame", path, field)


def _string(value: Any, path: Path, field: str) -> str:
    if not isinstance(value, str) or not value:
        raise InputError(f"expected a non-empty string, got {value!r}", path, field)
    return value


def _objects(raw: Any, path: Path) -> list[DemoObject]:
    if not isinstance(raw, list) or not raw:
        raise InputError("expected a non-empty list of objects", path, "objects")
    out, seen = [], set()
    for i, o in enumerate(raw):
        f = f"objects[{i}]"
        name = _string(require(o, "name", path, f), path, f"{f}.name")
        if name in seen:
            raise InputError(f"duplicate object name {name!r}", path, f"{f}.name")
        seen.add(name)
        prompt = _string(o.get("prompt", name), path, f"{f}.prompt")
        arm = as_choice(require(o, "arm", path, f), ("left", "right"), path, f"{f}.arm")
        out.append(DemoObject(name, prompt, Arm(arm)))
    return out


def _arm_state(raw: Any, path: Path, field: str) -> ArmState:
    pose = as_pose7(require(raw, "pose", path, field), path, f"{field}.pose")
    _check_position(pose[:3], path, f"{field}.pose")
    grip = as_choice(require(raw, "gripper", path, field), (0, 1), path, f"{field}.gripper")
    joints = None
    if "joints" in raw:
        joints = as_array(raw["joints"], (None,), path, f"{field}.joints")
    return ArmState(pose7_to_T(pose), int(grip), joints)


def _keypose(raw: Any, path: Path, field: str) -> Keypose:
    t = require(raw, "t", path, field)
    if not isinstance(t, (int, float)) or isinstance(t, bool) or not np.isfinite(t):
        raise InputError(f"expected a finite number of seconds, got {t!r}", path, f"{field}.t")
    return Keypose(
        float(t),
        _arm_state(require(raw, "left", path, field), path, f"{field}.left"),
        _arm_state(require(raw, "right", path, field), path, f"{field}.right"),
    )
