import os
import sys
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).parent))


@pytest.fixture(scope="session")
def twin_pouring(tmp_path_factory):
    """(demo dir, captures dir with 4 id scenes) of the twin's pouring task."""
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    root = tmp_path_factory.mktemp("pouring")
    task = get_task("pouring")
    write_demo(task, root / "demo")
    for spec in sample_scenes(task, load_workcell("primary"), "id", count=4, seed=3):
        scene = build_scene(task, spec.instances, spec.placement)
        write_capture_dir(scene, root / "captures" / f"pouring_id_{spec.index:04d}", spec.meta(task, "primary", 3))
    return root / "demo", root / "captures"
