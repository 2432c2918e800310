"""pressing, the shampoo bottle in the far right front corner: the cup's place under the
spout is out of the left arm's reach with the demo's grasp side (the ground-truth oracle
fails there too) and with every symmetry turn whose turned frame follows the demo path.
The cup is round: turned in the hand, with its own frame on the demo path, the TCP holds
it under the spout from the side facing the left arm; the episode replays in the twin."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")


def test_a_round_cup_under_a_far_spout_is_held_from_the_arm_side(tmp_path):
    from bidemosyn.dataset import Episode, Rejection
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.pipeline import Synthesizer
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.replay import episode_via, replay_episode
    from bidemosyn.twin.scene import ObjectPlacement, build_scene
    from bidemosyn.twin.tasks import get_task
    import numpy as np

    task = get_task("pressing")
    write_demo(task, tmp_path / "demo")
    scene = build_scene(task, {"cup": "tumbler_round", "bottle": "pump_octo"},
                        {"cup": ObjectPlacement(-0.061, -0.253, 0.0), "bottle": ObjectPlacement(0.277, -0.254, 0.0)})
    write_capture_dir(scene, tmp_path / "cap", {"task": "pressing"})
    syn = build_synthesizer([tmp_path / "demo"], SynthesisConfig())

    class TurnedFrameCarried(Synthesizer):
        def _alignments(self, seed):
            return [(p, t, r) for p, t, r in super()._alignments(seed) if not r]

    rej = TurnedFrameCarried(syn.seeds, syn.workcell, syn.config).run(tmp_path / "cap")
    assert isinstance(rej, Rejection) and (rej.stage, rej.reason) == ("ik", "unreachable"), rej
    res = syn.run(tmp_path / "cap")
    assert isinstance(res, Episode), (res.stage, res.reason, res.detail)
    assert res.meta.get("symmetry_turn_in_hand") is True and res.meta.get("symmetry_turn_deg"), res.meta
    joints = np.array([[kp.left.joints, kp.right.joints] for kp in res.keyposes])
    via = episode_via(joints, res.dense_joints.reshape(len(res.dense_joints), 2, -1))
    out = replay_episode(task, tmp_path / "cap", res.keyposes, via)
    assert out.success, (out.reason, out.detail)
