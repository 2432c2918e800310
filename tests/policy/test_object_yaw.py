"""``object_yaw``: each object's own yaw (horizontal principal axis) in the ``objects`` frame.

Plugpen-like scenes (a marker and a cap lying at independent yaws): the yaw follows the
object, the predictions stay SIM(3)-equivariant, and a grasp that turns with its object is a
constant in the canonical space (what the robot-anchored frame alone cannot express)."""

import numpy as np
import pytest
import torch

from bidemosyn.errors import InputError
from bidemosyn.dataset.features import keypose_state
from bidemosyn.geometry import axis_angle_to_R, rot_z
from bidemosyn.policy.config import PolicyConfig
from bidemosyn.policy.equibot_objects import ANCHOR_OBJECT
from bidemosyn.policy.model import BimanualDiffusionPolicy
from bidemosyn.policy.objects import scene_frame
from bidemosyn.policy.synthetic import home_keypose

from .conftest import small_policy
from .test_equibot import _transform, assert_keyposes_follow, transformed

K = 5


def _bar(rng, centre, yaw, length, width, n):
    """Points (n, 3) on the upper half of a lying bar along its yaw direction."""
    u = rng.uniform(-length / 2, length / 2, n)
    th = rng.uniform(0.0, np.pi, n)
    local = np.stack([u, width / 2 * np.cos(th), width / 2 * (1 + np.sin(th))], -1)
    return local @ rot_z(yaw).T + centre


def _scene(seed, yaws=None, n=600):
    """Marker left, cap right at yaws (radians, default random in +-30 deg): points, state, centres."""
    rng = np.random.default_rng(seed)
    yaws = rng.uniform(-0.5, 0.5, 2) if yaws is None else yaws
    cm = np.array([-0.17 + rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0.0])
    cc = np.array([0.17 + rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0.0])
    pts = np.concatenate([_bar(rng, cm, yaws[0], 0.14, 0.018, n // 2), _bar(rng, cc, yaws[1], 0.05, 0.023, n // 2)])
    return pts, keypose_state(home_keypose())


def _model(seed=0):
    torch.manual_seed(seed)
    scenes = [_scene(s) for s in range(8)]
    pts = np.stack([p for p, _ in scenes]).astype(np.float32)
    st = np.stack([s for _, s in scenes]).astype(np.float32)
    acts = np.random.default_rng(seed).normal(0, 0.05, (8, K, 14)).astype(np.float32)
    model = BimanualDiffusionPolicy(small_policy("equibot", points=256, rotations="start", object_yaw=True), K)
    model.fit_normalizer(pts, st, acts)
    return model.double().eval()


def test_the_yaw_follows_each_object_and_is_invariant_to_the_scene():
    yaws = np.array([0.35, -0.2])
    pts, st = _scene(1, yaws)
    pts, st = torch.as_tensor(pts[None]), torch.as_tensor(st[None])
    fr = scene_frame(pts, st, 2)
    np.testing.assert_allclose(fr.yaw[0].numpy(), yaws, atol=np.deg2rad(2.0))
    G = torch.as_tensor(axis_angle_to_R(np.array([0.4, -1.1, 0.7])))
    p2, st2 = _transform(pts, st, G, torch.tensor([0.3, -0.2, 0.5], dtype=torch.float64), 1.7)
    torch.testing.assert_close(scene_frame(p2, st2, 2).yaw, fr.yaw)


def test_predictions_rotate_translate_and_scale_with_the_scene():
    pts, st = zip(*[_scene(s) for s in (11, 12)])
    assert_keyposes_follow(transformed(_model(), torch.as_tensor(np.stack(pts)), torch.as_tensor(np.stack(st)), K))


def _grasp_actions(centres, yaws):
    """(K, 14) world actions: each arm goes to a grasp fixed in its object's frame
    (offset and orientation turned by the object's yaw), then to a fixed world pose."""
    from bidemosyn.demo import ArmState, Keypose
    from bidemosyn.dataset.features import keypose_actions
    from bidemosyn.geometry import make_T, rot_x

    grasp = {"left": make_T(rot_x(np.pi) @ rot_z(0.3), [0.03, 0.0, 0.02]),
             "right": make_T(rot_x(np.pi) @ rot_z(-0.2), [-0.01, 0.0, 0.02])}
    kps = []
    for k in range(K):
        arms = {}
        for i, arm in enumerate(("left", "right")):
            T_obj = make_T(rot_z(yaws[i]), centres[i])
            T = T_obj @ grasp[arm] if k < 3 else make_T(rot_x(np.pi), [0.1 * (2 * i - 1), 0.0, 0.25])
            arms[arm] = ArmState(make_T(T[:3, :3], T[:3, 3] + [0.0, 0.0, 0.03 * k]), int(k >= 1))
        kps.append(Keypose(float(k), arms["left"], arms["right"]))
    return torch.as_tensor(keypose_actions(kps, start=home_keypose())[None])


def test_a_grasp_that_turns_with_its_object_is_constant_in_the_canonical_space():
    model = _model()
    model.encoder.anchor[:3] = ANCHOR_OBJECT  # grasp steps on the objects, then the start
    model.encoder.anchor[3:] = 0
    model.encoder.rot_anchor.copy_(model.encoder.anchor)
    canon = []
    for yaws in ([0.0, 0.0], [0.4, -0.3], [-0.45, 0.25]):
        pts, st = _scene(3, np.array(yaws))
        fr = scene_frame(torch.as_tensor(pts[None]), torch.as_tensor(st[None]), 2)
        acts = _grasp_actions(fr.c[0].numpy(), fr.yaw[0].numpy())
        x = model.encoder.actions_in(acts, fr)
        torch.testing.assert_close(model.encoder.actions_out(x, fr), acts)  # round trip
        canon.append(x)
    for x in canon[1:]:
        torch.testing.assert_close(x, canon[0])
    # the control: without the object's yaw the same grasps differ in the canonical space
    model.encoder.object_yaw = False
    fr = [scene_frame(torch.as_tensor(_scene(3, np.array(y))[0][None]), torch.as_tensor(_scene(3)[1][None]), 2)
          for y in ([0.0, 0.0], [0.4, -0.3])]
    x = [model.encoder.actions_in(_grasp_actions(f.c[0].numpy(), f.yaw[0].numpy()), f) for f in fr]
    assert (x[0] - x[1]).abs().max() > 0.1


def test_fit_anchors_the_grasp_orientations_on_the_yawed_bar(tmp_path):
    """Synthetic bar at +-60 deg yaw: grasp orientations follow the bar, the carry's the world."""
    from bidemosyn.policy.data import load_episodes
    from bidemosyn.policy.synthetic import write_synthetic_dp3

    eps = load_episodes(write_synthetic_dp3(tmp_path / "d", episodes=32, points=256, seed=0))
    model = BimanualDiffusionPolicy(small_policy("equibot", objects=1, rotations="start", object_yaw=True), eps.horizon)
    model.fit_normalizer(eps.points[..., :3], eps.state, eps.actions)
    assert model.encoder.anchor.T.tolist() == [[1, 1, 1, 1, 0, 0]] * 2
    assert model.encoder.rot_anchor.T.tolist() == [[1, 1, 1, 1, 0, 0]] * 2


def test_object_yaw_needs_the_start_rotations():
    with pytest.raises(InputError, match="object_yaw"):
        PolicyConfig(policy="equibot", object_yaw=True)
