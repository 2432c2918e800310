import pytest

from bidemosyn.demo import load_demo
from bidemosyn.demo_import.build import build_demo, parse_objects, write_demo_dir
from bidemosyn.demo_import.mcap_log import read_mcap
from bidemosyn.errors import InputError
from bidemosyn.robot import RobotModel

from .helpers import assert_matches_the_demo
from .logs import write_mcap

pytest.importorskip("mcap")
pytest.importorskip("rosbags")

ARMS = {"left": list(range(6)), "right": list(range(6, 12))}


def test_an_mcap_with_one_joint_state_per_arm_gives_back_the_keyposes(pouring_log, tmp_path):
    p = pouring_log
    path = write_mcap(tmp_path / "demo.mcap", p.t, p.names, p.q, p.grip, arms=ARMS)
    logs = read_mcap(path, "/joint_states", ["left=/left/gripper", "right=/right/gripper"])
    assert [(lg.topic, lg.names[0]) for lg in logs] == [
        ("/joint_states", "left_j1"), ("/joint_states", "right_j1"),
        ("/left/gripper", "left_gripper"), ("/right/gripper", "right_gripper")]
    robot = RobotModel.from_workcell("primary")
    demo = build_demo(logs, robot, parse_objects("bottle:left,mug:right"), task="pouring", workcell="primary")
    loaded = load_demo(write_demo_dir(demo, tmp_path / "imported"))
    assert_matches_the_demo(loaded, p)


def test_mcap_errors_name_the_file_and_topic(pouring_log, tmp_path):
    p = pouring_log
    path = write_mcap(tmp_path / "demo.mcap", p.t[:5], p.names, p.q[:5], {a: g[:5] for a, g in p.grip.items()},
                      arms=ARMS)
    with pytest.raises(InputError, match=r"demo.mcap: no topic '/js'; the log has: /joint_states, /left/gripper"):
        read_mcap(path, "/js")
    with pytest.raises(InputError, match=r"topic '/left/gripper' \(std_msgs/msg/Float64\) carries one arm's gripper"):
        read_mcap(path, gripper_topics=["/left/gripper"])
    (tmp_path / "bad.mcap").write_bytes(b"not an mcap file at all")
    with pytest.raises(InputError, match="not a readable MCAP file"):
        read_mcap(tmp_path / "bad.mcap")
    with pytest.raises(InputError, match="is a folder"):
        read_mcap(tmp_path)


def test_without_mcap_the_error_names_the_logs_extra(monkeypatch, tmp_path):
    from bidemosyn.errors import MissingExtraError

    monkeypatch.setitem(__import__("sys").modules, "mcap.reader", None)
    with pytest.raises(MissingExtraError, match=r"optional package 'mcap'.*bidemosyn\[logs\]"):
        read_mcap(tmp_path / "x.mcap")
