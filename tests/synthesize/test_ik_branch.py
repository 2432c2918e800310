"""Validation picks another IK branch when the one nearest the previous keypose collides.

The twin's unscrew+pouring demo drops the cap behind the workspace: the IK solution nearest
the twisting pose puts the right arm's upper links into the table, the twin's own (recorded)
solution turns the base by half a turn. The demo itself must validate."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")


def test_the_unscrew_pouring_demo_validates(tmp_path):
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.tasks import get_task

    write_demo(get_task("unscrew+pouring"), tmp_path / "demo")
    syn = build_synthesizer([tmp_path / "demo"], SynthesisConfig())
    seed = syn.seeds[0]
    boxes = {n: (p.T_world_obj, p.size) for n, p in seed.poses.items()}
    joints, _ = syn.checker.solve_ik(seed.demo.keyposes)
    assert joints is not None
    res = syn.checker.check(seed.demo.keyposes, seed.deco, boxes)
    assert res.ok, (res.stage, res.reason, res.detail)
