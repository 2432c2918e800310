"""The capture dir: one RGB-D frame of the workcell with its camera model.

Layout (docs/formats.md):
- ``rgb.png``: H x W x 3 uint8.
- ``depth.png`` (uint16 millimetres, 0 = invalid) or ``depth.npy`` (float32 metres).
- ``camera.json``: ``width``, ``height``, ``K`` (3x3), ``T_world_camera`` (4x4, OpenCV axes:
  x right, y down, z forward).
- optional ``meta.json`` (task, cell, orientation index, instance names) and
  ``robot_state.json`` (``{"joints": {"left": [...], "right": [...]}}``, radians).
- twin captures only: ``gt.json``. The pipeline never reads it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from PIL import Image

from .geometry import T_inv
from .readers import as_array, as_transform, read_bytes, read_json, require, write_json_atomic
from .errors import InputError

DEPTH_PNG_SCALE = 1000.0  # depth.png stores millimetres
DEPTH_RANGE_M = (0.01, 100.0)
"""The median valid depth (m) of a capture must lie in this range: no depth camera sees a
scene closer than 1 cm or farther than 100 m, so a median outside it means the values are in
other units (millimetres in ``depth.npy``, metres in ``depth.png``)."""
NPY_MAGIC = b"\x93NUMPY"


@dataclass(frozen=True)
class Camera:
    """A pinhole camera.

    Attributes:
        width, height: image size in pixels.
        K: intrinsics (3, 3).
        T_world_camera: camera pose (4, 4) in the world frame, OpenCV axes.
    """

    width: int
    height: int
    K: np.ndarray
    T_world_camera: np.ndarray

    def to_json(self) -> dict[str, Any]:
        return {
            "width": int(self.width),
            "height": int(self.height),
            "K": np.asarray(self.K).tolist(),
            "T_world_camera": np.asarray(self.T_world_camera).tolist(),
        }

    @staticmethod
    def from_json(data: Any, path: Path) -> "Camera":
        width = require(data, "width", path, "")
        height = require(data, "height", path, "")
        for key, val in (("width", width), ("height", height)):
            if not isinstance(val, int) or val <= 0:
                raise InputError(f"expected a positive integer, got {val!r}", path, key)
        K = as_array(require(data, "K", path, ""), (3, 3), path, "K")
        if K[0, 0] <= 0 or K[1, 1] <= 0 or not np.allclose(K[2], [0, 0, 1]):
            raise InputError("expected positive focal lengths and last row [0, 0, 1]", path, "K")
        T = as_transform(require(data, "T_world_camera", path, ""), path, "T_world_camera")
        return Camera(width, height, K, T)


@dataclass
class Capture:
    """One RGB-D frame.

    Attributes:
        rgb: (H, W, 3) uint8.
        depth: (H, W) float32 metres, NaN where invalid.
        camera: the camera model.
        meta: contents of ``meta.json`` (may be empty).
        robot_joints: arm name -> joint positions (rad) at capture time, if recorded.
        path: the directory it was loaded from, if any.
    """

    rgb: np.ndarray
    depth: np.ndarray
    camera: Camera
    meta: dict[str, Any] = field(default_factory=dict)
    robot_joints: dict[str, np.ndarray] | None = None
    path: Path | None = None

    @property
    def name(self) -> str:
        return self.path.name if self.path is not None else "<memory>"


class Projection(NamedTuple):
    """Pixels of world points: ``uv`` (N, 2) float pixel coordinates, ``z`` (N,) depth (m)
    along the optical axis, ``visible`` (N,) True in front of the camera."""

    uv: np.ndarray
    z: np.ndarray
    visible: np.ndarray


def project(camera: Camera, p_world: np.ndarray) -> Projection:
    """Project (N, 3) world points through ``camera`` (``K``, ``T_world_camera``, OpenCV axes)."""
    p_world = np.asarray(p_world, float).reshape(-1, 3)
    T_camera_world = T_inv(np.asarray(camera.T_world_camera, float))
    p_cam = p_world @ T_camera_world[:3, :3].T + T_camera_world[:3, 3]
    z = p_cam[:, 2]
    uvw = p_cam @ np.asarray(camera.K, float).T
    uv = uvw[:, :2] / np.where(np.abs(z) > 1e-9, z, 1e-9)[:, None]
    return Projection(uv, z, z > 1e-6)


class PixelRays(NamedTuple):
    """Viewing rays of pixels: ``origin`` (3,) the camera centre (world), ``d_world`` (N, 3)
    the rays' directions (world), each scaled to unit camera z (a ray reaches camera depth
    1 m at its length), and ``norm`` (N,) their lengths (m per metre of camera depth)."""

    origin: np.ndarray
    d_world: np.ndarray
    norm: np.ndarray

    @property
    def unit(self) -> np.ndarray:
        """(N, 3) the directions scaled to unit length."""
        return self.d_world / self.norm[:, None]


def ray_coords(K: np.ndarray, v: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The normalised image coordinates ``K^-1 [u, v, 1] = (x, y, 1)`` of pixels at row
    ``v`` and column ``u`` (any matching shapes, float pixel coordinates)."""
    K = np.asarray(K, float)
    return (u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1]


def pixel_rays(K: np.ndarray, T_world_camera: np.ndarray, v: np.ndarray, u: np.ndarray) -> PixelRays:
    """The world viewing rays (:class:`PixelRays`) of pixels at rows ``v`` (N,) and columns
    ``u`` (N,) (float pixel coordinates) of a camera with intrinsics ``K`` (3, 3) and pose
    ``T_world_camera`` (4, 4), OpenCV axes."""
    T = np.asarray(T_world_camera, float)
    x, y = ray_coords(K, np.asarray(v, float).ravel(), np.asarray(u, float).ravel())
    d_cam = np.stack([x, y, np.ones_like(x)], axis=1)
    return PixelRays(T[:3, 3].copy(), d_cam @ T[:3, :3].T, np.linalg.norm(d_cam, axis=1))


def load_capture(directory: str | Path) -> Capture:
    """Load and validate a capture dir; every problem raises :class:`InputError`."""
    d = Path(directory)
    if not d.is_dir():
        raise InputError("capture directory not found", d)
    camera = Camera.from_json(read_json(d / "camera.json"), d / "camera.json")
    rgb = _read_rgb(d / "rgb.png", camera)
    depth = _read_depth(d, camera)
    meta: dict[str, Any] = {}
    if (d / "meta.json").exists():
        meta = read_json(d / "meta.json")
        if not isinstance(meta, dict):
            raise InputError("expected a JSON object", d / "meta.json")
    joints = None
    rs = d / "robot_state.json"
    if rs.exists():
        data = require(read_json(rs), "joints", rs, "")
        if not isinstance(data, dict):
            raise InputError("expected an object mapping arm name to joint list", rs, "joints")
        joints = {k: as_array(v, (None,), rs, f"joints.{k}") for k, v in data.items()}
    return Capture(rgb=rgb, depth=depth, camera=camera, meta=meta, robot_joints=joints, path=d)


def check_robot_joints(capture: Capture, workcell: Any) -> None:
    """The capture's ``robot_state.json`` must fit the workcell's arms: one angle (rad) per
    arm joint, arms named as in the workcell file. Raises :class:`InputError` naming the file
    and field (``joints.left``) otherwise; a capture without joints passes."""
    if not capture.robot_joints:
        return
    rs = (capture.path / "robot_state.json") if capture.path is not None else None
    for arm, q in capture.robot_joints.items():
        if arm not in workcell.arms:
            raise InputError(f"unknown arm {arm!r}; the workcell's arms: {', '.join(workcell.arms)}", rs,
                             f"joints.{arm}")
        n = len(workcell.arms[arm].joints)
        if len(q) != n:
            raise InputError(f"expected {n} joint angles (rad) for arm {arm!r} of workcell {workcell.name!r}, "
                             f"got {len(q)}", rs, f"joints.{arm}")


def _save_png(path: Path, image: np.ndarray, level: int | None) -> None:
    """``image`` (H, W, 3) uint8 RGB or (H, W) uint16 as a PNG: by PIL, or by OpenCV at zlib
    ``level`` (the same pixels; level 1 writes a few times faster than PIL's default)."""
    if level is None:
        Image.fromarray(image).save(path)
        return
    import cv2

    ok, data = cv2.imencode(".png", image[:, :, ::-1] if image.ndim == 3 else image,
                            [cv2.IMWRITE_PNG_COMPRESSION, int(level)])
    if not ok:
        raise OSError(f"{path}: OpenCV could not encode the PNG")
    with open(path, "wb") as f:
        f.write(data.tobytes())


def save_capture(capture: Capture, directory: str | Path, *, depth_format: str = "png",
                 png_level: int | None = None) -> Path:
    """Write a capture dir. ``depth_format`` is ``png`` (uint16 mm) or ``npy`` (float32 m);
    ``png_level``: the PNGs' zlib level, written by OpenCV (None: PIL's default)."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    _save_png(d / "rgb.png", np.ascontiguousarray(capture.rgb, dtype=np.uint8), png_level)
    depth = np.asarray(capture.depth, dtype=np.float32)
    if depth_format == "png":
        _save_png(d / "depth.png", depth_png_mm(depth), png_level)
    elif depth_format == "npy":
        np.save(d / "depth.npy", depth)
    else:
        raise InputError(f"depth_format must be 'png' or 'npy', got {depth_format!r}")
    write_json_atomic(d / "camera.json", capture.camera.to_json())
    if capture.meta:
        write_json_atomic(d / "meta.json", capture.meta)
    if capture.robot_joints is not None:
        joints = {k: np.asarray(v).tolist() for k, v in capture.robot_joints.items()}
        write_json_atomic(d / "robot_state.json", {"joints": joints})
    return d


def depth_png_mm(depth: np.ndarray) -> np.ndarray:
    """(H, W) uint16 of ``depth.png``: depth (metres) rounded to whole millimetres, clipped to
    65535, 0 where there is none (NaN, inf)."""
    depth = np.asarray(depth, dtype=np.float32)
    mm = np.where(np.isfinite(depth), np.round(depth * DEPTH_PNG_SCALE), 0)
    return np.clip(mm, 0, 65535).astype(np.uint16)


def as_saved(capture: Capture, path: Path | None = None) -> Capture:
    """``capture`` as :func:`load_capture` reads it back from the dir :func:`save_capture`
    writes with ``depth.png``, without the round trip: depth (metres, float32) in whole
    millimetres and NaN where there is none, the camera, ``meta`` and joints (rad) through
    their JSON text; ``path``: the dir it stands for."""
    camera = Camera.from_json(json.loads(json.dumps(capture.camera.to_json())), path)
    meta = json.loads(json.dumps(capture.meta)) if capture.meta else {}
    joints = None
    if capture.robot_joints is not None:
        joints = {k: np.asarray(json.loads(json.dumps(np.asarray(v).tolist())), dtype=float)
                  for k, v in capture.robot_joints.items()}
    rgb = np.array(capture.rgb, dtype=np.uint8, order="C")
    return Capture(rgb=rgb, depth=_mm_to_m(depth_png_mm(capture.depth)), camera=camera, meta=meta,
                   robot_joints=joints, path=path)


def _imread(path: Path, flags: int) -> np.ndarray:
    """Decode an image: :func:`_png_decode` when it gives the layout OpenCV would, else
    OpenCV (any format; OpenCV is about twice as fast as PIL on 960x540 PNGs)."""
    import cv2

    img = _png_decode(path, 3 if flags == cv2.IMREAD_COLOR_RGB else 2)
    if img is None:
        img = cv2.imread(str(path), flags)
    if img is None:
        raise InputError("not a readable PNG image", path)
    return img


def _png_decode(path: Path, ndim: int) -> np.ndarray | None:
    """The PNG at ``path`` decoded by imagecodecs (libpng with zlib-ng: 1.3x faster than
    OpenCV on an RGB capture, 1.6x on a 16-bit depth image, the same arrays) when it is
    installed and the image has the layout the caller wants (``ndim`` 3: 8-bit RGB; 2: one
    channel); None otherwise (OpenCV then converts or reports it)."""
    try:
        from imagecodecs import png_decode
    except ImportError:
        return None
    try:
        img = png_decode(path.read_bytes())
    except Exception:  # not a PNG, truncated, ...: OpenCV decides
        return None
    if img.ndim != ndim or (ndim == 3 and (img.shape[2] != 3 or img.dtype != np.uint8)):
        return None
    return img


def _read_rgb(path: Path, camera: Camera) -> np.ndarray:
    import cv2

    if not path.is_file():
        raise InputError("file not found", path)
    rgb = _imread(path, cv2.IMREAD_COLOR_RGB)  # decoded as RGB: no channel-flip copy
    if rgb.shape[:2] != (camera.height, camera.width):
        raise InputError(
            f"image is {rgb.shape[1]}x{rgb.shape[0]}, camera.json says "
            f"{camera.width}x{camera.height}",
            path,
        )
    return rgb


def _mm_to_m(raw: np.ndarray) -> np.ndarray:
    """Depth in millimetres (0 = invalid) to float32 metres, NaN where invalid: one
    conversion pass and an in-place divide (faster than a 65536-entry look-up table, whose
    gathers miss the cache)."""
    depth = raw.astype(np.float32)
    depth /= np.float32(DEPTH_PNG_SCALE)
    depth[raw == 0] = np.nan
    return depth


def _check_depth_units(sample: np.ndarray, per_metre: float, path: Path, unit: str) -> None:
    """An error when the median valid value of a depth ``sample`` (``per_metre`` units per
    metre) lies outside :data:`DEPTH_RANGE_M`: the file holds other units than ``unit``."""
    valid = sample[np.isfinite(sample) & (sample > 0)]
    if valid.size == 0:
        return
    median_m = float(np.median(valid)) / per_metre
    low, high = DEPTH_RANGE_M
    if not low <= median_m <= high:
        raise InputError(f"median depth reads as {median_m:g} m, outside the {low:g}-{high:g} m of any depth "
                         f"camera; expected depth in {unit}", path)


def _read_depth(d: Path, camera: Camera) -> np.ndarray:
    png, npy = d / "depth.png", d / "depth.npy"
    if png.is_file():
        import cv2

        raw = _imread(png, cv2.IMREAD_UNCHANGED)
        if raw.ndim != 2 or raw.dtype not in (np.uint16, np.int32):
            bits = f"{raw.dtype.itemsize * 8}-bit" if raw.dtype.kind in "ui" else str(raw.dtype)
            chans = "single-channel" if raw.ndim == 2 else f"{raw.shape[2]}-channel"
            raise InputError(f"a {chans} {bits} PNG; expected a single-channel 16-bit PNG (uint16) of depth in "
                             "millimetres, 0 = no depth", png)
        depth = _mm_to_m(raw)
        src = png
        any_valid = bool(raw.any())  # 0 mm is the only invalid value: the raw image tells (cheaper)
        if any_valid:
            _check_depth_units(raw[::8, ::8], DEPTH_PNG_SCALE, png, "millimetres (uint16)")
    elif npy.is_file():
        if read_bytes(npy)[:len(NPY_MAGIC)] != NPY_MAGIC:
            raise InputError("not a NumPy .npy file; expected a 2-D float32 array of depth in metres "
                             "(numpy.save)", npy)
        try:
            arr = np.load(npy, allow_pickle=False)
        except (ValueError, OSError, EOFError):
            raise InputError("a damaged or non-numeric .npy file; expected a 2-D float32 array of depth in "
                             "metres (numpy.save)", npy) from None
        if arr.dtype.kind != "f":
            raise InputError(f"holds {arr.dtype} values; expected float32 depth in metres (a uint16 image in "
                             "millimetres goes in depth.png)", npy)
        if arr.ndim != 2:
            raise InputError(f"expected a 2-D float32 array of depth in metres, got shape {arr.shape}", npy)
        depth = arr.astype(np.float32)
        depth = np.where(depth > 0, depth, np.nan).astype(np.float32)
        src = npy
        any_valid = bool(np.any(np.isfinite(depth)))
        if any_valid:
            _check_depth_units(depth[::8, ::8], 1.0, npy, "metres (float32)")
    else:
        raise InputError("missing depth: expected depth.png (uint16 mm) or depth.npy (float32 m)", d)
    if depth.shape != (camera.height, camera.width):
        raise InputError(
            f"depth is {depth.shape[1]}x{depth.shape[0]}, camera.json says "
            f"{camera.width}x{camera.height}",
            src,
        )
    if not any_valid:
        raise InputError("depth has no valid pixel", src)
    return depth
