import numpy as np
import pytest

from bidemosyn.demo_import.gripper import command_from_value, default_threshold, opening_from_fingers
from bidemosyn.errors import ConfigError


def test_each_value_kind_closes_on_its_side_of_the_threshold():
    v = np.array([0.0, 0.4, 0.6, 1.0])
    np.testing.assert_array_equal(command_from_value(v, "closure", 0.5), [0, 0, 1, 1])
    np.testing.assert_array_equal(command_from_value(v, "opening", 0.5), [1, 1, 0, 0])
    np.testing.assert_array_equal(command_from_value(np.array([0.01, 0.07]), "width", 0.04), [1, 0])
    assert default_threshold("width", 0.08) == pytest.approx(0.04) and default_threshold("opening", 0.08) == 0.5
    with pytest.raises(ConfigError, match="gripper_value must be one of closure, opening, width"):
        command_from_value(v, "percent", 0.5)


def test_finger_positions_are_normalised_between_the_closed_and_open_ends():
    q_open, q_closed = np.array([0.04, -0.04]), np.array([0.0, 0.0])
    q = np.array([[0.04, -0.04], [0.0, 0.0], [0.01, -0.01]])
    np.testing.assert_allclose(opening_from_fingers(q, q_open, q_closed), [1.0, 0.0, 0.25])
