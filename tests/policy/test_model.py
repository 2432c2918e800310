"""``clamp_invariants``: the ``objects`` frame clips its standardised invariants, so an unseen,
larger instance conditions the network like the largest training-range one."""

import numpy as np
import pytest
import torch

from bidemosyn.errors import InputError
from bidemosyn.policy.config import PolicyConfig
from bidemosyn.policy.model import BimanualDiffusionPolicy

from .conftest import small_policy
from .test_equibot_objects import K, _scene


def _encoded(clamp, scale_right):
    """Embeddings of a fitted model for scene 3 and the same scene with the right object
    (the bottle) scaled about its centroid by ``scale_right``."""
    torch.manual_seed(0)
    pts, st, acts = (np.stack(x) for x in zip(*[_scene(s) for s in range(16)]))
    model = BimanualDiffusionPolicy(small_policy("equibot", points=256, clamp_invariants=clamp), K)
    model.fit_normalizer(pts, st, acts)
    model = model.double().eval()
    p = torch.as_tensor(pts[3:4]).clone()
    right = p[0, 300:]
    p[0, 300:] = right.mean(0) + scale_right * (right - right.mean(0))
    with torch.no_grad():
        inv = (model.encoder.invariants(torch.as_tensor(st[3:4]), model.encoder.frame(p, torch.as_tensor(st[3:4])))
               - model.encoder.inv_mean) / model.encoder.inv_std
        return model.encoder.state_mlp(inv.clamp(-clamp, clamp) if clamp else inv), \
            model.encoder.encode(p, torch.as_tensor(st[3:4]))[0][:, -model.encoder.state_mlp[-1].out_features:], inv


def test_an_unseen_larger_instance_is_clipped_to_the_training_range():
    expected, got, inv = _encoded(2.0, 3.0)
    assert inv.abs().max() > 2.0  # the 3x bottle lies outside the training range
    torch.testing.assert_close(got, expected)
    unclipped, got_off, _ = _encoded(0.0, 3.0)
    torch.testing.assert_close(got_off, unclipped)  # off (the default): the raw invariants
    assert (got - got_off).abs().max() > 1e-3


def test_negative_clamp_is_refused():
    with pytest.raises(InputError, match="clamp_invariants"):
        PolicyConfig(policy="equibot", clamp_invariants=-1.0)
