"""The LeRobot export loads with the reference reader, lerobot 0.4.4, in its own venv.

Set it up as docs/datasets.md says (``/work/venv-lerobot`` by default, or set
``BIDEMOSYN_LEROBOT_PYTHON``). Run with ``pytest -m lerobot``.
"""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tests.dataset.dataset_factory import NAMES, expected

LEROBOT_PYTHON = Path(os.environ.get("BIDEMOSYN_LEROBOT_PYTHON", "/work/venv-lerobot/bin/python"))

_LOAD = """
import json, sys
from lerobot.datasets.lerobot_dataset import LeRobotDataset
ds = LeRobotDataset("local/bidemosyn", root=sys.argv[1], delta_timestamps={"action": [0.0, 0.1, 0.2]})
last = ds[len(ds) - 1]
items = [ds[i] for i in range(len(ds))]
print(json.dumps({
    "episodes": ds.num_episodes, "frames": ds.num_frames, "fps": ds.fps, "task": items[0]["task"],
    "state": [it["observation.state"].tolist() for it in items],
    "cloud_shape": list(items[0]["observation.pointcloud"].shape),
    "cloud": items[6]["observation.pointcloud"].tolist(),
    "episode_index": [int(it["episode_index"]) for it in items],
    "last_action_is_pad": last["action_is_pad"].tolist(),
    "stats_mean": ds.meta.stats["observation.state"]["mean"].tolist(),
}))
"""


@pytest.mark.lerobot
def test_lerobot_044_loads_the_export(write_dataset):
    if not LEROBOT_PYTHON.exists():
        pytest.skip(f"lerobot reference venv not found at {LEROBOT_PYTHON}")
    out, _ = write_dataset(NAMES, formats=("lerobot",), reject={"cap_02"})
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HOME": str(out / "hf-home")}
    res = subprocess.run(
        [str(LEROBOT_PYTHON), "-c", _LOAD, str(out / "lerobot")], capture_output=True, text=True, env=env, timeout=240
    )
    assert res.returncode == 0, res.stderr[-3000:]
    got = json.loads(res.stdout.strip().splitlines()[-1])
    accepted = [n for n in NAMES if n != "cap_02"]
    assert got["episodes"] == 4 and got["frames"] == 20 and got["fps"] == 10 and got["task"] == "pouring"
    want_state = np.concatenate([expected(n).state for n in accepted])
    np.testing.assert_allclose(got["state"], want_state, atol=1e-6)
    assert got["cloud_shape"] == [64, 6]
    np.testing.assert_allclose(got["cloud"], expected(accepted[1]).point_cloud, atol=1e-6)  # row 6 = episode 1
    assert got["episode_index"] == [e for e in range(4) for _ in range(5)]
    assert got["last_action_is_pad"] == [False, True, True]  # the horizon stops at the episode end
    np.testing.assert_allclose(got["stats_mean"], want_state.mean(0), atol=1e-5)
