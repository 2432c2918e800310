"""A task's instances fitted to the measured grippers of a workcell: unchanged on the twin's
platforms, scaled into a gripper that closes no narrower than its markers, and the same for
a scene rebuilt from its instance names."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.errors import MissingExtraError
from bidemosyn.twin.objects import INSTANCES, get_instance
from bidemosyn.twin.scene import build_scene
from bidemosyn.twin.tasks import get_task, task_names
from bidemosyn.twin.tasks.object_fit import arm_grasp_range, fitted_instances
from bidemosyn.workcell import load_workcell


@pytest.mark.parametrize("platform", ["primary", "humanoid"])
def test_every_catalogue_instance_fits_the_twins_own_grippers(platform: str):
    wc = load_workcell(platform)
    for name in task_names():
        task = get_task(name)
        for o in task.objects:
            for inst in (*o.id, *o.ood):
                names = dict(task.default_instances(), **{o.name: inst})
                fitted = fitted_instances(task, wc, names)
                assert all(fitted[n] is get_instance(v) for n, v in names.items()), (name, inst)


def test_the_primary_scene_holds_the_catalogue_instances():
    scene = build_scene("plugpen")
    assert scene.instance("marker") is INSTANCES["marker_round"] and scene.instance("cap") is INSTANCES["cap_round"]


def _baxter():
    try:
        return load_workcell("baxter")
    except MissingExtraError as exc:
        pytest.skip(str(exc))


def test_markers_narrower_than_a_closed_gripper_grow_with_their_cap_by_one_factor():
    wc = _baxter()
    task = get_task("plugpen")
    left = arm_grasp_range(wc, "left")
    assert left.least > get_instance("marker_square").grasp_width  # the closed fingers would miss it
    fitted = fitted_instances(task, wc, {"marker": "marker_square", "cap": "cap_square"})
    m, c = fitted["marker"], fitted["cap"]
    assert m.grasp_width == pytest.approx(left.least)
    s = m.body_r / get_instance("marker_square").body_r
    assert c.bore_r == pytest.approx(s * get_instance("cap_square").bore_r)  # the tip still fits the bore
    assert m.tip_r < c.bore_r
    assert arm_grasp_range(wc, "right").holds(c.grasp_width)
    thick = fitted_instances(task, wc, {"marker": "marker_thick", "cap": "cap_long"})
    assert thick["marker"] is get_instance("marker_thick")  # already fits: unchanged


def test_a_scene_rebuilt_from_its_instance_names_has_the_same_fitted_sizes():
    wc = _baxter()
    names = {"marker": "marker_square", "cap": "cap_octo"}
    scene = build_scene("plugpen", names, platform="baxter", settle=False)
    fitted = fitted_instances(get_task("plugpen"), wc, scene.instances)
    for n in names:
        assert scene.instance(n) == fitted[n] and scene.instances[n] == names[n]
    T = scene.object_pose("marker")
    assert T[2, 3] - wc.table_height == pytest.approx(scene.instance("marker").size[2] / 2, abs=0.003)
    assert not np.allclose(scene.instance("marker").size, get_instance("marker_square").size)


def test_the_open_fingers_let_the_perceived_shape_in_only_where_the_validator_does():
    """The validator allows contacts inside the gap between the fingers' boxes: on the
    primary those are the pads, ``contact_depth`` into each; ALOHA's boxes reach past its
    rounded pads, so there a perceived bottle may not touch them and is fitted narrower."""
    from bidemosyn.twin.tasks.object_fit import open_finger_allowance

    wc = load_workcell("primary")
    assert open_finger_allowance(wc, "left") == pytest.approx(wc.validation.contact_depth)
    assert arm_grasp_range(wc, "left").most == 0.075
    try:
        aloha = load_workcell("aloha")
    except MissingExtraError as exc:
        pytest.skip(str(exc))
    assert open_finger_allowance(aloha, "left") == 0.0
    r = arm_grasp_range(aloha, "left")
    assert r.most == pytest.approx(0.0691 - 2 * (0.002 + 0.0015))
    fitted = fitted_instances(get_task("pouring"), aloha, {"bottle": "bottle_round", "mug": "mug_round"})
    assert fitted["bottle"].grasp_width == pytest.approx(r.most)


def test_mesh_fingers_are_measured_by_their_vertices():
    """ALOHA's fingers are meshes whose bounding boxes overlap when closed and reach 5.6 mm
    past their rounded tips: measured by their vertices they open 69 mm, meet when closed
    and reach 23.7 mm past the TCP."""
    from bidemosyn.twin.tasks.poses import workcell_gripper

    try:
        wc = load_workcell("aloha")
    except MissingExtraError as exc:
        pytest.skip(str(exc))
    g = workcell_gripper(wc, "left")
    assert g.opening == pytest.approx(0.069, abs=0.001) and g.closed == 0.0 and g.tip == pytest.approx(0.0237, abs=5e-4)
