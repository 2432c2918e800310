"""RGB-D from the peer's ``top`` camera (640 x 480) and its pinhole model.

MuJoCo cameras look along -z with y up; captures use OpenCV axes, so
``R_world_cv = R_world_mj @ diag(1, -1, -1)``; ``f = (H / 2) / tan(fovy / 2)`` with the
principal point at the image centre (pixel-centre coordinates), as ``twin/render``.
"""

from __future__ import annotations

import mujoco
import numpy as np

from ...capture import Camera
from ...errors import SystemSetupError
from ...geometry import make_T

CAMERA, WIDTH, HEIGHT = "top", 640, 480
_FLIP = np.diag([1.0, -1.0, -1.0])


def camera_model(model: mujoco.MjModel, data: mujoco.MjData, camera: str = CAMERA) -> Camera:
    """The MuJoCo camera (after ``mj_forward``) as a :class:`Camera` with K and T_world_camera."""
    cam = model.camera(camera).id
    f = (HEIGHT / 2) / np.tan(np.deg2rad(model.cam_fovy[cam]) / 2)
    K = np.array([[f, 0, (WIDTH - 1) / 2], [0, f, (HEIGHT - 1) / 2], [0, 0, 1.0]])
    R = data.cam_xmat[cam].reshape(3, 3) @ _FLIP
    return Camera(WIDTH, HEIGHT, K, make_T(R, data.cam_xpos[cam].copy()))


class TopCamera:
    """One offscreen renderer per model: ``render()`` gives uint8 RGB and float32 metric
    depth (NaN where no surface)."""

    def __init__(self, model: mujoco.MjModel):
        try:
            self.renderer = mujoco.Renderer(model, HEIGHT, WIDTH)
        except Exception as exc:  # no GL context
            raise SystemSetupError(f"cannot create an OpenGL context for rendering ({exc}); set MUJOCO_GL=egl "
                                   "(GPU or Mesa) or MUJOCO_GL=osmesa") from None
        self.far = model.vis.map.zfar * model.stat.extent

    def render(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        r = self.renderer
        r.disable_depth_rendering()
        r.update_scene(data, CAMERA)
        rgb = r.render().copy()
        r.enable_depth_rendering()
        r.update_scene(data, CAMERA)
        depth = r.render().astype(np.float32)
        r.disable_depth_rendering()
        depth[~np.isfinite(depth) | (depth >= 0.999 * self.far)] = np.nan
        return rgb, depth

    def close(self) -> None:
        self.renderer.close()
