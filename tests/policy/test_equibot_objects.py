"""``anchors="all"``: keyposes anchored on the other arm's object or on an object's top.

Pressing-like scenes: a cup on the left, a bottle of varying height on the right. The left
arm grasps its cup, then holds it at a fixed offset from the bottle's top (the cup under
the spout); the right arm presses the bottle's top. Neither arm's own start pose or object
centroid is a fixed anchor for those steps (the ``own`` anchors' spread is the scenes'
spread), while the other arm's object top and the own object's top make them constants.
"""

import numpy as np
import pytest
import torch

from bidemosyn.errors import UnknownNameError
from bidemosyn.dataset.features import keypose_state
from bidemosyn.policy.config import PolicyConfig
from bidemosyn.policy.equibot_objects import (ANCHOR_OBJECT, ANCHOR_OBJECT_M, ANCHOR_OTHER_TOP, ANCHOR_START,
                                              ANCHOR_TOP)
from bidemosyn.policy.model import BimanualDiffusionPolicy
from bidemosyn.policy.synthetic import home_keypose

from .conftest import small_policy
from .test_equibot import assert_keyposes_follow, transformed
from .test_objects import _cylinder

K = 6
GRASP = np.array([0.0, -0.03, 0.0])        # left TCP from the cup's centroid (m)
UNDER = np.array([-0.09, 0.0, -0.05])      # left TCP from the bottle's top while filling (m)
PRESS = np.array([0.0, 0.0, 0.015])        # right TCP from the bottle's top (m)


def _scene(seed, n=600):
    """Points (n, 3), start state (26,), and (K, 14) world actions of one pressing-like scene."""
    rng = np.random.default_rng(seed)
    cup_c = np.array([-0.17 + rng.uniform(-0.06, 0.06), 0.03 + rng.uniform(-0.06, 0.06), 0.0])
    bottle_c = np.array([0.17 + rng.uniform(-0.06, 0.06), 0.03 + rng.uniform(-0.06, 0.06), 0.0])
    height = rng.uniform(0.14, 0.20)
    cup = _cylinder(rng, cup_c, 0.03, 0.08, n // 2)
    bottle = _cylinder(rng, bottle_c, 0.035, height, n // 2)
    start = home_keypose()
    p0 = np.stack([start.left.T_world_tcp[:3, 3], start.right.T_world_tcp[:3, 3]])
    top = bottle_c + [0.0, 0.0, height]
    P = np.empty((K, 2, 3))
    P[:3, 0] = cup.mean(0) + GRASP + np.array([0.0, 0.0, 0.02])[None] * np.arange(3)[:, None]
    P[3:, 0] = top + UNDER
    P[0, 1] = p0[1]
    P[1:, 1] = top + PRESS + np.array([0.0, 0.0, 0.01])[None] * np.arange(K - 1)[:, None]
    acts = np.zeros((K, 2, 7))
    acts[..., :3] = np.diff(P, axis=0, prepend=p0[None])
    acts[1:, :, 6] = 1.0
    return np.concatenate([cup, bottle]), keypose_state(start), acts.reshape(K, 14)


def _fitted(anchors, scenes=range(16), **kw):
    torch.manual_seed(0)
    pts, st, acts = (np.stack(x).astype(np.float64) for x in zip(*[_scene(s) for s in scenes]))
    model = BimanualDiffusionPolicy(small_policy("equibot", points=256, anchors=anchors, **kw), K)
    model.fit_normalizer(pts, st, acts)
    return model.double().eval(), torch.as_tensor(pts), torch.as_tensor(st), torch.as_tensor(acts)


def _spread_mm(model, pts, st, acts):
    """Std (K, 2) in mm of every step's canonical position, scaled back by its anchor's scale."""
    enc = model.encoder
    fr = enc.frame(pts, st)
    c = enc._canonical(acts, fr, enc.anchor, enc._rot_anchor()).reshape(len(pts), K, 2, 7)
    scale = enc._anchors(fr, enc.anchor)[1].mean(0)
    return (c[..., :3].std(0) * scale[..., None]).norm(dim=-1).numpy() * 1000


def test_fit_anchors_the_filling_on_the_other_object_and_the_press_on_the_top():
    model, pts, st, acts = _fitted("all")
    left, right = model.encoder.anchor.T.tolist()
    assert left[3:] == [ANCHOR_OTHER_TOP] * 3  # the cup held at the bottle's top
    assert right[0] == ANCHOR_START and right[1:] == [ANCHOR_TOP] * (K - 1)  # the press on the bottle's top
    assert left[0] in (ANCHOR_OBJECT, ANCHOR_TOP, ANCHOR_OBJECT_M)  # the grasp on the cup
    spread_all = _spread_mm(model, pts, st, acts)
    assert spread_all.max() < 3.0  # the centroids' sampling noise
    # the control: the own anchors leave the scenes' spread in the filling and press steps
    own, *_ = _fitted("own")
    assert set(own.encoder.anchor.flatten().tolist()) <= {ANCHOR_START, ANCHOR_OBJECT}
    spread = _spread_mm(own, pts, st, acts)
    assert spread[3:, 0].min() > 10.0 and spread[1:, 1].min() > 4.0
    assert (spread[1:, 1] > 2 * spread_all[1:, 1]).all()


@pytest.mark.parametrize("kw", [dict(), dict(rotations="start", object_yaw=True, extents=True)])
def test_predictions_with_every_anchor_rotate_translate_and_scale_with_the_scene(kw):
    model, pts, st, acts = _fitted("all", **kw)
    enc = model.encoder
    enc.anchor.copy_(torch.tensor([[0, 1, 2, 3, 4, 5], [5, 4, 3, 2, 1, 0]]).T)  # every kind on both arms
    if kw.get("object_yaw"):
        enc.rot_anchor.copy_(enc.anchor.flip(0))
    assert_keyposes_follow(transformed(model, pts[:2], st[:2], K))
    fr = enc.frame(pts[:2], st[:2])
    torch.testing.assert_close(enc.actions_out(enc.actions_in(acts[:2], fr), fr), acts[:2])  # round trip


def test_unknown_anchor_set_is_refused():
    with pytest.raises(UnknownNameError, match="all, own"):
        PolicyConfig(policy="equibot", anchors="other")
