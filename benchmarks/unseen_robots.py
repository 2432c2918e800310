"""Workcells written the way docs/robots.md tells a user to, for robots that are not built in:
two xArm7s and two UR3s (example-robot-data, extra ``robots``), each arm with the generated
parallel gripper on its flange, mounted on the short edges of a table sized to the arm.

Writes ``ROOT/<name>/workcell.yaml`` (``home``: the IK of a down-pointing TCP above the
arm's half of the workspace, as docs/robots.md suggests) and prints ``robot check --json``
figures for each. The twin's tasks then run on the written files::

    MUJOCO_GL=egl python benchmarks/unseen_robots.py --root DIR
    bidemosyn twin oracle --task plugpen --platform DIR/xarm7-pair/workcell.yaml --count 10 --seed 0 --json
    python benchmarks/eval_synthesis.py --tasks plugpen --count 10 --workers 1 --platform DIR/xarm7-pair/workcell.yaml
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml

# name: URDF below example-robot-data's robots/, joint names, flange body, base body, mount x (m),
#       table size (m), workspace size (m), camera, home TCP (|x| from the centre, height above
#       the table; m), IK start of the home (None: the solver's own seeds)
ROBOTS: dict[str, dict[str, Any]] = {
    "xarm7-pair": {
        "urdf": "xarm_description/urdf/xarm7.urdf",
        "joints": [f"joint{i}" for i in range(1, 8)], "flange": "link7", "base": "link_base",
        "mount_x": 0.6, "table": [1.1, 0.7], "workspace": [0.6, 0.5],
        "camera": {"pos": [0.0, -1.0, 1.05], "look_at": [0.0, 0.05, 0.0], "fovy": 58.0, "width": 848, "height": 480},
        "home_tcp": (0.2, 0.25), "q_start": None,
    },
    "ur3-pair": {
        "urdf": "ur_description/urdf/ur3_joint_limited_robot.urdf",
        "joints": [f"{j}_joint" for j in ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")],
        "flange": "tool0", "base": "base_link",
        "mount_x": 0.45, "table": [0.9, 0.6], "workspace": [0.4, 0.34],
        "camera": {"pos": [0.0, -0.8, 0.85], "look_at": [0.0, 0.0, 0.0], "fovy": 55.0, "width": 640, "height": 480},
        "home_tcp": (0.15, 0.22), "q_start": [-0.26, -1.76, 1.80, -1.61, -1.57, -0.26],  # elbow up, wrist down
    },
}


def workcell_doc(name: str, spec: dict[str, Any], data_root: Path, home: dict[str, list[float]]) -> dict[str, Any]:
    """The workcell document of ``spec`` (one entry of :data:`ROBOTS`) with ``home`` per side."""
    arms, grippers = {}, {}
    for side in ("left", "right"):
        p, g = f"{side}_", f"{side}_gripper"
        grippers[side] = {"body": p + spec["flange"], "name": g}
        arms[side] = {"joints": [p + j for j in spec["joints"]], "tcp_site": f"{g}_tcp",
                      "gripper_actuator": f"{g}_act", "gripper_joints": [f"{g}_finger_a_joint", f"{g}_finger_b_joint"],
                      "gripper_max_opening": 0.08, "base_body": p + spec["base"], "home": home[side]}
    return {
        "format": "bidemosyn.workcell/1", "name": name,
        "model": str(data_root / "robots" / spec["urdf"]),
        "arms": arms,
        "camera": {"name": "main_cam", **spec["camera"]},
        "table": {"center": [0.0, 0.0, 0.0], "size": spec["table"]},
        "workspace": {"center": [0.0, 0.0], "size": spec["workspace"]},
        "mounts": {"left": {"prefix": "left_", "pos": [-spec["mount_x"], 0.0, 0.0], "yaw_deg": 0.0},
                   "right": {"prefix": "right_", "pos": [spec["mount_x"], 0.0, 0.0], "yaw_deg": 180.0}},
        "package_dirs": {"example-robot-data": str(data_root)},
        "robot_prefixes": ["left_", "right_"],
        "grippers": grippers,
    }


def write_workcell(name: str, root: Path) -> Path:
    """``root/<name>/workcell.yaml`` (a new file) with the home the IK finds for a
    down-pointing TCP (fingers closing across y) above each arm's half, solved on a draft of
    the same file with a zero home."""
    from bidemosyn.builtin_robots.packages import example_robot_data_dir
    from bidemosyn.demo import Arm
    from bidemosyn.robot import IKSolver, RobotModel, down_pose

    spec = ROBOTS[name]
    data_root = example_robot_data_dir().parent
    path = root / name / "workcell.yaml"
    if path.exists():
        raise SystemExit(f"{path} exists: give another --root (this script writes new files only)")
    path.parent.mkdir(parents=True, exist_ok=True)
    draft = path.with_name("draft-workcell.yaml")
    zero = {s: [0.0] * len(spec["joints"]) for s in ("left", "right")}
    draft.write_text(yaml.safe_dump(workcell_doc(name, spec, data_root, zero), sort_keys=False))
    robot = RobotModel.from_workcell(draft)
    ik = IKSolver(robot)
    home = {}
    for arm, sign in ((Arm.LEFT, -1.0), (Arm.RIGHT, 1.0)):
        x, z = sign * spec["home_tcp"][0], robot.workcell.table_height + spec["home_tcp"][1]
        T = down_pose(x, 0.0, z, np.pi / 2)
        q_ref = np.asarray(spec["q_start"]) if spec["q_start"] is not None else None
        res = ik.solve(arm, T, q_ref=q_ref)
        if not res.success:
            raise SystemExit(f"{name}: no IK for the {arm.value} arm's home TCP at x={x:.3f} m")
        home[arm.value] = [round(float(v), 4) for v in res.q]
    draft.unlink()
    path.write_text(yaml.safe_dump(workcell_doc(name, spec, data_root, home), sort_keys=False))
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", type=Path, required=True, help="folder for the written workcells (made if missing)")
    ap.add_argument("--robots", default=",".join(ROBOTS), help=f"comma-separated, of {', '.join(ROBOTS)}")
    ap.add_argument("--samples", type=int, default=200, help="robot check IK targets")
    args = ap.parse_args()
    from bidemosyn.robot.check import run_check

    for name in args.robots.split(","):
        if name not in ROBOTS:
            raise SystemExit(f"--robots: unknown robot {name!r}; expected one of {', '.join(ROBOTS)}")
        path = write_workcell(name, args.root)
        print(name, path, json.dumps(run_check(path, samples=args.samples).summary()), flush=True)


if __name__ == "__main__":
    main()
