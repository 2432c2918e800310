"""Seed preparation (``synthesize.seed``): the demo must validate on its own observation,
and when it does not the error names the demo dir, keypose, arm, check and measured value."""

from __future__ import annotations

import pytest

from bidemosyn.errors import InputError


@pytest.fixture(scope="module")
def robot():
    from bidemosyn.robot import RobotModel

    return RobotModel.from_workcell("primary")


def test_the_twin_demo_validates_on_its_own_observation(twin_pouring, robot):
    from bidemosyn.synthesize.seed import load_seed
    from bidemosyn.validate.trajectory import TrajectoryChecker

    demo, _ = twin_pouring
    seed = load_seed(demo, checker=TrajectoryChecker(robot))
    assert seed.observation_joints is not None and set(seed.points) == set(seed.poses)


def test_a_demo_rejected_on_its_own_observation_names_keypose_arm_check_and_value(twin_pouring, robot):
    """With a singularity threshold that no pose of this arm meets, the first keypose of the
    left arm fails: the error says so with the measured value against min_singular_value."""
    from bidemosyn.robot.ik import IKConfig
    from bidemosyn.synthesize.seed import load_seed
    from bidemosyn.validate.trajectory import TrajectoryChecker

    demo, _ = twin_pouring
    checker = TrajectoryChecker(robot, ik_config=IKConfig(n_seeds=8, min_singular_value=0.9))
    with pytest.raises(InputError) as info:
        load_seed(demo, checker=checker)
    msg = str(info.value)
    assert str(demo) in msg and info.value.field == "keyposes[0].left"
    assert "keypose 0, left arm: check 'singular'" in msg
    assert "< min_singular_value 0.9" in msg and "validation.min_singular_value" in msg


def test_a_collision_at_a_demo_keypose_names_the_check(twin_pouring, robot):
    """An object perceived where the left gripper stands at the first keypose (here: the
    right arm's object moved there) collides: the error names the check, the keypose, the
    arm and the contact depth against the allowed 0 mm."""
    from dataclasses import replace

    from bidemosyn.align import ObjectPose
    from bidemosyn.synthesize.seed import load_seed, validate_seed
    from bidemosyn.validate.trajectory import TrajectoryChecker

    demo, _ = twin_pouring
    checker = TrajectoryChecker(robot)
    seed = load_seed(demo, checker=checker)
    other = next(o.name for o in seed.demo.objects if o.arm.value == "right")
    at_left = seed.demo.keyposes[0].left.T_world_tcp
    seed = replace(seed, poses={**seed.poses, other: ObjectPose(at_left, seed.poses[other].size)}, points=None)
    with pytest.raises(InputError) as info:
        validate_seed(seed, checker)
    msg = str(info.value)
    assert str(demo) in msg and info.value.field == "keyposes[0].left"
    assert "keypose 0, left arm: check 'keypose-collision'" in msg
    assert "mm into" in msg and "allowed: 0 mm" in msg
