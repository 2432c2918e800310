"""The twin's scripted demo of each fitted task, on every built-in workcell, validates on its
own observation: the one check a seed must pass before any capture is synthesized.

Slow (a demo recorded per workcell, task and sensor): ``pytest -m slow tests/builtin_robots``.
"""

from __future__ import annotations

import pytest

from .conftest import load_or_skip

PLATFORMS = ("primary", "aloha", "baxter", "panda-pair", "ur5-pair")
TASKS = ("plugpen", "pouring", "unscrew")  # the scripts fitted to a measured gripper (docs/robots.md)
D435_FAILING = {  # (platform, task) -> why its d435 demo does not validate on its own observation (docs/robots.md)
    ("baxter", "pouring"): "the mug's box under d435 is 4.8 mm longer than its own (its handle's reach): a right "
                           "finger tip 2 mm into it",
}


@pytest.mark.slow
@pytest.mark.parametrize("sensor", ["ideal", "d435"])
@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("platform", PLATFORMS)
def test_the_twins_demo_validates_on_its_own_observation(request, tmp_path, platform: str, task: str,
                                                         sensor: str) -> None:
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.run import _load_seeds, check_seeds
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.sensors import make_sensor
    from bidemosyn.twin.tasks import get_task

    if platform != "primary":
        load_or_skip(platform)
    if sensor == "d435" and (platform, task) in D435_FAILING:  # runs, and reports whether it passes
        request.applymarker(pytest.mark.xfail(reason=D435_FAILING[(platform, task)], strict=False))
    write_demo(get_task(task), tmp_path / "demo", platform=platform, sensor=make_sensor(sensor))
    check = check_seeds([tmp_path / "demo"])
    seeds = _load_seeds([tmp_path / "demo"], SynthesisConfig(), check)  # raises InputError naming the check
    assert len(seeds) == 1
