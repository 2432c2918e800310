"""One stored episode as a Rerun recording (``.rrd``, the ``viz`` extra: rerun-sdk).

Entities (world frame, metres; z up):

- ``world/capture/cloud``: the capture's depth back-projected through its camera, coloured
  by its ``rgb.png`` (every ``stride``-th pixel); ``world/capture/camera``: the camera pose.
- ``world/episode/cloud``: the episode's stored (P, 6) object cloud.
- ``world/keyposes/{left,right}``: the TCP frame of each keypose (x red, y green, z blue
  arrows) and its position, labelled ``k<i> open|closed``.
- ``world/paths/{left,right}``: each arm's TCP path (the dense trajectory's TCP positions).
- ``world/objects/<name>``: the perceived pose (a transform with its axes) and, below it,
  ``box``: the oriented box of the episode cloud's points nearest that object, in its frame.
- ``world/robot/{left,right}/links`` and ``.../frames`` on the ``step`` timeline (one step
  per dense step, or per keypose without a dense trajectory): the arm's link origins joined
  parent to child, and each link's frame axes, from MuJoCo forward kinematics at the
  stored joints (on the episode's workcell).
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..demo import ARMS
from ..errors import MissingExtraError
from .view import ARM_COLOURS, AXIS_LENGTH_M, EpisodeView, publish_new_file, robot_model

AXIS_RGB = np.array([[255, 0, 0], [0, 200, 0], [0, 0, 255]], np.uint8)
RRD_ENTITIES = (
    "world/capture/cloud", "world/capture/camera", "world/episode/cloud",
    "world/keyposes/left", "world/keyposes/right", "world/paths/left", "world/paths/right",
    "world/robot/left/links", "world/robot/left/frames", "world/robot/right/links", "world/robot/right/frames",
)
"""The entities every recording holds (plus ``world/objects/<name>`` and its ``box`` per object)."""


def require_rerun():
    """The ``rerun`` module; a :class:`~bidemosyn.errors.MissingExtraError` naming the
    ``viz`` extra when rerun-sdk does not import."""
    try:
        import rerun as rr
    except ImportError:
        raise MissingExtraError("rerun-sdk", "viz", "dataset view --rrd") from None
    return rr


class LinkPoses(NamedTuple):
    """One arm's links along a trajectory: ``T_world_link`` (S, L, 4, 4) for S steps and L
    bodies (the arm's base and every body below it), ``parent`` (L,) the index of each
    body's parent among them (-1 for the base), ``names`` (L,) body names."""

    T_world_link: np.ndarray
    parent: np.ndarray
    names: tuple[str, ...]


def link_poses(robot, arm, q: np.ndarray) -> LinkPoses:
    """World poses of ``arm``'s bodies at each configuration of ``q`` (S, n) rad, by MuJoCo
    forward kinematics (the other arm at home)."""
    import mujoco

    from ..robot.model import subtree

    a = robot.arms[arm]
    m, d = robot.model, mujoco.MjData(robot.model)
    bodies = subtree(m, a.base_body)
    index = {b: i for i, b in enumerate(bodies)}
    parent = np.array([index.get(int(m.body_parentid[b]), -1) for b in bodies])
    out = np.tile(np.eye(4), (len(q), len(bodies), 1, 1))
    for s, qs in enumerate(np.asarray(q, float)):
        d.qpos[:] = robot.qpos0
        d.qpos[a.qpos_adr] = qs
        mujoco.mj_kinematics(m, d)
        out[s, :, :3, :3] = d.xmat[bodies].reshape(-1, 3, 3)
        out[s, :, :3, 3] = d.xpos[bodies]
    names = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}" for b in bodies)
    return LinkPoses(out, parent, names)


def _axes(T: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Arrows of the frames ``T`` (N, 4, 4): origins (3N, 3), vectors (3N, 3), colours (3N, 3)."""
    T = np.asarray(T, float).reshape(-1, 4, 4)
    origins = np.repeat(T[:, :3, 3], 3, axis=0)
    vectors = (length * np.transpose(T[:, :3, :3], (0, 2, 1))).reshape(-1, 3)  # rows: the x, y, z columns
    return origins, vectors, np.tile(AXIS_RGB, (len(T), 1))


def object_boxes(view: EpisodeView) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per object: (centre (3,), size (3,)) in the object's frame (m), the extents of the
    episode cloud's points nearer that object's origin than any other's (horizontal
    distance); an object with no such point has none."""
    names = list(view.T_world_obj)
    if not names or len(view.point_cloud) == 0:
        return {}
    p = view.point_cloud[:, :3]
    origins = np.stack([view.T_world_obj[n][:3, 3] for n in names])
    nearest = np.argmin(np.linalg.norm(p[:, None, :2] - origins[None, :, :2], axis=2), axis=1)
    out = {}
    for i, n in enumerate(names):
        pts = p[nearest == i]
        if len(pts) == 0:
            continue
        T = view.T_world_obj[n]
        local = (pts - T[:3, 3]) @ T[:3, :3]
        lo, hi = local.min(axis=0), local.max(axis=0)
        out[n] = ((lo + hi) / 2, hi - lo)
    return out


def episode_rrd(view: EpisodeView, path: str | Path, source: str | Path | None = None, stride: int = 2,
                axis_length: float = AXIS_LENGTH_M) -> Path:
    """Write the recording of ``view`` (see the module doc) at ``path``, atomically; an
    existing ``path`` is never overwritten (:class:`~bidemosyn.errors.InputError`). The
    robot comes from ``view.workcell``; ``source`` (the ``dataset.json`` that records it)
    is what a workcell that does not load is reported against."""
    rr = require_rerun()
    from ..perception.cloud import backproject

    path = Path(path)
    robot = robot_model(view.workcell, None if source is None else Path(source))
    q = view.dense_joints if view.dense_joints is not None else view.joints  # (S, 2, J)
    links = {a.value: link_poses(robot, a, q[:, i]) for i, a in enumerate(ARMS)}
    cap = view.capture
    pts, valid = backproject(cap.depth, cap.camera, stride)
    rgb = cap.rgb[::stride, ::stride][..., :3]

    def _write(tmp: Path) -> None:
        rec = rr.RecordingStream("bidemosyn", recording_id=f"{cap.name}-episode-{view.index}")
        rec.save(str(tmp))
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        rec.log("world/capture/cloud", rr.Points3D(pts[valid], colors=rgb[valid], radii=0.0015), static=True)
        Tc = np.asarray(cap.camera.T_world_camera, float)
        rec.log("world/capture/camera", rr.Transform3D(translation=Tc[:3, 3], mat3x3=Tc[:3, :3]),
                rr.TransformAxes3D(axis_length), static=True)
        pc = view.point_cloud
        rec.log("world/episode/cloud", rr.Points3D(pc[:, :3], colors=np.clip(pc[:, 3:6], 0, 1), radii=0.003),
                static=True)
        for i, arm in enumerate(ARM_COLOURS):
            T = view.T_world_tcp[:, i]
            o, v, c = _axes(T, axis_length)
            labels = [f"k{k} {'closed' if g >= 0.5 else 'open'}" for k, g in enumerate(view.gripper[:, i])]
            rec.log(f"world/keyposes/{arm}", rr.Arrows3D(origins=o, vectors=v, colors=c),
                    rr.Points3D(T[:, :3, 3], colors=[ARM_COLOURS[arm]] * len(T), radii=0.008, labels=labels),
                    static=True)
            rec.log(f"world/paths/{arm}", rr.LineStrips3D([view.p_world_tcp[arm]], colors=[ARM_COLOURS[arm]],
                                                          radii=0.002), static=True)
        boxes = object_boxes(view)
        for name, T in view.T_world_obj.items():
            rec.log(f"world/objects/{name}", rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3]),
                    rr.TransformAxes3D(axis_length), static=True)
            if name in boxes:
                centre, size = boxes[name]
                rec.log(f"world/objects/{name}/box", rr.Boxes3D(centers=[centre], sizes=[size], labels=[name]),
                        static=True)
        for s in range(len(q)):
            rec.set_time("step", sequence=s)
            for arm, lp in links.items():
                T = lp.T_world_link[s]
                segs = [np.stack([T[lp.parent[j], :3, 3], T[j, :3, 3]]) for j in range(len(lp.parent))
                        if lp.parent[j] >= 0]
                rec.log(f"world/robot/{arm}/links", rr.LineStrips3D(segs, colors=[ARM_COLOURS[arm]], radii=0.004))
                o, v, c = _axes(T, axis_length / 2)
                rec.log(f"world/robot/{arm}/frames", rr.Arrows3D(origins=o, vectors=v, colors=c))
        rec.flush()
        rec.disconnect()

    return publish_new_file(path, _write)
