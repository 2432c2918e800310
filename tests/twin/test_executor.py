import numpy as np

from bidemosyn.demo import ArmState, Keypose
from bidemosyn.geometry import make_T
from bidemosyn.twin.executor import Failure, execute
from bidemosyn.twin.tasks.poses import down


def _both(scene, left, right, lg=0, rg=0):
    return Keypose(0.0, ArmState(left, lg), ArmState(right, rg))


def _home_tcps(scene):
    return scene.tcp_pose("left"), scene.tcp_pose("right")


def test_unreachable_pose_is_an_ik_failure(make_scene):
    scene = make_scene("plugpen")
    left, right = _home_tcps(scene)
    res = execute(scene, [_both(scene, make_T(p=[2.0, 0, 0.3]), right)])
    assert not res.ok and res.failure is Failure.IK and res.keypose == 0
    assert "left" in res.detail


def test_driving_the_fingers_into_the_table_is_a_collision(make_scene):
    scene = make_scene("plugpen")
    _, right = _home_tcps(scene)
    res = execute(scene, [_both(scene, down("left", [-0.2, -0.2, 0.06]), right),
                          _both(scene, down("left", [-0.2, -0.2, 0.0]), right)])
    assert not res.ok and res.failure in (Failure.COLLISION, Failure.BLOCKED) and res.keypose == 1
    if res.failure is Failure.COLLISION:
        assert "table" in res.detail


def test_arms_meeting_is_an_arm_arm_collision(make_scene):
    scene = make_scene("plugpen")
    p = [0.0, -0.15, 0.25]
    res = execute(scene, [_both(scene, down("left", p), down("right", p))])
    assert not res.ok and res.failure is Failure.COLLISION and "arm-arm" in res.detail


def test_free_motion_tracks_the_keyposes_and_reports_success(make_scene):
    scene = make_scene("plugpen")
    targets = [down("left", [-0.25, 0.0, 0.25]), down("right", [0.25, 0.1, 0.2])]
    res = execute(scene, [_both(scene, *targets, 1, 0)])
    assert res.ok and res.failure is None and res.sim_time > 0.3
    for arm, T in zip(("left", "right"), targets):
        assert np.linalg.norm(scene.tcp_pose(arm)[:3, 3] - T[:3, 3]) < 0.003
    assert scene.data.ctrl[scene.arms["left"].gripper] == 1  # the binary command was applied


def test_objects_move_only_through_contact(make_scene):
    """Executing a motion that never touches the objects leaves them where they were."""
    scene = make_scene("plugpen")
    before = {n: scene.object_pose(n) for n in scene.objects}
    res = execute(scene, [_both(scene, down("left", [-0.2, -0.25, 0.3]), down("right", [0.2, -0.25, 0.3]), 1, 1)])
    assert res.ok
    for n, T in before.items():
        assert np.allclose(scene.object_pose(n)[:3, 3], T[:3, 3], atol=1e-3)
