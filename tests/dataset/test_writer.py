"""The writer never crashes on a bad episode, and takes episodes from worker processes."""

import json
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np
import pytest
from tests.dataset.dataset_factory import synthetic_episode

from bidemosyn.dataset import DatasetWriter, Rejection, WriterConfig, open_dataset, prepare_episode
from bidemosyn.dataset.verify import verify_dataset
from bidemosyn.errors import UnknownNameError
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from tests.dataset.dataset_factory import synthetic_rejection
from bidemosyn.errors import BiDemoSynError
from bidemosyn.errors import InputError


def test_corrupt_episode_becomes_a_write_rejection(tmp_path):
    w = DatasetWriter(tmp_path / "ds", formats=("zarr",))
    good = synthetic_episode("a", P=64)
    pc = good.point_cloud.copy()
    pc[3, 1] = np.nan
    rec_nan = w.add(replace(synthetic_episode("b"), point_cloud=pc))
    rec_ok = w.add(good)
    rec_p = w.add(synthetic_episode("c", P=32))  # unlike the dataset's 64 points
    rec_empty = w.add(replace(synthetic_episode("d"), keyposes=[]))
    report = w.finalize()
    assert rec_ok["accepted"] and not (tmp_path / "ds" / "shards" / "b.shard").exists()
    assert (rec_nan["stage"], rec_nan["reason"]) == ("write", "invalid_episode")
    assert "point_cloud" in rec_nan["detail"] and "NaN" in rec_nan["detail"]
    assert "32 points, the dataset has 64" in rec_p["detail"] and "keyposes" in rec_empty["detail"]
    assert report.accepted == 1 and report.rejected == {"write": {"invalid_episode": 3}}
    assert open_dataset(tmp_path / "ds").captures == ["a"]


def test_duck_typed_rejections_are_accepted(tmp_path):
    class PipelineRejection:  # the pipeline's own type, with the same attribute names
        capture, stage, reason, detail = "x", "perceive", "object_not_found", "mug"

    w = DatasetWriter(tmp_path / "ds", formats=("zarr",))
    rec = w.add(PipelineRejection())
    w.add(Rejection("y", "align", "no_match"))
    w.close()
    assert (rec["stage"], rec["reason"], rec["detail"]) == ("perceive", "object_not_found", "mug")
    lines = [json.loads(x) for x in (tmp_path / "ds" / "episodes.jsonl").read_text().splitlines()]
    assert [x["capture"] for x in lines] == ["x", "y"]


def test_config_names_valid_formats():
    with pytest.raises(UnknownNameError, match="hdf5, lerobot, zarr"):
        WriterConfig(("zarr", "parquet"))
    assert WriterConfig("hdf5").formats == ("hdf5",)


def _produce(i: int):
    """What a pipeline worker returns: a prepared episode (made in the worker) or a rejection."""
    return prepare_episode(synthetic_episode(f"w{i:03d}", seed=i)) if i % 5 else Rejection(f"w{i:03d}", "validate", "collision")


def test_two_worker_processes_feed_one_writer(tmp_path):
    w = DatasetWriter(tmp_path / "ds", formats=("zarr", "hdf5"), durable=False)
    with ProcessPoolExecutor(2) as pool:
        for item in pool.map(_produce, range(30), chunksize=3):
            w.add(item)
    report = w.finalize()
    assert report.captures == 30 and report.accepted == 24
    ds = open_dataset(tmp_path / "ds", "hdf5")
    assert ds.captures == [f"w{i:03d}" for i in range(30) if i % 5]
    np.testing.assert_array_equal(ds.episode(0).joints[:, 0], np.stack([k.left.joints for k in synthetic_episode('w001', seed=1).keyposes]).astype(np.float32))


def test_formats_may_be_one_string(tmp_path):
    with DatasetWriter(tmp_path / "ds", formats="hdf5") as w:
        assert w.config.formats == ("hdf5",)


def _lines(out: Path) -> list[dict]:
    return [json.loads(x) for x in (out / "episodes.jsonl").read_text().splitlines()]


def _run(out: Path, names, resume: bool):
    w = DatasetWriter(out, formats=("zarr", "hdf5"), resume=resume, meta={"task": "pouring"})
    done = w.done_captures()
    for i, n in enumerate(names):
        if n not in done:
            w.add(synthetic_rejection(n) if i % 4 == 3 else synthetic_episode(n, seed=i))
    return w.finalize()


NAMES = [f"c{i:03d}" for i in range(12)]


def test_resume_after_simulated_kill_has_no_duplicates_or_gaps(tmp_path):
    out = tmp_path / "ds"
    w = DatasetWriter(out, formats=("zarr",), meta={"task": "pouring"})
    for i, n in enumerate(NAMES[:5]):
        w.add(synthetic_episode(n, seed=i))
    w.close()  # "killed": no finalize
    # the kill left: an orphan shard (written, line not yet appended), a torn temp shard,
    # and a torn journal line
    lines = (out / "episodes.jsonl").read_bytes().splitlines(keepends=True)
    (out / "episodes.jsonl").write_bytes(b"".join(lines[:4]) + lines[4][:25])  # c004's shard is now an orphan
    (out / "shards" / ".tmp-123-c005.shard").write_bytes(b"PK\x03\x04 half a zip")
    (out / "shards" / "c099.shard").write_bytes(b"orphan from a capture never journaled")

    w2 = DatasetWriter(out, formats=("zarr",), resume=True)
    assert w2.done_captures() == set(NAMES[:5])  # c004's whole shard is adopted: its line rebuilt from its header
    assert not (out / "shards" / "c099.shard").exists() and not (out / "shards" / ".tmp-123-c005.shard").exists()
    assert (out / "quarantine" / "c099.shard").read_bytes() == b"orphan from a capture never journaled"
    assert sorted((r["capture"], r["action"]) for r in w2.recovery) == [("c004", "adopted"), ("c099", "quarantined")]
    w2.close()
    report = _run(out, NAMES, resume=True)
    caps = [r["capture"] for r in _lines(out)]
    assert sorted(caps) == NAMES and len(caps) == len(set(caps))
    assert report.captures == 12 and report.accepted == 10  # c003 was accepted before the kill
    assert verify_dataset(out).ok
    ds = open_dataset(out)
    assert list(ds.captures) == [n for n in NAMES if n not in ("c007", "c011")]


def test_accepted_line_whose_shard_vanished_or_tore_is_redone(tmp_path):
    out = tmp_path / "ds"
    _run(out, NAMES[:4], resume=False)
    (out / "shards" / "c001.shard").unlink()
    torn = out / "shards" / "c002.shard"  # e.g. a power loss with durable=False
    torn.write_bytes(torn.read_bytes()[:-100])
    blob = torn.read_bytes()
    w = DatasetWriter(out, resume=True)
    assert w.done_captures() == {"c000", "c003"} and not torn.exists()
    assert (out / "quarantine" / "c002.shard").read_bytes() == blob  # kept, never deleted
    quarantined = [json.loads(l)["capture"] for l in (out / "quarantine" / "episodes.jsonl").read_text().splitlines()]
    assert sorted(quarantined) == ["c001", "c002"]  # their lines are kept beside them
    w.close()
    _run(out, NAMES[:4], resume=True)
    assert sorted(r["capture"] for r in _lines(out)) == NAMES[:4]
    assert verify_dataset(out).ok


def test_resumed_dataset_equals_uninterrupted_one(tmp_path):
    full, part = tmp_path / "full", tmp_path / "part"
    _run(full, NAMES, resume=False)
    w = DatasetWriter(part, formats=("zarr", "hdf5"), meta={"task": "pouring"})
    for i, n in enumerate(NAMES[:7]):
        w.add(synthetic_rejection(n) if i % 4 == 3 else synthetic_episode(n, seed=i))
    w.close()
    _run(part, NAMES, resume=True)
    a, b = open_dataset(full), open_dataset(part)
    assert a.captures == b.captures
    for i in range(len(a)):
        np.testing.assert_array_equal(a.episode(i).state, b.episode(i).state)
        np.testing.assert_array_equal(a.episode(i).point_cloud, b.episode(i).point_cloud)


def test_fresh_writer_refuses_an_existing_dataset_and_a_second_writer(tmp_path):
    out = tmp_path / "ds"
    w = DatasetWriter(out)
    w.add(synthetic_episode("a"))
    with pytest.raises(InputError, match="another process"):
        DatasetWriter(out, resume=True)
    with pytest.raises(BiDemoSynError, match="already in"):
        w.add(synthetic_episode("a"))
    w.close()
    with pytest.raises(BiDemoSynError, match="closed"):
        w.add(synthetic_episode("b"))
    with pytest.raises(InputError, match="--resume"):
        DatasetWriter(out)


_KILLED_WRITER = textwrap.dedent(
    """
    import sys
    sys.path[:0] = [{src!r}, {tests!r}]
    from dataset_factory import synthetic_episode
    from bidemosyn.dataset import DatasetWriter
    w = DatasetWriter({out!r}, formats=("zarr",))
    for i in range(100000):
        w.add(synthetic_episode(f"c{{i:06d}}", seed=i % 50, P=256))
    """
)


def test_real_sigkill_then_resume(tmp_path):
    out = tmp_path / "ds"
    here = Path(__file__).parent
    code = _KILLED_WRITER.format(src=str(here.parents[1] / "src"), tests=str(here), out=str(out))
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE)
    journal = out / "episodes.jsonl"
    deadline = time.time() + 60
    while time.time() < deadline and (not journal.exists() or journal.stat().st_size < 20_000):
        assert proc.poll() is None, proc.stderr.read().decode()
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    w = DatasetWriter(out, formats=("zarr",), resume=True)
    done = w.done_captures()
    n = len(done)
    assert n > 10 and done == {f"c{i:06d}" for i in range(n)}  # a prefix: no gap
    for i in range(n, n + 5):
        w.add(synthetic_episode(f"c{i:06d}", seed=i % 50, P=256))
    report = w.finalize()
    caps = [r["capture"] for r in _lines(out)]
    assert len(caps) == len(set(caps)) == n + 5 == report.accepted
    assert sorted(p.stem for p in (out / "shards").glob("*.shard")) == sorted(caps)
    assert len(open_dataset(out)) == n + 5


def test_resume_keeps_dataset_meta_and_can_rebuild_other_formats(tmp_path):
    out = tmp_path / "ds"
    w = DatasetWriter(out, formats=("zarr",), meta={"task": "pouring", "base_poses": {"left": [0] * 7}})
    w.add(synthetic_episode("a"))
    w.finalize()
    report = DatasetWriter(out, formats=("hdf5",), resume=True).finalize()  # nothing new: rebuild only
    assert report.extra["formats"] == {"hdf5": "hdf5/data.hdf5"} and report.captures == 1
    assert json.loads((out / "dataset.json").read_text())["task"] == "pouring"
    assert open_dataset(out, "hdf5").captures == ["a"]


def test_a_refused_write_is_exit_2_naming_the_file_and_resume_repairs_it(tmp_path):
    """A file-size limit (as a full disk) makes the next shard write fail: an InputError
    naming that shard; once lifted, resume continues with nothing lost."""
    script = textwrap.dedent(f"""
        import resource, signal, sys
        sys.path.insert(0, {str(Path(__file__).parents[2])!r})
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        from bidemosyn.dataset import DatasetWriter
        from bidemosyn.errors import InputError
        from tests.dataset.dataset_factory import synthetic_episode
        w = DatasetWriter({str(tmp_path / "ds")!r}, formats=("zarr",))
        w.add(synthetic_episode("c000", 0))
        resource.setrlimit(resource.RLIMIT_FSIZE, (1000, 1000))
        try:
            w.add(synthetic_episode("c001", 1))
        except InputError as exc:
            print(exc)
    """)
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert "shards/c001.shard: cannot write" in res.stdout and "--resume" in res.stdout, res.stderr
    report = _run(tmp_path / "ds", ["c000", "c001"], resume=True)
    assert report.captures == 2 and verify_dataset(tmp_path / "ds").ok
