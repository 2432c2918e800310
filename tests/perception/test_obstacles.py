"""The objects on the table that no prompt names: found beside the task objects (not in
their place), bounded by boxes that hold them, none on a clean table; and look-alike
distractors are not taken for the task objects."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bidemosyn.capture import load_capture
from bidemosyn.errors import ConfigError
from bidemosyn.geometry import T_inv, pose7_to_T, transform_points
from bidemosyn.perception import ObjectSpec
from bidemosyn.perception.obstacles import ObstacleConfig
from bidemosyn.perception.perceive import perceive_scene
from bidemosyn.twin.distractors import Distractor
from bidemosyn.twin.groundtruth import write_capture_dir
from bidemosyn.twin.objects import get_instance
from bidemosyn.twin.sampler import sample_scenes
from bidemosyn.twin.scene import ObjectPlacement, build_scene
from bidemosyn.twin.tasks import get_task
from bidemosyn.workcell import load_workcell

pytest.importorskip("mujoco")

HIDDEN = 0.006  # m: how far an object may reach beyond its obstacle box on the sides the camera does not see


def _specs(task):
    return [ObjectSpec(o.name, o.prompt, o.category, o.arm.value, o.symmetry, o.rests) for o in task.objects]


def _body_points(scene, body: str) -> np.ndarray:
    """(N, 3) world points on the outline of a body's geoms: box corners, cylinder rims."""
    import mujoco

    m, d = scene.model, scene.data
    out = []
    for g in np.flatnonzero(m.geom_bodyid == m.body(body).id):
        size = m.geom_size[g]
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            local = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * size
        else:  # a cylinder: its two rims
            a = np.linspace(0, 2 * np.pi, 24, endpoint=False)
            local = np.concatenate([np.stack([size[0] * np.cos(a), size[0] * np.sin(a), np.full(24, z)], 1)
                                    for z in (-size[1], size[1])])
        out.append(local @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g])
    return np.concatenate(out)


@pytest.mark.parametrize("task_name", ["pouring", "plugpen"])
def test_each_distractor_is_one_obstacle_whose_box_holds_it(tmp_path, task_name):
    task, wc = get_task(task_name), load_workcell("primary")
    spec = sample_scenes(task, wc, "id", count=1, seed=6, distractors=3)[0]
    scene = build_scene(task, spec.instances, spec.placement, distractors=spec.distractors)
    cap = write_capture_dir(scene, tmp_path / "cap", spec.meta(task, "primary", 6))
    gt = json.loads((cap / "gt.json").read_text())
    seen = perceive_scene(load_capture(cap), _specs(task), "classic", workcell=wc)
    for name, est in seen.objects.items():  # the task objects, not the clutter
        assert np.linalg.norm(est.T_world_obj[:2, 3] - np.array(gt["objects"][name]["pose"][:2])) < 0.02
    assert len(seen.obstacles) == 3
    for name, d in gt["distractors"].items():
        T_world_d = pose7_to_T(np.array(d["pose"]))
        hits = [o for o in seen.obstacles if np.linalg.norm(o.T_world_obj[:2, 3] - T_world_d[:2, 3]) < 0.03]
        assert len(hits) == 1, name
        o = hits[0]
        # the true geometry: inside its box, and inside the union of its slices, up to 6 mm
        # (the sides the camera does not see: a crumpled ball's lower far side)
        true = _body_points(scene, name)
        p = transform_points(T_inv(o.T_world_obj), true)
        assert np.all(np.abs(p) <= o.size / 2 + HIDDEN), (name, np.abs(p).max(axis=0), o.size / 2)
        inside = np.zeros(len(true), bool)
        for part in o.parts:
            inside |= np.all(np.abs(transform_points(T_inv(part.T_world_obj), true)) <= part.size / 2 + HIDDEN, axis=1)
        assert inside.all(), (name, true[~inside])
        assert sum(np.prod(b.size) for b in o.parts) <= np.prod(o.size) * 1.3  # slices hug it, the box holds them
        assert o.T_world_obj[2, 3] - o.size[2] / 2 == pytest.approx(wc.table_height, abs=0.003)  # down to the table
        # its top is the sampled top (no margin over it: the room an arm passes over)
        top = o.T_world_obj[2, 3] + o.size[2] / 2
        assert top <= d["pose"][2] + d["size"][2] / 2 + 0.002, (name, top)


def test_a_clean_table_has_no_obstacles(tmp_path):
    task, wc = get_task("pouring"), load_workcell("primary")
    spec = sample_scenes(task, wc, "id", count=1, seed=6)[0]
    scene = build_scene(task, spec.instances, spec.placement)
    cap = write_capture_dir(scene, tmp_path / "cap", spec.meta(task, "primary", 6))
    seen = perceive_scene(load_capture(cap), _specs(task), "classic", workcell=wc)
    assert seen.obstacles == [] and set(seen.objects) == {"bottle", "mug"}


def test_a_look_alike_lying_beside_the_marker_is_not_taken_for_it(tmp_path):
    """A screwdriver lies like a marker and a paper ball fits a cap's size range: the demo's
    sizes and a lying object's length pick the task objects."""
    from bidemosyn.synthesize.seed import load_seed
    from bidemosyn.twin.demo_writer import write_demo

    task, wc = get_task("plugpen"), load_workcell("primary")
    write_demo(task, tmp_path / "demo")
    seed = load_seed(tmp_path / "demo", workcell=wc)
    base = build_scene(task)
    m, c = (base.object_pose(n)[:3, 3] for n in ("marker", "cap"))
    clutter = (Distractor("distractor_0", get_instance("screwdriver"), ObjectPlacement(float(m[0]), float(m[1] - 0.08))),
               Distractor("distractor_1", get_instance("paper_ball_small"),
                          ObjectPlacement(float(c[0]), float(c[1] - 0.07))))
    scene = build_scene(task, distractors=clutter)
    cap = write_capture_dir(scene, tmp_path / "cap", {"task": "plugpen"})
    seen = perceive_scene(load_capture(cap), seed.object_specs, "classic", seed.estimates, workcell=wc)
    for name in ("marker", "cap"):
        assert np.linalg.norm(seen.objects[name].points.mean(axis=0)[:2] - scene.object_pose(name)[:2, 3]) < 0.02
    assert len(seen.obstacles) == 2


def test_obstacle_settings_are_checked_with_their_names():
    with pytest.raises(ConfigError, match="claimed_reach"):
        ObstacleConfig(claimed_reach=0.0)
    with pytest.raises(ConfigError, match="margin"):
        ObstacleConfig(margin=-0.001)
    with pytest.raises(ConfigError, match="top_margin"):
        ObstacleConfig(top_margin=-0.001)


def test_the_workspace_half_costs_only_where_both_arms_have_an_object():
    """An object alone (unscrew's bottle, acted on by the left arm) may lie anywhere; of two
    objects, the left arm's belongs in the left half. Demo sizes rank look-alikes."""
    from bidemosyn.perception.segment.classic import ClassicSegmenter, Cluster

    seg = ClassicSegmenter()
    right = Cluster(np.arange(3), np.array([0.2, 0.0]), np.array([0.06, 0.06, 0.2]), np.zeros(3))
    can = Cluster(np.arange(3), np.array([-0.1, 0.0]), np.array([0.066, 0.066, 0.115]), np.zeros(3))
    bottle = ObjectSpec("bottle", "bottle", "bottle", arm="left")
    _, zone, _ = seg._costs([bottle], [right, can])
    assert not zone.any()
    _, zone, _ = seg._costs([bottle, ObjectSpec("mug", "mug", "mug", arm="right")], [right, can])
    assert zone[0, 0] > 0 and zone[0, 1] == 0
    sized = ObjectSpec("bottle", "bottle", "bottle", arm="left", size=(0.06, 0.06, 0.2))
    pairs, _, _ = seg._assign([sized], [can, right])
    assert pairs == {0: 1}  # both fit a bottle's prior: the one the size of the demo's bottle
    assert seg._assign([bottle], [can, right])[0] == {0: 0}  # without sizes: the first


def test_a_mugs_handle_missed_by_its_mask_is_no_obstacle(tmp_path):
    """Under d435 noise a mug's handle can fall out of the mug's mask; its points lie inside
    the mug's estimated box, so they are the mug's, not an object of their own (quickstart
    scene 56 of seed 0: a 31 x 43 x 82 mm obstacle beside the mug)."""
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.sensors import make_sensor

    task, wc = get_task("pouring"), load_workcell("primary")
    write_demo(task, tmp_path / "demo", sensor=make_sensor("d435"))
    seed = build_synthesizer([tmp_path / "demo"], SynthesisConfig()).seeds[0]
    spec = sample_scenes(task, wc, "id", count=200, seed=0)[56]
    scene = build_scene(task, spec.instances, spec.placement)
    cap = write_capture_dir(scene, tmp_path / "cap", spec.meta(task, "primary", 0), make_sensor("d435"))
    seen = perceive_scene(load_capture(cap), seed.object_specs, "classic", reference=seed.estimates, workcell=wc)
    assert set(seen.objects) == {"bottle", "mug"}
    assert seen.obstacles == []


def test_a_thin_rim_under_depth_noise_stays_inside_its_obstacle(tmp_path):
    """Under ``d435`` the median filter lowers a white espresso cup's thin rim ring into the
    cup's hole behind it (7 mm low): the obstacle's top comes from the unfiltered depth too,
    and holds the rim, which an arm link passing over it would otherwise graze."""
    from bidemosyn.twin.sensors import make_sensor

    task, wc = get_task("pouring"), load_workcell("primary")
    spec = sample_scenes(task, wc, "id", count=20, seed=0, distractors=3)[16]
    scene = build_scene(task, spec.instances, spec.placement, distractors=spec.distractors)
    cap = write_capture_dir(scene, tmp_path / "cap", spec.meta(task, "primary", 0), sensor=make_sensor("d435"))
    gt = json.loads((cap / "gt.json").read_text())
    cup = next(n for n, d in gt["distractors"].items() if d["instance"] == "cup_espresso")
    demo = write_capture_dir(build_scene(task), tmp_path / "demo", {})
    ref = perceive_scene(load_capture(demo), _specs(task), "classic", workcell=wc, obstacles=None).objects
    seen = perceive_scene(load_capture(cap), _specs(task), "classic", reference=ref, workcell=wc)
    T_world_cup = pose7_to_T(np.array(gt["distractors"][cup]["pose"]))
    o = min(seen.obstacles, key=lambda o: np.linalg.norm(o.T_world_obj[:2, 3] - T_world_cup[:2, 3]))
    top = o.T_world_obj[2, 3] + o.size[2] / 2
    assert _body_points(scene, cup)[:, 2].max() <= top


def test_a_can_joined_to_the_mugs_outline_is_still_an_obstacle(tmp_path):
    """Under ``stereo`` a soda can standing in front of the mug joins the mug's points
    through a few mixed pixels: those points are the mug's, and the rest of the can's region
    is an obstacle of its own whose box holds the can (scene 9 of the seed-0 id captures with
    3 distractors: dropped whole, the mug carried into it on replay)."""
    from bidemosyn.twin.sensors import make_sensor

    task, wc = get_task("pouring"), load_workcell("primary")
    spec = sample_scenes(task, wc, "id", count=20, seed=0, distractors=3)[9]
    scene = build_scene(task, spec.instances, spec.placement, distractors=spec.distractors)
    cap = write_capture_dir(scene, tmp_path / "cap", spec.meta(task, "primary", 0), sensor=make_sensor("stereo"))
    gt = json.loads((cap / "gt.json").read_text())
    can = next(n for n, d in gt["distractors"].items() if d["instance"] == "can_soda")
    demo = write_capture_dir(build_scene(task), tmp_path / "demo", {})
    ref = perceive_scene(load_capture(demo), _specs(task), "classic", workcell=wc, obstacles=None).objects
    seen = perceive_scene(load_capture(cap), _specs(task), "classic", reference=ref, workcell=wc)
    T_world_can = pose7_to_T(np.array(gt["distractors"][can]["pose"]))
    assert seen.obstacles
    o = min(seen.obstacles, key=lambda o: np.linalg.norm(o.T_world_obj[:2, 3] - T_world_can[:2, 3]))
    assert np.linalg.norm(o.T_world_obj[:2, 3] - T_world_can[:2, 3]) < 0.02
    local = transform_points(T_inv(o.T_world_obj), _body_points(scene, can))
    assert np.all(np.abs(local) <= o.size / 2 + HIDDEN)
