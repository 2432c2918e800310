"""Small synthetic tabletop scenes rendered with MuJoCo, with exact ground truth.

Used by the tests and the benchmark, and useful to check a perception setup without a
twin: primitives (bottles, hollow mugs and cups, markers with a tip, caps with a clip,
boxes) placed at known poses on a table, an optional toy two-arm robot whose bodies are
prefixed ``left_``/``right_``, and a camera 1 m above the table's long edge. A
:class:`SceneSetup` changes the camera (resolution, field of view, position), the table
(height, tilt, colour): the conditions under which perception must hold.

Every object's body frame is the frame documented in :mod:`bidemosyn.perception.spec`,
so its ``T_world_obj`` is the ground truth of the estimator.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image

from ..capture import Camera, Capture, save_capture
from ..errors import ConfigError
from ..geometry import R_to_quat, T_to_pose7, axis_angle_to_R, make_T, rot_z
from ..readers import write_json_atomic

WIDTH, HEIGHT, FOVY_DEG = 960, 540, 45.0
CAMERA_POS = (0.0, -0.45, 1.0)
CAMERA_TARGET = (0.0, 0.02, 0.0)
TABLE_RGB = (0.78, 0.72, 0.62)


@dataclass(frozen=True)
class SceneSetup:
    """Camera and table of a synthetic scene (the defaults are the original scene's).

    Attributes:
        width, height: image size (pixels).
        fovy_deg: vertical field of view (degrees); square pixels, principal point centred.
        camera_pos: (3,) camera centre, world frame (m).
        camera_target: (3,) the point the optical axis passes through, world frame (m).
        table_z: height of the table's top surface at the world origin (m).
        table_tilt_deg: tilt of the table top (degrees) about ``table_tilt_axis``.
        table_tilt_axis: (3,) world axis of the tilt.
        table_rgb: table colour in [0, 1] (near black for a dark table).
    """

    width: int = WIDTH
    height: int = HEIGHT
    fovy_deg: float = FOVY_DEG
    camera_pos: tuple[float, float, float] = CAMERA_POS
    camera_target: tuple[float, float, float] = CAMERA_TARGET
    table_z: float = 0.0
    table_tilt_deg: float = 0.0
    table_tilt_axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    table_rgb: tuple[float, float, float] = TABLE_RGB

    def T_world_table(self) -> np.ndarray:
        """(4, 4) the table top's frame: z its normal, origin on it above the world origin."""
        axis = np.asarray(self.table_tilt_axis, float)
        R = axis_angle_to_R(axis / np.linalg.norm(axis) * np.radians(self.table_tilt_deg))
        return make_T(R, [0.0, 0.0, self.table_z])


DEFAULT_SETUP = SceneSetup()
DARK_TABLE, LIGHT_TABLE = (0.04, 0.04, 0.05), (0.92, 0.92, 0.9)

# cameras and tables perception must hold for (tests, benchmarks/bench_perception.py --conditions)
CONDITIONS: dict[str, SceneSetup] = {
    "twin_960x540": DEFAULT_SETUP,
    # the ALOHA top camera: straight down, the objects right below it see only their tops
    "aloha_640x480_overhead": SceneSetup(640, 480, 58.0, (0.0, 0.0, 0.8), (0.0, 0.0, 0.0)),
    "848x480_fov70_tilt8_dark": SceneSetup(848, 480, 70.0, (0.05, -0.5, 1.25), (0.0, 0.0, 0.15), table_z=0.15,
                                           table_tilt_deg=8.0, table_rgb=DARK_TABLE),
    "1280x720_fov90_1.5m_tilt6": SceneSetup(1280, 720, 90.0, (0.0, -0.3, 1.4), (0.0, 0.0, -0.1), table_z=-0.1,
                                            table_tilt_deg=6.0, table_tilt_axis=(0.0, 1.0, 0.0)),
    "640x480_fov45_0.6m_light": SceneSetup(640, 480, 45.0, (0.0, -0.35, 0.6), (0.0, 0.0, 0.0),
                                           table_rgb=LIGHT_TABLE),
    "1280x720_fov60_tilt10_dark": SceneSetup(1280, 720, 60.0, (-0.1, -0.6, 1.1), (0.0, 0.0, 0.3), table_z=0.3,
                                             table_tilt_deg=10.0, table_tilt_axis=(1.0, 1.0, 0.0),
                                             table_rgb=DARK_TABLE),
}


@dataclass(frozen=True)
class SceneObject:
    """One synthetic object.

    Attributes:
        name: body name (also the object's key).
        kind: bottle, capped_bottle, cup, mug, marker, cap or box.
        xy: (2,) position on the table (m).
        yaw: rotation about world z (rad).
        rgb: colour in [0, 1].
        dims: kind-specific sizes (see :func:`object_size`); defaults per kind.
        base_z: height (m) of the object's bottom above the table top: 0 on the table, the
            top of another object when it stands on that one.
    """

    name: str
    kind: str
    xy: tuple[float, float]
    yaw: float = 0.0
    rgb: tuple[float, float, float] = (0.2, 0.4, 0.8)
    dims: tuple[float, ...] = ()
    base_z: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in DEFAULT_DIMS:
            raise ConfigError(f"kind must be one of {sorted(DEFAULT_DIMS)}, got {self.kind!r}", "kind")
        if self.base_z < 0:
            raise ConfigError(f"object '{self.name}': base_z must be >= 0 (m above the table), got {self.base_z}",
                              "base_z")


# bottle: (radius, body height, neck radius, neck height); cup/mug: (radius, height, wall);
# marker: (radius, length, tip length); cap: (radius, length); box: (l, w, h)
DEFAULT_DIMS: dict[str, tuple[float, ...]] = {
    "bottle": (0.035, 0.15, 0.014, 0.04),
    "capped_bottle": (0.033, 0.14, 0.015, 0.035),
    "cup": (0.04, 0.09, 0.004),
    "mug": (0.042, 0.095, 0.005),
    "marker": (0.008, 0.12, 0.018),
    "cap": (0.009, 0.05),
    "box": (0.12, 0.07, 0.05),
}


def object_dims(obj: SceneObject) -> tuple[float, ...]:
    return obj.dims or DEFAULT_DIMS[obj.kind]


def object_size(obj: SceneObject) -> np.ndarray:
    """The true oriented box size ``l, w, h`` (3,) in the object frame."""
    d = object_dims(obj)
    if obj.kind in ("bottle", "capped_bottle"):
        return np.array([2 * d[0], 2 * d[0], d[1] + d[3]])
    if obj.kind == "cup":
        return np.array([2 * d[0], 2 * d[0], d[1]])
    if obj.kind == "mug":
        return np.array([2 * d[0] + 0.03, 2 * d[0], d[1]])
    if obj.kind == "marker":
        return np.array([d[1], 2 * d[0], 2 * d[0]])
    if obj.kind == "cap":
        return np.array([d[1], 2 * d[0], 2 * d[0] + 0.004])
    return np.array(d[:3], float)


def object_pose(obj: SceneObject, setup: SceneSetup = DEFAULT_SETUP) -> np.ndarray:
    """The true ``T_world_obj`` (4, 4): resting ``base_z`` above the table top of ``setup``
    (on it, or on the object below) at ``xy`` (table frame) with ``yaw`` about the table's
    normal."""
    h = object_size(obj)[2]
    if obj.kind == "cap":
        h = 2 * object_dims(obj)[0]  # the clip sticks out above the axis
    return setup.T_world_table() @ make_T(rot_z(obj.yaw), [obj.xy[0], obj.xy[1], obj.base_z + h / 2])


def _geom(kind: str, rgb, **attrs) -> str:
    a = " ".join(f'{k}="{v}"' for k, v in attrs.items())
    return f'<geom type="{kind}" rgba="{rgb[0]} {rgb[1]} {rgb[2]} 1" {a}/>'


def _ring(rgb, radius: float, z0: float, z1: float, wall: float, n: int = 32) -> list[str]:
    out = []
    half_len = radius * np.tan(np.pi / n) * 1.02
    for k in range(n):
        a = 2 * np.pi * k / n
        c = radius - wall / 2
        out.append(_geom("box", rgb, size=f"{wall / 2} {half_len} {(z1 - z0) / 2}",
                         pos=f"{c * np.cos(a)} {c * np.sin(a)} {(z0 + z1) / 2}", euler=f"0 0 {a}"))
    return out


def _object_geoms(obj: SceneObject) -> list[str]:
    d, rgb = object_dims(obj), obj.rgb
    h = object_size(obj)[2]
    if obj.kind in ("bottle", "capped_bottle"):
        r, hb, rn, hn = d
        g = [_geom("cylinder", rgb, size=f"{r} {hb / 2}", pos=f"0 0 {-h / 2 + hb / 2}"),
             _geom("cylinder", rgb, size=f"{rn} {hn / 2}", pos=f"0 0 {h / 2 - hn / 2}")]
        if obj.kind == "capped_bottle":
            g[-1] = _geom("cylinder", (0.9, 0.9, 0.9), size=f"{rn * 1.15} {hn / 2}", pos=f"0 0 {h / 2 - hn / 2}")
        return g
    if obj.kind in ("cup", "mug"):
        r, hh, wall = d
        g = _ring(rgb, r, -h / 2, h / 2, wall)
        g.append(_geom("cylinder", rgb, size=f"{r - wall / 2} {0.004}", pos=f"0 0 {-h / 2 + 0.004}"))
        if obj.kind == "mug":  # a C-shaped handle on +x
            t = 0.006
            g += [_geom("box", rgb, size=f"0.016 {t} {t / 2}", pos=f"{r + 0.014} 0 {h / 2 - 0.015}"),
                  _geom("box", rgb, size=f"0.016 {t} {t / 2}", pos=f"{r + 0.014} 0 {-h / 2 + 0.02}"),
                  _geom("box", rgb, size=f"{t / 2} {t} {(h - 0.035) / 2 + t / 2}",
                        pos=f"{r + 0.03 - t / 2} 0 {(0.005) / 2 - 0.0025 + (h / 2 - 0.015 - h / 2 + 0.02) / 2}")]
        return g
    if obj.kind == "marker":  # body along x, a thinner tip at +x
        r, length, tip = d
        body = length - tip
        return [_geom("cylinder", rgb, size=f"{r} {body / 2}", pos=f"{-length / 2 + body / 2} 0 0", euler="0 90 0"),
                _geom("cylinder", (0.1, 0.1, 0.1), size=f"{r * 0.45} {tip / 2}",
                      pos=f"{length / 2 - tip / 2} 0 {-r * 0.55}", euler="0 90 0")]
    if obj.kind == "cap":  # lying cylinder, a clip on top near -x
        r, length = d
        return [_geom("cylinder", rgb, size=f"{r} {length / 2}", euler="0 90 0"),
                _geom("box", rgb, size=f"{length * 0.3} 0.003 0.002", pos=f"{-length * 0.15} 0 {r + 0.002}")]
    l, w, hh = d
    return [_geom("box", rgb, size=f"{l / 2} {w / 2} {hh / 2}")]


def robot_xml_bodies() -> str:
    """A toy two-arm robot: on each short edge a base, a yaw joint and a link reaching over
    the table with a gripper block; every body name is prefixed ``left_``/``right_``."""
    out = []
    for side, x0, sgn in (("left", -0.62, 1.0), ("right", 0.62, -1.0)):
        out.append(f"""
    <body name="{side}_base" pos="{x0} 0 0">
      <geom type="cylinder" size="0.06 0.05" pos="0 0 0.05" rgba="0.7 0.7 0.72 1"/>
      <body name="{side}_link1" pos="0 0 0.25">
        <joint name="{side}_j1" type="hinge" axis="0 0 1" range="-3 3"/>
        <joint name="{side}_j2" type="slide" axis="0 0 1" range="-0.2 0.2"/>
        <geom type="box" size="0.2 0.025 0.025" pos="{sgn * 0.2} 0 0" rgba="0.7 0.7 0.72 1"/>
        <body name="{side}_gripper" pos="{sgn * 0.4} 0 -0.05">
          <geom type="box" size="0.02 0.045 0.04" rgba="0.15 0.15 0.15 1"/>
        </body>
      </body>
    </body>""")
    return "".join(out)


def robot_xml() -> str:
    """The toy robot alone (the model a :class:`~.robot_mask.RobotMasker` renders)."""
    return f"""<mujoco model="toy_robot"><visual><global offwidth="{WIDTH}" offheight="{HEIGHT}"/></visual>
  <worldbody>{robot_xml_bodies()}</worldbody></mujoco>"""


def _camera_R(setup: SceneSetup = DEFAULT_SETUP) -> np.ndarray:
    """OpenCV-axes rotation of the camera (x right, y down, z forward); image x along world
    +x when the camera looks straight down."""
    pos, tgt = np.asarray(setup.camera_pos, float), np.asarray(setup.camera_target, float)
    z = tgt - pos
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    if np.linalg.norm(x) < 1e-6:  # straight down: image rows along world -y
        x = np.array([1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def camera(width: int = WIDTH, height: int = HEIGHT, fovy_deg: float = FOVY_DEG,
           setup: SceneSetup | None = None) -> Camera:
    """The scene's camera; ``setup`` (when given) supplies size, field of view and pose."""
    if setup is not None:
        width, height, fovy_deg = setup.width, setup.height, setup.fovy_deg
    setup = setup or DEFAULT_SETUP
    f = (height / 2) / np.tan(np.radians(fovy_deg) / 2)
    K = np.array([[f, 0, width / 2 - 0.5], [0, f, height / 2 - 0.5], [0, 0, 1.0]])
    return Camera(width, height, K, make_T(_camera_R(setup), setup.camera_pos))


def scene_xml(objects: list[SceneObject], with_robot: bool = False, setup: SceneSetup = DEFAULT_SETUP) -> str:
    R_mj = _camera_R(setup) @ np.diag([1.0, -1.0, -1.0])  # MuJoCo cameras look along -z, y up
    q = R_to_quat(R_mj)
    T_table = setup.T_world_table() @ make_T(None, [0.0, 0.0, -0.02])
    qt = R_to_quat(T_table[:3, :3])
    tr, cp = setup.table_rgb, setup.camera_pos
    bodies = []
    for obj in objects:
        T = object_pose(obj, setup)
        qo = R_to_quat(T[:3, :3])
        geoms = "".join(_object_geoms(obj))
        if obj.kind == "mug":  # the frame is the box centre, handle included: the axis sits at -x
            geoms = f'<body pos="{-(object_size(obj)[0] - 2 * object_dims(obj)[0]) / 2} 0 0">{geoms}</body>'
        bodies.append(f'<body name="{obj.name}" pos="{T[0, 3]} {T[1, 3]} {T[2, 3]}" '
                      f'quat="{qo[0]} {qo[1]} {qo[2]} {qo[3]}">{geoms}</body>')
    return f"""<mujoco model="synthetic_scene">
  <visual><global offwidth="{setup.width}" offheight="{setup.height}"/><headlight ambient="0.4 0.4 0.4" diffuse="0.5 0.5 0.5"/></visual>
  <worldbody>
    <light pos="0 0 {2 + setup.table_z}" dir="0 0 -1" diffuse="0.5 0.5 0.5"/>
    <geom name="table" type="box" size="0.55 0.35 0.02" pos="{T_table[0, 3]} {T_table[1, 3]} {T_table[2, 3]}"
          quat="{qt[0]} {qt[1]} {qt[2]} {qt[3]}" rgba="{tr[0]} {tr[1]} {tr[2]} 1"/>
    <camera name="cam" pos="{cp[0]} {cp[1]} {cp[2]}" quat="{q[0]} {q[1]} {q[2]} {q[3]}" fovy="{setup.fovy_deg}"/>
    {"".join(bodies)}{robot_xml_bodies() if with_robot else ""}
  </worldbody>
</mujoco>"""


@dataclass
class SceneRenderer:
    """Renders scenes; keeps one MuJoCo renderer (GL context) for many scenes."""

    width: int = WIDTH
    height: int = HEIGHT
    setup: SceneSetup | None = None
    _renderer: object = field(default=None, repr=False)

    def _setup(self) -> SceneSetup:
        if self.setup is not None:
            return self.setup
        return SceneSetup(width=self.width, height=self.height)

    def render(self, objects: list[SceneObject], robot_joints: dict[str, list[float]] | None = None,
               ) -> Capture:
        """Render ``objects`` (and the toy robot at ``robot_joints`` when given) to a Capture
        whose ``meta['gt']`` holds each object's true pose (4, 4), size (3,) and visible
        mask (H, W)."""
        import mujoco

        setup = self._setup()
        model = mujoco.MjModel.from_xml_string(scene_xml(objects, robot_joints is not None, setup))
        data = mujoco.MjData(model)
        if robot_joints is not None:
            for arm, values in robot_joints.items():
                for k, val in enumerate(values):
                    data.qpos[model.jnt_qposadr[model.joint(f"{arm}_j{k + 1}").id]] = val
        mujoco.mj_forward(model, data)
        r = mujoco.Renderer(model, height=setup.height, width=setup.width)
        try:
            r.update_scene(data, camera="cam")
            rgb = r.render().copy()
            r.enable_depth_rendering()
            r.update_scene(data, camera="cam")
            depth = r.render().astype(np.float32).copy()
            r.disable_depth_rendering()
            r.enable_segmentation_rendering()
            r.update_scene(data, camera="cam")
            seg = r.render()[..., 0].copy()
        finally:
            r.close()
        depth[depth > 4.0] = np.nan
        body_of_geom = np.append(model.body_rootid[model.geom_bodyid], -1)
        seg_body = body_of_geom[np.where(seg >= 0, seg, model.ngeom)]
        gt = {o.name: {"T_world_obj": object_pose(o, setup), "size": object_size(o),
                       "mask": seg_body == model.body(o.name).id} for o in objects}
        joints = None if robot_joints is None else {k: np.asarray(v, float) for k, v in robot_joints.items()}
        return Capture(rgb=rgb, depth=depth, camera=camera(setup=setup),
                       meta={"gt": gt}, robot_joints=joints)


def save_synthetic(capture: Capture, directory, *, masks: bool = False):
    """Write a rendered capture as a capture dir with a twin-style ``gt.json``
    (``{"objects": {name: {"pose", "instance", "size"}}}``) and, if ``masks``, the true
    masks as ``masks/<name>.png`` (input of the ``masks`` segmenter)."""
    gt = capture.meta.get("gt", {})
    meta = {k: v for k, v in capture.meta.items() if k != "gt"}
    d = save_capture(Capture(capture.rgb, capture.depth, capture.camera, meta, capture.robot_joints), directory)
    write_json_atomic(Path(d) / "gt.json", {"objects": {
        n: {"pose": T_to_pose7(g["T_world_obj"]).tolist(), "instance": n, "size": np.asarray(g["size"]).tolist()}
        for n, g in gt.items()}})
    if masks:
        (Path(d) / "masks").mkdir(exist_ok=True)
        for n, g in gt.items():
            Image.fromarray((g["mask"] * 255).astype(np.uint8)).save(Path(d) / "masks" / f"{n}.png")
    return d
