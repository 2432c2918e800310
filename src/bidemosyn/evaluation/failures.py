"""The paper's five failure types (appendix D), decided from the twin's ground truth.

Evaluation only: the checks compare what the policy saw and did with the true scene.

- ``perception``: an object was not found, or its mask is off the true object (centroid of
  the masked points farther than ``perception_tol`` from the object's true position; the
  visible-surface centroid of a round object sits up to 2r/π toward the camera, hence 5 cm);
- ``orientation``: the first grasp of some arm is turned more than ``orientation_tol``
  from the oracle's grasp (the scripted demo re-targeted with true poses);
- ``alignment``: that grasp is displaced more than ``alignment_tol``;
- ``initial-grasp``: execution failed on the way to, or while taking, the first grasp or
  the lift right after it;
- ``propagation``: everything later (the task ran but did not succeed, or failed late).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..demo import ARMS, Keypose
from ..geometry import pose_distance

FAILURES = ("perception", "orientation", "alignment", "initial-grasp", "propagation")


@dataclass(frozen=True)
class FailureTolerances:
    perception_tol: float = 0.05  # m
    orientation_tol: float = np.deg2rad(15.0)  # rad
    alignment_tol: float = 0.015  # m


def first_grasp(keyposes: Sequence[Keypose], arm: str) -> int | None:
    """Index of the first keypose where ``arm``'s gripper is closed."""
    return next((k for k, kp in enumerate(keyposes) if kp.arm(arm).gripper == 1), None)


def perception_failed(centroids: Mapping[str, np.ndarray], truth: Mapping[str, np.ndarray], tol: float) -> bool:
    """An object is missing, or the horizontal distance between its masked-point centroid
    (3,) and its true position (``truth``: T_world_obj (4, 4)) exceeds ``tol``."""
    if set(truth) - set(centroids):
        return True
    return any(np.linalg.norm(np.asarray(centroids[n])[:2] - truth[n][:2, 3]) > tol for n in truth)


def grasp_failure(predicted: Sequence[Keypose], oracle: Sequence[Keypose], tol: FailureTolerances) -> str | None:
    """``orientation`` or ``alignment`` when some arm's first grasp misses the oracle's."""
    worst = None
    for arm in (a.value for a in ARMS):
        ko, kp = first_grasp(oracle, arm), first_grasp(predicted, arm)
        if ko is None:
            continue
        if kp is None:
            return "alignment"
        d, ang = pose_distance(predicted[kp].arm(arm).T_world_tcp, oracle[ko].arm(arm).T_world_tcp)
        if ang > tol.orientation_tol:
            return "orientation"
        if d > tol.alignment_tol:
            worst = "alignment"
    return worst


def execution_failure(predicted: Sequence[Keypose], failed_at: int | None) -> str:
    """``initial-grasp`` when execution stopped by the first grasp's lift, else ``propagation``."""
    grasps = [k for k in (first_grasp(predicted, a.value) for a in ARMS) if k is not None]
    if failed_at is not None and grasps and failed_at <= max(grasps) + 1:
        return "initial-grasp"
    return "propagation"
