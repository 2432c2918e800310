"""Mask the robot's own arms and grippers out of a capture.

The workcell's robot model (loaded as the robot package loads it: MJCF or URDF, mounted
copies, generated grippers) is rendered from the capture's camera at the recorded joint
state (MuJoCo segmentation + depth). A pixel belongs to the robot when a robot geom (a
geom of a body under a world child that carries an arm joint, or of a body named
``left_``/``right_``) is visible there and the capture's depth is not clearly in front of it (an object between the
camera and the arm stays the object's). The fingers' positions are not recorded, so they are
rendered at evenly spaced positions over their ranges; where the renders differ (the
fingers' sweep), a pixel whose depth lies clearly behind the farthest of them shows what lies
past the sweep (a bottle's cap beside a waiting gripper's closed fingers, seen where the open
fingers would be): no finger is there. A render costs ~0.1 s at full size, so results are
cached per (camera, joint state, stride).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping, Sequence
import os
import threading
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..capture import Camera
from ..errors import InputError, SystemSetupError
from ..robot.loading import load_spec
from ..workcell import Workcell, load_workcell

PREFIXES = ("left_", "right_")
_CAM = "_bidemosyn_capture_cam"


class RobotDepth(NamedTuple):
    """The robot's rendered depth (h, w) float32 (m, NaN where no robot geom is visible)
    with its fingers at evenly spaced positions over their ranges
    (:attr:`RobotMasker.sweep_positions`): ``near`` the nearest of the renders, ``far`` the
    farthest of those that show the robot, and ``sweep`` (h, w) bool where they differ (the
    robot in some renders only, or at different depths: the fingers' sweep)."""

    near: np.ndarray
    far: np.ndarray
    sweep: np.ndarray


class RobotMasker:
    """Renders the robot of a model file from any capture camera.

    Args:
        model: an MJCF file of the robot, or an uncompiled ``mujoco.MjSpec`` of it.
        arm_joints: arm name -> joint names, in the order of ``robot_state.json``.
        finger_joints: arm name -> its gripper's finger joints. ``robot_state.json`` holds no
            finger positions, so the fingers are rendered over their ranges (``sweep_step``)
            and the mask is the union: whatever the gripper's opening, its fingers are masked.
        prefixes: body-name prefixes that mark robot bodies.
        cache_size: number of renders kept.
        sweep_step: the farthest (m) any finger geom moves between two consecutive renders
            of the fingers' sweep: the fingers are rendered at ``ceil(travel / sweep_step) + 1``
            evenly spaced positions over their ranges (``travel``: the farthest a finger
            geom moves from one end to the other, from the model), at least both ends, so
            that a finger at any opening lies near one of them.
    """

    def __init__(self, model: str | Path | Any, arm_joints: Mapping[str, Sequence[str]],
                 finger_joints: Mapping[str, Sequence[str]] | None = None,
                 prefixes: Sequence[str] = PREFIXES, cache_size: int = 64, sweep_step: float = 0.02):
        import mujoco

        if isinstance(model, mujoco.MjSpec):
            spec, self.model_path = model, Path(model.modelfiledir or ".")
        else:
            self.model_path = Path(model)
            try:
                spec = mujoco.MjSpec.from_file(str(self.model_path))
            except Exception as exc:  # mujoco raises ValueError with the parser's message
                raise InputError(f"robot model does not load ({exc})", self.model_path) from None
        spec.worldbody.add_camera(name=_CAM, pos=[0, 0, 1], quat=[1, 0, 0, 0], fovy=45)
        spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, 4096)
        spec.visual.global_.offheight = max(spec.visual.global_.offheight, 4096)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._qadr: dict[str, list[int]] = {}
        for arm, names in arm_joints.items():
            adr = []
            for n in names:
                jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)
                if jid < 0:
                    raise InputError(f"joint '{n}' of arm '{arm}' is not in the robot model", self.model_path)
                adr.append(int(m.jnt_qposadr[jid]))
            self._qadr[arm] = adr
        self._fingers: list[tuple[int, float, float]] = []  # (qpos address, range low, range high)
        for names in (finger_joints or {}).values():
            for n in names:
                jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)
                if jid < 0:
                    raise InputError(f"finger joint '{n}' is not in the robot model", self.model_path)
                if m.jnt_limited[jid]:
                    self._fingers.append((int(m.jnt_qposadr[jid]), *map(float, m.jnt_range[jid])))
        self.sweep_positions = self._sweep_positions(sweep_step)
        # the robot: every body under the world's child that carries an arm joint (its base,
        # a shared torso), whatever the model names it, and bodies named with a robot prefix
        roots = set()
        for adr_joints in arm_joints.values():
            for n in adr_joints:
                b = int(m.jnt_bodyid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)])
                while m.body_parentid[b] != 0:
                    b = int(m.body_parentid[b])
                roots.add(b)
        robot_body = np.zeros(m.nbody, bool)
        for b in range(1, m.nbody):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or ""
            robot_body[b] = b in roots or name.startswith(tuple(prefixes)) or robot_body[m.body_parentid[b]]
        self.robot_geom = np.append(robot_body[m.geom_bodyid], False)  # index -1 -> False
        self._cache: OrderedDict = OrderedDict()
        self._cache_size = cache_size
        self._thread = threading.local()  # each thread's renderers: a GL context is current in one thread
        self._last_mask: tuple | None = None  # (render, depth grid, options, mask) of the last mask call

    def _sweep_positions(self, step: float) -> int:
        """How many finger positions the sweep is rendered at: the farthest a geom of a
        finger's body (or of a body under it) moves between the ranges' two ends, over
        ``step``, plus one; at least 2 (the ends). 1 without fingers."""
        import mujoco

        if not self._fingers:
            return 1
        m, d = self.model, mujoco.MjData(self.model)
        moved = np.zeros(m.nbody, bool)
        adrs = {f[0] for f in self._fingers}
        for j in range(m.njnt):
            if int(m.jnt_qposadr[j]) in adrs:
                moved[m.jnt_bodyid[j]] = True
        for b in range(1, m.nbody):
            moved[b] |= moved[m.body_parentid[b]]
        geoms = np.flatnonzero(moved[m.geom_bodyid])
        if len(geoms) == 0:
            return 2
        ends = []
        for end in (1, 2):
            for f in self._fingers:
                d.qpos[f[0]] = f[end]
            mujoco.mj_kinematics(m, d)
            ends.append(d.geom_xpos[geoms].copy())
        travel = float(np.max(np.linalg.norm(ends[1] - ends[0], axis=1)))
        return max(2, int(np.ceil(travel / step - 1e-9)) + 1)  # 1e-9: rounding of the kinematics

    def _renderer(self, w: int, h: int):
        import mujoco

        key = (w, h)
        if key not in self._renderers:
            # an offscreen buffer of exactly this size: creating the GL context is ~4x
            # cheaper than with the model's 4096 x 4096 (same pixels)
            self.model.vis.global_.offwidth, self.model.vis.global_.offheight = w, h
            try:
                self._renderers[key] = mujoco.Renderer(self.model, height=h, width=w)
            except Exception as exc:
                raise SystemSetupError(f"cannot open an offscreen renderer for the robot mask ({exc}); "
                                       "set MUJOCO_GL=egl (or osmesa) on a headless machine") from None
        return self._renderers[key]

    def render(self, camera: Camera, joints: Mapping[str, Sequence[float]], stride: int = 1) -> np.ndarray:
        """Depth (h, w) float32 of the robot's visible surface on the capture's stride grid,
        NaN where no robot geom is visible: the nearest over the fingers' sweep. Cached per
        (camera, joints, stride)."""
        return self.render_range(camera, joints, stride).near

    def render_range(self, camera: Camera, joints: Mapping[str, Sequence[float]], stride: int = 1) -> "RobotDepth":
        """:class:`RobotDepth` of the robot on the capture's stride grid, its fingers over
        their sweep. Cached per (camera, joints, stride)."""
        import mujoco

        key = (np.asarray(camera.K).tobytes(), np.asarray(camera.T_world_camera).tobytes(), stride,
               tuple((a, tuple(np.round(np.asarray(v, float), 5))) for a, v in sorted(joints.items())))
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        m, d = self.model, self.data
        for arm, adr in self._qadr.items():
            if arm in joints:
                vals = np.asarray(joints[arm], float)
                n = min(len(adr), len(vals))
                d.qpos[adr[:n]] = vals[:n]
        h, w = -(-camera.height // stride), -(-camera.width // stride)
        cid = m.camera(_CAM).id
        R_mj = np.asarray(camera.T_world_camera)[:3, :3] @ np.diag([1.0, -1.0, -1.0])
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, R_mj.flatten())
        m.cam_pos[cid] = np.asarray(camera.T_world_camera)[:3, 3]
        m.cam_quat[cid] = quat
        m.cam_fovy[cid] = np.degrees(2 * np.arctan((camera.height / 2) / camera.K[1, 1]))
        r = self._renderer(w, h)
        if self._fingers:
            near = far = None
            for t in np.linspace(0.0, 1.0, self.sweep_positions):  # from the low to the high end of the ranges
                for f in self._fingers:
                    d.qpos[f[0]] = f[1] + t * (f[2] - f[1])
                part = self._robot_depth(r, cid)
                near = part if near is None else np.fmin(near, part)
                far = part if far is None else np.fmax(far, part)
                seen = np.isfinite(part) if t == 0.0 else seen & np.isfinite(part)
            with np.errstate(invalid="ignore"):
                sweep = ~((near == far) & seen) & np.isfinite(near)
            out = RobotDepth(near, far, sweep)
        else:
            near = self._robot_depth(r, cid)
            out = RobotDepth(near, near, np.zeros(near.shape, bool))
        self._cache[key] = out
        if len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return out

    def _robot_depth(self, r, cid: int) -> np.ndarray:
        """Depth (h, w) float32 of the robot's visible surface at the current ``qpos``, NaN elsewhere."""
        import mujoco

        m, d = self.model, self.data
        mujoco.mj_kinematics(m, d)  # after the camera: it places cam_xpos too
        mujoco.mj_camlight(m, d)
        r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        r.update_scene(d, camera=cid)
        seg = r.render().copy()
        r.disable_segmentation_rendering()
        r.enable_depth_rendering()
        r.update_scene(d, camera=cid)
        depth = r.render().astype(np.float32)
        r.disable_depth_rendering()
        is_geom = (seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & (seg[..., 0] >= 0)
        is_robot = self.robot_geom[np.where(is_geom, seg[..., 0], -1)]
        return np.where(is_robot, depth, np.nan).astype(np.float32)

    def mask(self, camera: Camera, joints: Mapping[str, Sequence[float]], depth_grid: np.ndarray,
             stride: int = 1, tolerance: float = 0.02, dilate: int = 2) -> np.ndarray:
        """(h, w) bool: robot pixels on the stride grid, where the capture's depth
        ``depth_grid`` (h, w) is not more than ``tolerance`` (m) in front of the robot and, in
        the fingers' sweep, not more than ``tolerance`` behind the farthest of its renders; then
        grown by ``dilate`` grid cells (the render's silhouette against the capture's).
        Read-only: the segmenter and the obstacle finder ask for the same mask of one
        capture, and the second gets the first's."""
        import cv2

        h, w = depth_grid.shape[:2]
        rd = self.render_range(camera, joints, stride)
        last = self._last_mask
        if last is not None and last[0] is rd and last[1] is depth_grid and last[2] == (stride, tolerance, dilate):
            return last[3]
        near, far, sweep = rd.near[:h, :w], rd.far[:h, :w], rd.sweep[:h, :w]
        with np.errstate(invalid="ignore"):
            robot = np.isfinite(near) & ~(depth_grid < near - tolerance) & ~(sweep & (depth_grid > far + tolerance))
        if dilate:  # 0/1 bytes in and out: viewed as uint8 and back as bool, no conversion passes
            robot = cv2.dilate(robot.view(np.uint8), np.ones((2 * dilate + 1,) * 2, np.uint8)).view(bool)
        robot.flags.writeable = False
        self._last_mask = (rd, depth_grid, (stride, tolerance, dilate), robot)  # holds both: no id is reused
        return robot

    @property
    def _renderers(self) -> dict[tuple[int, int], Any]:
        """This thread's renderers by image size (made on first use)."""
        cache = getattr(self._thread, "renderers", None)
        if cache is None:
            cache = self._thread.renderers = {}
        return cache

    def close(self) -> None:
        """Free this thread's renderers."""
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()


_MASKERS: dict[tuple, RobotMasker] = {}
_BY_ARGS: dict[tuple, RobotMasker] = {}  # the same maskers by absolute path as given: no resolve() per capture


def robot_masker(workcell: Workcell) -> RobotMasker:
    """A shared :class:`RobotMasker` per workcell: loading, compiling and the GL context are
    paid once per process."""
    joints = tuple((a, tuple(c.joints)) for a, c in sorted(workcell.arms.items()))
    fingers = tuple((a, tuple(c.gripper_joints)) for a, c in sorted(workcell.arms.items()))
    given = (str(workcell.path), joints, fingers)
    hit = _BY_ARGS.get(given)
    if hit is not None:
        return hit
    key = (str(Path(workcell.path).resolve()), joints, fingers)
    if key not in _MASKERS:
        _MASKERS[key] = RobotMasker(load_spec(workcell), dict(joints), dict(fingers))
    if os.path.isabs(given[0]):  # a relative path may name another file after a chdir
        _BY_ARGS[given] = _MASKERS[key]
    return _MASKERS[key]


RenderEntry = tuple[tuple, tuple, RobotDepth]
"""(masker key: workcell file, arm joints and finger joints, render key: camera, stride and joint state,
the robot's :class:`RobotDepth`)."""


def cached_renders() -> list[RenderEntry]:
    """Every render held by this process's shared maskers, to hand to another process
    (:func:`load_renders`): a worker whose captures share the camera and joint state of
    the demo's first frame then never opens a GL context."""
    return [(mkey, rkey, depth) for mkey, m in _MASKERS.items() for rkey, depth in m._cache.items()]


def load_renders(entries: Sequence[RenderEntry]) -> None:
    """Put renders from :func:`cached_renders` of another process into this one's maskers."""
    for (workcell_path, _, _), rkey, depth in entries:
        m = robot_masker(load_workcell(workcell_path))
        m._cache[rkey] = depth
        if len(m._cache) > m._cache_size:
            m._cache.popitem(last=False)
