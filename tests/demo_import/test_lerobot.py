import json

import numpy as np
import pytest

from bidemosyn.demo import load_demo
from bidemosyn.demo_import.build import ImportConfig, build_demo, parse_objects, write_demo_dir
from bidemosyn.demo_import.lerobot import read_lerobot
from bidemosyn.errors import InputError
from bidemosyn.robot import RobotModel

from .helpers import assert_matches_the_demo
from .logs import write_lerobot


def test_an_episode_of_a_lerobot_dataset_gives_back_the_keyposes(pouring_log, tmp_path):
    p = pouring_log
    root = write_lerobot(tmp_path / "ds", p.t, p.names, p.q, p.grip, episode=3)
    (log,) = read_lerobot(root, episode=3)
    assert log.names[-2:] == ("left_gripper", "right_gripper") and len(log.t) == len(p.t)
    robot = RobotModel.from_workcell("primary")
    demo = build_demo([log], robot, parse_objects("bottle:left,mug:right"), task="pouring", workcell="primary",
                      config=ImportConfig(gripper_value="opening"))
    loaded = load_demo(write_demo_dir(demo, tmp_path / "imported"))
    assert_matches_the_demo(loaded, p)


def test_state_names_and_one_parquet_file_and_errors(pouring_log, tmp_path):
    p = pouring_log
    root = write_lerobot(tmp_path / "ds", p.t[:10], p.names, p.q[:10], {a: g[:10] for a, g in p.grip.items()},
                         with_names=False)
    with pytest.raises(InputError, match="have no names in meta/info.json; give --state-names"):
        read_lerobot(root, episode=1)
    names = [f"c{i}" for i in range(14)]
    (log,) = read_lerobot(root / "data" / "chunk-000" / "file-000.parquet", episode=1, state_names=names)
    assert log.names == tuple(names)
    np.testing.assert_allclose(log.positions[:, :12], p.q[:10], atol=1e-6)  # float32 in the file
    with pytest.raises(InputError, match="--state-names gives 3 names but column 'observation.state' has 14"):
        read_lerobot(root, episode=1, state_names=["a", "b", "c"])
    with pytest.raises(InputError, match="no rows of episode 7; the dataset has episodes 0, 1"):
        read_lerobot(root, episode=7, state_names=names)
    with pytest.raises(InputError, match="no column 'action'"):
        read_lerobot(root, episode=1, column="action")
    (root / "meta" / "info.json").write_text(json.dumps({"features": {"observation.state": {"names": names[:5]}}}))
    with pytest.raises(InputError, match="have no names"):
        read_lerobot(root, episode=1)
    with pytest.raises(InputError, match="not found"):
        read_lerobot(tmp_path / "nothing")
