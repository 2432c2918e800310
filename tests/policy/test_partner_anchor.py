"""Per-axis anchors with the other arm's TCP (``partner_anchor``): exact round trip, SIM(3)
equivariance, the fit choosing the partner where one arm acts at a size-dependent offset from
the other, and that offset extrapolating to a larger unseen object with no learning."""

import numpy as np
import pytest
import torch

from bidemosyn.errors import InputError
from bidemosyn.features import keypose_state
from bidemosyn.policy.model import BimanualDiffusionPolicy
from bidemosyn.policy.objects import scene_frame
from bidemosyn.policy.partner_anchor import ANCHOR_PARTNER, choose_anchors
from bidemosyn.policy.synthetic import home_keypose

from .conftest import small_policy
from .test_equibot import assert_keyposes_follow, transformed
from .test_object_frames import _actions, _cylinder
from .test_object_frames import _scene as _two_objects

K = 6
HOLD = np.array([-0.05, 0.0, 0.25])  # the left arm holds its object here (world), at steps 2..5
CAP_OVER_HOLD = 1.5  # the right arm works this many object spreads above the left TCP


def _bottle_scene(seed, height):
    """A bottle of ``height`` left, a mug right (points (600, 3)), and the home state (26,)."""
    rng = np.random.default_rng(seed)
    b = _cylinder(rng, [-0.17 + rng.uniform(-0.05, 0.05), 0.03 + rng.uniform(-0.05, 0.05), 0.0], 0.03, height, 300)
    m = _cylinder(rng, [0.19 + rng.uniform(-0.05, 0.05), 0.03 + rng.uniform(-0.05, 0.05), 0.0], 0.045, 0.09, 300)
    return np.concatenate([b, m]), keypose_state(home_keypose())


def _hold_and_twist(pts, st):
    """Actions (K, 14): the left TCP goes to the bottle, then to HOLD; the right goes to a fixed
    pre-pose, then CAP_OVER_HOLD spreads of the bottle above the left TCP (the cap)."""
    fr = scene_frame(torch.as_tensor(pts[None]), torch.as_tensor(st[None]), 2)
    s_left = float(fr.s[0, 0])
    p0 = fr.p0[0].numpy()
    left = [fr.c[0, 0].numpy() + [0, 0, 0.05], fr.c[0, 0].numpy()] + [HOLD] * 4
    right = [p0[1]] * 2 + [np.array([0.2, 0.0, 0.3])] + [HOLD + [0.0, 0.0, CAP_OVER_HOLD * s_left]] * 3
    P = np.stack([np.stack(left), np.stack(right)], axis=1)  # (K, 2, 3)
    dp = np.diff(P, axis=0, prepend=p0[None])
    a = np.zeros((K, 2, 7))
    a[..., :3] = dp
    a[2:, :, 6] = 1.0
    return a.reshape(K, 14)


def _fitted(heights=(0.16, 0.18, 0.20), n=24):
    torch.manual_seed(0)
    scenes = [_bottle_scene(s, heights[s % len(heights)]) for s in range(n)]
    pts = np.stack([p for p, _ in scenes])
    st = np.stack([s for _, s in scenes])
    acts = np.stack([_hold_and_twist(p, s) for p, s in scenes])
    model = BimanualDiffusionPolicy(small_policy("equibot", points=256, partner_anchor=True), K)
    model.fit_normalizer(pts.astype(np.float32), st.astype(np.float32), acts.astype(np.float32))
    return model.double().eval(), pts, st, acts


def test_the_cap_height_follows_the_partner_and_extrapolates_to_a_taller_bottle():
    model, pts, st, acts = _fitted()
    enc = model.encoder
    assert (enc.anchor_axes[3:, 1, 2] == ANCHOR_PARTNER).all()  # the right arm's height over the left TCP
    assert (enc.anchor_axes[:2, 1] != ANCHOR_PARTNER).all()  # the right arm's start steps do not need it
    assert torch.count_nonzero(enc.c_mean.reshape(K, 2, 7)[..., :6]) == 0  # untrained: on the anchors

    def canonical(p, s, a):
        p, s = torch.as_tensor(p[None]), torch.as_tensor(s[None])
        _, fr = enc.encode(p, s, p)
        return enc.actions_in(torch.as_tensor(a[None]), fr)[0].reshape(K, 2, 7), fr

    seen, _ = canonical(pts[0], st[0], acts[0])
    tall_p, tall_s = _bottle_scene(99, 0.26)  # taller than every training bottle
    tall_a = _hold_and_twist(tall_p, tall_s)
    unseen, fr = canonical(tall_p, tall_s, tall_a)
    torch.testing.assert_close(unseen[3:, 1, 2], seen[3:, 1, 2])  # one constant: nothing to extrapolate
    decoded = enc.actions_out(seen.reshape(1, K, 14), fr)[0]  # a training scene's canonical actions, decoded
    cap = (fr.p0[0, 1] + decoded.reshape(K, 2, 7)[..., :3].cumsum(0)[:, 1])[-1]
    assert abs(float(cap[2]) - (HOLD[2] + CAP_OVER_HOLD * float(fr.s[0, 0]))) < 1e-6


def test_actions_round_trip_and_predictions_follow_a_similarity_transform():
    model, _, _, _ = _fitted()
    pts, st = zip(*[_two_objects(s) for s in (11, 12)])
    pts, st = torch.as_tensor(np.stack(pts)), torch.as_tensor(np.stack(st))
    acts = _actions(np.random.default_rng(9), 2)
    _, fr = model.encoder.encode(pts, st)
    torch.testing.assert_close(model.encoder.actions_out(model.encoder.actions_in(acts, fr), fr), acts)
    assert_keyposes_follow(transformed(model, pts, st, K))


def test_both_arms_never_take_the_partner_at_one_step_and_axis():
    spread = torch.ones(3, 2, 2, 3)
    spread[2] = 0.1  # the partner is best everywhere for both arms
    spread[2, :, 1] = 0.05  # the right arm's partner is better still
    spread[0, :, 0] = 0.5
    a = choose_anchors(spread)
    assert (a[:, 1] == ANCHOR_PARTNER).all() and (a[:, 0] == 0).all()


def test_partner_anchor_needs_the_objects_frame_without_object_yaw():
    with pytest.raises(InputError, match="partner_anchor"):
        small_policy("equibot", partner_anchor=True, rotations="start", object_yaw=True)
    with pytest.raises(InputError, match="partner_anchor"):
        small_policy("equibot", partner_anchor=True, frame="sim3")
