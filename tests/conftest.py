import os
import sys
import tempfile
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
# generated workcells go to a folder of the test run, never the user's cache
os.environ.setdefault("BIDEMOSYN_CACHE", tempfile.mkdtemp(prefix="bidemosyn-test-cache-"))
sys.path.insert(0, str(Path(__file__).parent))


@pytest.fixture(scope="session")
def twin_pouring(tmp_path_factory):
    """(demo dir, captures dir with 4 id scenes) of the twin's pouring task."""
    from tests.factories import write_twin_pouring

    return write_twin_pouring(tmp_path_factory.mktemp("pouring"), count=4, seed=3)


@pytest.fixture(scope="module")
def primary_world():
    """The primary workcell's collision world with both grippers open and one far-away box."""
    from bidemosyn.demo import Arm
    from bidemosyn.geometry import make_T
    from bidemosyn.robot import RobotModel
    from bidemosyn.robot.collision import CollisionWorld
    from bidemosyn.robot.obstacles import Obstacle
    from bidemosyn.workcell import load_workcell

    robot = RobotModel.from_workcell(load_workcell("primary"))
    w = CollisionWorld(robot, [Obstacle.box("obj", make_T(p=[0, 0, -5.0]), [0.01] * 3)])
    for a in Arm:
        w.set_gripper(a, 0.0)
    return w
