"""pressing's checker: drops in a square tumbler's bore corners count as in the cup and stay
there (a 4 mm drop touching both walls of a corner has its centre 17.7 mm from the axis,
outside the 17 mm inscribed circle); the press needs its depth and the cup under the spout."""

import mujoco
import numpy as np

from bidemosyn.twin.tasks import get_task
from bidemosyn.twin.tasks.pressing import DROP_R, TRIGGER, drops_in_cup, scene_pump
from bidemosyn.twin.executor import execute
from bidemosyn.twin.scene import build_scene


def _put(scene, pump, k: int, p_world: np.ndarray) -> None:
    """Place drop ``k`` (the pump's dispensing order) at rest at ``p_world`` (3,)."""
    scene.data.qpos[pump.drop_qadr[k]] = p_world - pump.drop_origin[k]
    scene.data.qvel[pump.drop_dadr[k]] = 0.0


def test_drops_in_a_square_cups_corners_count_and_stay(make_scene):
    scene = make_scene("pressing", {"cup": "tumbler_square"})
    cup = scene.objects["cup"].instance
    assert cup.sides == 4 and not cup.upside_down
    pump = scene_pump(scene)
    T_world_cup = scene.object_pose("cup")
    c = cup.inner_r - DROP_R - 0.0005                    # a drop touching both walls of a corner
    assert np.hypot(c, c) > cup.inner_r                  # outside the inscribed circle
    z = -cup.height / 2 + cup.wall + DROP_R + 0.002     # just above the cup's floor
    p_cup = [[sx * c, sy * c, z] for sx in (-1, 1) for sy in (-1, 1)]
    # a fifth drop on the table just beside the cup's wall: outside the bore, not in the cup
    p_cup.append([cup.outer_r + DROP_R + 0.001, 0.0, -cup.height / 2 + DROP_R + 0.0005])
    p_world = (T_world_cup[:3, :3] @ np.asarray(p_cup).T).T + T_world_cup[:3, 3]
    for k, p in enumerate(p_world):
        _put(scene, pump, k, p)
    pump.emitted = len(p_world)
    mujoco.mj_forward(scene.model, scene.data)
    assert drops_in_cup(scene, pump) == 4, "drops in the square bore's corners should count"

    scene.step(int(0.5 / scene.model.opt.timestep))
    p_after = (np.linalg.inv(scene.object_pose("cup")) @ np.c_[scene.data.xpos[pump.drops[:4]], np.ones(4)].T)[2]
    assert (p_after > -cup.height / 2 + cup.wall).all(), f"drops fell through the cup's floor: z = {p_after}"
    assert drops_in_cup(scene, pump) == 4
    pump.max_depth = max(pump.max_depth, TRIGGER)        # as if the press had dispensed these five
    assert get_task("pressing").check_success(scene), "4 of 5 drops in the cup is a success (>= half)"


def test_pressing_needs_the_press_depth_and_the_cup_under_the_spout():
    from bidemosyn.twin.tasks.pressing import scene_pump

    task = get_task("pressing")
    scene = build_scene(task)
    script = task.script(scene)
    from bidemosyn.demo import Keypose

    no_cup = [Keypose(kp.t, script.keyposes[0].left, kp.right) for kp in script.keyposes]  # left arm stays away
    execute(scene, no_cup)
    pump = scene_pump(scene)
    assert pump.max_depth >= 0.008 and pump.emitted > 0, "the press dispensed"
    assert not task.check_success(scene), "drops on the table are not caught"
