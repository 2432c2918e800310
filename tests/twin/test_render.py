import numpy as np
import pytest

from bidemosyn.geometry import T_inv, transform_points
from bidemosyn.twin.render import render_capture


def test_capture_is_960x540_with_metric_depth_and_opencv_extrinsics(make_scene):
    scene = make_scene("plugpen")
    cap = render_capture(scene)
    assert cap.rgb.shape == (540, 960, 3) and cap.rgb.dtype == np.uint8
    assert cap.depth.shape == (540, 960) and cap.depth.dtype == np.float32
    T = cap.camera.T_world_camera
    assert T[2, 3] == pytest.approx(1.0, abs=0.01)  # 1 m above the table
    assert T[1, 3] < -0.3  # over the long edge on the y < 0 side
    assert T[:3, 2] @ [0, 0, -1] > 0.3  # OpenCV z (forward) looks down at the table
    assert np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-6)
    assert set(cap.robot_joints) == {"left", "right"}


@pytest.mark.parametrize("task", ["plugpen", "unscrew"])
def test_object_centres_project_onto_their_own_pixels_at_their_depth(make_scene, task):
    scene = make_scene(task)
    cap = render_capture(scene)
    for name in scene.objects:
        p_cam = transform_points(T_inv(cap.camera.T_world_camera), scene.object_pose(name)[:3, 3])
        u, v, w = cap.camera.K @ p_cam
        u, v = int(round(u / w)), int(round(v / w))
        # the surface seen there is in front of the centre by at most the object's half-size
        half = max(scene.objects[name].instance.size) / 2
        assert p_cam[2] - half - 0.01 < cap.depth[v, u] <= p_cam[2] + 0.01
    table = cap.depth[520, 480]  # bottom middle of the image: the table's front edge region
    assert np.isfinite(table) and 0.8 < table < 2.5


def test_a_thread_renders_with_contexts_of_its_own(make_scene):
    """An OpenGL context is current in one thread only: a renderer made in a thread that
    ended without releasing it is not reused by the next thread, which renders the same."""
    import threading

    from bidemosyn.twin import render

    scene = make_scene("pouring")
    out = {}

    def other():
        out["rgb"], out["depth"] = render.render_rgbd(scene)  # left current in this thread

    t = threading.Thread(target=other)
    t.start()
    t.join()
    rgb, depth = render.render_rgbd(scene)
    assert np.array_equal(rgb, out["rgb"]) and np.array_equal(np.isnan(depth), np.isnan(out["depth"]))
    render.release_renderers()
    assert render.render_rgbd(scene)[0].shape == rgb.shape  # made again after a release
