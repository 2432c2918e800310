"""Alignment retries of the pipeline on the twin's unscrew task: a square bottle (shorter
than the demo's round one) whose λ = 1 instance offset brings the holding gripper within
reach of the twisting one's fingers, for every symmetry turn."""

from __future__ import annotations

import pytest

from bidemosyn.synthesize import SynthesisConfig
from bidemosyn.synthesize.pipeline import LAMBDA_RETRY, SYMMETRY_TURNS


@pytest.fixture(scope="module")
def unscrew_square(tmp_path_factory):
    """(synthesizer, {index: capture dir}) for the id scenes 1 and 22 of unscrew (both
    ``cbottle_square``; 22 in the far corner)."""
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    root = tmp_path_factory.mktemp("unscrew")
    task = get_task("unscrew")
    write_demo(task, root / "demo")
    caps = {}
    for spec in sample_scenes(task, load_workcell("primary"), "id", all_cells=True, seed=0):
        if spec.index in (1, 22):
            assert spec.instances["bottle"] == "cbottle_square"
            caps[spec.index] = root / "captures" / f"unscrew_{spec.index:04d}"
            write_capture_dir(build_scene(task, spec.instances, spec.placement), caps[spec.index], spec.meta(task, "primary", 0))
    return build_synthesizer([root / "demo"], SynthesisConfig()), caps


def test_alignments_try_every_turn_then_the_low_lambda(unscrew_square):
    """Both λ with every turn carried on the demo path, then both with every turn but 0 kept
    in the hand."""
    syn, _ = unscrew_square
    triples = syn._alignments(syn.seeds[0])
    n = len(SYMMETRY_TURNS)
    assert [p.lam for p, _, _ in triples] == [1.0] * n + [LAMBDA_RETRY] * n + [1.0] * (n - 1) + [LAMBDA_RETRY] * (n - 1)
    assert [t for _, t, _ in triples] == list(SYMMETRY_TURNS) * 2 + list(SYMMETRY_TURNS[1:]) * 2
    assert [h for _, _, h in triples] == [False] * (2 * n) + [True] * (2 * n - 2)


def test_square_bottle_is_accepted_with_the_low_lambda_and_unscrews(unscrew_square):
    from bidemosyn.dataset import Episode
    from bidemosyn.twin.replay import replay_episode

    syn, caps = unscrew_square
    ep = syn.run(caps[1])
    assert isinstance(ep, Episode), f"rejected: {ep.stage} {ep.reason} {ep.detail}"
    assert ep.meta["lambda"] == LAMBDA_RETRY
    res = replay_episode("unscrew", caps[1], ep.keyposes)
    assert res.success, res.reason


def test_a_rejection_reports_the_plain_alignment_failure(unscrew_square):
    """Without the λ retry (and the turns kept in the hand) the far-corner square bottle
    (cell 22) is rejected: every turn collides at the twist except those whose start pose is
    out of reach, the last one tried (180°) among them; the rejection names the plain
    alignment's collision."""
    from bidemosyn.dataset import Rejection
    from bidemosyn.synthesize.pipeline import Synthesizer

    class NoLambdaRetry(Synthesizer):
        def _alignments(self, seed):
            return [(p, t, h) for p, t, h in super()._alignments(seed) if p.lam == self.config.lam and not h]

    syn, caps = unscrew_square
    rej = NoLambdaRetry(syn.seeds, syn.workcell, syn.config).run(caps[22])
    assert isinstance(rej, Rejection)
    assert (rej.stage, rej.reason) == ("collision", "keypose-collision") and "10->11" in rej.detail, rej.detail
