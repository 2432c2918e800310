import json

from typer.testing import CliRunner

from bidemosyn.cli import app
from tests.dataset.dataset_factory import NAMES


def test_dataset_info_and_build(write_dataset):
    out, _ = write_dataset(NAMES, formats=("zarr",), reject={"cap_00"})
    runner = CliRunner()
    res = runner.invoke(app, ["dataset", "info", str(out), "--json"])
    assert res.exit_code == 0, res.output
    info = json.loads(res.stdout)
    assert info["captures"] == 5 and info["accepted"] == 4 and info["formats"] == {"zarr": 4}
    assert info["shapes"]["state"] == [5, 26]
    res = runner.invoke(app, ["dataset", "build", str(out), "--formats", "hdf5", "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["formats"] == {"hdf5": "hdf5/data.hdf5"}
    assert json.loads(runner.invoke(app, ["dataset", "info", str(out), "--json"]).stdout)["formats"]["hdf5"] == 4


def test_dataset_commands_reject_bad_input_with_exit_2(tmp_path):
    runner = CliRunner()
    assert runner.invoke(app, ["dataset", "info", str(tmp_path)]).exit_code == 2
    assert runner.invoke(app, ["dataset", "build", str(tmp_path)]).exit_code == 2
    (tmp_path / "episodes.jsonl").write_text("")
    res = runner.invoke(app, ["dataset", "build", str(tmp_path), "--formats", "parquet"])
    assert res.exit_code == 2 and "valid names: hdf5, lerobot, zarr" in res.output
