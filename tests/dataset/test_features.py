import numpy as np

from bidemosyn.dataset.features import STATE_DIM, integrate_actions, keypose_actions, keypose_state, proprio_to_pose
from tests.factories import DemoBuilder, approach_grasp_lift


def test_actions_integrate_back_to_keyposes():
    b = DemoBuilder([("bottle", "left")])
    approach_grasp_lift(b, "left", (0.1, 0.05, -0.2))
    b.move("left", rot=(0.3, 1.2, -0.4))
    kps = b.build().keyposes
    acts = keypose_actions(kps)
    assert acts.shape == (len(kps), 14)
    assert np.allclose(acts[0, :6], 0) and np.allclose(acts[0, 7:13], 0)
    assert acts[3, 6] == 1.0  # gripper closed into keypose 3
    out = integrate_actions(kps[0], acts)
    for o, k in zip(out, kps):
        assert np.allclose(o.left.T_world_tcp, k.left.T_world_tcp, atol=1e-9)
        assert o.left.gripper == k.left.gripper


def test_state_layout():
    kp = DemoBuilder([("x", "left")]).grip("left", 1).build().keyposes[-1]
    s = keypose_state(kp)
    assert s.shape == (STATE_DIM,)
    assert np.allclose(proprio_to_pose(s[:13]), kp.left.T_world_tcp)
    assert np.allclose(s[9:12], [0, 0, 1])  # TCP points down: gravity along +z_tcp
    assert s[12] == 0.0 and s[25] == 1.0  # left closed, right open


def test_start_state_convention():
    from bidemosyn.dataset.features import keypose_states

    b = DemoBuilder([("bottle", "left")])
    approach_grasp_lift(b, "left", (0.1, 0.05, -0.2))
    kps = b.build().keyposes
    start = kps[1]  # the robot stands somewhere else when the scene is captured
    states, acts = keypose_states(kps, start), keypose_actions(kps, start)
    assert np.allclose(states[0], keypose_state(start)) and np.allclose(states[3], keypose_state(kps[2]))
    assert not np.allclose(acts[0, :3], 0)
    for o, k in zip(integrate_actions(start, acts), kps):
        assert np.allclose(o.left.T_world_tcp, k.left.T_world_tcp, atol=1e-9)
