"""The twin on the built-in workcells from installed robot descriptions: a scene builds on
each, its objects rest on the table inside the workspace, and the scripted plugpen demo runs
on the UR5 and Panda pairs. Skipped without example-robot-data."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.errors import MissingExtraError

PLATFORMS = ["baxter", "ur5-pair", "panda-pair"]


def _scene(task: str, platform: str):
    from bidemosyn.twin.scene import build_scene

    try:
        return build_scene(task, platform=platform)
    except MissingExtraError as exc:
        pytest.skip(str(exc))


@pytest.mark.parametrize("platform", PLATFORMS)
def test_scene_builds_with_objects_on_the_table_in_the_workspace(platform: str) -> None:
    scene = _scene("plugpen", platform)
    wc = scene.workcell
    assert scene.model.camera(wc.camera.name) is not None and scene.table_geom >= 0
    for name in scene.objects:
        T = scene.object_pose(name)
        assert wc.workspace.contains(T[:2, 3]), f"{name} at {T[:2, 3]} is outside the workspace"
        assert wc.table_height < T[2, 3] < wc.table_height + 0.05
    for arm, idx in scene.arms.items():
        assert idx.finger_geoms and idx.finger_geoms <= idx.hand_geoms <= idx.geoms


def test_placements_follow_the_workspace_centre() -> None:
    from bidemosyn.twin.tasks import get_task

    scene = _scene("plugpen", "baxter")
    cx, cy = scene.workcell.workspace.center
    for o in get_task("plugpen").objects:
        assert np.allclose([scene.placement[o.name].x, scene.placement[o.name].y], [o.demo.x + cx, o.demo.y + cy])


@pytest.mark.parametrize("platform", ["ur5-pair", "panda-pair"])
def test_scripted_plugpen_runs(platform: str) -> None:
    from bidemosyn.twin.executor import execute
    from bidemosyn.twin.tasks import get_task

    task = get_task("plugpen")
    scene = _scene("plugpen", platform)
    res = execute(scene, task.script(scene).keyposes)
    assert res.ok, res.detail
    assert task.check_success(scene)


def test_scripts_use_the_measured_gripper() -> None:
    """The twin's grippers are the scripts' reference (so their scripts are unchanged); the
    Panda's fingers close along its TCP's y and end 9.5 mm past it."""
    from bidemosyn.twin.tasks.poses import REFERENCE, fit_gripper, gripper, tip_offset
    from bidemosyn.twin.tasks import get_task

    primary = _scene("plugpen", "primary")
    g = gripper(primary, "left")
    assert (g.axis, g.opening, g.tip, g.flange) == (REFERENCE.axis, REFERENCE.opening, REFERENCE.tip, REFERENCE.flange)
    assert tip_offset(primary, "right") == 0.0
    script = get_task("plugpen").script(primary)
    assert fit_gripper(primary, script) is script
    panda = _scene("plugpen", "panda-pair")
    p = gripper(panda, "left")
    assert p.axis == 1 and p.opening == 0.08 and p.tip == 0.0095
    T = get_task("plugpen").script(panda).keyposes[1].left.T_world_tcp
    assert abs(T[:3, 1] @ np.array([0.0, 1.0, 0.0])) > 0.99  # fingers close across the lying marker (world y)


def test_aloha_scene_keeps_its_table_and_gives_objects_mass_fingers_and_a_held_arm() -> None:
    """ALOHA's table is a mesh in a body of its own, its inertia comes from geom groups 4-5,
    its finger actuators take metres and its arms are not gravity-compensated: the twin's
    objects still rest on the table with their own mass, a 0..1 gripper opens and closes
    both fingers, and an arm holds its home."""
    scene = _scene("plugpen", "aloha")
    m, d, wc = scene.model, scene.data, scene.workcell
    for name in scene.objects:
        T = scene.object_pose(name)
        assert wc.workspace.contains(T[:2, 3]) and wc.table_height < T[2, 3] < wc.table_height + 0.05
        assert m.body_mass[m.body(name).id] > 0.005
    idx = scene.arms["left"]
    assert scene.joints("left") == pytest.approx(wc.arms["left"].home, abs=0.01)
    fingers = [int(m.jnt_qposadr[m.dof_jntid[v]]) for v in idx.finger_dadr]
    scene.step(500)  # the fingers start at the closed end of their slides and open
    opened = d.qpos[fingers].copy()
    d.ctrl[idx.gripper] = 1.0
    scene.step(500)
    assert np.all(opened > 0.05) and np.all(d.qpos[fingers] < 0.025)  # 57 mm open, 21 mm closed slides


def test_urdf_arms_are_integrated_implicitly_and_track_their_targets() -> None:
    """Baxter's wrists are lighter than timestep x the generated actuators' kv: explicit Euler
    made them oscillate by 0.03 rad; integrated implicitly they settle on their target."""
    scene = _scene("plugpen", "baxter")
    m, d = scene.model, scene.data
    assert m.opt.integrator == 3  # implicitfast
    idx = scene.arms["left"]
    target = scene.joints("left") + 0.1
    d.ctrl[idx.actuators] = target
    scene.step(int(1.0 / m.opt.timestep))
    assert np.abs(d.qpos[idx.qadr] - target).max() < 0.005


@pytest.mark.parametrize("platform", ["primary", "aloha", "panda-pair"])
def test_every_scene_uses_the_twins_contact_and_integration_options(platform: str) -> None:
    """The twin's own MJCF sets elliptic cones, impratio 10 and implicitfast; a robot file
    with MuJoCo's defaults gets the same, so that a pinched object does not creep."""
    scene = _scene("plugpen", platform)
    opt = scene.model.opt
    assert (opt.cone, opt.impratio, opt.integrator) == (1, 10.0, 3)
