"""Training really learns, checkpoints resume, and the files of a run are written."""

import json

import numpy as np
import pytest
import torch

from bidemosyn.errors import InputError
from bidemosyn.policy.checkpoint import load_checkpoint
from bidemosyn.policy.data import load_episodes
from bidemosyn.policy.evaluate import offline_errors
from bidemosyn.policy.inference import Policy
from bidemosyn.policy.train import train

from .conftest import small_policy, small_train


def test_brief_training_gets_much_closer_than_untrained(make_dataset, tmp_path):
    """Held-out episodes (another seed): ~10 cm mean keypose error untrained, a few cm after 120 steps."""
    ds = make_dataset(episodes=64, points=128, seed=0, yaw_range=0.3)
    held_out = load_episodes(make_dataset(episodes=24, points=128, seed=99, yaw_range=0.3))
    cfg = small_train("dp3", epochs=30, lr=3e-3, checkpoint_every=100,
                      policy_cfg=small_policy("dp3", points=64, arm_channels=16, fused_channels=64))
    untrained = offline_errors(_untrained(cfg, ds), held_out, cfg.policy.points)
    res = train(ds, tmp_path / "run", cfg, progress=False)
    trained = offline_errors(Policy.load(tmp_path / "run").model, held_out, cfg.policy.points)
    assert res.steps == 30 * 4
    assert untrained.position_m > 0.05, untrained  # far from the targets
    assert trained.position_m < 0.5 * untrained.position_m, (untrained, trained)
    losses = json.loads((tmp_path / "run" / "train.json").read_text())["losses"]
    assert losses[-1] < 0.5 * losses[0]


def _untrained(cfg, ds):
    from bidemosyn.policy.model import BimanualDiffusionPolicy

    eps = load_episodes(ds)
    torch.manual_seed(cfg.seed)
    m = BimanualDiffusionPolicy(cfg.policy, eps.horizon)
    m.fit_normalizer(eps.points[..., :3], eps.state, eps.actions)
    return m


def test_resume_continues_the_step_count_and_the_losses(make_dataset, tmp_path):
    ds = make_dataset(episodes=20, points=128)
    run = tmp_path / "run"
    first = train(ds, run, small_train("equibot", epochs=2), progress=False)
    ck = load_checkpoint(run)
    assert (ck["epoch"], ck["step"]) == (2, first.steps) and first.steps == 2 * 2
    resumed = train(ds, run, small_train("equibot", epochs=4), resume=True, progress=False)
    ck2 = load_checkpoint(run)
    assert resumed.steps == 8 and ck2["step"] == 8 and ck2["epoch"] == 4
    assert ck2["losses"][:2] == ck["losses"] and len(ck2["losses"]) == 4
    report = json.loads((run / "train.json").read_text())
    assert report["resumed_from_epoch"] == 2 and report["steps"] == 8
    # a resumed model differs from the one it started from (training went on)
    w1 = ck["model"]["unet.head.weight"]
    assert not torch.equal(w1, ck2["model"]["unet.head.weight"])
    assert not list(run.glob("*.tmp"))  # atomic writes leave no temp file


def test_resume_rejects_a_different_architecture_and_missing_checkpoint(make_dataset, tmp_path):
    ds = make_dataset(episodes=8, points=64)
    with pytest.raises(InputError, match="checkpoint"):
        train(ds, tmp_path / "none", small_train("dp3"), resume=True, progress=False)
    train(ds, tmp_path / "run", small_train("dp3"), progress=False)
    with pytest.raises(InputError, match="policy"):
        train(ds, tmp_path / "run", small_train("equibot", epochs=2), resume=True, progress=False)


def test_corrupt_checkpoint_is_an_input_error(tmp_path):
    (tmp_path / "checkpoint.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(InputError, match="checkpoint.pt"):
        Policy.load(tmp_path)


def test_normalizer_statistics_travel_in_the_checkpoint(make_dataset, tmp_path):
    ds = make_dataset(episodes=10, points=64)
    train(ds, tmp_path / "run", small_train("dp3"), progress=False)
    pol = Policy.load(tmp_path / "run")
    eps = load_episodes(ds)
    np.testing.assert_allclose(pol.model.encoder.a_mean.numpy(), eps.actions.mean(0), atol=1e-5)


def test_sliced_run_with_resume_reproduces_an_uninterrupted_run(make_dataset, tmp_path):
    ds = make_dataset(episodes=12, points=64)
    straight = train(ds, tmp_path / "a", small_train("dp3", epochs=3), progress=False)
    part = train(ds, tmp_path / "b", small_train("dp3", epochs=3), progress=False, stop_at=1)
    assert part.epochs == 1 and load_checkpoint(tmp_path / "b")["epoch"] == 1
    sliced = train(ds, tmp_path / "b", small_train("dp3", epochs=3), resume=True, progress=False)
    assert sliced.steps == straight.steps
    a, b = load_checkpoint(tmp_path / "a"), load_checkpoint(tmp_path / "b")
    np.testing.assert_allclose(a["losses"], b["losses"], rtol=1e-5)
    for k in a["ema"]:
        torch.testing.assert_close(a["ema"][k], b["ema"][k], rtol=1e-4, atol=1e-6)


def test_training_logs_plain_progress_lines_when_stderr_is_not_a_terminal(make_dataset, tmp_path, capsys):
    """A log file shows no live bar, so a tenth of the run at a time gets one line."""
    ds = make_dataset(episodes=8, points=64, seed=0)
    train(ds, tmp_path / "run", small_train("dp3", epochs=10), progress=True)
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("train epoch")]
    assert [ln.split()[2] for ln in lines] == [f"{e}/10" for e in range(1, 11)], lines
    assert all("samples/s" in ln and "loss" in ln for ln in lines)
