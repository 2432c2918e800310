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


def _est_sigma(sigma: float, **sizes):
    return {n: SimpleNamespace(size=np.asarray(s, float), depth_sigma=sigma) for n, s in sizes.items()}


def test_a_cup_far_wider_than_the_demos_is_rejected():
    """A cup fitted 16 cm wide for the demo's 9 cm one (a same-coloured neighbour taken in)
    is rejected though its largest side is within twice the demo's; a taller instance, or
    a width within the slack and the depth noise, is not."""
    ref = _est_sigma(0.006, mug=[0.119, 0.090, 0.102])
    assert implausible_size(_est_sigma(0.006, mug=[0.125, 0.087, 0.132]), ref) is None  # taller
    assert implausible_size(_est_sigma(0.006, mug=[0.121, 0.121, 0.098]), ref) is None  # within slack + noise
    why = implausible_size(_est_sigma(0.006, mug=[0.177, 0.159, 0.103]), ref)
    assert why is not None and "'mug'" in why and "15.9 cm wide" in why
    # more depth noise widens what a width may read
    assert implausible_size(_est_sigma(0.015, mug=[0.177, 0.159, 0.103]), ref) is None
