from pathlib import Path

import numpy as np
import pytest

from bidemosyn.demo import Arm, load_demo
from bidemosyn.demo_import.build import (ImportConfig, arm_tracks, build_demo, check_new_dir, common_clock,
                                         parse_objects, write_demo_dir)
from bidemosyn.demo_import.joint_log import make_log
from bidemosyn.errors import ConfigError, InputError
from bidemosyn.robot import RobotModel


@pytest.fixture(scope="module")
def robot():
    return RobotModel.from_workcell("primary")


def _still_log(robot, seconds=2.0, hz=50.0, drop=None):
    """Both arms at home for ``seconds``, closing the left gripper half-way through."""
    t = np.arange(0, seconds, 1 / hz)
    names = [j for a in Arm for j in robot.arms[a].joints] + ["left_gripper", "right_gripper"]
    q = np.concatenate([np.tile(robot.home(a), (len(t), 1)) for a in Arm], axis=1)
    g = np.stack([(t >= seconds / 2).astype(float), np.zeros(len(t))], axis=1)
    pos = np.concatenate([q, g], axis=1)
    if drop is not None:
        keep = [i for i, n in enumerate(names) if n != drop]
        names, pos = [names[i] for i in keep], pos[:, keep]
    return make_log(t, tuple(names), pos, Path("log.csv"))


def test_a_missing_joint_names_the_file_topic_joint_and_arm(robot):
    log = _still_log(robot, drop="right_j3")._replace(path=Path("run.bag"), topic="/joint_states")
    with pytest.raises(InputError, match=r"^run.bag: topic '/joint_states' has no joint 'right_j3' \(the right arm "
                                         r"of workcell 'primary'\); the log has: topic '/joint_states': left_j1"):
        arm_tracks([log], robot, ImportConfig())


def test_a_missing_gripper_signal_is_an_input_error(robot):
    with pytest.raises(InputError, match="no gripper signal for the right arm: expected a channel 'right_gripper' "
                                         "or the finger joints right_finger_a_joint"):
        arm_tracks([_still_log(robot, drop="right_gripper")], robot, ImportConfig())


def test_the_clock_is_uniform_over_the_common_span_at_the_rate(robot):
    a = make_log(np.linspace(0, 2, 7), ("x",), np.zeros((7, 1)), Path("f"), "/a")
    b = make_log(np.linspace(0.5, 3, 11), ("y",), np.zeros((11, 1)), Path("f"), "/b")
    t = common_clock([a, b], 10.0)
    assert t[0] == 0.5 and t[-1] == pytest.approx(2.0) and len(t) == 16
    with pytest.raises(InputError, match="overlap for less than one sample"):
        common_clock([a, make_log(np.array([5.0, 6.0]), ("z",), np.zeros((2, 1)), Path("f"), "/c")], 10.0)


def test_a_still_log_gives_the_first_last_and_switch_keyposes_with_joints(robot, tmp_path):
    demo = build_demo([_still_log(robot)], robot, parse_objects("box:left"), task="t", workcell="primary")
    assert [k.left.gripper for k in demo.keyposes] == [0, 0, 1, 1]
    assert demo.keyposes[1].t == pytest.approx(0.95) and demo.keyposes[2].t == pytest.approx(1.0)
    np.testing.assert_allclose(demo.keyposes[0].left.joints, robot.home(Arm.LEFT))
    np.testing.assert_allclose(demo.keyposes[0].left.T_world_tcp, robot.fk(Arm.LEFT, robot.home(Arm.LEFT)))
    loaded = load_demo(write_demo_dir(demo, tmp_path / "d"))
    src = loaded.extra["source"]
    assert src["rate_hz"] == 20.0 and src["samples"] == len(loaded.stream.t) and src["max_gap_s"] == pytest.approx(0.02)
    assert not any(p.name.startswith(".") for p in tmp_path.iterdir())  # no temporary folder left


def test_write_demo_dir_never_overwrites_and_accepts_an_empty_folder(robot, tmp_path):
    demo = build_demo([_still_log(robot)], robot, parse_objects("box:left"), task="t", workcell="primary")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "keep.txt").write_text("mine")
    with pytest.raises(InputError, match=r"full: exists and is not empty; demo import never overwrites"):
        write_demo_dir(demo, tmp_path / "full")
    assert (tmp_path / "full" / "keep.txt").read_text() == "mine"
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError, match="exists and is not empty"):
        check_new_dir(tmp_path / "file")
    (tmp_path / "empty").mkdir()
    assert load_demo(write_demo_dir(demo, tmp_path / "empty")).keyposes


@pytest.mark.parametrize("text", ["bottle", "bottle:up", "a:left,a:right", ",", "bottle:left:x:y"])
def test_bad_objects_are_config_errors(text):
    with pytest.raises(ConfigError, match="--objects"):
        parse_objects(text)


def test_objects_default_their_prompt_to_the_name_and_config_checks_the_rate():
    objs = parse_objects("bottle:left:green bottle, mug:right")
    assert [(o.name, o.arm.value, o.prompt) for o in objs] == [("bottle", "left", "green bottle"), ("mug", "right", "mug")]
    with pytest.raises(ConfigError, match="rate must be at least 10 Hz"):
        ImportConfig(rate=5)


def test_an_observation_capture_dir_is_copied_in(pouring_log, robot, tmp_path):
    demo = build_demo([_still_log(robot)], robot, parse_objects("bottle:left"), task="t", workcell="primary")
    loaded = load_demo(write_demo_dir(demo, tmp_path / "d", observation=pouring_log.demo.path / "observation"))
    assert loaded.observation_dir is not None and (loaded.observation_dir / "rgb.png").is_file()
    with pytest.raises(InputError):
        write_demo_dir(demo, tmp_path / "e", observation=tmp_path / "no-capture")
    assert not (tmp_path / "e").exists()
