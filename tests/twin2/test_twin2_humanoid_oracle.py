"""The twin's oracle on the humanoid platform (issue #4): the generated asset matches the
shipped files, and the scripted plugpen and reorient demos re-target and succeed there."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402

from bidemosyn.twin.workcells import ASSETS, HUMANOID, humanoid_workcell_yaml, humanoid_xml  # noqa: E402
from bidemosyn.twin.oracle import sweep  # noqa: E402
from bidemosyn.twin.sampler import sample_scenes  # noqa: E402
from bidemosyn.twin.tasks import get_task  # noqa: E402
from bidemosyn.workcell import load_workcell  # noqa: E402

WC = load_workcell("humanoid")


def test_shipped_humanoid_files_are_the_generator_output():
    assert (ASSETS / "humanoid" / "robot.xml").read_text() == humanoid_xml()
    assert (ASSETS / "humanoid" / "workcell.yaml").read_text() == humanoid_workcell_yaml()
    assert list(WC.arms["left"].home) == pytest.approx(list(HUMANOID.home))
    assert list(WC.arms["right"].home) == pytest.approx([-q for q in HUMANOID.home])


@pytest.mark.parametrize("name", ["plugpen", "reorient"])
def test_humanoid_oracle_succeeds_on_two_replaced_scenes(name):
    task = get_task(name)
    report = sweep(task, sample_scenes(task, WC, count=2, seed=5), platform="humanoid")
    assert report.succeeded == 2, report.to_json()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["plugpen", "reorient"])
def test_humanoid_oracle_reaches_90_percent_on_10_id_scenes(name):
    task = get_task(name)
    report = sweep(task, sample_scenes(task, WC, "id", count=10, seed=7), platform="humanoid")
    assert report.cells == 10
    assert report.rate >= 0.9, report.to_json()
