"""A synthetic but learnable DP3 zarr, for tests and benchmarks without the pipeline.

Each episode places one asymmetric object (a bar with a nub on one side, so its pose is
well defined) at a random table position and yaw. Both arms start at fixed home poses
(the start state S, state row 0), then move to pre-grasp and grasp poses that are the object pose composed with fixed grasp
offsets (left arm at the bar's -x end, right arm at its +x end), close, lift, and carry the
object to a fixed world goal. The keyposes are thus a known function of the cloud, which a
policy must learn. Written with the exact layout of the dataset stage (docs/policy.md);
``data/joints`` holds zeros (the synthetic arms have no joint solution).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..demo import ArmState, Keypose
from ..dataset.features import keypose_actions, keypose_states
from ..geometry import T_to_pose7, make_T, rot_x, rot_z, transform_points
from .data import DP3_FORMAT
from ..errors import ConfigError

# (centre in object frame, half sizes, rgb)
BOXES = (
    (np.array([0.0, 0.0, 0.0]), np.array([0.10, 0.025, 0.03]), np.array([0.8, 0.2, 0.2])),
    (np.array([0.05, 0.045, -0.01]), np.array([0.025, 0.02, 0.02]), np.array([0.2, 0.3, 0.8])),
)
R_DOWN = rot_x(np.pi)  # TCP z axis pointing down
HOME = {"left": make_T(R_DOWN, [-0.40, 0.0, 0.30]), "right": make_T(R_DOWN, [0.40, 0.0, 0.30])}
GRASP = {"left": make_T(R_DOWN, [-0.07, 0.0, 0.0]), "right": make_T(R_DOWN, [0.07, 0.0, 0.0])}
T_WORLD_GOAL = make_T(rot_z(0.3), [0.0, 0.1, 0.18])
PREGRASP_HEIGHT = 0.08
LIFT_HEIGHT = 0.10


def sample_surface(n: int, rng: np.random.Generator, scale: float = 1.0) -> np.ndarray:
    """(n, 6) points on the object's box faces (object frame, xyz + rgb)."""
    areas = []
    for _, h, _ in BOXES:
        areas += [h[1] * h[2], h[1] * h[2], h[0] * h[2], h[0] * h[2], h[0] * h[1], h[0] * h[1]]
    areas = np.asarray(areas)
    face = rng.choice(len(areas), size=n, p=areas / areas.sum())
    out = np.empty((n, 6))
    for i, f in enumerate(face):
        c, h, rgb = BOXES[f // 6]
        axis, sign = (f % 6) // 2, 1.0 if f % 2 == 0 else -1.0
        p = rng.uniform(-h, h)
        p[axis] = sign * h[axis]
        out[i, :3] = (c + p) * scale
        out[i, 3:] = rgb
    return out


def home_keypose() -> Keypose:
    """The fixed start state S of every episode (both grippers open)."""
    return Keypose(0.0, ArmState(HOME["left"], 0), ArmState(HOME["right"], 0))


def episode_keyposes(T_world_obj: np.ndarray, K: int, scale: float = 1.0) -> list[Keypose]:
    """K keyposes after the home start: pre-grasp, grasp, close, lift, carry to goal, hold."""
    up = lambda T, dz: make_T(T[:3, :3], T[:3, 3] + [0.0, 0.0, dz])  # noqa: E731
    seq: list[dict[str, tuple[np.ndarray, int]]] = []
    grasp = {a: T_world_obj @ make_T(G[:3, :3], G[:3, 3] * scale) for a, G in GRASP.items()}
    T_obj_lifted = up(T_world_obj, LIFT_HEIGHT)
    seq.append({a: (up(grasp[a], PREGRASP_HEIGHT), 0) for a in HOME})
    seq.append({a: (grasp[a], 0) for a in HOME})
    seq.append({a: (grasp[a], 1) for a in HOME})
    seq.append({a: (up(grasp[a], LIFT_HEIGHT), 1) for a in HOME})
    T_goal_world_obj = T_WORLD_GOAL @ np.linalg.inv(T_obj_lifted)
    seq.append({a: (T_goal_world_obj @ up(grasp[a], LIFT_HEIGHT), 1) for a in HOME})
    seq = seq[:K] + [seq[-1]] * max(0, K - len(seq))
    return [Keypose(float(k), ArmState(s["left"][0], s["left"][1]), ArmState(s["right"][0], s["right"][1]))
            for k, s in enumerate(seq)]


def write_synthetic_dp3(
    dataset_dir: str | Path, episodes: int = 64, keyposes: int = 6, points: int = 1024, seed: int = 0,
    yaw_range: float = np.pi / 3, scale_range: tuple[float, float] = (1.0, 1.0), task: str = "synthetic-lift",
) -> Path:
    """Write ``dataset_dir/zarr/data.zarr`` and return its path."""
    import zarr

    if keyposes < 1:
        raise ConfigError(f"keyposes must be >= 1, got {keyposes}", "keyposes")
    rng = np.random.default_rng(seed)
    pcs, states, actions, tcps, grips = [], [], [], [], []
    for _ in range(episodes):
        scale = rng.uniform(*scale_range)
        half_h = BOXES[0][1][2] * scale
        T_world_obj = make_T(rot_z(rng.uniform(-yaw_range, yaw_range)),
                             [rng.uniform(-0.2, 0.2), rng.uniform(-0.15, 0.15), half_h])
        cloud = sample_surface(points, rng, scale)
        cloud[:, :3] = transform_points(T_world_obj, cloud[:, :3])
        kps = episode_keyposes(T_world_obj, keyposes, scale)
        pcs.append(np.repeat(cloud[None], keyposes, 0))
        states.append(keypose_states(kps, start=home_keypose()))
        actions.append(keypose_actions(kps, start=home_keypose()))
        tcps.append(np.stack([[T_to_pose7(kp.left.T_world_tcp), T_to_pose7(kp.right.T_world_tcp)] for kp in kps]))
        grips.append(np.array([[kp.left.gripper, kp.right.gripper] for kp in kps]))
    path = Path(dataset_dir) / "zarr" / "data.zarr"
    root = zarr.open_group(str(path), mode="w", zarr_format=2)
    data = root.require_group("data")
    R = episodes * keyposes
    for name, arr in (("point_cloud", np.concatenate(pcs)), ("state", np.concatenate(states)),
                      ("action", np.concatenate(actions)), ("tcp_pose", np.concatenate(tcps)),
                      ("gripper", np.concatenate(grips)), ("joints", np.zeros((R, 2, 7)))):
        data.create_array(name, data=np.asarray(arr, np.float32))
    root.require_group("meta").create_array("episode_ends", data=np.arange(1, episodes + 1, dtype=np.int64) * keyposes)
    root.attrs.update({"format": DP3_FORMAT, "task": task, "keyposes_per_episode": keyposes, "points": points,
                       "synthetic": True})
    return path
