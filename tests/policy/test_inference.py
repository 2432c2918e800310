import numpy as np
import pytest

from bidemosyn.errors import InputError
from bidemosyn.dataset.features import integrate_actions, keypose_state
from bidemosyn.policy.data import load_episodes
from bidemosyn.policy.inference import Policy, keypose_from_state
from bidemosyn.policy.train import train

from .conftest import small_train


@pytest.fixture
def trained(make_dataset, tmp_path):
    ds = make_dataset(episodes=8, points=96)
    train(ds, tmp_path / "run", small_train("equibot"), progress=False)
    return Policy.load(tmp_path / "run"), load_episodes(ds)


def test_predict_shape_and_seed_determinism(trained):
    pol, eps = trained
    a = pol.predict(eps.points[0], eps.state[0], seed=3)
    assert a.shape == (eps.horizon, 14) and np.all(np.isfinite(a))
    np.testing.assert_array_equal(a, pol.predict(eps.points[0], eps.state[0], seed=3))
    assert not np.allclose(a, pol.predict(eps.points[0], eps.state[0], seed=4))
    assert pol.predict(eps.points[0][:, :3], eps.state[0]).shape == (eps.horizon, 14)  # xyz only is fine
    assert pol.predict(eps.points[0][:10], eps.state[0]).shape == (eps.horizon, 14)  # fewer points than trained


def test_predict_keyposes_integrates_the_predicted_actions(trained):
    pol, eps = trained
    start = keypose_from_state(eps.state[0].astype(float))
    kps = pol.predict_keyposes(eps.points[0], start, seed=1)
    ref = integrate_actions(start, pol.predict(eps.points[0], keypose_state(start), seed=1))
    assert len(kps) == eps.horizon
    for a, b in zip(kps, ref):
        np.testing.assert_allclose(a.left.T_world_tcp, b.left.T_world_tcp)
        np.testing.assert_allclose(a.right.T_world_tcp, b.right.T_world_tcp)


def test_keypose_from_state_inverts_keypose_state(trained):
    _, eps = trained
    kp = keypose_from_state(eps.state[0].astype(float))
    np.testing.assert_allclose(keypose_state(kp), eps.state[0], atol=1e-5)


def test_bad_inputs_name_the_field(trained):
    pol, eps = trained
    with pytest.raises(InputError, match="point_cloud"):
        pol.predict(np.zeros((5, 4)), eps.state[0])
    with pytest.raises(InputError, match="state"):
        pol.predict(eps.points[0], np.zeros(13))
