"""Render a capture (RGB + metric depth) of a scene from the workcell camera.

MuJoCo cameras look along their -z axis with y up; captures use OpenCV axes (x right,
y down, z forward), so ``R_world_cv = R_world_mj @ diag(1, -1, -1)``. The intrinsics follow
from the vertical field of view: ``f = (H / 2) / tan(fovy / 2)``, principal point at the
image centre in pixel-centre coordinates, ``((W - 1) / 2, (H - 1) / 2)``.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from ..capture import Camera, Capture
from ..errors import SystemSetupError
from ..geometry import make_T
from .scene import Scene

_FLIP = np.diag([1.0, -1.0, -1.0])


def camera_model(scene: Scene) -> Camera:
    """The workcell camera of ``scene`` as a pinhole :class:`Camera` (OpenCV axes)."""
    m, d = scene.model, scene.data
    cfg = scene.workcell.camera
    cam = m.camera(cfg.name).id
    f = (cfg.height / 2) / np.tan(np.deg2rad(m.cam_fovy[cam]) / 2)
    K = np.array([[f, 0, (cfg.width - 1) / 2], [0, f, (cfg.height - 1) / 2], [0, 0, 1.0]])
    R = d.cam_xmat[cam].reshape(3, 3) @ _FLIP
    return Camera(cfg.width, cfg.height, K, make_T(R, d.cam_xpos[cam]))


class _Renderer:
    """One offscreen GL context (of one thread); one ``MjrContext`` for the current model."""

    def __init__(self, width: int, height: int):
        import mujoco

        try:
            self.gl = mujoco.GLContext(width, height)
            self.gl.make_current()
        except Exception as exc:  # no GL: say how to fix it
            raise SystemSetupError(
                f"cannot create an OpenGL context for rendering ({exc}); set MUJOCO_GL=egl (GPU or "
                "Mesa) or MUJOCO_GL=osmesa"
            ) from None
        self.size = (width, height)
        self.model_id = -1
        self.con = self.scn = None
        self.rgb = np.zeros((height, width, 3), np.uint8)
        self.depth = np.zeros((height, width), np.float32)

    def bind(self, model: Any) -> None:
        import mujoco

        if id(model) == self.model_id:
            return
        if self.con is not None:
            self.con.free()
        model.vis.quality.shadowsize = min(int(model.vis.quality.shadowsize), SHADOW_SIZE)
        self.con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.con)
        self.scn = mujoco.MjvScene(model, maxgeom=2000)
        self.model_id = id(model)

    def render(self, model: Any, data: Any, camera: str) -> tuple[np.ndarray, np.ndarray]:
        import mujoco

        self.gl.make_current()
        self.bind(model)
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        cam.fixedcamid = model.camera(camera).id
        mujoco.mjv_updateScene(model, data, mujoco.MjvOption(), None, cam, mujoco.mjtCatBit.mjCAT_ALL, self.scn)
        self.scn.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = int(SHADOWS)
        rect = mujoco.MjrRect(0, 0, *self.size)
        mujoco.mjr_render(rect, self.scn, self.con)
        mujoco.mjr_readPixels(self.rgb, self.depth, rect, self.con)
        # OpenGL rows run bottom-up; the depth buffer is non-linear in [0, 1]
        rgb = np.flipud(self.rgb).copy()
        extent = model.stat.extent
        near, far = model.vis.map.znear * extent, model.vis.map.zfar * extent
        z = np.flipud(self.depth).astype(np.float64)
        depth = (near / (1 - z * (1 - near / far))).astype(np.float32)
        depth[(z >= 1.0) | ~np.isfinite(depth)] = np.nan
        return rgb, depth


SHADOWS = False     # cast shadows: about 2.5x the render time on a CPU rasteriser (Mesa llvmpipe)
SHADOW_SIZE = 1024  # shadow map texels when SHADOWS is on
_THREAD = threading.local()  # each thread's renderers: an OpenGL context is current in one thread only


def _renderers() -> dict[tuple[int, int], _Renderer]:
    """This thread's renderers by image size (made on first use)."""
    cache = getattr(_THREAD, "renderers", None)
    if cache is None:
        cache = _THREAD.renderers = {}
    return cache


def render_rgbd(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """(H, W, 3) uint8 RGB and (H, W) float32 depth in metres (NaN: no surface), by this
    thread's renderer of the camera's image size."""
    cfg = scene.workcell.camera
    key = (cfg.width, cfg.height)
    cache = _renderers()
    if key not in cache:
        cache[key] = _Renderer(*key)
    return cache[key].render(scene.model, scene.data, cfg.name)


def release_renderers() -> None:
    """Free this thread's renderers and their OpenGL contexts: a context left current in a
    thread that ends stays bound to it (a thread that stops rendering calls this first)."""
    cache = _renderers()
    for r in cache.values():
        if r.con is not None:
            r.con.free()
        r.gl.free()
    cache.clear()


def render_capture(scene: Scene, meta: dict[str, Any] | None = None) -> Capture:
    """A :class:`Capture` of the scene as it is now, with the arms' joints recorded."""
    import mujoco

    mujoco.mj_forward(scene.model, scene.data)
    rgb, depth = render_rgbd(scene)
    joints = {arm: scene.joints(arm) for arm in scene.arms}
    return Capture(rgb=rgb, depth=depth, camera=camera_model(scene), meta=dict(meta or {}), robot_joints=joints)
