import numpy as np
import pytest

from bidemosyn.dataset import EpisodeProblem, episode_arrays
from bidemosyn.demo import ArmState, Keypose
from bidemosyn.dataset.features import keypose_actions, keypose_state
from bidemosyn.geometry import T_to_pose7


def test_arrays_have_documented_shapes_and_match_appendix_c(make_episode):
    ep = make_episode("c0", K=4, P=32, J=7, T=11)
    a = episode_arrays(ep)
    assert a.point_cloud.shape == (32, 6) and a.state.shape == (4, 26) and a.action.shape == (4, 14)
    assert a.tcp_pose.shape == (4, 2, 7) and a.gripper.shape == (4, 2) and a.joints.shape == (4, 2, 7)
    assert a.dense_joints.shape == (11, 2, 7) and a.dense_gripper.shape == (11, 2)
    assert all(x.dtype == np.float32 for x in a)
    np.testing.assert_allclose(a.state[0], keypose_state(ep.keyposes[0]), atol=1e-6)  # no start: the first keypose
    np.testing.assert_allclose(a.state[2], keypose_state(ep.keyposes[1]), atol=1e-6)  # the state before action 2
    np.testing.assert_allclose(a.action, keypose_actions(ep.keyposes), atol=1e-6)
    np.testing.assert_allclose(a.tcp_pose[3, 1], T_to_pose7(ep.keyposes[3].right.T_world_tcp), atol=1e-6)
    np.testing.assert_array_equal(a.joints[1, 0], ep.keyposes[1].left.joints.astype(np.float32))
    # dense (T, 2J) splits into left then right
    np.testing.assert_array_equal(a.dense_joints[5, 1], ep.dense_joints[5, 7:])


def test_start_state_is_the_first_row(make_episode):
    from dataclasses import replace

    from bidemosyn.dataset.features import integrate_actions

    ep = make_episode("c0", K=4, P=32, J=7, T=11)
    start = ep.keyposes[2]  # any robot state
    a = episode_arrays(replace(ep, start=start))
    np.testing.assert_allclose(a.state[0], keypose_state(start), atol=1e-6)
    reached = integrate_actions(start, a.action.astype(float))
    for r, k in zip(reached, ep.keyposes):
        np.testing.assert_allclose(r.left.T_world_tcp, k.left.T_world_tcp, atol=1e-5)


def _replace_kp(ep, k, **arm_changes):
    kp = ep.keyposes[k]
    left = ArmState(kp.left.T_world_tcp, kp.left.gripper, arm_changes.get("joints", kp.left.joints))
    kps = list(ep.keyposes)
    kps[k] = Keypose(kp.t, left, kp.right)
    return kps


@pytest.mark.parametrize(
    "change, field",
    [
        (lambda ep: {"point_cloud": np.full((10, 6), np.nan)}, "point_cloud"),
        (lambda ep: {"point_cloud": np.zeros((10, 3))}, "point_cloud"),
        (lambda ep: {"keyposes": []}, "keyposes"),
        (lambda ep: {"keyposes": _replace_kp(ep, 2, joints=None)}, "keyposes[2].left.joints"),
        (lambda ep: {"keyposes": _replace_kp(ep, 1, joints=np.zeros(3))}, "keyposes[1]"),
        (lambda ep: {"dense_joints": np.zeros((5, 7))}, "dense_joints"),
        (lambda ep: {"dense_gripper": np.zeros((3, 2))}, "dense_gripper"),
        (lambda ep: {"dense_dt": 0.0}, "dense_dt"),
        (lambda ep: {"capture": "../escape"}, "capture"),
    ],
)
def test_bad_episodes_name_the_field(make_episode, change, field):
    from dataclasses import replace

    ep = make_episode("c0")
    with pytest.raises(EpisodeProblem) as info:
        episode_arrays(replace(ep, **change(ep)))
    assert info.value.field == field


def test_shard_bytes_round_trip_and_truncation_is_detected(make_episode):
    from bidemosyn.dataset import prepare_episode
    from bidemosyn.dataset.shard import decode_shard, encode_shard

    prep = prepare_episode(make_episode("c0"))
    blob = encode_shard(prep.shard)
    back = decode_shard(blob)
    assert back.header == prep.shard.header
    for a, b in zip(back.arrays, prep.shard.arrays):
        np.testing.assert_array_equal(a, b)
    flipped = bytearray(blob)
    flipped[-5] ^= 0xFF  # same size, garbled data
    for bad in (blob[:-1], b"XXXXXXXX" + blob[8:], blob[:20], bytes(flipped)):
        with pytest.raises(ValueError, match="unreadable shard"):
            decode_shard(bad)


def test_prepare_turns_a_bad_episode_into_a_write_rejection(make_episode):
    from dataclasses import replace

    from bidemosyn.dataset import Rejection, prepare_episode

    rej = prepare_episode(replace(make_episode("c0"), dense_dt=-1.0))
    assert isinstance(rej, Rejection) and (rej.stage, rej.reason) == ("write", "invalid_episode")
    assert rej.capture == "c0" and "dense_dt" in rej.detail and "perceive" in rej.timing_ms
