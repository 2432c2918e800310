"""One stored episode drawn on the image of the capture it was synthesized from.

>>> view = load_episode_view("runs/pouring", 0, captures="captures/")
>>> img = episode_png(view)                  # (H, W, 3) uint8, the capture's size
>>> write_png(img, "episode0.png")           # refuses an existing file
>>> img = episode_png(view_of_episode(episode, capture, "primary"))   # an Episode still in memory

The picture shows both arms' adapted TCP paths (the dense trajectory's TCP positions by
forward kinematics, one colour per arm), the keyposes (a filled disc where the gripper is
closed, a ring where it is open, numbered in order), and each perceived object's frame
axes (x red, y green, z blue) at its recorded ``T_world_obj``, with its name. Everything
is projected through the capture's camera (``K``, ``T_world_camera``, OpenCV axes).
``bidemosyn dataset view`` writes it; :func:`episode_png` serves any caller that has an
:class:`EpisodeView`.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ..capture import Capture, load_capture, project
from ..demo import ARMS
from ..errors import InputError
from ..geometry import pose7_to_T

if TYPE_CHECKING:
    from .episode import Episode

ARM_COLOURS = {"left": (255, 140, 0), "right": (0, 190, 255)}
"""RGB colour of each arm's path and keyposes."""
AXIS_COLOURS = ((255, 0, 0), (0, 200, 0), (0, 0, 255))
"""RGB colours of an object's x, y and z axes."""
AXIS_LENGTH_M = 0.06
CAPTURES_KEY = "captures_dir"
"""The ``dataset.json`` key of the captures folder the dataset was synthesized from."""


class EpisodeView(NamedTuple):
    """What a picture of one episode shows, in the world frame (K keyposes, T dense steps).

    Attributes:
        index: the episode's index in the dataset (reader order).
        capture: the capture it was synthesized from (its ``rgb.png``, camera and depth).
        p_world_tcp: arm name -> (T, 3) world TCP positions (m) along the episode's path:
            the dense trajectory when the format stores one, else the keyposes.
        dense: True when ``p_world_tcp`` comes from the dense trajectory.
        T_world_tcp: (K, 2, 4, 4) the keyposes' TCP poses of (left, right).
        gripper: (K, 2) the keyposes' gripper commands (0 open, 1 closed).
        joints: (K, 2, J) the keyposes' joints (rad).
        dense_joints: (T, 2, J) the dense joint trajectory (rad), or None.
        T_world_obj: object name -> (4, 4) perceived pose as the dataset records it.
        point_cloud: (P, 6) the episode's stored cloud, xyz world (m) and rgb in [0, 1].
        workcell: the workcell file or name the dataset records (``dataset.json``), or None.
    """

    index: int
    capture: Capture
    p_world_tcp: dict[str, np.ndarray]
    dense: bool
    T_world_tcp: np.ndarray
    gripper: np.ndarray
    joints: np.ndarray
    dense_joints: np.ndarray | None
    T_world_obj: dict[str, np.ndarray]
    point_cloud: np.ndarray
    workcell: str | None


def dataset_info(dataset: str | Path) -> dict[str, Any]:
    """The content of ``dataset.json`` ({} when there is none); an unreadable one is an
    :class:`InputError` naming it."""
    path = Path(dataset) / "dataset.json"
    if not path.exists():
        return {}
    try:
        info = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise InputError(f"not readable JSON ({exc})", path) from None
    if not isinstance(info, dict):
        raise InputError("expected a JSON object", path)
    return info


def find_capture_dir(dataset: str | Path, capture: str, captures: str | Path | None = None) -> Path:
    """The capture dir an episode was synthesized from: ``captures / capture`` when
    ``captures`` is given, else under the folder ``dataset.json["captures_dir"]`` records.
    An :class:`InputError` names what is missing."""
    if captures is not None:
        d = Path(captures) / capture
        if not (d / "rgb.png").is_file():
            raise InputError(f"capture {capture!r} of the episode not found here (no rgb.png); give the captures "
                             "folder the dataset was synthesized from", d)
        return d
    info_path = Path(dataset) / "dataset.json"
    recorded = dataset_info(dataset).get(CAPTURES_KEY)
    if not recorded:
        raise InputError(f"records no captures folder: give --captures DIR, the folder that holds {capture!r}",
                         info_path, CAPTURES_KEY)
    d = Path(recorded) / capture
    if not (d / "rgb.png").is_file():
        raise InputError(f"capture {capture!r} not found under the recorded captures folder {recorded} (no "
                         f"{d / 'rgb.png'}): give --captures DIR", info_path, CAPTURES_KEY)
    return d


def load_episode_view(dataset: str | Path, index: int = 0, captures: str | Path | None = None,
                      format: str | None = None) -> EpisodeView:
    """Episode ``index`` of ``dataset`` with its capture and its TCP path by forward
    kinematics on the dataset's workcell. Raises :class:`InputError` for an index out of
    range (naming the count), a capture that cannot be found, or a workcell that does not
    load."""
    from .reader import open_dataset

    with open_dataset(dataset, format) as ds:
        n = len(ds)
        if not 0 <= index < n:
            have = f"the dataset has {n} episode(s), 0..{n - 1}" if n else "the dataset has no episode"
            raise InputError(f"episode {index} (--episode) out of range: {have}", dataset)
        ep = ds.episode(index)
    capture = load_capture(find_capture_dir(dataset, ep.capture, captures))
    info_path = Path(dataset) / "dataset.json"
    return episode_view(index, capture, ep.tcp_pose, ep.gripper, ep.joints, ep.dense_joints, ep.objects or {},
                        ep.point_cloud, dataset_info(dataset).get("workcell"), info_path)


def view_of_episode(episode: "Episode", capture: Capture, workcell: str | Path, index: int = 0) -> EpisodeView:
    """The view of an :class:`~bidemosyn.dataset.episode.Episode` still in memory (the one
    just saved, say) on its ``capture``; ``workcell`` is the workcell's name or file."""
    from .episode import episode_arrays

    a = episode_arrays(episode)
    return episode_view(index, capture, a.tcp_pose, a.gripper, a.joints, a.dense_joints, episode.objects,
                        a.point_cloud, str(workcell), None)


def episode_view(index: int, capture: Capture, tcp_pose: np.ndarray, gripper: np.ndarray, joints: np.ndarray,
                 dense_joints: np.ndarray | None, objects: dict[str, Any], point_cloud: np.ndarray,
                 workcell: str | None, source: Path | None) -> EpisodeView:
    """An :class:`EpisodeView` from an episode's arrays: ``tcp_pose`` (K, 2, 7) world pose7,
    ``gripper`` (K, 2), ``joints`` (K, 2, J), ``dense_joints`` (T, 2, J) or None, ``objects``
    ``{name: {"pose": pose7, ...}}``, ``point_cloud`` (P, 6). The dense path's TCP positions
    come from forward kinematics on ``workcell``; ``source`` (the file that records it, e.g.
    ``dataset.json``) is named by the errors."""
    tcp = np.asarray(tcp_pose, float)
    T_world_tcp = np.stack([np.stack([pose7_to_T(p) for p in row]) for row in tcp])
    dense = dense_joints is not None and len(dense_joints) > 0
    if dense:
        dj = np.asarray(dense_joints, float)
        robot = robot_model(workcell, source)
        path = {a.value: robot.tcp_positions(a, dj[:, i]) for i, a in enumerate(ARMS)}
    else:
        dj = None
        path = {a.value: T_world_tcp[:, i, :3, 3].copy() for i, a in enumerate(ARMS)}
    T_world_obj = {}
    for name, obj in objects.items():
        try:
            T_world_obj[str(name)] = pose7_to_T(np.asarray(obj["pose"], float))
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"episode {index}: object pose not readable ({exc})", source,
                             f"objects.{name}.pose") from None
    return EpisodeView(index, capture, path, dense, T_world_tcp, np.asarray(gripper, float),
                       np.asarray(joints, float), dj, T_world_obj, np.asarray(point_cloud, float), workcell)


def robot_model(workcell: str | None, info_path: Path | None):
    """The :class:`~bidemosyn.robot.model.RobotModel` of ``workcell`` (the one
    ``info_path``, e.g. ``dataset.json``, records); an :class:`InputError` naming that file's
    field ``workcell`` when there is none or it does not load."""
    from ..errors import BiDemoSynError
    from ..robot import RobotModel

    if not workcell:
        raise InputError("records no workcell: the TCP path needs the robot's kinematics", info_path, "workcell")
    try:
        return RobotModel.from_workcell(workcell)
    except BiDemoSynError as exc:
        raise InputError(f"the workcell {workcell!r} does not load ({exc})", info_path, "workcell") from None


PIXEL_LIMIT = 1 << 15
"""Pixel coordinates are clipped to +-this before drawing (a point near the camera plane
projects arbitrarily far; OpenCV takes 32-bit coordinates)."""


def _px(uv: np.ndarray) -> tuple[int, int]:
    u, v = np.clip(np.round(np.asarray(uv, float)), -PIXEL_LIMIT, PIXEL_LIMIT)
    return int(u), int(v)


def episode_png(view: EpisodeView, axis_length: float = AXIS_LENGTH_M) -> np.ndarray:
    """(H, W, 3) uint8: the capture's ``rgb.png`` with the paths, keyposes, object frames
    and a legend drawn on it (see the module doc). Lines are drawn without anti-aliasing,
    so a path pixel has exactly its arm's colour (:data:`ARM_COLOURS`)."""
    import cv2

    img = np.ascontiguousarray(view.capture.rgb[..., :3].astype(np.uint8).copy())
    cam = view.capture.camera
    s = max(1, int(round(min(img.shape[:2]) / 540)))  # drawing sizes scale with the image (1 on 960x540)
    font = cv2.FONT_HERSHEY_SIMPLEX
    for arm in ARM_COLOURS:  # the paths, under everything else
        pr = project(cam, view.p_world_tcp[arm])
        pts = [_px(uv) for uv, ok in zip(pr.uv, pr.visible) if ok]
        if len(pts) > 1:
            cv2.polylines(img, [np.asarray(pts, np.int32)], False, ARM_COLOURS[arm], 2 * s, cv2.LINE_8)
    for name, T in view.T_world_obj.items():  # object frames
        ends = np.vstack([T[:3, 3], T[:3, 3] + axis_length * T[:3, :3].T])
        pr = project(cam, ends)
        if not pr.visible[0]:
            continue
        o = _px(pr.uv[0])
        for a in range(3):
            if pr.visible[a + 1]:
                cv2.arrowedLine(img, o, _px(pr.uv[a + 1]), AXIS_COLOURS[a], 2 * s, cv2.LINE_AA, tipLength=0.2)
        cv2.circle(img, o, 3 * s, (255, 255, 255), -1, cv2.LINE_AA)
        _text(img, name, (o[0] + 6 * s, o[1] - 6 * s), 0.5 * s, s)
    for i, arm in enumerate(ARM_COLOURS):  # keyposes: disc closed, ring open, numbered
        pr = project(cam, view.T_world_tcp[:, i, :3, 3])
        groups: list[tuple[tuple[int, int], list[int]]] = []  # keyposes within a marker of each other share a label
        for k, (uv, ok) in enumerate(zip(pr.uv, pr.visible)):
            if not ok:
                continue
            c = _px(uv)
            closed = view.gripper[k, i] >= 0.5
            cv2.circle(img, c, 5 * s, (255, 255, 255), -1 if closed else 2 * s, cv2.LINE_AA)
            cv2.circle(img, c, 4 * s if closed else 3 * s, ARM_COLOURS[arm], -1 if closed else s, cv2.LINE_AA)
            near = next((g for g in groups if abs(g[0][0] - c[0]) + abs(g[0][1] - c[1]) <= 10 * s), None)
            if near is None:
                groups.append((c, [k]))
            else:
                near[1].append(k)
        for c, ks in groups:
            _text(img, _index_label(ks), (c[0] + 7 * s, c[1] + 14 * s), 0.4 * s, s)
    _legend(img, view, s)
    return img


def _index_label(ks: list[int]) -> str:
    """Keypose indices as a short label: runs of consecutive indices as ``a-b``."""
    runs: list[list[int]] = []
    for k in ks:
        if runs and k == runs[-1][-1] + 1:
            runs[-1].append(k)
        else:
            runs.append([k])
    return ",".join(str(r[0]) if len(r) == 1 else f"{r[0]}-{r[-1]}" for r in runs)


def _text(img: np.ndarray, text: str, org: tuple[int, int], scale: float, s: int) -> None:
    """White text with a dark outline, readable on any background."""
    import cv2

    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), 3 * s, cv2.LINE_AA)
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), s, cv2.LINE_AA)


LEGEND_ORIGIN_PX = (8, 8)


def legend_box(img_shape: tuple[int, ...], s: int = 1, title: str = "") -> tuple[int, int, int, int]:
    """(x0, y0, x1, y1) pixels of the legend's box in the top-left corner: 250 px wide (at
    ``s`` 1), or as wide as its ``title`` line is, within the image."""
    import cv2

    x0, y0 = (v * s for v in LEGEND_ORIGIN_PX)
    (w, _), _ = cv2.getTextSize(title, cv2.FONT_HERSHEY_SIMPLEX, 0.45 * s, 3 * s) if title else ((0, 0), 0)
    return x0, y0, min(int(img_shape[1]), x0 + max(250 * s, int(w) + 12 * s)), y0 + 100 * s


def _legend(img: np.ndarray, view: EpisodeView, s: int) -> None:
    import cv2

    title = f"episode {view.index}: {view.capture.name}"
    x0, y0, x1, y1 = legend_box(img.shape, s, title)
    box = img[y0:y1, x0:x1].astype(np.float32)
    img[y0:y1, x0:x1] = (0.35 * box).astype(np.uint8)
    path = "dense TCP path" if view.dense else "TCP path (keyposes)"
    _text(img, title, (x0 + 6 * s, y0 + 16 * s), 0.45 * s, s)
    for row, arm in enumerate(ARM_COLOURS):
        y = y0 + (34 + 18 * row) * s
        cv2.line(img, (x0 + 8 * s, y - 4 * s), (x0 + 34 * s, y - 4 * s), ARM_COLOURS[arm], 2 * s, cv2.LINE_8)
        _text(img, f"{arm} {path}", (x0 + 42 * s, y), 0.4 * s, s)
    y = y0 + 70 * s
    cv2.circle(img, (x0 + 14 * s, y - 4 * s), 5 * s, (255, 255, 255), -1, cv2.LINE_AA)
    cv2.circle(img, (x0 + 30 * s, y - 4 * s), 5 * s, (255, 255, 255), 2 * s, cv2.LINE_AA)
    _text(img, "keypose k: gripper closed / open", (x0 + 42 * s, y), 0.4 * s, s)
    y = y0 + 88 * s
    for a in range(3):
        cv2.line(img, (x0 + (8 + 10 * a) * s, y - 4 * s), (x0 + (14 + 10 * a) * s, y - 4 * s), AXIS_COLOURS[a],
                 2 * s, cv2.LINE_8)
    _text(img, "object x y z axes, name", (x0 + 42 * s, y), 0.4 * s, s)


def write_png(img: np.ndarray, path: str | Path) -> Path:
    """Write ``img`` (H, W, 3) uint8 as a PNG at ``path``, atomically (a temporary file in
    the same folder, then a link that fails if ``path`` appeared meanwhile). An existing
    ``path`` is never overwritten: :class:`InputError`."""
    from PIL import Image

    path = Path(path)

    def _save(tmp: Path) -> None:
        Image.fromarray(np.asarray(img, np.uint8)).save(tmp, format="PNG")

    return publish_new_file(path, _save)


def publish_new_file(path: Path, write) -> Path:
    """Call ``write(tmp)`` on a temporary path beside ``path``, then give it the name
    ``path`` without replacing anything there (an :class:`InputError` if it exists)."""
    if path.exists():
        raise InputError("exists; it is never overwritten (give a new path or remove it)", path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # the mode of a file opened for writing, not mkstemp's 0600
        try:
            os.link(tmp, path)  # fails with FileExistsError instead of replacing
        except FileExistsError:
            raise InputError("exists; it is never overwritten (give a new path or remove it)", path) from None
        except OSError:  # a file system without hard links
            if path.exists():
                raise InputError("exists; it is never overwritten (give a new path or remove it)", path) from None
            os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
