import numpy as np
import torch

from bidemosyn.policy.schedule import cosine_alpha_bar, ddim_sample, ddim_timesteps


def test_cosine_schedule_is_monotone_from_clean_to_noise():
    ab = cosine_alpha_bar(100)
    assert ab.shape == (100,)
    assert np.all(np.diff(ab) < 0)
    assert ab[0] > 0.999 and ab[-1] < 1e-3
    # the cosine schedule keeps half the signal power near the middle (linear betas lose it early)
    assert 0.3 < ab[50] < 0.7


def test_ddim_timesteps_eight_distinct_descending():
    ts = ddim_timesteps(100, 8)
    assert len(ts) == 8 and ts[0] == 99 and ts[-1] == 0 and np.all(np.diff(ts) < 0)


def test_ddim_with_an_oracle_denoiser_returns_the_clean_sequence_in_8_calls():
    ab = torch.as_tensor(cosine_alpha_bar(100), dtype=torch.float64)
    x0 = torch.randn(2, 6, 14, dtype=torch.float64, generator=torch.Generator().manual_seed(0))
    calls = []

    def oracle(x, t):
        calls.append(int(t[0]))
        return x0

    out = ddim_sample(oracle, torch.randn_like(x0), ab, ddim_timesteps(100, 8), clip=None)
    assert calls == list(ddim_timesteps(100, 8))
    torch.testing.assert_close(out, x0)


def test_ddim_steps_move_toward_the_prediction():
    """With a denoiser that predicts 'x_t shrunk', each step's input gets closer to x0 = 0."""
    ab = torch.as_tensor(cosine_alpha_bar(100), dtype=torch.float64)
    seen = []

    def shrink(x, t):
        seen.append(float(x.abs().mean()))
        return 0.0 * x

    ddim_sample(shrink, torch.ones(1, 4, 14, dtype=torch.float64), ab, ddim_timesteps(100, 8))
    assert all(b < a for a, b in zip(seen, seen[1:]))
