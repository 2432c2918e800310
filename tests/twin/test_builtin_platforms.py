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
