"""inserting's success test: the marker's back end must be inside the cup's bore polygon,
its corners included (up to 19.8 / 15.7 mm from the axis of ``cup_square`` / ``cup_octo``,
outside the inscribed circle). The rule tests the end's axis point, not the marker's
footprint (docs/tasks.md). The bodies are posed and read with ``mj_forward`` only: no
physics step, so the marker may overlap the walls; only the rule is under test."""

import mujoco
import numpy as np
import pytest

from bidemosyn.geometry import R_to_quat, make_T, rot_y, transform_points
from bidemosyn.twin.tasks import get_task
from bidemosyn.twin.tasks.inserting import CUP_AT, MIN_DEPTH, back_end


def _pose(scene, name: str, T_world_obj: np.ndarray) -> None:
    """Set the free body ``name`` at ``T_world_obj`` (4, 4), at rest."""
    j = scene.model.joint(f"{name}_free")
    scene.data.qpos[j.qposadr[0]:j.qposadr[0] + 7] = [*T_world_obj[:3, 3], *R_to_quat(T_world_obj[:3, :3])]
    scene.data.qvel[j.dofadr[0]:j.dofadr[0] + 6] = 0.0


def _judge(scene, xy_cup: tuple[float, float]) -> bool:
    """Flip the cup open side up at ``CUP_AT``, stand the marker tip up with its back end at
    ``xy_cup`` (m, cup frame) 10 mm deeper than ``MIN_DEPTH`` below the rim, and judge."""
    cup, marker = scene.objects["cup"].instance, scene.objects["marker"].instance
    T_world_cup = make_T(rot_y(np.pi), CUP_AT)           # cup +z (its floor) points down
    end_world = transform_points(T_world_cup, [*xy_cup, -cup.height / 2 + MIN_DEPTH + 0.01])
    R_m = rot_y(-np.pi / 2)                              # marker +x (its tip) points up
    _pose(scene, "cup", T_world_cup)
    _pose(scene, "marker", make_T(R_m, end_world - R_m @ back_end(marker)))
    mujoco.mj_forward(scene.model, scene.data)
    return get_task("inserting").check_success(scene)


@pytest.mark.parametrize("cup_name, corner_deg", [("cup_square", 45.0), ("cup_octo", 22.5)])
def test_marker_end_in_a_bore_corner_is_inside(make_scene, cup_name, corner_deg):
    scene = make_scene("inserting", {"cup": cup_name}, settle=False)
    cup = scene.objects["cup"].instance
    assert cup.upside_down
    assert _judge(scene, (0.0, 0.0)), "the end on the cup's axis should succeed"
    corner_r = cup.inner_r / np.cos(np.pi / cup.sides)   # the bore polygon's circumradius
    r = cup.inner_r + 0.8 * (corner_r - cup.inner_r)     # outside the inscribed circle
    th = np.deg2rad(corner_deg)                          # towards one of the polygon's corners
    assert _judge(scene, (r * np.cos(th), r * np.sin(th))), "an end in the bore's corner is inside the bore"
    # just past a face of the bore (inside the circumcircle): outside the bore, so not a success
    assert not _judge(scene, (cup.inner_r + 0.0005, 0.0))
    assert not _judge(scene, (0.0, -(cup.inner_r + 0.0005)))
