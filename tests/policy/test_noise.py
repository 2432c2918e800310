import numpy as np
import pytest
import torch

from bidemosyn.policy.noise import (coordinated_covariance, from_arm_major, mahalanobis_loss, noise_factor,
                                    sample_noise, temporal_kernel, to_arm_major)


@pytest.mark.parametrize("rho", [0.0, 0.3, 1.0])
def test_covariance_blocks_and_positive_definite(rho):
    K, jitter = 6, 0.05
    S = temporal_kernel(K, 1.5)
    sigma = coordinated_covariance(K, rho, 1.5, jitter)
    assert sigma.shape == (2 * K, 2 * K)
    np.testing.assert_allclose(sigma, sigma.T)
    np.testing.assert_allclose(sigma[:K, :K], S + jitter * np.eye(K))
    np.testing.assert_allclose(sigma[K:, K:], S + jitter * np.eye(K))
    np.testing.assert_allclose(sigma[:K, K:], rho * S)
    assert np.linalg.eigvalsh(sigma).min() > 0.9 * jitter
    L = noise_factor(sigma)
    np.testing.assert_allclose(L @ L.T, sigma, atol=1e-12)
    assert np.allclose(L, np.tril(L))


def test_rho_zero_is_block_diagonal_and_rho_outside_range_rejected():
    sigma = coordinated_covariance(4, 0.0)
    assert np.all(sigma[:4, 4:] == 0)
    with pytest.raises(ValueError):
        coordinated_covariance(4, 1.2)


def test_temporal_smoothness_decays_with_distance():
    S = temporal_kernel(5, 1.0)
    assert S[0, 0] == 1.0 and S[0, 1] > S[0, 2] > S[0, 4] > 0


def test_arm_major_round_trip_and_layout():
    x = torch.arange(2 * 3 * 14, dtype=torch.float32).reshape(2, 3, 14)
    y = to_arm_major(x)
    assert y.shape == (2, 6, 7)
    assert torch.equal(y[:, :3], x[:, :, :7]) and torch.equal(y[:, 3:], x[:, :, 7:])
    assert torch.equal(from_arm_major(y), x)


def test_sampled_noise_has_the_covariance():
    K, rho = 4, 0.8
    sigma = coordinated_covariance(K, rho, 1.0, 0.05)
    L = torch.as_tensor(noise_factor(sigma))
    eps = sample_noise(L, (40000, K, 14), torch.Generator().manual_seed(0))
    a = to_arm_major(eps)  # (B, 2K, 7): covariance over rows for each of the 7 dims
    emp = torch.einsum("bid,bjd->ij", a, a).numpy() / (a.shape[0] * a.shape[2])
    np.testing.assert_allclose(emp, sigma, atol=0.03)
    # left step 0 and right step 0 are correlated by rho * S[0, 0] = rho
    assert abs(emp[0, K] - rho) < 0.03


def test_loss_equals_explicit_mahalanobis_form():
    K = 5
    sigma = coordinated_covariance(K, 0.6, 1.2, 0.05)
    W = np.linalg.inv(sigma)
    L = torch.as_tensor(noise_factor(sigma))
    g = torch.Generator().manual_seed(1)
    pred, target = torch.randn(3, K, 14, generator=g, dtype=torch.float64), torch.randn(3, K, 14, generator=g, dtype=torch.float64)
    r = to_arm_major(pred - target).numpy()  # (3, 2K, 7)
    explicit = np.mean([sum(r[b, :, d] @ W @ r[b, :, d] for d in range(7)) for b in range(3)]) / (2 * K * 7)
    assert float(mahalanobis_loss(pred, target, L)) == pytest.approx(explicit, rel=1e-9)
    # coordinated errors (same on both arms, smooth in time) cost less than anti-coordinated ones
    smooth = torch.ones(1, K, 14, dtype=torch.float64)
    anti = smooth.clone()
    anti[..., 7:] *= -1
    zero = torch.zeros_like(smooth)
    assert mahalanobis_loss(smooth, zero, L) < mahalanobis_loss(anti, zero, L)
