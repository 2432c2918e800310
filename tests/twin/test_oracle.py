"""The oracle works and the demo does not: re-targeted demos succeed, unchanged ones fail."""

import pytest

from bidemosyn.twin.oracle import demo_reference, retarget, success_map, sweep
from bidemosyn.twin.sampler import sample_scenes
from bidemosyn.twin.tasks import get_task
from bidemosyn.workcell import load_workcell

WC = load_workcell("primary")
NEGATIVE = {"plugpen": 12, "unscrew": 8, "pouring": 6}


@pytest.mark.parametrize("name", ["plugpen", "unscrew", "pouring"])
def test_negative_control_unchanged_demo_mostly_fails_on_replaced_scenes(name):
    """An always-yes checker would pass this scene set; the physical checker must not."""
    task = get_task(name)
    specs = sample_scenes(task, WC, count=NEGATIVE[name], seed=11)
    report = sweep(task, specs, unchanged=True)
    assert report.cells == NEGATIVE[name]
    assert report.rate <= 0.3, report.to_json()


@pytest.mark.parametrize("name", ["plugpen", "unscrew", "pouring"])
def test_oracle_succeeds_on_a_replaced_id_scene(name):
    task = get_task(name)
    spec = sample_scenes(task, WC, count=1, seed=4)[0]
    report = sweep(task, [spec])
    assert report.succeeded == 1, report.outcomes[0].result


def test_retarget_is_identity_on_the_demo_scene_and_follows_a_shifted_object(make_scene):
    task = get_task("plugpen")
    ref = demo_reference("plugpen")
    same = retarget(task, ref, make_scene("plugpen"))
    for a, b in zip(same, ref.script.keyposes):
        assert abs(a.left.T_world_tcp - b.left.T_world_tcp).max() < 2e-3
    from bidemosyn.twin.scene import ObjectPlacement

    demo = task.object("marker").demo
    moved = make_scene("plugpen", placement={"marker": ObjectPlacement(demo.x + 0.05, demo.y - 0.04, 0.0)})
    kps = retarget(task, ref, moved)
    grasp = kps[1].left.T_world_tcp[:3, 3] - ref.script.keyposes[1].left.T_world_tcp[:3, 3]
    assert grasp[:2] == pytest.approx([0.05, -0.04], abs=2e-3)
    # after the lift the left arm follows the demo in the world frame (invariant block)
    assert abs(kps[-1].left.T_world_tcp - ref.script.keyposes[-1].left.T_world_tcp).max() < 1e-9


@pytest.mark.slow
@pytest.mark.parametrize("name, count", [("plugpen", 60), ("unscrew", 40), ("pouring", 40)])
def test_oracle_reaches_95_percent_on_id_instances(name, count, tmp_path):
    task = get_task(name)
    report = sweep(task, sample_scenes(task, WC, "id", count=count, seed=0))
    success_map(report, task, str(tmp_path / "map.png"))
    assert report.rate >= 0.95, report.to_json()
