import json

import pytest
from typer.testing import CliRunner

from bidemosyn.cli import app

torch = pytest.importorskip("torch")


def test_train_one_epoch_writes_checkpoint_plot_and_report(make_dataset, tmp_path):
    ds = make_dataset(episodes=6, points=64)
    out = tmp_path / "run"
    r = CliRunner().invoke(app, ["train", "--dataset", str(ds), "--policy", "dp3", "--out", str(out), "--epochs", "1",
                                 "--points", "32", "--batch-size", "4", "--lr", "0.002", "--encoder-layers", "2", "--json"])
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    assert summary["epochs_done"] == 1 and summary["steps"] == 2
    assert (out / "loss.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = json.loads((out / "train.json").read_text())
    assert report["config"]["policy"]["points"] == 32 and report["samples_per_s"] > 0
    assert report["config"]["lr"] == 0.002 and report["config"]["policy"]["encoder_layers"] == 2
    assert report["config"]["epochs"] == 1 and report["config"]["batch_size"] == 4
    assert len(report["losses"]) == 1 and (out / "checkpoint.pt").is_file()
    # --resume continues from the checkpoint's config
    r2 = CliRunner().invoke(app, ["train", "--dataset", str(ds), "--out", str(out), "--epochs", "2", "--resume", "--json"])
    assert r2.exit_code == 0, r2.output
    assert json.loads(r2.stdout.strip().splitlines()[-1])["steps"] == 4


def test_bad_arguments_exit_2_with_one_line(make_dataset, tmp_path):
    ds = make_dataset(episodes=2, points=32)
    r = CliRunner().invoke(app, ["train", "--dataset", str(ds), "--policy", "act", "--out", str(tmp_path / "r")])
    assert r.exit_code == 2 and "dp3, equibot" in r.output
    r = CliRunner().invoke(app, ["train", "--dataset", str(tmp_path / "missing"), "--out", str(tmp_path / "r")])
    assert r.exit_code == 2 and "data.zarr" in r.output
    r = CliRunner().invoke(app, ["train", "--dataset", str(ds), "--out", str(tmp_path / "r"), "--rho", "2"])
    assert r.exit_code == 2 and "rho" in r.output
    r = CliRunner().invoke(app, ["train", "--dataset", str(ds), "--out", str(tmp_path / "r"), "--frame", "so2"])
    assert r.exit_code == 2 and "gravity, objects, sim3, translation" in r.output
    r = CliRunner().invoke(app, ["train", "--dataset", str(ds), "--out", str(tmp_path / "r"), "--epochs", "0"])
    assert r.exit_code == 2 and "epochs" in r.output  # 0 is refused, not read as "the schedule's"
    r = CliRunner().invoke(app, ["train", "--dataset", str(ds), "--out", str(tmp_path / "r"), "--lr", "fast"])
    assert r.exit_code == 2
