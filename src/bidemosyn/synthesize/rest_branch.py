"""Another IK branch for an arm at rest whose configuration collides with the other arm.

An arm that stands still while the other arm moves keeps its configuration (a branch
switch at rest is a large motion the demo never made). When the moving arm meets it at a
keypose and no branch of the moving arm is free (the moving arm's wrist is fixed by its
TCP pose: inserting's right wrist reaching for a marker in front of the left forearm that
holds the cup), the arm at rest may still have taken another branch when it last moved:
:func:`rest_branch` re-solves it at the first keypose of its rest, collision-free against
the other arm's configuration at the colliding keypose, and keeps that branch through the
rest. The switch then happens on the motion into the rest, where the segment check (and a
plan, if the straight joint motion collides) validates it like any other motion.
"""

from __future__ import annotations

import numpy as np

from ..demo import ARMS, Arm, Keypose


def rest_start(keyposes: list[Keypose], arm: Arm, k: int) -> int:
    """The first keypose of the rest ``arm`` is in at keypose ``k`` (``k`` itself when it
    moved there; 0 when it has not moved since the start)."""
    j = k
    while j > 0 and np.allclose(keyposes[j].arm(arm).T_world_tcp, keyposes[j - 1].arm(arm).T_world_tcp, atol=1e-6):
        j -= 1
    return j


def rest_branch(checker, keyposes: list[Keypose], joints: list[dict[str, np.ndarray]], k: int, validator,
                tried: set[tuple[str, int]]) -> bool:
    """Keypose ``k`` collides and a colliding arm is at rest: re-solve that arm at the start
    ``j`` of its rest (``j`` > 0; the start configuration is where the robot stands) with a
    branch free of contacts at keypose ``k``, use it for keyposes ``j..k`` and re-solve the
    later ones from it (nearest to the previous). Updates ``joints`` in place; True when
    a branch was found (the caller validates again from the start). ``tried`` holds the
    (arm, j) rests already re-solved, so each is re-solved at most once."""
    world, space = validator.world, validator.space
    pairs = world.check({b: joints[k][b.value] for b in ARMS}).pairs
    changed = False
    for a in ARMS:
        if not any(n.startswith(f"{a.value}_") for pair in pairs for n in pair):
            continue
        j = rest_start(keyposes, a, k)
        if j == 0 or j == k or (a.value, j) in tried:
            continue
        tried.add((a.value, j))

        def is_free(qa: np.ndarray, a: Arm = a) -> bool:
            qs = {**joints[k], a.value: qa}
            if not validator.within_limits(space.join({b: qs[b.value] for b in ARMS})):
                return False
            return not any(n.startswith(f"{a.value}_") for pair in world.check({b: qs[b.value] for b in ARMS}).pairs
                           for n in pair)

        res = checker.branch_ik.solve(a, keyposes[j].arm(a).T_world_tcp, q_ref=joints[j - 1][a.value], is_free=is_free)
        if not res.success:
            continue
        for i in range(j, k + 1):
            joints[i] = {**joints[i], a.value: res.q}
        for i in range(k + 1, len(keyposes)):
            r = checker.ik.solve(a, keyposes[i].arm(a).T_world_tcp, q_ref=joints[i - 1][a.value])
            if r.success:
                joints[i] = {**joints[i], a.value: r.q}
        changed = True
    return changed
