import numpy as np
import pytest

from bidemosyn.demo import load_demo
from bidemosyn.demo_import.build import build_demo, parse_objects, write_demo_dir
from bidemosyn.demo_import.csv_log import read_csv_log
from bidemosyn.errors import InputError
from bidemosyn.robot import RobotModel

from .helpers import assert_matches_the_demo
from .logs import write_csv


def test_a_csv_of_the_pouring_demo_gives_back_its_keyposes(pouring_log, tmp_path):
    p = pouring_log
    (log,) = read_csv_log(write_csv(tmp_path / "demo.csv", p.t, p.names, p.q, p.grip))
    assert log.names == (*p.names, "left_gripper", "right_gripper") and log.positions.shape == (len(p.t), 14)
    np.testing.assert_array_equal(log.positions[:, :12], p.q)  # repr() round-trips floats exactly
    robot = RobotModel.from_workcell("primary")
    demo = build_demo([log], robot, parse_objects("bottle:left,mug:right"), task="pouring", workcell="primary")
    loaded = load_demo(write_demo_dir(demo, tmp_path / "imported"))
    assert_matches_the_demo(loaded, p)


@pytest.mark.parametrize("text, message", [
    ("", "empty CSV file"),
    ("time_s,a\n0,1\n", "the first column must be the time 't'"),
    ("t,a\n", "a header but no samples"),
    ("t,a\n0,1\n1\n", "line 3: 1 values, expected 2"),
    ("t,a\n0,x\n", "line 2: could not convert"),
    ("t,a,a\n0,1,2\n", "names the channel.*a twice"),
    ("t,a\n0,nan\n", "NaN or infinite value at sample 0"),
])
def test_malformed_csv_files_are_input_errors(tmp_path, text, message):
    path = tmp_path / "log.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=message):
        read_csv_log(path)


def test_comments_blank_lines_and_unsorted_rows_are_accepted(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("# from my robot\nt,a\n\n1,3\n0,2\n1,4\n")
    (log,) = read_csv_log(path)
    np.testing.assert_array_equal(log.t, [0, 1])
    np.testing.assert_array_equal(log.positions[:, 0], [2, 4])  # of two rows at t=1 the last one
