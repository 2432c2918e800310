"""The per-object EquiBot encoder (frame="objects") on two-object clouds: exact SIM(3)
equivariance of the predictions, and a canonical frame that does not move when the cloud is
re-sampled (the single learnt frame of frame="sim3" does: the control)."""

import numpy as np
import pytest
import torch

from bidemosyn.dataset import fps_sample
from bidemosyn.dataset.features import keypose_state
from bidemosyn.geometry import rotation_angle
from bidemosyn.policy.model import BimanualDiffusionPolicy
from bidemosyn.policy.objects import scene_frame
from bidemosyn.policy.sampling import subsample
from bidemosyn.policy.synthetic import home_keypose

from .conftest import small_policy
from .test_equibot import _transform, assert_keyposes_follow, transformed

K = 6


def _cylinder(rng, centre, radius, height, n):
    """Visible half of an upright cylinder's side + top (a camera looks from -y), (n, 3)."""
    th = rng.uniform(-np.pi, 0.0, n)
    z = rng.uniform(0.0, height, n)
    pts = np.stack([radius * np.cos(th), radius * np.sin(th), z], -1)
    top = rng.random(n) < 0.25
    r = radius * np.sqrt(rng.random(n))
    pts[top] = np.stack([r * np.cos(th), r * np.sin(th), np.full(n, height)], -1)[top]
    return pts + centre


def _scene(seed, n=600):
    """A bottle left, a mug right: points (n, 3) and the home start state (26,)."""
    rng = np.random.default_rng(seed)
    b = _cylinder(rng, [-0.17 + rng.uniform(-0.05, 0.05), 0.03 + rng.uniform(-0.05, 0.05), 0.0], 0.035, 0.2, n // 2)
    m = _cylinder(rng, [0.19 + rng.uniform(-0.05, 0.05), 0.03 + rng.uniform(-0.05, 0.05), 0.0], 0.045, 0.09, n // 2)
    return np.concatenate([b, m]), keypose_state(home_keypose())


def _actions(rng, B):
    return torch.as_tensor(rng.normal(0, 0.05, (B, K, 14)))


def _model(frame, seed=0, **kw):
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    scenes = [_scene(s) for s in range(8)]
    pts = np.stack([p for p, _ in scenes]).astype(np.float32)
    st = np.stack([s for _, s in scenes]).astype(np.float32)
    model = BimanualDiffusionPolicy(small_policy("equibot", frame=frame, points=256, **kw), K)
    model.fit_normalizer(pts, st, _actions(rng, 8).float().numpy())
    return model.double().eval()


def test_objects_split_by_arm_and_size_follows_each_object():
    pts, st = _scene(1)
    fr = scene_frame(torch.as_tensor(pts[None]), torch.as_tensor(st[None]), 2)
    labels = fr.labels[0].numpy()
    assert (labels[:300] == 0).all() and (labels[300:] == 1).all()  # bottle = left arm's, mug = right's
    np.testing.assert_allclose(fr.c[0].numpy(), [pts[:300].mean(0), pts[300:].mean(0)], atol=1e-9)
    assert fr.s[0, 0] > fr.s[0, 1]  # the taller bottle has the larger spread


@pytest.mark.parametrize("rotations,extents", [("start", True), ("steps", False)])
def test_predictions_rotate_translate_and_scale_with_a_two_object_scene(rotations, extents):
    model = _model("objects", rotations=rotations, extents=extents)
    pts, st = zip(*[_scene(s) for s in (11, 12)])
    pts, st = torch.as_tensor(np.stack(pts)), torch.as_tensor(np.stack(st))
    tr = transformed(model, pts, st, K)
    G, t, a, fr1, fr2 = tr.G, tr.t, tr.a, tr.fr1, tr.fr2
    torch.testing.assert_close(fr2.c, a * fr1.c @ G.T + t)
    torch.testing.assert_close(fr2.s, a * fr1.s)
    torch.testing.assert_close(fr2.R, G @ fr1.R)
    assert_keyposes_follow(tr)  # the UNet's condition is invariant, the keyposes follow
    p2, st2 = _transform(pts, st, G, t, a)
    acts = _actions(np.random.default_rng(3), 2)
    a2 = acts.reshape(2, K, 2, 7).clone()
    a2[..., :3] = a * a2[..., :3] @ G.T
    a2[..., 3:6] = a2[..., 3:6] @ G.T
    l1 = model.loss(pts, st, acts, torch.Generator().manual_seed(2))
    l2 = model.loss(p2, st2, a2.reshape(acts.shape), torch.Generator().manual_seed(2))
    torch.testing.assert_close(l1, l2)


@pytest.mark.parametrize("rotations,extents", [("start", True), ("steps", False)])
def test_actions_round_trip_through_the_anchored_canonical_space(rotations, extents):
    model = _model("objects", rotations=rotations, extents=extents)
    pts, st = _scene(4)
    pts, st = torch.as_tensor(pts[None]), torch.as_tensor(st[None])
    acts = _actions(np.random.default_rng(9), 1)
    _, fr = model.encoder.encode(pts, st)
    torch.testing.assert_close(model.encoder.actions_out(model.encoder.actions_in(acts, fr), fr), acts)


def _resampled_frames(model, seeds=range(12), resamples=6):
    """Canonical rotations (S, R, 3, 3) and object centroids of the same scene re-sampled:
    a dense surface cloud farthest-point sampled to 1024 points with another start each time
    (as the pipeline's ``object_cloud``), then 256 random points for the features."""
    Rs, cs = [], []
    for s in seeds:
        dense, st = _scene(s, n=6000)
        full = torch.as_tensor(np.stack([fps_sample(dense, 1024, seed=r) for r in range(resamples)]))
        sub = subsample(full, 256, torch.Generator().manual_seed(s))
        S = torch.as_tensor(st[None]).expand(resamples, -1)
        with torch.no_grad():
            _, fr = model.encoder.encode(sub, S, full_points=full)
        Rs.append(fr.R.numpy())
        cs.append(fr.c.numpy() if fr.c.ndim == 3 else fr.c.numpy()[:, None])
    return np.stack(Rs), np.stack(cs)


def _turns_deg(Rs):
    return np.array([np.rad2deg(rotation_angle(r[i] @ r[0].T)) for r in Rs for i in range(1, len(r))])


@pytest.mark.parametrize("frame", ["objects", "sim3"])
def test_the_canonical_frame_is_stable_under_resampling(frame):
    """objects: the frame is built from gravity, the arm axis and object centroids, so
    re-sampling the cloud moves it by less than 1 deg and the centroids by < 3 mm.
    sim3 (the control): the single learnt frame turns by tens of degrees on the same clouds."""
    Rs, cs = _resampled_frames(_model(frame))
    turns = _turns_deg(Rs)
    shift = np.linalg.norm(cs - cs[:, :1], axis=-1).max()
    if frame == "objects":
        assert np.median(turns) < 1.0 and turns.max() < 1.0
        assert shift < 0.003
    else:
        assert np.median(turns) > 5.0  # what the objects frame fixes


@pytest.mark.parametrize("objects", [1, 2])
def test_fit_anchors_object_steps_on_the_object_and_the_carry_on_the_start(tmp_path, objects):
    """Synthetic bar: pre-grasp, grasp, close and lift follow the bar; the carry to the fixed
    world goal and the hold do not (the task deconstruction's object / world anchors)."""
    from bidemosyn.policy.data import load_episodes
    from bidemosyn.policy.synthetic import write_synthetic_dp3

    eps = load_episodes(write_synthetic_dp3(tmp_path / "d", episodes=32, points=256, seed=0))
    model = BimanualDiffusionPolicy(small_policy("equibot", objects=objects), eps.horizon)
    model.fit_normalizer(eps.points[..., :3], eps.state, eps.actions)
    assert model.encoder.anchor.T.tolist() == [[1, 1, 1, 1, 0, 0]] * 2
    # no data mean on the pose parts: an untrained network lands on the anchors
    mean = model.encoder.c_mean.reshape(-1, 2, 7)
    assert torch.count_nonzero(mean[..., :6]) == 0


def test_quaternion_composition_matches_integrate_actions():
    """so3.cumulative/steps: the orientation after each step equals integrate_actions'."""
    from bidemosyn.dataset.features import integrate_actions
    from bidemosyn.geometry import R_to_axis_angle
    from bidemosyn.policy.so3 import cumulative, steps

    w = torch.as_tensor(np.random.default_rng(0).normal(0, 0.6, (1, 12, 2, 3)))
    r = cumulative(w)
    torch.testing.assert_close(steps(r), w, atol=1e-9, rtol=0)  # |w| < pi here: unique
    acts = np.zeros((12, 14))
    acts[:, 3:6], acts[:, 10:13] = w[0, :, 0].numpy(), w[0, :, 1].numpy()
    start = home_keypose()
    for k, kp in enumerate(integrate_actions(start, acts)):
        D = kp.left.T_world_tcp[:3, :3] @ start.left.T_world_tcp[:3, :3].T
        np.testing.assert_allclose(R_to_axis_angle(D), r[0, k, 0].numpy(), atol=1e-8)
