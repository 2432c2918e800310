"""Task spec files: errors name the offending field."""

from __future__ import annotations
import pytest
from bidemosyn.errors import InputError
from bidemosyn.taskspec import load_task_spec


def test_task_spec_errors_name_the_field(tmp_path):
    p = tmp_path / "task.yaml"
    p.write_text("format: bidemosyn.task/1\ntask: t\nobjects:\n  bottle: {category: bottle, symmetry: round}\n")
    with pytest.raises(InputError, match=r"objects.bottle.*symmetry must be one of \['none', 'axial'\]"):
        load_task_spec(p)
    p.write_text("format: bidemosyn.task/1\ntask: t\nblocks:\n  - {index: 0, label: maybe}\n")
    with pytest.raises(InputError, match=r"blocks\[0\].*label must be one of"):
        load_task_spec(p)
    p.write_text("format: bidemosyn.task/1\ntask: t\nobjects:\n  mug: {category: mug, rests: upright}\n")
    assert load_task_spec(p).objects["mug"].rests == "upright"
