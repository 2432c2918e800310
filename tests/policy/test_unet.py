import pytest
import torch

from bidemosyn.policy.unet import BimanualUnet1D


@pytest.mark.parametrize("K", [1, 5, 6, 8])
def test_output_shape_for_any_horizon(K):
    net = BimanualUnet1D(14, obs_dim=10, arm_channels=8, fused_channels=16)
    out = net(torch.randn(3, K, 14), torch.tensor([0, 5, 99]), torch.randn(3, 10))
    assert out.shape == (3, K, 14)


def test_early_stage_keeps_arms_separate_and_deeper_stages_fuse_them():
    torch.manual_seed(0)
    net = BimanualUnet1D(14, obs_dim=10, arm_channels=8, fused_channels=16).eval()
    x, t, c = torch.randn(2, 6, 14), torch.tensor([3, 40]), torch.randn(2, 10)
    x2 = x.clone()
    x2[..., 7:] += 1.0  # change only the right arm's actions
    h = lambda v: torch.nn.functional.pad(v.transpose(1, 2), (0, 2), mode="replicate")  # noqa: E731
    with torch.no_grad():
        s1, s1b = net.enc_arm(h(x), torch.cat([c, net.step_emb(t.float())], -1)), net.enc_arm(h(x2), torch.cat([c, net.step_emb(t.float())], -1))
        left = slice(0, 8)
        torch.testing.assert_close(s1[:, left], s1b[:, left])  # per-arm stage: left untouched
        assert not torch.allclose(s1[:, 8:], s1b[:, 8:])
        out, out2 = net(x, t, c), net(x2, t, c)
    assert not torch.allclose(out[..., :7], out2[..., :7])  # fused stages: left output reacts


def test_film_conditioning_changes_the_output():
    torch.manual_seed(0)
    net = BimanualUnet1D(14, obs_dim=4, arm_channels=8, fused_channels=16).eval()
    x, t = torch.randn(1, 6, 14), torch.tensor([10])
    with torch.no_grad():
        a, b = net(x, t, torch.zeros(1, 4)), net(x, t, torch.ones(1, 4))
        c = net(x, torch.tensor([90]), torch.zeros(1, 4))
    assert not torch.allclose(a, b) and not torch.allclose(a, c)


def test_precomputed_films_give_the_same_prediction():
    torch.manual_seed(0)
    net = BimanualUnet1D(14, obs_dim=10, arm_channels=8, fused_channels=16).eval()
    x, t, c = torch.randn(2, 6, 14), torch.tensor([7, 70]), torch.randn(2, 10)
    with torch.no_grad():
        torch.testing.assert_close(net(x, None, None, films=net.films(t, c)), net(x, t, c))
