"""Turn a workcell's robot description (MJCF, URDF, or one arm mounted twice) into an MjSpec.

Three ways a workcell names its robot model:

* an MJCF scene with both arms (the twin's platforms);
* a URDF with both arms; ``package://`` mesh URIs are resolved against ``package_dirs``
  and visual elements are dropped (MuJoCo cannot read COLLADA and only collision matters);
* a single-arm MJCF/URDF plus a ``mounts`` section, which places two prefixed copies
  facing each other and adds a table whose top is z = 0::

      mounts:
        left:  {prefix: left_,  pos: [-0.55, 0, 0], yaw_deg: 0}
        right: {prefix: right_, pos: [0.55, 0, 0], yaw_deg: 180}
      table_size: [1.1, 0.7]        # optional, metres
      package_dirs: {example-robot-data: /abs/path}   # optional, for package:// URIs

Joint, site and body names in the workcell then carry the prefixes. A TCP given as a
body name (URDF has no sites) gets a site of the same name at the body origin.

Optional keys that complete a description which lacks what the pipeline needs
(docs/robots.md shows them on Baxter and the UR5 pair):

* ``base: {pos: [x, y, z], yaw_deg: a}``: where a model with both arms stands in the world;
* ``sites: {name: {body: b, pos: [x, y, z], quat: [w, x, y, z]}}``: extra sites (a TCP
  between the fingertips);
* ``grippers: {left: {body: b, name: n, ...}, right: ...}``: a generated parallel gripper
  on a flange body (:func:`add_parallel_gripper`) for an arm description without one;
* ``grip: {payload: kg, accel: m/s^2, safety_factor: x}``: what a generated gripper
  actuator squeezes for (:class:`~.gripper.GripForce`);
* ``allowed_contacts: [[body, body], ...]``: pairs that never collide (MuJoCo contact
  excludes), e.g. the overlapping link cylinders of a crude collision model (an SRDF's
  ``disable_collisions``);
* ``camera: {..., pos: [x, y, z], look_at: [x, y, z], fovy: deg}``: a camera added to the
  world when the model has none;
* a model without a geom named ``table`` gets one, its top at ``table.center``;
* robot body pairs that touch at home get contact excludes (URDF and mounted models);
* arm joints without a position actuator get one, and a missing ``gripper_actuator`` is
  made from the ``gripper_joints`` (one 0..1 actuator on their tendon, 0 open), whose fingers
  then get the twin's finger physics (armature, damping, the pads' contact parameters); so is
  one that is not that 0..1 command (ALOHA's finger position actuators), in its place.

A collision mesh MuJoCo cannot read (COLLADA ``.dae``) becomes the convex hull of its vertices.
Every body of a URDF model is gravity-compensated (``gravcomp``), like the twin's arms, so
that position actuators track without sag, and integrated ``implicitfast``, like the twin's
MJCF and the mounted pairs, so that the actuators' velocity gain cannot make light links
oscillate.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import mujoco

from ..errors import InputError
from ..workcell import Workcell
from .gripper import GripForce, add_parallel_gripper

_MESH_FORMATS = (".stl", ".obj", ".msh")


def load_spec(workcell: Workcell) -> mujoco.MjSpec:
    """The robot scene of ``workcell`` as an uncompiled MjSpec (arms, grippers, table)."""
    extra = workcell.extra
    package_dirs = {str(k): Path(v) for k, v in (extra.get("package_dirs") or {}).items()}
    mounts = extra.get("mounts")
    if mounts is None:
        spec = _spec_from_file(workcell.model_path, package_dirs, workcell.path)
        if extra.get("base") is not None:
            _place_base(spec, extra["base"], workcell)
    else:
        spec = _two_copies(workcell, mounts, package_dirs)
    for side, g in (extra.get("grippers") or {}).items():
        if side not in workcell.arms or not isinstance(g, dict) or spec.body(str(g.get("body", ""))) is None:
            raise InputError("expected {left|right: {body: <flange body>, name: <prefix>}}", workcell.path, f"grippers.{side}")
        add_parallel_gripper(spec, spec.body(str(g["body"])), str(g.get("name", f"{side}_gripper")),
                             workcell.arms[side].gripper_max_opening, **{k: float(v) for k, v in g.items() if k not in ("body", "name")})
    for name, site in (extra.get("sites") or {}).items():
        body = spec.body(str(site.get("body", ""))) if isinstance(site, dict) else None
        if body is None:
            raise InputError("expected {body: <body name>, pos: [x, y, z]}", workcell.path, f"sites.{name}")
        body.add_site(name=str(name), pos=[float(v) for v in site.get("pos", [0, 0, 0])],
                      quat=[float(v) for v in site.get("quat", [1, 0, 0, 0])], size=[0.005, 0, 0], group=5)
    for pair in extra.get("allowed_contacts") or ():
        if not (isinstance(pair, (list, tuple)) and len(pair) == 2 and all(spec.body(str(b)) is not None for b in pair)):
            raise InputError(f"expected a pair of body names, got {pair!r}", workcell.path, "allowed_contacts")
        spec.add_exclude(bodyname1=str(pair[0]), bodyname2=str(pair[1]))
    if spec.geom("table") is None:
        _add_table(spec, list(workcell.table.center) + [workcell.table_height],
                   workcell.extra.get("table_size", list(workcell.table.size)))
    _add_camera(spec, workcell)
    _add_missing_actuators(spec, workcell)
    _ensure_tcp_sites(spec, workcell)
    if mounts is not None or workcell.model_path.suffix.lower() == ".urdf":
        _exclude_home_overlaps(spec, workcell)
    return spec


def _exclude_home_overlaps(spec: mujoco.MjSpec, workcell: Workcell) -> None:
    """Contact excludes for robot body pairs that already touch with the arms at home: the
    overlaps of a description's crude collision shapes (Baxter's shoulder cylinders), never
    motion collisions, and in physics they would push the links apart with kilonewtons.
    (The collision checker allows these pairs by the same rule.) An MJCF is taken as is."""
    try:
        m = spec.compile()
    except ValueError:
        return  # compile_spec reports the error
    d = mujoco.MjData(m)
    for arm in workcell.arms.values():
        for j, q in zip(arm.joints, arm.home):
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)
            if jid >= 0:
                d.qpos[m.jnt_qposadr[jid]] = q
    mujoco.mj_forward(m, d)
    pairs = set()
    for c in d.contact[: d.ncon]:
        b1, b2 = sorted(int(m.geom_bodyid[g]) for g in c.geom)
        if b1 > 0 and b2 > 0 and b1 != b2:
            pairs.add((m.body(b1).name, m.body(b2).name))
    for a, b in sorted(pairs):
        spec.add_exclude(bodyname1=a, bodyname2=b)


def _place_base(spec: mujoco.MjSpec, base: Any, workcell: Workcell) -> None:
    """Move every top-level body of ``spec`` by the pose ``base`` (pos, yaw about z)."""
    try:
        pos = [float(v) for v in base["pos"]]
        yaw = math.radians(float(base.get("yaw_deg", 0.0)))
    except (KeyError, TypeError, ValueError):
        raise InputError("expected {pos: [x, y, z], yaw_deg: float}", workcell.path, "base") from None
    c, s_ = math.cos(yaw), math.sin(yaw)
    qb = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    for body in spec.worldbody.bodies:
        x, y, z = (float(v) for v in body.pos)
        body.pos = [pos[0] + c * x - s_ * y, pos[1] + s_ * x + c * y, pos[2] + z]
        q = [float(v) for v in body.quat]
        w0, x0, y0, z0 = qb
        w1, x1, y1, z1 = q
        body.quat = [w0 * w1 - x0 * x1 - y0 * y1 - z0 * z1, w0 * x1 + x0 * w1 + y0 * z1 - z0 * y1,
                     w0 * y1 - x0 * z1 + y0 * w1 + z0 * x1, w0 * z1 + x0 * y1 - y0 * x1 + z0 * w1]


def _add_table(spec: mujoco.MjSpec, top: list[float], size: list[float]) -> None:
    spec.worldbody.add_geom(
        name="table", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[top[0], top[1], top[2] - 0.02],
        size=[float(size[0]) / 2, float(size[1]) / 2, 0.02], rgba=[0.62, 0.55, 0.45, 1],
    )


def _add_camera(spec: mujoco.MjSpec, workcell: Workcell) -> None:
    """The workcell's ``camera`` as a world camera when it gives ``pos`` and ``look_at``."""
    cam = workcell.camera
    if cam.pos is None or cam.look_at is None or spec.camera(cam.name) is not None:
        return
    g = spec.visual.global_  # the offscreen buffer must hold a capture
    g.offwidth, g.offheight = max(g.offwidth, cam.width), max(g.offheight, cam.height)
    eye, at, fovy = list(cam.pos), list(cam.look_at), cam.fovy
    fwd = [a - e for a, e in zip(at, eye)]
    n = math.sqrt(sum(v * v for v in fwd))
    zc = [-v / n for v in fwd]                      # MuJoCo cameras look along -z
    up = [0.0, 0.0, 1.0] if abs(zc[2]) < 0.999 else [0.0, 1.0, 0.0]
    xc = [up[1] * zc[2] - up[2] * zc[1], up[2] * zc[0] - up[0] * zc[2], up[0] * zc[1] - up[1] * zc[0]]
    nx = math.sqrt(sum(v * v for v in xc))
    xc = [v / nx for v in xc]
    yc = [zc[1] * xc[2] - zc[2] * xc[1], zc[2] * xc[0] - zc[0] * xc[2], zc[0] * xc[1] - zc[1] * xc[0]]
    spec.worldbody.add_camera(name=workcell.camera.name, pos=eye, xyaxes=[*xc, *yc], fovy=fovy)


def _spec_from_file(path: Path, package_dirs: dict[str, Path], wc_path: Path) -> mujoco.MjSpec:
    try:
        if path.suffix.lower() == ".urdf":
            hulls: dict[str, list[float]] = {}
            spec = mujoco.MjSpec.from_string(urdf_for_mujoco(path, package_dirs, hulls))
            # a URDF sets no integrator: take the twin's, which integrates the generated
            # actuators' velocity gain implicitly (explicit Euler makes them oscillate on a
            # link whose inertia is below timestep x kv, as Baxter's wrists are)
            spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
            for body in spec.bodies:  # the arms hold themselves up, as the twin's do (gravcomp)
                body.gravcomp = 1.0
            for name, verts in hulls.items():
                spec.add_mesh(name=f"{name}_hull", uservert=verts)
                geom = spec.geom(name)
                geom.type = mujoco.mjtGeom.mjGEOM_MESH
                geom.meshname = f"{name}_hull"
        else:
            spec = mujoco.MjSpec.from_file(str(path))
    except (ValueError, mujoco.FatalError) as exc:
        raise InputError(f"MuJoCo cannot load robot model {path}: {exc}", wc_path, "model") from None
    return spec


def urdf_for_mujoco(path: Path, package_dirs: dict[str, Path], hulls: dict[str, list[float]] | None = None) -> str:
    """URDF text MuJoCo can compile: absolute mesh paths, no visuals, fixed links kept.

    A COLLADA collision mesh (MuJoCo reads none) becomes a placeholder box named
    ``collada_<k>``; its vertices go into ``hulls`` under that name, and
    :func:`_spec_from_file` turns the geom into their convex hull."""
    root = ET.parse(path).getroot()
    for link in root.iter("link"):
        for visual in list(link.findall("visual")):
            link.remove(visual)
    for link in root.iter("link"):
        for collision in link.findall("collision"):
            geometry = collision.find("geometry")
            mesh = geometry.find("mesh") if geometry is not None else None
            if mesh is None:
                continue
            file = _resolve_uri(mesh.get("filename", ""), path, package_dirs)
            if file.suffix.lower() == ".dae":
                sc = mesh.get("scale", "1 1 1").split()
                verts = _collada_vertices(file, [float(v) for v in sc] if len(sc) == 3 else [1.0, 1.0, 1.0])
                geometry.remove(mesh)
                ET.SubElement(geometry, "box", size="0.01 0.01 0.01")
                if len(verts) >= 12 and hulls is not None:
                    name = f"collada_{len(hulls)}"
                    collision.set("name", name)
                    hulls[name] = verts
            else:
                mesh.set("filename", str(file))
    mj = root.find("mujoco")
    if mj is None:
        mj = ET.SubElement(root, "mujoco")
    comp = mj.find("compiler")
    if comp is None:
        comp = ET.SubElement(mj, "compiler")
    comp.set("fusestatic", "false")
    comp.set("discardvisual", "true")
    comp.set("strippath", "false")
    comp.set("balanceinertia", "true")
    return ET.tostring(root, encoding="unicode")


def _collada_vertices(file: Path, scale: list[float]) -> list[float]:
    """The vertex positions of a COLLADA file, flat [x0, y0, z0, x1, ...] in metres (its
    ``unit`` and the URDF mesh ``scale`` applied; node transforms are taken as identity)."""
    text = file.read_text(errors="replace")
    unit = re.search(r'<unit[^>]*meter="([0-9.eE+-]+)"', text)
    k = float(unit.group(1)) if unit else 1.0
    out: list[float] = []
    for m in re.finditer(r'<float_array[^>]*id="[^"]*positions[^"]*"[^>]*>([^<]*)</float_array>', text):
        vals = [float(v) for v in m.group(1).split()]
        for i in range(0, len(vals) - 2, 3):
            out.extend(vals[i + j] * k * scale[j] for j in range(3))
    return out


def _resolve_uri(uri: str, urdf: Path, package_dirs: dict[str, Path]) -> Path:
    if uri.startswith("package://"):
        pkg, _, rest = uri[len("package://") :].partition("/")
        if pkg in package_dirs:
            return package_dirs[pkg] / rest
        # ROS layout: the package is a folder somewhere above the URDF
        for parent in urdf.resolve().parents:
            if (parent / pkg).is_dir():
                return parent / pkg / rest
            if parent.name == pkg:
                return parent / rest
        raise InputError(f"cannot resolve '{uri}'; add its package to 'package_dirs'", urdf, "mesh")
    if uri.startswith("file://"):
        uri = uri[len("file://") :]
    p = Path(uri)
    return p if p.is_absolute() else (urdf.parent / p).resolve()


def _two_copies(workcell: Workcell, mounts: Any, package_dirs: dict[str, Path]) -> mujoco.MjSpec:
    if not isinstance(mounts, dict) or set(mounts) != {"left", "right"}:
        raise InputError("expected 'mounts' with exactly 'left' and 'right'", workcell.path, "mounts")
    size = workcell.extra.get("table_size", list(workcell.table.size))
    scene = mujoco.MjSpec()
    scene.compiler.degree = False
    scene.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    _add_table(scene, [0.0, 0.0, 0.0], size)
    for side in ("left", "right"):
        mount = mounts[side]
        field = f"mounts.{side}"
        try:
            prefix = str(mount["prefix"])
            pos = [float(v) for v in mount["pos"]]
            yaw = math.radians(float(mount.get("yaw_deg", 0.0)))
        except (KeyError, TypeError, ValueError):
            raise InputError("expected {prefix: str, pos: [x, y, z], yaw_deg: float}", workcell.path, field) from None
        arm = _spec_from_file(workcell.model_path, package_dirs, workcell.path)
        frame = scene.worldbody.add_frame(pos=pos, quat=[math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)])
        frame.attach_body(arm.worldbody.first_body(), prefix, "")
    return scene


def _add_missing_actuators(scene: mujoco.MjSpec, workcell: Workcell) -> None:
    """Position actuators for arm joints that have none, and a 0..1 gripper actuator on the
    tendon of the ``gripper_joints`` when the model lacks ``gripper_actuator`` or has one that
    is not that command (ALOHA's drives one finger to a position in metres, a second
    actuator the other finger): then every actuator on the finger joints gives way to it.
    The generated actuator squeezes each pad with :class:`~.gripper.GripForce`'s force."""
    grip = GripForce.from_document(workcell.extra.get("grip"), workcell.path)
    for arm in workcell.arms.values():
        act = scene.actuator(arm.gripper_actuator) if arm.gripper_joints else None
        if act is not None and not (act.ctrllimited and list(act.ctrlrange) == [0.0, 1.0]):
            for other in list(scene.actuators):
                if other.name == arm.gripper_actuator or (other.trntype == mujoco.mjtTrn.mjTRN_JOINT
                                                          and other.target in arm.gripper_joints):
                    scene.delete(other)
    driven = {a.target for a in scene.actuators if a.trntype == mujoco.mjtTrn.mjTRN_JOINT}
    names = {a.name for a in scene.actuators}
    for arm in workcell.arms.values():
        for j in arm.joints:
            if j not in driven:
                scene.add_actuator(name=f"{j}_pos", target=j, trntype=mujoco.mjtTrn.mjTRN_JOINT).set_to_position(kp=2000, kv=100)
        if arm.gripper_joints and arm.gripper_actuator not in names:
            # each finger coordinate counts with the sign of its wider range end (where it
            # opens), so the tendon grows from 0 (closed) to the stroke (open) for fingers
            # that mirror each other (Baxter) as for fingers that move alike (Panda)
            tendon = scene.add_tendon(name=f"{arm.gripper_actuator}_tendon")
            strokes = []
            for j in arm.gripper_joints:
                joint = scene.joint(j)
                if joint is None:
                    raise InputError(f"no joint named '{j}' in the model", workcell.path, "gripper_joints")
                lo, hi = (float(v) for v in joint.range)
                sign = 1.0 if abs(hi) >= abs(lo) else -1.0
                strokes.append(max(abs(lo), abs(hi)))
                tendon.wrap_joint(j, sign / len(arm.gripper_joints))
            for j in arm.gripper_joints:
                _as_twin_finger(scene.joint(j))
            act = scene.add_actuator(name=arm.gripper_actuator, target=tendon.name, trntype=mujoco.mjtTrn.mjTRN_TENDON)
            act.ctrlrange = [0, 1]
            act.ctrllimited = True
            # the target stroke * (1 - 1.5 ctrl) makes ctrl 0 open and ctrl 1 closed; closed, it
            # lies half a stroke past the fingers' closed end, so a closed gripper squeezes
            # with the saturated force whatever it holds (a target at the closed end gave
            # kp x the held width: 40 N on a 16 mm marker, 13 N once the soft contact had
            # sunk in). The tendon is the mean of the n finger coordinates, so a tendon force
            # F pushes each finger with F / n: F = n x the pad force.
            force = len(arm.gripper_joints) * grip.pad_force(float(PAD_CONTACT["friction"][0]))
            kp, stroke = 5000.0, sum(strokes) / len(strokes)
            act.set_to_position(kp=kp, kv=20)
            act.forcerange = [-force, force]
            act.forcelimited = True
            act.gainprm[0] = -1.5 * kp * stroke
            act.biasprm[0] = kp * stroke


FINGER_ARMATURE, FINGER_DAMPING = 0.05, 120.0
"""kg (slide) and N s/m of each finger joint of a generated gripper actuator, as on the twin's
grippers (``bidemosyn.twin.mjcf``)."""
PAD_CONTACT = {"friction": [1.3, 0.02, 0.0005], "condim": 6, "solref": [0.004, 1.0],
               "solimp": [0.95, 0.99, 0.001, 0.5, 2.0], "priority": 1}
"""The contact of a generated gripper's finger geoms: the twin's finger pads'."""


def _as_twin_finger(joint: Any) -> None:
    """Give a URDF finger (``joint`` and the colliding geoms of its body and those below it) the
    twin's finger physics. A URDF finger is a light body (15 g on the Panda) with MuJoCo's
    default soft limits and contacts, whose penetration grows with force over mass: squeezed
    with 30 N it slid 18 mm past its closed limit, through a 17 mm marker."""
    joint.armature = max(float(joint.armature), FINGER_ARMATURE)
    joint.damping[0] = max(float(joint.damping[0]), FINGER_DAMPING)
    # no dry friction, as on the twin's fingers: ALOHA's 30 N per finger held them 6 mm short
    # of open against the actuator's 5000 N/m (and took half its 60 N squeeze)
    joint.frictionloss = 0.0
    stack = [joint.parent]
    while stack:
        body = stack.pop()
        stack.extend(body.bodies)
        for g in body.geoms:
            if g.contype or g.conaffinity:
                for k, v in PAD_CONTACT.items():
                    setattr(g, k, v)


def _ensure_tcp_sites(spec: mujoco.MjSpec, workcell: Workcell) -> None:
    site_names = {s.name for s in spec.sites}
    for side, arm in workcell.arms.items():
        if arm.tcp_site in site_names:
            continue
        body = spec.body(arm.tcp_site)
        if body is None:
            raise InputError(
                f"'{arm.tcp_site}' is neither a site nor a body of the robot model", workcell.path, f"arms.{side}.tcp_site"
            )
        body.add_site(name=arm.tcp_site, pos=[0, 0, 0], size=[0.005, 0, 0], group=5)


def compile_spec(spec: mujoco.MjSpec, where: Path) -> mujoco.MjModel:
    try:
        return spec.compile()
    except ValueError as exc:
        raise InputError(f"MuJoCo cannot compile the robot scene: {exc}", where, "model") from None

