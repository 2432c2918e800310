from pathlib import Path

import numpy as np
import pytest

from bidemosyn.demo_import.joint_log import find_channel, hold, interpolate, make_log, rename
from bidemosyn.errors import InputError


def test_make_log_sorts_and_keeps_the_last_of_equal_stamps():
    log = make_log(np.array([1.0, 0.0, 1.0]), ("a",), np.array([[1.0], [0.0], [2.0]]), Path("x.csv"))
    np.testing.assert_array_equal(log.t, [0, 1])
    np.testing.assert_array_equal(log.column("a"), [0, 2])


def test_hold_is_the_latest_sample_at_or_before_and_interpolate_is_linear():
    log = make_log(np.array([0.0, 1.0, 2.0]), ("g",), np.array([[0.0], [1.0], [0.0]]), Path("x"))
    np.testing.assert_array_equal(hold(log, "g", np.array([-1.0, 0.5, 1.0 - 1e-9, 1.5, 3.0])), [0, 0, 1, 1, 0])
    np.testing.assert_allclose(interpolate(log, "g", np.array([0.5, 1.5, 5.0])), [0.5, 0.5, 0.0])


def test_errors_name_the_file_and_topic():
    with pytest.raises(InputError, match=r"bag: topic '/js' has no samples"):
        make_log(np.zeros(0), ("a",), np.zeros((0, 1)), Path("bag"), "/js")
    with pytest.raises(InputError, match=r"log.csv: the table has a NaN or infinite value at sample 1"):
        make_log(np.array([0.0, 1.0]), ("a",), np.array([[0.0], [np.inf]]), Path("log.csv"))


def test_rename_and_find_channel_prefers_the_longest_log():
    a = make_log(np.arange(3.0), ("x", "y"), np.zeros((3, 2)), Path("f"), "/a")
    b = make_log(np.arange(5.0), ("x",), np.zeros((5, 1)), Path("f"), "/b")
    assert find_channel([a, b], "x") is b and find_channel([a, b], "y") is a and find_channel([a, b], "z") is None
    assert rename(a, {"x": "left_j1"}).names == ("left_j1", "y")
