"""SIM(3) equivariance of the EquiBot-style encoder and of the whole policy's predictions."""

from typing import NamedTuple

import numpy as np
import pytest
import torch

from bidemosyn.geometry import axis_angle_to_R
from bidemosyn.policy.model import BimanualDiffusionPolicy
from bidemosyn.policy.synthetic import write_synthetic_dp3
from bidemosyn.policy.data import load_episodes

from .conftest import small_policy


def _transform(points, state, G, t, a):
    """Scene transform x -> a G x + t; gravity co-rotates, so gravity in the TCP frame is unchanged."""
    p2 = a * points @ G.T + t
    st = state.reshape(-1, 2, 13).clone()
    st[..., :3] = a * st[..., :3] @ G.T + t
    st[..., 3:6] = st[..., 3:6] @ G.T
    st[..., 6:9] = st[..., 6:9] @ G.T
    return p2, st.reshape(-1, 26)


class Transformed(NamedTuple):
    """A model's encodings and samples for a scene batch and for the same batch moved by
    x -> a G x + t (``_transform``)."""

    G: torch.Tensor
    t: torch.Tensor
    a: float
    e1: torch.Tensor
    fr1: object
    e2: torch.Tensor
    fr2: object
    y1: torch.Tensor  # (B, K, 2, 7)
    y2: torch.Tensor


def transformed(model, pts, st, horizon: int) -> Transformed:
    """Encode and sample (seeded) ``pts``/``st`` and their transformed copy."""
    G = torch.as_tensor(axis_angle_to_R(np.array([0.4, -1.1, 0.7])))
    t, a = torch.tensor([0.3, -0.2, 0.5], dtype=torch.float64), 1.7
    p2, st2 = _transform(pts, st, G, t, a)
    B = len(pts)
    with torch.no_grad():
        e1, fr1 = model.encoder.encode(pts, st)
        e2, fr2 = model.encoder.encode(p2, st2)
        y1 = model.sample(pts, st, torch.Generator().manual_seed(5)).reshape(B, horizon, 2, 7)
        y2 = model.sample(p2, st2, torch.Generator().manual_seed(5)).reshape(B, horizon, 2, 7)
    return Transformed(G, t, a, e1, fr1, e2, fr2, y1, y2)


def assert_keyposes_follow(tr: Transformed) -> None:
    """The condition is invariant; positions move with a G x + t's linear part (the keyposes
    are relative), rotation vectors turn with G, grippers stay."""
    torch.testing.assert_close(tr.e2, tr.e1)
    torch.testing.assert_close(tr.y2[..., :3], tr.a * tr.y1[..., :3] @ tr.G.T)
    torch.testing.assert_close(tr.y2[..., 3:6], tr.y1[..., 3:6] @ tr.G.T)
    torch.testing.assert_close(tr.y2[..., 6], tr.y1[..., 6])


ROTATIONS = {"sim3": np.array([0.4, -1.1, 0.7]), "gravity": np.array([0.0, 0.0, 1.3]), "translation": np.zeros(3)}


def _setup(tmp_path, frame="sim3"):
    torch.manual_seed(0)
    eps = load_episodes(write_synthetic_dp3(tmp_path / "d", episodes=4, points=200, seed=3))
    model = BimanualDiffusionPolicy(small_policy("equibot", frame=frame), eps.horizon)
    model.fit_normalizer(eps.points[..., :3], eps.state, eps.actions)
    model = model.double().eval()
    pts = torch.as_tensor(eps.points[:2, :, :3], dtype=torch.float64)
    st = torch.as_tensor(eps.state[:2], dtype=torch.float64)
    G = torch.as_tensor(axis_angle_to_R(ROTATIONS[frame]))
    return model, pts, st, G, torch.tensor([0.3, -0.2, 0.5], dtype=torch.float64), 1.7


def test_encoder_features_frame_and_embedding_transform_correctly(tmp_path):
    model, pts, st, G, t, a = _setup(tmp_path)
    enc = model.encoder
    with torch.no_grad():
        Z, fr = enc.vector_features(pts)
        p2, st2 = _transform(pts, st, G, t, a)
        Z2, fr2 = enc.vector_features(p2)
        e1, _ = enc.encode(pts, st)
        e2, _ = enc.encode(p2, st2)
    torch.testing.assert_close(Z2, Z @ G.T)  # rotation-equivariant, translation/scale-invariant
    torch.testing.assert_close(fr2.R, G @ fr.R)
    torch.testing.assert_close(fr2.c, a * fr.c @ G.T + t)
    torch.testing.assert_close(fr2.s, a * fr.s)
    torch.testing.assert_close(e2, e1)  # the UNet's condition is invariant
    assert not torch.allclose(Z2, Z)  # the test is not vacuous


@pytest.mark.parametrize("frame", sorted(ROTATIONS))
def test_predicted_actions_rotate_translate_and_scale_with_the_cloud(tmp_path, frame):
    """sim3: any rotation; gravity: rotations about world z; translation: none (G = I)."""
    model, pts, st, G, t, a = _setup(tmp_path, frame)
    p2, st2 = _transform(pts, st, G, t, a)
    with torch.no_grad():
        y1 = model.sample(pts, st, torch.Generator().manual_seed(5)).reshape(2, -1, 2, 7)
        y2 = model.sample(p2, st2, torch.Generator().manual_seed(5)).reshape(2, -1, 2, 7)
    torch.testing.assert_close(y2[..., :3], a * y1[..., :3] @ G.T)  # position offsets: a G dp
    torch.testing.assert_close(y2[..., 3:6], y1[..., 3:6] @ G.T)  # axis-angle steps: G w
    torch.testing.assert_close(y2[..., 6], y1[..., 6])  # gripper command: invariant
    # and the loss is invariant too (same noise, same t)
    acts = torch.randn(2, y1.shape[1], 14, dtype=torch.float64)
    a2 = acts.reshape(2, -1, 2, 7).clone()
    a2[..., :3] = a * a2[..., :3] @ G.T
    a2[..., 3:6] = a2[..., 3:6] @ G.T
    l1 = model.loss(pts, st, acts, torch.Generator().manual_seed(2))
    l2 = model.loss(p2, st2, a2.reshape(acts.shape), torch.Generator().manual_seed(2))
    torch.testing.assert_close(l1, l2)


def test_dp3_is_not_equivariant(tmp_path):
    """Control: the world-frame DP3 encoder gives a different condition after the transform."""
    eps = load_episodes(write_synthetic_dp3(tmp_path / "d", episodes=4, points=200, seed=3))
    model = BimanualDiffusionPolicy(small_policy("dp3"), eps.horizon).double().eval()
    pts = torch.as_tensor(eps.points[:2, :, :3], dtype=torch.float64)
    st = torch.as_tensor(eps.state[:2], dtype=torch.float64)
    G = torch.as_tensor(axis_angle_to_R(np.array([0.0, 0.0, 1.0])))
    p2, st2 = _transform(pts, st, G, torch.zeros(3, dtype=torch.float64), 1.0)
    with torch.no_grad():
        assert not torch.allclose(model.encoder.encode(pts, st)[0], model.encoder.encode(p2, st2)[0], atol=1e-4)


@pytest.mark.parametrize("frame", ["gravity", "translation"])
def test_restricted_frames_are_not_equivariant_to_tilts(tmp_path, frame):
    """Control: a rotation outside a frame's symmetry group changes the invariant embedding."""
    model, pts, st, _, t, a = _setup(tmp_path, frame)
    G = torch.as_tensor(axis_angle_to_R(np.array([0.9, 0.0, 0.0])))
    p2, st2 = _transform(pts, st, G, t, a)
    with torch.no_grad():
        assert not torch.allclose(model.encoder.encode(pts, st)[0], model.encoder.encode(p2, st2)[0], atol=1e-4)


def test_checkpoints_of_the_first_buffer_layout_still_load(tmp_path):
    model, pts, st, *_ = _setup(tmp_path)
    sd = model.state_dict()
    K = model.horizon
    std = sd.pop("encoder.c_std").reshape(K, 2, 7)
    mean = sd.pop("encoder.c_mean").reshape(K, 2, 7)
    sd["encoder.v_scale"] = torch.stack([std[..., 0], std[..., 3]], dim=-1)
    sd["encoder.g_mean"], sd["encoder.g_std"] = mean[..., 6], std[..., 6]
    other = BimanualDiffusionPolicy(model.cfg, K).double()
    other.load_state_dict(sd)
    with torch.no_grad():
        a = model.sample(pts, st, torch.Generator().manual_seed(1))
        b = other.eval().sample(pts, st, torch.Generator().manual_seed(1))
    torch.testing.assert_close(a, b)
