import numpy as np

from bidemosyn.twin.thread import engaged, turns


def _twist(scene, torque, seconds):
    cap = scene.model.body(scene.objects["bottle"].parts["cap"]).id
    bottle = scene.model.body("bottle").id
    for _ in range(int(seconds / 0.02)):
        scene.data.xfrc_applied[cap, 5] = torque
        scene.data.xfrc_applied[bottle, 5] = -torque  # hold the bottle against the reaction
        scene.step(10)


def test_counter_clockwise_turns_raise_the_cap_until_the_thread_runs_out(make_scene):
    scene = make_scene("unscrew")
    th = scene.threads["bottle"]
    rise0 = scene.data.qpos[th.qadr_rise]
    _twist(scene, 0.08, 0.3)
    assert engaged(scene.data, th) and 0 < turns(scene.data, th) < 1
    lead = scene.objects["bottle"].instance.pitch / (2 * np.pi)
    assert abs((scene.data.qpos[th.qadr_rise] - rise0) - lead * scene.data.qpos[th.qadr_turn]) < 6e-4
    _twist(scene, 0.08, 1.5)
    assert not engaged(scene.data, th) and turns(scene.data, th) >= 0.99


def test_the_cap_cannot_be_screwed_tighter(make_scene):
    scene = make_scene("unscrew")
    th = scene.threads["bottle"]
    _twist(scene, -0.08, 0.5)
    assert engaged(scene.data, th)
    assert turns(scene.data, th) > -0.01


def test_a_released_cap_rests_on_the_bottle_rather_than_falling_through(make_scene):
    scene = make_scene("unscrew")
    th = scene.threads["bottle"]
    scene.data.eq_active[th.eq_ids] = 0
    scene.step(500)
    cap = scene.body_pose(scene.objects["bottle"].parts["cap"])
    top = scene.object_pose("bottle")[2, 3] + scene.objects["bottle"].instance.size[2] / 2
    assert cap[2, 3] > top - 0.02
