import numpy as np
import pytest

from bidemosyn.errors import InputError
from bidemosyn.twin.scene import ObjectPlacement, build_scene
from bidemosyn.twin.tasks import get_task


def test_objects_settle_resting_on_the_table_at_their_placement(make_scene):
    scene = make_scene("plugpen", placement={"marker": ObjectPlacement(-0.2, 0.1, 0.3)})
    for name, h in scene.objects.items():
        T = scene.object_pose(name)
        assert T[2, 3] == pytest.approx(h.instance.size[2] / 2, abs=0.002)  # on the table top (z = 0)
        assert T[2, 2] > 0.999  # upright / lying as designed, not tipped over
    T = scene.object_pose("marker")
    assert T[:2, 3] == pytest.approx([-0.2, 0.1], abs=0.002)
    assert np.arctan2(T[1, 0], T[0, 0]) == pytest.approx(0.3, abs=0.01)


def test_arms_start_at_home_with_open_grippers(make_scene):
    scene = make_scene("plugpen")
    for arm, cfg in scene.workcell.arms.items():
        assert scene.joints(arm) == pytest.approx(cfg.home, abs=0.02)
        assert scene.data.ctrl[scene.arms[arm].gripper] == 0


def test_pouring_scene_has_liquid_particles_inside_the_bottle(make_scene):
    scene = make_scene("pouring")
    p = scene.data.xpos[scene.particles]
    b = scene.objects["bottle"].instance
    T = scene.object_pose("bottle")
    assert len(p) >= 30
    assert np.all(np.hypot(*(p[:, :2] - T[:2, 3]).T) < b.inner_r)
    assert np.all(p[:, 2] < T[2, 3] + b.height / 2)


def test_wrong_instance_category_is_an_input_error():
    with pytest.raises(InputError, match="needs a marker_cap"):
        build_scene(get_task("plugpen"), {"cap": "bottle_round"})
