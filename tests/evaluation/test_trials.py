"""`twin eval`: the executed keyposes are the network's, so an untrained policy fails."""

from __future__ import annotations


import pytest

torch = pytest.importorskip("torch")


@pytest.fixture(scope="module")
def untrained_dataset(twin_pouring, tmp_path_factory):
    from bidemosyn.synthesize import synthesize

    demo, captures = twin_pouring
    root = tmp_path_factory.mktemp("untrained")
    synthesize([demo], captures, root / "ds", formats=("zarr",), progress=False)
    return root / "ds"


VARIANTS = {"dp3": dict(policy="dp3"), "equibot": dict(policy="equibot"),
            "equibot-yaw": dict(policy="equibot", rotations="start", object_yaw=True)}


@pytest.fixture(scope="module", params=list(VARIANTS))
def untrained_run(request, untrained_dataset):
    """A policy trained for one step at a negligible learning rate on a tiny dataset (its
    normaliser is fitted: for EquiBot that includes the per-step object/start anchors and,
    with ``object_yaw``, the objects' own frames)."""
    from bidemosyn.policy.config import PolicyConfig, TrainConfig
    from bidemosyn.policy.train import train

    pol = PolicyConfig(**VARIANTS[request.param], points=128, encoder_hidden=16, obs_dim=32, state_embed=32,
                       arm_channels=16, fused_channels=32)
    run = untrained_dataset.parent / f"run_{request.param}"
    train(untrained_dataset, run, TrainConfig(epochs=1, batch_size=4, lr=1e-9, warmup_steps=0, policy=pol),
          progress=False)
    return run


def test_untrained_policy_scores_zero(untrained_run):
    from bidemosyn.evaluation import policy_predictor, run_trials, summary

    outcomes = run_trials("pouring", policy_predictor(untrained_run), trials=3, split="id", seed=11)
    doc = summary("pouring", "id", outcomes)
    assert doc["trials"] == 3 and doc["succeeded"] == 0 and doc["rate"] == 0.0
    assert all(o["failure"] in ("perception", "orientation", "alignment", "initial-grasp", "propagation") for o in doc["outcomes"])
    assert list(doc) == ["task", "split", "trials", "succeeded", "rate", "outcomes"]
    assert list(doc["outcomes"][0]) == ["trial", "success", "failure"]


def test_training_free_baseline_succeeds(twin_pouring):
    from bidemosyn.evaluation import align_baseline, run_trials

    outcomes = run_trials("pouring", align_baseline(twin_pouring[0]), trials=2, split="id", seed=12)
    assert sum(o.success for o in outcomes) >= 1, outcomes


