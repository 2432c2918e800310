"""``dataset verify`` and the damage checks of ``open_dataset`` / ``dataset info``."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from bidemosyn.cli import app
from bidemosyn.dataset import open_dataset
from bidemosyn.dataset.manifest import DamagedFormatError
from bidemosyn.dataset.verify import verify_dataset
from bidemosyn.errors import InputError
from tests.dataset.dataset_factory import NAMES

UNCHECKED = {".lock", "coverage.png", "rejections.png", "rejections.md"}  # figures and the lock hold no data


@pytest.fixture(scope="module")
def pristine(tmp_path_factory) -> Path:
    """A finalized 5-capture dataset (one rejected) in all three formats."""
    from bidemosyn.dataset import DatasetWriter
    from tests.dataset.dataset_factory import synthetic_episode, synthetic_rejection

    out = tmp_path_factory.mktemp("verify") / "ds"
    w = DatasetWriter(out, meta={"task": "pouring", "workcell": "primary"})
    for i, n in enumerate(NAMES):
        w.add(synthetic_rejection(n) if i == 2 else synthetic_episode(n, seed=i))
    w.finalize()
    return out


def _data_files(root: Path) -> list[str]:
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file() and p.name not in UNCHECKED)


def test_a_whole_dataset_verifies(pristine):
    res = verify_dataset(pristine)
    assert res.ok, res.problems
    assert res.formats == {"zarr": 4, "lerobot": 4, "hdf5": 4} and res.accepted == 4 and res.captures == 5
    doc = json.loads((pristine / "dataset.json").read_text())
    assert set(doc["files"]) == {"zarr", "lerobot", "hdf5"}
    recorded = {f for files in doc["files"].values() for f in files}
    shards = {f"shards/{n}.shard" for i, n in enumerate(NAMES) if i != 2}
    # every data file has a recorded sha256: the format files in dataset.json, the shards in their lines
    assert set(_data_files(pristine)) == recorded | shards | {"episodes.jsonl", "dataset.json", "report.json"}
    lines = [json.loads(l) for l in (pristine / "episodes.jsonl").read_text().splitlines()]
    assert all(len(l["sha256"]) == 64 and len(l["digest"]) == 64 for l in lines if l["accepted"])


@pytest.mark.parametrize("damage", ["delete", "truncate_half", "truncate_one_byte"])
def test_verify_detects_every_single_file_corruption(pristine, tmp_path, damage):
    """Each data file of the dataset, damaged alone on a fresh copy: verify reports it by name."""
    files = _data_files(pristine)
    assert len(files) >= 40, files  # shards, zarr chunks and metadata, parquet, json, HDF5
    missed = []
    ds = tmp_path / "ds"
    shutil.copytree(pristine, ds)
    for rel in files:
        target = ds / rel
        blob = target.read_bytes()
        if damage == "delete":
            target.unlink()
        else:
            target.write_bytes(blob[: len(blob) // 2] if damage == "truncate_half" else blob[:-1])
        try:
            res = verify_dataset(ds)
        except InputError as exc:  # no episodes.jsonl: not a dataset any more, named as such
            assert rel == "episodes.jsonl" and damage == "delete", exc
            res = None
        target.write_bytes(blob)  # whole again for the next file
        if res is None:
            continue
        named = {p.file for p in res.problems}
        if res.ok or not (rel in named or any(rel.startswith(f"{n}/") for n in named)):
            missed.append((rel, res.problems))
    assert missed == [], f"{len(missed)}/{len(files)} not detected: {missed}"


def test_verify_catches_a_changed_value_and_a_foreign_file(pristine, tmp_path):
    ds = tmp_path / "ds"
    shutil.copytree(pristine, ds)
    chunk = ds / "zarr/data.zarr/data/state/0.0"
    chunk.write_bytes(chunk.read_bytes()[:-1] + b"\x00")  # same size, one byte changed
    (ds / "lerobot/data/chunk-000/extra.parquet").write_bytes(b"PAR1")
    files = {p.file: p.problem for p in verify_dataset(ds).problems}
    assert "sha256" in files["zarr/data.zarr/data/state/0.0"]
    assert "not among" in files["lerobot/data/chunk-000/extra.parquet"]


def test_verify_cli_exit_codes_and_json(pristine, tmp_path):
    runner = CliRunner()
    res = runner.invoke(app, ["dataset", "verify", str(pristine), "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["ok"] is True
    ds = tmp_path / "ds"
    shutil.copytree(pristine, ds)
    (ds / "shards" / f"{NAMES[0]}.shard").unlink()
    (ds / "hdf5/data.hdf5").write_bytes((ds / "hdf5/data.hdf5").read_bytes()[:1000])
    res = runner.invoke(app, ["dataset", "verify", str(ds), "--json"])
    assert res.exit_code == 2
    doc = json.loads(res.stdout)  # one document on stdout
    assert doc["ok"] is False and {p["file"] for p in doc["problems"]} >= {f"shards/{NAMES[0]}.shard", "hdf5/data.hdf5"}
    assert f"shards/{NAMES[0]}.shard" in res.stderr and "hdf5/data.hdf5" in res.stderr


def test_open_dataset_and_info_refuse_a_deleted_zarr_chunk(pristine, tmp_path):
    ds = tmp_path / "ds"
    shutil.copytree(pristine, ds)
    (ds / "zarr/data.zarr/data/state/0.0").unlink()  # zarr alone would read zeros here
    with pytest.raises(DamagedFormatError, match="data/state/0.0: missing"):
        open_dataset(ds)
    with pytest.raises(DamagedFormatError):
        open_dataset(ds / "zarr" / "data.zarr")
    with open_dataset(ds, "hdf5") as h:  # the other formats are whole
        assert len(h) == 4
    res = CliRunner().invoke(app, ["dataset", "info", str(ds), "--json"])
    assert res.exit_code == 2
    doc = json.loads(res.stdout)
    assert "zarr" in doc["damaged"] and "data/state/0.0" in doc["damaged"]["zarr"] and doc["formats"]["hdf5"] == 4


@pytest.mark.parametrize("damage", ["garbage_zattrs", "truncated_hdf5", "empty_journal"])
def test_dataset_info_names_a_damaged_format(pristine, tmp_path, damage):
    ds = tmp_path / "ds"
    shutil.copytree(pristine, ds)
    fmt = {"garbage_zattrs": "zarr", "truncated_hdf5": "hdf5", "empty_journal": "lerobot"}[damage]
    if damage == "garbage_zattrs":
        (ds / "zarr/data.zarr/.zattrs").write_text("{not json")
    elif damage == "truncated_hdf5":
        h = ds / "hdf5/data.hdf5"
        h.write_bytes(h.read_bytes()[:2048])
    else:
        (ds / "episodes.jsonl").write_text("")  # the formats are full, the journal says 0 captures
    res = CliRunner().invoke(app, ["dataset", "info", str(ds)])
    assert res.exit_code == 2, res.output
    assert fmt in res.output and "dataset verify" in res.output


def test_build_recovers_an_emptied_journal_from_the_shards(pristine, tmp_path):
    ds = tmp_path / "ds"
    shutil.copytree(pristine, ds)
    (ds / "episodes.jsonl").write_text("")
    res = CliRunner().invoke(app, ["dataset", "build", str(ds), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["accepted"] == 4 and [r["action"] for r in doc["recovered"]] == ["adopted"] * 4
    with open_dataset(ds) as z, open_dataset(pristine) as ref:
        assert z.captures == ref.captures
    assert verify_dataset(ds).ok


def test_build_quarantines_a_truncated_shard_and_says_so(pristine, tmp_path):
    ds = tmp_path / "ds"
    shutil.copytree(pristine, ds)
    shard = ds / "shards" / f"{NAMES[1]}.shard"
    blob = shard.read_bytes()
    shard.write_bytes(blob[:-10])
    res = CliRunner().invoke(app, ["dataset", "build", str(ds), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["accepted"] == 3
    assert doc["recovered"] == [{"capture": NAMES[1], "file": f"shards/{NAMES[1]}.shard", "action": "quarantined",
                                 "problem": doc["recovered"][0]["problem"], "quarantine": f"quarantine/{NAMES[1]}.shard"}]
    assert (ds / "quarantine" / f"{NAMES[1]}.shard").read_bytes() == blob[:-10]  # moved, not deleted
    assert f"shards/{NAMES[1]}.shard" in res.stderr and "synthesize --resume" in res.stderr
    assert verify_dataset(ds).ok  # the rest is whole; the capture is to be redone
