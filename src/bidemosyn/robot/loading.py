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
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import mujoco

from ..errors import InputError
from ..workcell import Workcell

_MESH_FORMATS = (".stl", ".obj", ".msh")


def load_spec(workcell: Workcell) -> mujoco.MjSpec:
    """The robot scene of ``workcell`` as an uncompiled MjSpec (arms, grippers, table)."""
    extra = workcell.extra
    package_dirs = {str(k): Path(v) for k, v in (extra.get("package_dirs") or {}).items()}
    mounts = extra.get("mounts")
    if mounts is None:
        spec = _spec_from_file(workcell.model_path, package_dirs, workcell.path)
    else:
        spec = _two_copies(workcell, mounts, package_dirs)
    _ensure_tcp_sites(spec, workcell)
    return spec


def _spec_from_file(path: Path, package_dirs: dict[str, Path], wc_path: Path) -> mujoco.MjSpec:
    try:
        if path.suffix.lower() == ".urdf":
            spec = mujoco.MjSpec.from_string(urdf_for_mujoco(path, package_dirs))
        else:
            spec = mujoco.MjSpec.from_file(str(path))
    except (ValueError, mujoco.FatalError) as exc:
        raise InputError(f"MuJoCo cannot load robot model {path}: {exc}", wc_path, "model") from None
    return spec


def urdf_for_mujoco(path: Path, package_dirs: dict[str, Path]) -> str:
    """URDF text MuJoCo can compile: absolute mesh paths, no visuals, fixed links kept."""
    root = ET.parse(path).getroot()
    for link in root.iter("link"):
        for visual in list(link.findall("visual")):
            link.remove(visual)
    for mesh in root.iter("mesh"):
        mesh.set("filename", str(_resolve_uri(mesh.get("filename", ""), path, package_dirs)))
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
    scene.worldbody.add_geom(
        name="table", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0, 0, -0.02], size=[size[0] / 2, size[1] / 2, 0.02],
        rgba=[0.62, 0.55, 0.45, 1],
    )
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
    _add_mount_actuators(scene, workcell)
    return scene


def _add_mount_actuators(scene: mujoco.MjSpec, workcell: Workcell) -> None:
    """Position actuators for the arm joints and one 0..1 actuator per gripper joint set."""
    for arm in workcell.arms.values():
        for j in arm.joints:
            scene.add_actuator(name=f"{j}_pos", target=j, trntype=mujoco.mjtTrn.mjTRN_JOINT).set_to_position(kp=2000, kv=100)
        if arm.gripper_joints:
            tendon = scene.add_tendon(name=f"{arm.gripper_actuator}_tendon")
            for j in arm.gripper_joints:
                tendon.wrap_joint(j, 1.0 / len(arm.gripper_joints))
            act = scene.add_actuator(name=arm.gripper_actuator, target=tendon.name, trntype=mujoco.mjtTrn.mjTRN_TENDON)
            act.ctrlrange = [0, 1]
            act.ctrllimited = True
            # URDF finger coordinates grow as the fingers open: the target stroke * (1 - ctrl)
            # makes ctrl 0 open and ctrl 1 closed
            kp, stroke = 1000.0, arm.gripper_max_opening / 2
            act.set_to_position(kp=kp, kv=20)
            act.gainprm[0] = -kp * stroke
            act.biasprm[0] = kp * stroke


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

