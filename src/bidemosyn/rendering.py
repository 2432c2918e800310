"""Headless rendering set-up: MuJoCo through EGL, with a clear message when it is missing."""

from __future__ import annotations

import functools
import os

from .errors import SystemSetupError

SYSTEM_PACKAGES = "libegl1 libgl1 libgles2 libgl1-mesa-dri (Debian/Ubuntu: apt-get install ...)"


def configure_gl() -> str:
    """Default MuJoCo to EGL when no display is set; returns the backend in use."""
    if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
        os.environ["MUJOCO_GL"] = "egl"
    return os.environ.get("MUJOCO_GL", "glfw")


@functools.cache
def check_rendering() -> None:
    """Render one tiny frame; raise :class:`SystemSetupError` naming the packages if it fails."""
    backend = configure_gl()
    try:
        import mujoco

        model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='1 1 .1' type='plane'/></worldbody></mujoco>")
        with mujoco.Renderer(model, 8, 8) as r:
            r.update_scene(mujoco.MjData(model))
            r.render()
    except Exception as exc:  # the GL stack raises many types
        raise SystemSetupError(
            f"headless rendering with MUJOCO_GL={backend} failed ({type(exc).__name__}: {exc}); "
            f"install the EGL/Mesa system packages {SYSTEM_PACKAGES}, or set MUJOCO_GL=osmesa"
        ) from None
