import numpy as np
import pytest

from bidemosyn.demo import load_demo
from bidemosyn.demo_import.build import build_demo, parse_objects, write_demo_dir
from bidemosyn.demo_import.rosbag import read_rosbag2
from bidemosyn.errors import InputError
from bidemosyn.robot import RobotModel

from .helpers import (assert_covers_demo_keyposes, assert_joints_reproduce_poses, assert_same_gripper_switches,
                      assert_same_keyposes)
from .logs import write_rosbag2

pytest.importorskip("rosbags")


@pytest.fixture(scope="module")
def robot():
    return RobotModel.from_workcell("primary")


def _import(logs, robot, tmp_path):
    demo = build_demo(logs, robot, parse_objects("bottle:left,mug:right"), task="pouring", workcell="primary")
    return load_demo(write_demo_dir(demo, tmp_path / "imported")), demo


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_bag_of_the_pouring_demo_gives_back_its_keyposes(pouring_log, robot, tmp_path, storage):
    p = pouring_log
    bag = write_rosbag2(tmp_path / "bag", p.t, p.names, p.q, p.grip, storage=storage)
    logs = read_rosbag2(bag, "/joint_states", ["/gripper_command"])
    assert [lg.topic for lg in logs] == ["/joint_states", "/gripper_command"]
    assert len(logs[0].t) == len(p.t) and len(logs[1].t) == 2  # published on change: at the start and when both close
    loaded, demo = _import(logs, robot, tmp_path)
    assert_same_keyposes(loaded.keyposes, p.keyposes)
    assert_covers_demo_keyposes(loaded.keyposes, p.demo.keyposes)
    assert_joints_reproduce_poses(loaded, robot)
    assert_same_gripper_switches(loaded.stream, p.t, p.grip)
    assert len(loaded.stream.t) == 300 and np.allclose(np.diff(loaded.stream.t), 0.05)  # 14.98 s at 20 Hz


def test_finger_joints_on_the_joint_topic_give_the_gripper_commands(pouring_log, robot, tmp_path):
    p = pouring_log
    fingers, cols = [], []
    for arm in ("left", "right"):
        a = robot.arms[arm]
        q = np.where(p.grip[arm][:, None] == 1, a.gripper_closed, a.gripper_open)
        fingers += list(robot.workcell.arms[arm].gripper_joints)
        cols.append(q)
    q = np.concatenate([p.q, *cols], axis=1)
    bag = write_rosbag2(tmp_path / "bag", p.t, p.names + fingers, q, p.grip, gripper="joints")
    loaded, demo = _import(read_rosbag2(bag), robot, tmp_path)
    assert_same_keyposes(loaded.keyposes, p.keyposes)
    assert demo.extra["source"]["gripper"]["left"].startswith("finger joints left_finger_a_joint")


def test_header_stamps_can_be_the_clock(pouring_log, tmp_path):
    p = pouring_log
    bag = write_rosbag2(tmp_path / "bag", p.t[:20], p.names, p.q[:20], {a: g[:20] for a, g in p.grip.items()})
    logs = read_rosbag2(bag, clock="header")
    np.testing.assert_allclose(logs[0].t - logs[0].t[0], p.t[:20], atol=1e-6)


def test_a_missing_topic_an_empty_topic_and_a_missing_bag_are_input_errors(pouring_log, tmp_path):
    p = pouring_log
    bag = write_rosbag2(tmp_path / "bag", p.t[:5], p.names, p.q[:5], {a: g[:5] for a, g in p.grip.items()},
                        empty_topic="/empty")
    with pytest.raises(InputError, match=r"no topic '/nope'; the log has: /empty, /gripper_command, /joint_states"):
        read_rosbag2(bag, "/nope")
    with pytest.raises(InputError, match=r"bag.*topic '/empty' has no messages"):
        read_rosbag2(bag, "/empty")
    with pytest.raises(InputError, match="joint topic '/gripper_command' has type std_msgs/msg/Float64MultiArray"):
        read_rosbag2(bag, "/gripper_command")
    with pytest.raises(InputError, match="not found"):
        read_rosbag2(tmp_path / "nothing")
    (tmp_path / "junk").mkdir()
    with pytest.raises(InputError, match="not a readable ROS 2 bag"):
        read_rosbag2(tmp_path / "junk")


def test_without_rosbags_the_error_names_the_logs_extra(monkeypatch, tmp_path):
    from bidemosyn.errors import MissingExtraError

    monkeypatch.setitem(__import__("sys").modules, "rosbags.rosbag2", None)
    with pytest.raises(MissingExtraError, match=r"pip install 'bidemosyn\[logs\]'"):
        read_rosbag2(tmp_path)
