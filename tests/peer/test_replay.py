from __future__ import annotations

from bidemosyn.demo import load_demo
from bidemosyn.peer.aloha.capture import read_ground_truth, write_captures
from bidemosyn.peer.aloha.keyposes import KeyposeSolver, joint_waypoints
from bidemosyn.peer.aloha.physics import PeerScene
from bidemosyn.peer.aloha.replay import oracle_plan, run_plan
from bidemosyn.peer.aloha.tasks import get_peer_task


def test_the_oracle_succeeds_and_the_unchanged_demo_fails_on_a_moved_scene(tmp_path, insertion_demo):
    task = get_peer_task("insertion")
    (d,) = write_captures(task, tmp_path, count=1, seed=1001)
    gt = read_ground_truth(d)
    demo_gt = read_ground_truth(insertion_demo.path / "observation")
    assert max(abs(gt[k][:2] - demo_gt[k][:2]).max() for k in gt) > 0.03  # the scene moved
    scene = PeerScene(task)
    assert run_plan(scene, gt, oracle_plan(task.name, gt, KeyposeSolver())).success
    unchanged = run_plan(scene, gt, joint_waypoints(load_demo(insertion_demo.path).keyposes))
    assert not unchanged.success and unchanged.max_reward < scene.reward.max_reward


def test_replay_judges_a_synthesized_dataset_beside_the_oracle_and_the_demo(tmp_path, insertion_demo):
    from bidemosyn.peer.aloha.replay import replay
    from bidemosyn.synthesize.run import synthesize

    caps = tmp_path / "captures"
    write_captures(get_peer_task("insertion"), caps, count=1, seed=1001)
    synthesize([insertion_demo.path], caps, tmp_path / "ds", formats=("zarr",), progress=False)
    report = replay(tmp_path / "ds", caps)  # the demo from dataset.json's seeds
    assert report["task"] == "insertion" and report["captures"] == 1
    assert report["oracle"]["success"] == 1 and report["unchanged"]["success"] == 0
    row = report["per_capture"][0]
    assert ("synthesized" in row) == row["accepted"] and report["synthesized"]["episodes"] == int(row["accepted"])


def test_a_turned_scene_keeps_the_demos_wrist_branch_and_succeeds(tmp_path, insertion_demo):
    """Scene 2004 turned by up to 20 degrees: the solutions nearest the previous keypose put
    the right wrist on its flipped branch at the pre-grasp, where the meeting pose needs the
    forearm roll at its ±pi limit, and the forearm turned a full turn with the peg in the
    hand (reward 3 of 4). Following the demo's branch, no joint turns more than half a turn
    on any segment and the insertion succeeds in the peer's physics."""
    import numpy as np

    from bidemosyn.dataset.reader import open_dataset
    from bidemosyn.peer.aloha.replay import _episode_plan
    from bidemosyn.synthesize.run import synthesize

    caps = tmp_path / "captures"
    (d,) = write_captures(get_peer_task("insertion"), caps, count=1, seed=2004, yaw_deg=20.0)
    synthesize([insertion_demo.path], caps, tmp_path / "ds", formats=("zarr",), progress=False)
    with open_dataset(tmp_path / "ds") as ds:
        (ep,) = [ds.episode(i) for i in range(len(ds))]
    joints = np.asarray(ep.joints, float).reshape(len(ep.joints), -1)
    assert np.abs(np.diff(joints, axis=0)).max() < np.pi
    scene = PeerScene(get_peer_task("insertion"))
    assert run_plan(scene, read_ground_truth(d), _episode_plan(ep)).success
