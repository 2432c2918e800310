"""Small factories shared by the tests: hand-made demos and captures."""

from __future__ import annotations

import numpy as np

from bidemosyn.demo import Arm, ArmState, DemoObject, Demonstration, Keypose
from bidemosyn.geometry import axis_angle_to_R, make_T, rot_x

DOWN = rot_x(np.pi)  # TCP z pointing down


class DemoBuilder:
    """Script a kinesthetic demo step by step; each step adds one keypose (one pause)."""

    def __init__(self, objects: list[tuple[str, str]], task: str = "test"):
        self.objects = [DemoObject(n, n, Arm(a)) for n, a in objects]
        self.task = task
        self.state = {
            "left": [make_T(DOWN, [-0.35, 0.0, 0.35]), 0],
            "right": [make_T(DOWN, [0.35, 0.0, 0.35]), 0],
        }
        self.keyposes: list[Keypose] = []
        self.t = 0.0
        self._emit()

    def _emit(self) -> None:
        self.keyposes.append(
            Keypose(self.t, *(ArmState(self.state[a][0].copy(), self.state[a][1]) for a in ("left", "right")))
        )
        self.t += 1.0

    def move(self, arm: str, dp=(0, 0, 0), rot=(0, 0, 0), other_dp=None) -> "DemoBuilder":
        """Move ``arm`` by ``dp`` (world, m) and rotate it by axis-angle ``rot`` (world)."""
        self._apply(arm, dp, rot)
        if other_dp is not None:
            self._apply("right" if arm == "left" else "left", other_dp, (0, 0, 0))
        self._emit()
        return self

    def both(self, dp_left=(0, 0, 0), dp_right=(0, 0, 0), rot_left=(0, 0, 0), rot_right=(0, 0, 0)) -> "DemoBuilder":
        self._apply("left", dp_left, rot_left)
        self._apply("right", dp_right, rot_right)
        self._emit()
        return self

    def grip(self, arm: str, closed: int) -> "DemoBuilder":
        self.state[arm][1] = closed
        self._emit()
        return self

    def pause(self) -> "DemoBuilder":
        self._emit()
        return self

    def _apply(self, arm: str, dp, rot) -> None:
        T = self.state[arm][0]
        R = axis_angle_to_R(np.asarray(rot, float)) @ T[:3, :3]
        self.state[arm][0] = make_T(R, T[:3, 3] + np.asarray(dp, float))

    def build(self) -> Demonstration:
        return Demonstration(self.task, "primary", self.objects, self.keyposes)


def approach_grasp_lift(b: DemoBuilder, arm: str, target_dp, lift: float = 0.1) -> DemoBuilder:
    """Pre-grasp above the object, descend, close, lift (4 keyposes)."""
    b.move(arm, dp=(target_dp[0], target_dp[1], 0.0))
    b.move(arm, dp=(0, 0, target_dp[2]))
    b.grip(arm, 1)
    if lift:
        b.move(arm, dp=(0, 0, lift))
    return b


def scaled_robot(robot, s: float):
    """A copy of ``robot`` with every length multiplied by ``s`` (MjSpec: body, joint, site
    and geom positions, primitive geom sizes, mesh scales, slide-joint ranges)."""
    import mujoco

    spec = robot.spec.copy()
    for b in spec.bodies:
        b.pos = np.asarray(b.pos) * s
    for j in spec.joints:
        j.pos = np.asarray(j.pos) * s
        if j.type == mujoco.mjtJoint.mjJNT_SLIDE:
            j.range = np.asarray(j.range) * s
    for x in spec.sites:
        x.pos = np.asarray(x.pos) * s
    for g in spec.geoms:
        g.pos = np.asarray(g.pos) * s
        if g.type != mujoco.mjtGeom.mjGEOM_MESH:
            g.size = np.asarray(g.size) * s
    for m in spec.meshes:
        m.scale = np.asarray(m.scale) * s
    from bidemosyn.robot import RobotModel

    return RobotModel(robot.workcell, spec)


def project(m, d, cam: str, p: np.ndarray, w: int, h: int) -> np.ndarray:
    """Pixel (u, v) of world point ``p`` in MuJoCo camera ``cam`` (looks along -z, y up)."""
    c = m.camera(cam).id
    R, t = d.cam_xmat[c].reshape(3, 3), d.cam_xpos[c]
    x, y, z = R.T @ (p - t)
    f = (h / 2) / np.tan(np.radians(m.cam_fovy[c]) / 2)
    assert z < 0, "the point must be in front of the camera"
    return np.array([w / 2 + f * x / -z, h / 2 - f * y / -z])


def write_twin_pouring(root, count: int, seed: int, keep=None):
    """The twin's pouring demo at ``root / "demo"`` and ``count`` sampled id scenes (``seed``)
    as capture dirs under ``root / "captures"``; ``keep(index)`` picks which scenes are
    written (all by default). Returns ``(demo dir, captures dir)``."""
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    task = get_task("pouring")
    write_demo(task, root / "demo")
    for spec in sample_scenes(task, load_workcell("primary"), "id", count=count, seed=seed):
        if keep is None or keep(spec.index):
            scene = build_scene(task, spec.instances, spec.placement)
            write_capture_dir(scene, root / "captures" / f"pouring_id_{spec.index:04d}", spec.meta(task, "primary", seed))
    return root / "demo", root / "captures"


def twin_scene_capture(task_name: str, platform: str, index: int, out, seed: int = 0, count: int = 10):
    """Scene ``index`` of the twin's ``count`` sampled id scenes (``seed``) of ``task_name``
    on the built-in ``platform``, written as a capture dir at ``out``; returns its scene
    spec. Skips the test when the platform's extra is not installed."""
    import pytest

    from bidemosyn.errors import MissingExtraError
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    task = get_task(task_name)
    try:
        wc = load_workcell(platform)
    except MissingExtraError as exc:
        pytest.skip(str(exc))
    spec = sample_scenes(task, wc, "id", count=count, seed=seed)[index]
    write_capture_dir(build_scene(task, spec.instances, spec.placement, platform=platform), out, {})
    return spec
