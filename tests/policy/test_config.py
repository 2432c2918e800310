import builtins

import pytest

from bidemosyn.errors import InputError, MissingExtraError, UnknownNameError
from bidemosyn.policy.config import PolicyConfig, TrainConfig, epochs_for, schedule_defaults


@pytest.mark.parametrize("kw,field", [({"rho": 1.5}, "rho"), ({"points": 0}, "points"),
                                      ({"arm_channels": 6}, "arm_channels"), ({"inference_steps": 200}, "inference_steps"),
                                      ({"jitter": 0.0}, "jitter")])
def test_policy_config_rejects_bad_values_naming_the_field(kw, field):
    with pytest.raises(InputError, match=field):
        PolicyConfig(**kw)


def test_unknown_policy_lists_valid_names():
    with pytest.raises(UnknownNameError, match="dp3, equibot"):
        PolicyConfig(policy="act")
    with pytest.raises(UnknownNameError, match="cpu, cuda"):
        TrainConfig(device="tpu")


def test_train_config_json_round_trip():
    cfg = TrainConfig(epochs=3, policy=PolicyConfig(policy="equibot", rho=0.2))
    assert TrainConfig.from_json(cfg.to_json()) == cfg


def test_paper_schedule_matches_appendix_c():
    d = schedule_defaults("paper", "equibot")
    assert (d["points"], d["epochs"], d["batch_size"], d["encoder_hidden"]) == (1024, 500, 64, 128)
    assert schedule_defaults("paper", "dp3")["encoder_hidden"] == 64  # DP3's own 64-128-256 PointNet
    with pytest.raises(UnknownNameError):
        schedule_defaults("slow", "dp3")


def test_missing_torch_names_the_policy_extra(monkeypatch):
    from bidemosyn.policy._torch import require_torch

    real_import = builtins.__import__

    def fake_import(name, *args, **kwargs):
        if name == "torch":
            raise ImportError("No module named 'torch'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", fake_import)
    with pytest.raises(MissingExtraError, match=r"bidemosyn\[policy\]"):
        require_torch("bidemosyn train")


def test_fast_schedule_keeps_the_sample_budget_for_smaller_datasets():
    assert epochs_for("fast", "dp3", 1000) == 150
    assert epochs_for("fast", "equibot", 345) == 435  # ceil(150000 / 345)
    assert epochs_for("fast", "dp3", 10) == 1000 and epochs_for("fast", "dp3", 5000) == 150
    assert epochs_for("paper", "dp3", 345) == 500
