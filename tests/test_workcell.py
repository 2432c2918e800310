"""task.yaml, workcell.yaml and the demo.json JSON Schema."""

from __future__ import annotations


import pytest

from bidemosyn.errors import InputError, UnknownNameError
from bidemosyn.workcell import load_workcell


WORKCELL = """format: bidemosyn.workcell/1
name: mine
model: robot.xml
arms:
  left: {joints: [a, b], tcp_site: lt, gripper_actuator: lg, base_body: lb, home: [0, 0]}
  right: {joints: [c, d], tcp_site: rt, gripper_actuator: rg, base_body: rb, home: [0, 0]}
camera: {name: cam}
table: {center: [0, 0, 0], size: [1.1, 0.7]}
workspace: {center: [0, 0], size: [0.675, 0.615]}
"""


def test_user_workcell_file(tmp_path):
    (tmp_path / "robot.xml").write_text("<mujoco/>")
    p = tmp_path / "workcell.yaml"
    p.write_text(WORKCELL)
    wc = load_workcell(p)
    assert wc.name == "mine" and wc.arms["left"].joints == ("a", "b") and wc.model_path == (tmp_path / "robot.xml").resolve()
    assert wc.workspace.contains([[0.3, 0.3], [0.4, 0.0]]).tolist() == [True, False]
    p.write_text(WORKCELL.replace("home: [0, 0]}\n  right", "home: [0]}\n  right"))
    with pytest.raises(InputError, match=r"arms.left.home.*expected 2 finite numbers"):
        load_workcell(p)
    p.write_text(WORKCELL.replace("model: robot.xml", "model: nothere.xml"))
    with pytest.raises(InputError, match="field 'model'.*not found"):
        load_workcell(p)


def test_unknown_workcell_name_lists_builtins():
    with pytest.raises(UnknownNameError, match="unknown workcell"):
        load_workcell("no-such-cell")


def test_a_generated_builtin_loads_by_name_and_is_written_once(tmp_path, monkeypatch):
    pytest.importorskip("cmeel", reason="example-robot-data (extra 'robots') is not installed")
    from bidemosyn.workcell import resolve_workcell, workcell_names

    monkeypatch.setenv("BIDEMOSYN_CACHE", str(tmp_path))
    assert "panda-pair" in workcell_names()
    path = resolve_workcell("panda-pair")
    assert path.parent == tmp_path / "workcells" / "panda-pair"
    mtime = path.stat().st_mtime_ns
    wc = load_workcell("panda-pair")
    assert wc.name == "panda-pair" and len(wc.arms["left"].joints) == 7 and wc.model_path.is_file()
    assert path.stat().st_mtime_ns == mtime  # same content: not rewritten


def test_an_unknown_workcell_lists_the_generated_names_too():
    with pytest.raises(UnknownNameError, match="panda-pair"):
        load_workcell("no-such-cell")


def test_validation_thresholds_load_with_defaults_and_in_their_units(tmp_path):
    (tmp_path / "robot.xml").write_text("<mujoco/>")
    p = tmp_path / "workcell.yaml"
    p.write_text(WORKCELL)
    v = load_workcell(p).validation
    assert (v.min_singular_value, v.check_sweep) == (0.005, 0.06)
    assert (v.plan_clearance, v.contact_depth, v.ik_rot_weight) == (0.005, 0.001, 0.3)
    assert v.arm_clearance == 0.005
    p.write_text(WORKCELL + "validation: {plan_clearance: 0.01, contact_depth: 0.002, ik_rot_weight: 0.5, "
                 "arm_clearance: 0.008}\n")
    v = load_workcell(p).validation
    assert (v.plan_clearance, v.contact_depth, v.ik_rot_weight, v.arm_clearance) == (0.01, 0.002, 0.5, 0.008)
    p.write_text(WORKCELL + "validation: {plan_clearance: abc}\n")
    with pytest.raises(InputError, match="validation.plan_clearance"):
        load_workcell(p)
    p.write_text(WORKCELL + "validation: {min_singular_value: 0.002}\n")
    assert load_workcell(p).validation.min_singular_value == 0.002
    p.write_text(WORKCELL + "validation: {min_singular_value: -1}\n")
    with pytest.raises(InputError, match="field 'validation.min_singular_value'.*positive"):
        load_workcell(p)
    p.write_text(WORKCELL + "validation: {singularity: 0.1}\n")
    with pytest.raises(InputError, match="unknown key.*singularity"):
        load_workcell(p)


def test_an_obsolete_key_loads_with_a_warning_naming_file_and_key(tmp_path):
    (tmp_path / "robot.xml").write_text("<mujoco/>")
    p = tmp_path / "workcell.yaml"
    p.write_text(WORKCELL.replace("home: [0, 0]}\n  right", "home: [0, 0], finger_length: 0.05}\n  right")
                 + "min_manipulability: 0.001\n")
    with pytest.warns(UserWarning) as record:
        wc = load_workcell(p)
    messages = [str(w.message) for w in record]
    assert any(str(p) in m and "'min_manipulability'" in m and "min_singular_value" in m for m in messages)
    assert any(str(p) in m and "'arms.left.finger_length'" in m for m in messages)
    assert "min_manipulability" not in wc.extra and wc.validation.min_singular_value == 0.005
