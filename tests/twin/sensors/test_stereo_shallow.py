"""Plugpen's lying marker and cap through ``stereo``: half a disparity pixel above the table,
smoothed into it by the matcher, they are found by colour and posed from their silhouette."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from bidemosyn.errors import InputError
from bidemosyn.geometry import pose7_to_T
from bidemosyn.perception import perceive
from bidemosyn.perception.cloud import scene_cloud
from bidemosyn.perception.config import PerceptionConfig
from bidemosyn.perception.spec import ObjectSpec
from bidemosyn.twin.groundtruth import ground_truth
from bidemosyn.twin.scene import build_scene
from bidemosyn.twin.sensors import make_sensor, sense_capture
from bidemosyn.twin.tasks import get_task
from bidemosyn.workcell import load_workcell

SPECS = [ObjectSpec("marker", "marker", "marker", arm="left", rests="lying"),
         ObjectSpec("cap", "marker cap", "cap", arm="right", rests="lying")]


@pytest.fixture(scope="module")
def plugpen_stereo():
    """The plugpen task's default scene through ``stereo``, and its ground truth."""
    scene = build_scene(get_task("plugpen"))
    return sense_capture(scene, make_sensor("stereo"), {}), ground_truth(scene)["objects"]


def test_the_table_plane_is_refitted_under_the_stereo_bands(plugpen_stereo):
    """SGBM's pixel locking lays the table's depth in bands; the 4 mm RANSAC band holds one of
    them, 2 mm off the table (z = 0). Refitted with 2 sigmas of the measured noise, it is the
    table within 1 mm."""
    cap, _ = plugpen_stereo
    ws = load_workcell("primary").workspace
    kw = dict(workspace_center=tuple(ws.center), workspace_size=tuple(ws.size))

    def table_z(cfg: PerceptionConfig) -> float:
        plane = scene_cloud(cap, config=cfg, **kw).plane
        return 1000 * plane.offset / float(plane.normal[2])

    assert abs(table_z(PerceptionConfig())) < 1.0
    assert abs(table_z(PerceptionConfig(plane_noise_sigmas=0.1))) > 1.5  # the band under the RANSAC threshold


def test_plugpen_marker_and_cap_are_found_and_posed_on_stereo(plugpen_stereo):
    cap, gt = plugpen_stereo
    wc = load_workcell("primary")
    est = perceive(cap, SPECS, workcell=wc)
    for name in ("marker", "cap"):
        T_true = pose7_to_T(np.asarray(gt[name]["pose"]))
        T = est[name].T_world_obj
        assert np.linalg.norm(T[:3, 3] - T_true[:3, 3]) < 0.004, (name, T[:3, 3], T_true[:3, 3])
        assert abs(float(T[:3, 0] @ T_true[:3, 0])) > 0.995  # the axis
        assert abs(float(T[2, 2])) > 0.999  # z up
    # the marker's tip is its silhouette's thinner end: the sign is read, along the twin's +x
    assert est["marker"].axis_confident and float(est["marker"].T_world_obj[:3, 0] @ np.asarray(
        pose7_to_T(np.asarray(gt["marker"]["pose"]))[:3, 0])) > 0.99
    assert abs(est["marker"].size[1] - gt["marker"]["size"][1]) < 0.002  # the radius from the silhouette's width
    # a capture with the demo's estimate as the reference: the demo's radius and sign
    again = perceive(cap, SPECS, reference=est, workcell=wc)
    for name in ("marker", "cap"):
        assert np.allclose(again[name].size[1:], est[name].size[1:])
        assert float(again[name].T_world_obj[:3, 0] @ est[name].T_world_obj[:3, 0]) > 0.99


def test_without_the_shallow_rule_the_marker_and_cap_are_not_segmented(plugpen_stereo):
    cap, _ = plugpen_stereo
    with pytest.raises(InputError, match="no point cluster matches"):
        perceive(cap, SPECS, workcell=load_workcell("primary"), config=PerceptionConfig(shallow_sigmas=0.1))


def test_a_depth_hole_over_the_marker_is_no_gap_in_its_silhouette(plugpen_stereo):
    """A fifth of the marker loses its depth (a dark paint, a failed match): its colour still
    shows, the holes meet the table plane, and the marker keeps its length and centre."""
    cap, gt = plugpen_stereo
    wc = load_workcell("primary")
    est = perceive(cap, SPECS, workcell=wc)
    v, u = np.nonzero(est["marker"].mask)
    cut = u >= np.quantile(u, 0.8)
    depth = cap.depth.copy()
    depth[v[cut], u[cut]] = np.nan
    holed = perceive(replace(cap, depth=depth), SPECS, reference=est, workcell=wc)
    T_true = pose7_to_T(np.asarray(gt["marker"]["pose"]))
    assert np.linalg.norm(holed["marker"].T_world_obj[:3, 3] - T_true[:3, 3]) < 0.004
    assert holed["marker"].size[0] == pytest.approx(est["marker"].size[0], abs=0.004)


def test_a_taller_objects_outline_is_no_shallow_object(plugpen_stereo, monkeypatch):
    """Seed 0's 11th id scene with 3 distractors: the matcher puts a red can's far rim at the
    depth of the table behind it, a red patch on the table the size of the cap (which
    matched the cap as well as the cap did). Beside a point taller than the relief limit a
    colour is left out of the foreground."""
    import bidemosyn.perception.segment.classic as classic
    from bidemosyn.perception.perceive import build_segmenter
    from bidemosyn.twin.sampler import sample_scenes

    task, wc = get_task("plugpen"), load_workcell("primary")
    spec = sample_scenes(task, wc, "id", count=20, seed=0, distractors=3)[10]
    scene = build_scene(task, spec.instances, spec.placement, distractors=spec.distractors)
    cap = sense_capture(scene, make_sensor("stereo"), spec.meta(task, "primary", 0))
    truth = ground_truth(scene)
    demo = perceive(plugpen_stereo[0], SPECS, workcell=wc)
    est = perceive(cap, SPECS, reference=demo, workcell=wc)
    for name in ("marker", "cap"):
        T_true = pose7_to_T(np.asarray(truth["objects"][name]["pose"]))
        assert np.linalg.norm(est[name].T_world_obj[:3, 3] - T_true[:3, 3]) < 0.004, name
    can = next(np.asarray(d["pose"][:2]) for d in truth["distractors"].values() if d["instance"].startswith("can"))
    ws = wc.workspace
    cloud = scene_cloud(cap, workspace_center=tuple(ws.center), workspace_size=tuple(ws.size))

    def flat_beside_can() -> int:
        seg = build_segmenter("classic", wc)
        clusters, _ = seg.clusters(cap, cloud, seg.relief(cap, cloud, SPECS))
        return sum(1 for c in clusters if np.linalg.norm(c.xy - can) < 0.12 and c.size[2] < 0.005)

    assert flat_beside_can() == 0
    monkeypatch.setattr(classic, "beside_taller", lambda scene, relief: np.zeros(scene.valid.shape, bool))
    assert flat_beside_can() == 1
