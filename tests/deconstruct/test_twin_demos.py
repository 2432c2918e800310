"""Demos nobody wrote for these tests: the twin's scripted demos of every task.

Each scripted keypose carries the anchor the twin's ground-truth oracle uses to re-target
it (``object`` X or ``world``). The deconstruction, which sees only the keyposes and the
object list, must agree wherever an arm moves.
"""

from __future__ import annotations

import pytest

from bidemosyn.deconstruct import WORLD, deconstruct
from bidemosyn.demo import DemoObject, Demonstration
from bidemosyn.twin.scene import build_scene
from bidemosyn.twin.tasks import get_task, task_names


@pytest.mark.parametrize("name", task_names())
def test_labels_match_the_oracle_anchors(name):
    task = get_task(name)
    script = task.script(build_scene(task))
    demo = Demonstration(task.name, "primary", [DemoObject(o.name, o.prompt, o.arm) for o in task.objects], script.keyposes)
    deco = deconstruct(demo)
    checked = 0
    for k in range(1, len(script.keyposes)):
        for arm, anchor in zip(("left", "right"), script.anchors[k]):
            lab = deco.arm_label(k - 1, arm)
            if lab is None or anchor.kind not in ("object", "world"):
                continue  # the arm rests, or a task-specific oracle anchor
            want = anchor.name if anchor.kind == "object" else WORLD
            assert lab.anchor == want, f"{name} keypose {k} {arm}: {lab} vs oracle {anchor}"
            checked += 1
    assert checked >= 2
    assert any(b.label == "variable" for b in deco.blocks) and any(b.label == "invariant" for b in deco.blocks)
