"""Replay follows the dataset's validated joints: the IK branch per keypose and the dense path."""

import numpy as np

from bidemosyn.demo import ArmState, Keypose
from bidemosyn.twin.executor import execute, ik_solver
from bidemosyn.twin.replay import episode_keyposes, episode_via
from bidemosyn.twin.tasks.poses import down


def test_episode_via_splits_the_dense_path_at_the_keyposes() -> None:
    J = 2
    kj = np.array([[[0, 0], [0, 0]], [[1, 0], [0, 0]], [[1, 0], [0, 0]], [[1, 1], [0, 1]]], float)  # (K, 2, J)
    detour = np.array([[0.5, 0.3, 0, 0], [0.9, 0.3, 0, 0]])
    dense = np.concatenate([kj[0].reshape(1, -1), detour, kj[1].reshape(1, -1), [[1, 0.5, 0, 0.5]],
                            kj[3].reshape(1, -1)]).reshape(-1, 2, J)
    via = episode_via(kj, dense)
    assert via[0] is None and np.allclose(via[1], detour) and via[2] is None  # no move: nothing between
    assert np.allclose(via[3], [[1, 0.5, 0, 0.5]])
    assert episode_via(kj, None) is None
    # a dense path that never reaches keypose 3: straight moves from there on
    assert episode_via(kj, dense[:-1])[3] is None


def test_a_keypose_with_joints_is_reached_on_their_ik_branch(make_scene) -> None:
    scene = make_scene("plugpen")
    right = scene.tcp_pose("right")
    T = down("left", [-0.2, -0.05, 0.2])
    solver = ik_solver(scene)
    near = solver.solve("left", T, scene.joints("left")).q  # the branch nearest home
    # the other wrist branch: same TCP pose, joints 4-6 flipped
    other = None
    for seed in range(64):
        res = solver.solve("left", T, np.random.default_rng(seed).uniform(-3, 3, len(near)))
        if res.success and np.max(np.abs(res.q - near)) > 1.0:
            other = res.q
            break
    assert other is not None
    reached = {}
    kp = Keypose(0.0, ArmState(T, 0, other), ArmState(right, 0, scene.joints("right")))
    res = execute(scene, [kp], on_keypose=lambda k, s: reached.setdefault(k, s.joints("left")))
    assert res.ok, res
    assert np.max(np.abs(reached[0] - other)) < 0.05 < np.max(np.abs(reached[0] - near))


def test_via_points_are_passed_through(make_scene) -> None:
    scene = make_scene("plugpen")
    q0 = np.concatenate([scene.joints("left"), scene.joints("right")])
    kp = Keypose(0.0, ArmState(scene.tcp_pose("left"), 0), ArmState(scene.tcp_pose("right"), 0))
    via = q0.copy()
    via[0] += 0.3  # out and back: the base joint of the left arm swings by 0.3 rad
    seen = []
    res = execute(scene, [kp], on_chunk=lambda s: seen.append(s.joints("left")[0]), via=[via[None]])
    assert res.ok, res
    assert max(seen) - q0[0] > 0.25  # without the via point the arm would stand still
    assert episode_keyposes(np.zeros((1, 2, 7)) + [0, 0, 0, 1, 0, 0, 0], np.zeros((1, 2)),
                            np.ones((1, 2, 6)))[0].left.joints is not None
