"""The oracle works and the demo does not: re-targeted demos succeed, unchanged ones fail."""

import pytest

from bidemosyn.twin.oracle import demo_reference, retarget, success_map, sweep
from bidemosyn.twin.sampler import sample_scenes
from bidemosyn.twin.tasks import get_task
from bidemosyn.workcell import load_workcell
from bidemosyn.twin.objects import get_instance
from bidemosyn.twin.oracle import SYMMETRY_YAWS_DEG
from bidemosyn.twin.oracle import _feasible_yaw
from bidemosyn.twin.oracle import symmetry_yaws
from bidemosyn.twin.oracle import run_scene
from bidemosyn.twin.sampler import SceneSpec
from bidemosyn.twin.scene import ObjectPlacement
from bidemosyn.twin.scene import build_scene

WC = load_workcell("primary")
NEGATIVE = {"plugpen": 12, "unscrew": 8, "pouring": 6,
            "inserting": 6, "pressing": 4, "reorient": 8, "reorient+unscrew": 4, "unscrew+pouring": 3}
ORACLE = ["inserting", "pressing", "reorient", "reorient+unscrew"]


@pytest.mark.parametrize("name", list(NEGATIVE))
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
@pytest.mark.parametrize("name, count", [("plugpen", 60), ("unscrew", 40), ("pouring", 40), ("inserting", 40),
                                         ("pressing", 30), ("reorient", 40), ("reorient+unscrew", 30),
                                         ("unscrew+pouring", 40)])
def test_oracle_reaches_95_percent_on_id_instances(name, count, tmp_path):
    task = get_task(name)
    report = sweep(task, sample_scenes(task, WC, "id", count=count, seed=0))
    success_map(report, task, str(tmp_path / "map.png"))
    assert report.rate >= 0.95, report.to_json()


HUMANOID_WC = load_workcell("humanoid")


@pytest.mark.parametrize("name", ["plugpen", "reorient"])
def test_humanoid_oracle_succeeds_on_two_replaced_scenes(name):
    task = get_task(name)
    report = sweep(task, sample_scenes(task, HUMANOID_WC, count=2, seed=5), platform="humanoid")
    assert report.succeeded == 2, report.to_json()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["plugpen", "reorient"])
def test_humanoid_oracle_reaches_90_percent_on_10_id_scenes(name):
    task = get_task(name)
    report = sweep(task, sample_scenes(task, HUMANOID_WC, "id", count=10, seed=7), platform="humanoid")
    assert report.cells == 10
    assert report.rate >= 0.9, report.to_json()


TASK = get_task("unscrew+pouring")


# the flask and the mug in the two cells next to the centre line (cells 11 and 9 of the grid)
SIDE_BY_SIDE = {"bottle": ObjectPlacement(-0.056, 0.052, 0.0), "mug": ObjectPlacement(0.054, 0.050, 0.0)}


def test_a_square_flask_keeps_its_symmetric_yaws_round_and_octagonal_ones_all():
    opening = 0.08
    assert symmetry_yaws(get_instance("flask_round"), opening) == SYMMETRY_YAWS_DEG
    assert symmetry_yaws(get_instance("flask_octo"), opening) == SYMMETRY_YAWS_DEG
    assert symmetry_yaws(get_instance("flask_square"), opening) == (0.0, 90.0, -90.0, 180.0)


def test_side_by_side_flask_is_grasped_from_another_side_and_the_oracle_succeeds():
    """The demo's pinch approaches along +y, its fingers closing along x: next to the mug the
    open finger on the mug's side would push it. The oracle turns the grasp about the flask."""
    ref = demo_reference(TASK.name)
    scene = build_scene(TASK, placement=SIDE_BY_SIDE)
    assert _feasible_yaw(TASK, ref, scene, "bottle") != 0.0
    spec = SceneSpec(0, {"bottle": 11, "mug": 9}, {"bottle": 0, "mug": 0}, TASK.default_instances(), SIDE_BY_SIDE, "id")
    res = run_scene(TASK, spec, lambda s: retarget(TASK, ref, s))
    assert res.success, res


@pytest.mark.parametrize("name", ORACLE)
def test_oracle_succeeds_on_two_replaced_id_scenes(name):
    task = get_task(name)
    report = sweep(task, sample_scenes(task, WC, count=2, seed=5))
    assert report.succeeded == 2, report.to_json()
