"""``bidemosyn train`` with one bad option: every numeric flag out of its range, names that
are not valid, missing or wrong paths, and ``--resume`` with a flag that conflicts with the
run being resumed. Each exits 2 with one line naming the option."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.bad_input.environment import unwritable
from tests.bad_input.inject import Case, assert_clear_error, invoke

pytest.importorskip("torch")

BASE = ["--epochs", "1", "--points", "32", "--batch-size", "4", "--encoder-layers", "2"]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """(dataset, run dir) of a one-epoch run on a small synthetic DP3 dataset."""
    from bidemosyn.policy.synthetic import write_synthetic_dp3

    root = tmp_path_factory.mktemp("train")
    write_synthetic_dp3(root / "ds", episodes=6, keyposes=6, points=64, seed=0)
    write_synthetic_dp3(root / "other", episodes=6, keyposes=6, points=64, seed=1)
    res = invoke(["train", "--dataset", root / "ds", "--out", root / "run", "--policy", "dp3", *BASE])
    assert res.exit_code == 0, res.output
    return root / "ds", root / "run"


NEW_RUN = [
    Case("--batch-size 0", lambda r: ["--batch-size", "0"], ("--batch-size", "> 0")),
    Case("--batch-size -3", lambda r: ["--batch-size", "-3"], ("--batch-size",)),
    Case("--batch-size 10000000", lambda r: ["--batch-size", "10000000"], ("--batch-size", "65536")),
    Case("--epochs 0", lambda r: ["--epochs", "0"], ("--epochs",)),
    Case("--lr nan", lambda r: ["--lr", "nan"], ("--lr", "finite")),
    Case("--lr inf", lambda r: ["--lr", "inf"], ("--lr", "finite")),
    Case("--points 100000000", lambda r: ["--points", "100000000"], ("--points", "65536")),
    Case("--points 0", lambda r: ["--points", "0"], ("--points",)),
    Case("--threads -1", lambda r: ["--threads", "-1"], ("--threads",)),
    Case("--stop-at 0", lambda r: ["--stop-at", "0"], ("--stop-at",)),
    Case("--ema-decay 1.5", lambda r: ["--ema-decay", "1.5"], ("--ema-decay",)),
    Case("--rho 2", lambda r: ["--rho", "2"], ("--rho", "[0, 1]")),
    Case("--inference-steps above --diffusion-steps", lambda r: ["--inference-steps", "500"],
         ("--inference-steps", "diffusion_steps")),
    Case("--diffusion-steps 10000000", lambda r: ["--diffusion-steps", "10000000"], ("--diffusion-steps", "10000")),
    Case("--policy act", lambda r: ["--policy", "act"], ("--policy", "dp3, equibot")),
    Case("--device tpu", lambda r: ["--device", "tpu"], ("--device", "cpu, cuda")),
    Case("--schedule slow", lambda r: ["--schedule", "slow"], ("--schedule", "fast, paper")),
    Case("--grad-clip -1", lambda r: ["--grad-clip", "-1"], ("--grad-clip",)),
]


@pytest.mark.parametrize("case", NEW_RUN, ids=lambda c: c.kind)
def test_bad_numbers_and_names_exit_2_naming_the_option(trained, tmp_path, case):
    ds, _ = trained
    res = invoke(["train", "--dataset", ds, "--out", tmp_path / "run", *BASE, *case.inject(tmp_path)])
    assert_clear_error(res, case.names)
    assert not (tmp_path / "run" / "checkpoint.pt").exists()


RESUME = [
    Case("--batch-size of another run", lambda ds: ["--batch-size", "8"], ("--batch-size", "8", "4")),
    Case("--policy of another run", lambda ds: ["--policy", "equibot"], ("--policy", "equibot", "dp3")),
    Case("--points of another run", lambda ds: ["--points", "16"], ("--points", "32")),
    Case("--lr of another run", lambda ds: ["--lr", "0.1"], ("--lr",)),
    Case("--schedule on resume", lambda ds: ["--schedule", "paper"], ("--schedule",)),
    Case("--dataset of another run", lambda ds: ["--dataset", ds.parent / "other"], ("--dataset", "other")),
]


@pytest.mark.parametrize("case", RESUME, ids=lambda c: c.kind)
def test_resume_refuses_a_flag_that_conflicts_with_the_run(trained, tmp_path, case):
    import shutil

    ds, run = trained
    run = Path(shutil.copytree(run, tmp_path / "run"))
    before = (run / "checkpoint.pt").stat().st_mtime_ns
    args = case.inject(ds)
    dataset = [] if args[0] == "--dataset" else ["--dataset", ds]
    res = invoke(["train", *dataset, "--out", run, "--resume", "--epochs", "2", *args])
    assert_clear_error(res, case.names)
    assert (run / "checkpoint.pt").stat().st_mtime_ns == before


def test_resume_accepts_the_run_s_own_values(trained, tmp_path):
    """A flag equal to the run's value is no conflict (the refusal is not a blanket one)."""
    import shutil

    ds, run = trained
    shutil.copytree(run, tmp_path / "run")
    res = invoke(["train", "--dataset", ds, "--out", tmp_path / "run", "--resume", "--epochs", "2",
                  "--batch-size", "4", "--points", "32", "--json"])
    assert res.exit_code == 0, res.output


def test_bad_paths_exit_2_naming_the_path(trained, tmp_path):
    ds, _ = trained
    (tmp_path / "file").write_text("not a folder")
    for args, names in (
        (["--dataset", tmp_path / "missing", "--out", tmp_path / "r1"], ("missing", "data.zarr")),
        (["--dataset", ds, "--out", tmp_path / "file"], ("file", "--out")),
        (["--dataset", ds, "--out", tmp_path / "empty", "--resume"], ("checkpoint",)),
        (["--dataset", ds, "--out", unwritable(tmp_path) / "run"], ("run", "permission")),
    ):
        assert_clear_error(invoke(["train", *args, *BASE]), names)
