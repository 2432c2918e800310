"""A perceived object many times the demo's size is a wrong segment: rejected, named."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from bidemosyn.perception.plausible import implausible_size


def _est(**sizes):
    return {n: SimpleNamespace(size=np.asarray(s, float)) for n, s in sizes.items()}


def test_a_cup_seven_times_the_demos_is_rejected():
    ref = _est(cup=[0.034, 0.034, 0.085], marker=[0.123, 0.016, 0.016])
    assert implausible_size(_est(cup=[0.036, 0.036, 0.115], marker=[0.12, 0.017, 0.017]), ref) is None  # an ood instance
    why = implausible_size(_est(cup=[0.242, 0.242, 0.09], marker=[0.12, 0.017, 0.017]), ref)
    assert why is not None and "'cup'" in why and "24.2 cm" in why


def test_objects_without_a_reference_are_not_judged():
    assert implausible_size(_est(extra=[1.0, 1.0, 1.0]), _est(cup=[0.03, 0.03, 0.08])) is None
