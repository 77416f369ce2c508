"""Robot descriptions: the URDF text an arm is loaded from, and the one ROS consumers read.

For a URDF arm, one text drives everything: ``robot_description_urdf`` is the arm's URDF with
its locked joints made fixed and, when the scenario holds one, the held object as a fixed link
on the hand frame. Pinocchio loads that text as it is (``ArmModel.from_urdf``), the nodes
publish it on ``robot_description`` (RViz, robot_state_publisher), and MuJoCo builds its scene
from the same text with the visual meshes (DAE, which MuJoCo does not read) dropped and the mesh
paths resolved (``mujoco_urdf``; sim/scene.py then adds sensors, motors and sites).

The reference arm's MJCF stays what MuJoCo and Pinocchio load (its figures are measured on it);
``models/arm6.urdf`` is the same arm as URDF for ROS consumers (test/core/test_description.py
checks FK, gravity and masses of the two against each other).
"""

from __future__ import annotations

from pathlib import Path
import re
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

from contact_path_teach.arms import ArmSpec
from contact_path_teach.core.errors import ModelError

__all__ = ['HELD_OBJECT', 'description_kind', 'mujoco_urdf', 'robot_description_urdf',
           'urdf_from_mjcf']

HELD_OBJECT = 'held_object'        # link / body / frame name of the held object everywhere


def _fmt(values) -> str:
    return ' '.join(f'{float(v) + 0.0:.12g}' for v in values)      # + 0.0: no '-0'


def _lock(robot: ET.Element, joint: ET.Element, value: float, where: str) -> None:
    """Turns a 1-DOF joint into a fixed one at ``value`` (m or rad)."""
    kind = joint.get('type')
    axis_el = joint.find('axis')
    axis = np.array([float(v) for v in (axis_el.get('xyz') if axis_el is not None
                                        else '1 0 0').split()])
    axis /= np.linalg.norm(axis)
    origin = joint.find('origin')
    if origin is None:
        origin = ET.SubElement(joint, 'origin')
    xyz = np.array([float(v) for v in origin.get('xyz', '0 0 0').split()])
    rpy = np.array([float(v) for v in origin.get('rpy', '0 0 0').split()])
    rot = pin.rpy.rpyToMatrix(*rpy)
    if kind == 'prismatic':
        xyz = xyz + rot @ (value * axis)
    elif kind in ('revolute', 'continuous'):
        rot = rot @ pin.AngleAxis(value, axis).toRotationMatrix()
    else:
        raise ModelError(f'{where}: locked joint {joint.get("name")!r} is {kind}, not a 1-DOF '
                         'joint')
    origin.set('xyz', _fmt(xyz))
    origin.set('rpy', _fmt(pin.rpy.matrixToRpy(rot)))
    joint.set('type', 'fixed')
    for tag in ('axis', 'limit', 'mimic', 'dynamics', 'safety_controller'):
        for el in joint.findall(tag):
            joint.remove(el)


def _held_object_link(robot: ET.Element, spec: ArmSpec, parent: str) -> None:
    sx, sy, sz = spec.held_size
    m = spec.held_mass
    link = ET.SubElement(robot, 'link', name=HELD_OBJECT)
    inertial = ET.SubElement(link, 'inertial')
    ET.SubElement(inertial, 'origin', xyz='0 0 0', rpy='0 0 0')
    ET.SubElement(inertial, 'mass', value=f'{m:.12g}')
    # solid box
    ET.SubElement(inertial, 'inertia', ixx=f'{m * (sy ** 2 + sz ** 2) / 12:.12g}',
                  iyy=f'{m * (sx ** 2 + sz ** 2) / 12:.12g}',
                  izz=f'{m * (sx ** 2 + sy ** 2) / 12:.12g}', ixy='0', ixz='0', iyz='0')
    for tag in ('visual', 'collision'):
        el = ET.SubElement(link, tag)
        ET.SubElement(el, 'origin', xyz='0 0 0', rpy='0 0 0')
        ET.SubElement(ET.SubElement(el, 'geometry'), 'box', size=_fmt(spec.held_size))
    joint = ET.SubElement(robot, 'joint', name=f'{HELD_OBJECT}_joint', type='fixed')
    ET.SubElement(joint, 'parent', link=parent)
    ET.SubElement(joint, 'child', link=HELD_OBJECT)
    ET.SubElement(joint, 'origin', xyz=f'0 0 {spec.held_center:.12g}', rpy='0 0 0')


def robot_description_urdf(spec: ArmSpec, holds_object: bool = False) -> str:
    """The arm as ROS consumers and Pinocchio read it (see the module docstring)."""
    if spec.urdf is None:
        raise ModelError(f'arm {spec.name} has no URDF ({spec.source}: description.urdf)')
    where = str(spec.urdf)
    try:
        robot = ET.fromstring(spec.urdf.read_text())
    except ET.ParseError as exc:
        raise ModelError(f'{where}: not valid XML: {exc}') from exc
    if robot.tag != 'robot':
        raise ModelError(f'{where}: not a URDF (root element <{robot.tag}>)')
    # Gazebo plugins and transmissions are for other simulators
    for tag in ('gazebo', 'transmission'):
        for el in robot.findall(tag):
            robot.remove(el)
    joints = {j.get('name'): j for j in robot.findall('joint')}
    for name, value in spec.locked_joints.items():
        if name not in joints:
            raise ModelError(f'{spec.source}: locked joint {name!r} is not in {where}')
        _lock(robot, joints[name], value, spec.source)
    links = {link.get('name') for link in robot.findall('link')}
    if spec.hand_frame not in links:
        raise ModelError(f'{where}: no link named {spec.hand_frame!r} (the hand frame of '
                         f'{spec.source})')
    if holds_object:
        if HELD_OBJECT in links:
            raise ModelError(f'{where}: already has a link named {HELD_OBJECT!r}')
        _held_object_link(robot, spec, spec.hand_frame)
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding='unicode') + '\n'


def mujoco_urdf(spec: ArmSpec, urdf_text: str) -> str:
    """``urdf_text`` as MuJoCo's URDF importer takes it: no visuals, mesh paths on disk."""
    text = re.sub(r'<visual\b.*?</visual>', '', urdf_text, flags=re.S)
    root = spec.urdf_root

    def resolve(match: re.Match) -> str:
        uri = match.group(1)
        if uri.startswith('package://'):
            # package://<package>/<path>: the arm's package root holds <path>
            path = root / uri[len('package://'):].split('/', 1)[1]
        elif uri.startswith('file://'):
            path = uri[len('file://'):]
        else:
            path = root / uri
        return f'filename="{path}"'
    return re.sub(r'filename="([^"]+)"', resolve, text)


def description_kind(text: str) -> tuple[str, str]:
    """('urdf' or 'mjcf', the robot or model name) of a robot description text."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise ModelError(f'robot_description is not valid XML: {exc}') from exc
    if root.tag == 'robot':
        return 'urdf', root.get('name', '')
    if root.tag == 'mujoco':
        return 'mjcf', root.get('model', '')
    raise ModelError(f'robot_description is neither URDF nor MJCF (root <{root.tag}>)')


def urdf_from_mjcf(mjcf_path, spec: ArmSpec) -> str:
    """URDF of an MJCF arm: the same bodies, joints, inertias and collision shapes.

    For ROS consumers (RViz, robot_state_publisher) of an arm whose simulator model is MJCF;
    ``models/arm6.urdf`` is this function's output for the reference arm
    (``tools/mjcf_to_urdf.py``). Capsules become cylinders of the same radius and length
    (URDF has no capsule); the held object is left out (``robot_description_urdf`` adds it when
    a scenario holds one) and the hand site becomes a fixed link.
    """
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(mjcf_path))
    robot = ET.Element('robot', name=spec.robot_name)
    skip = {model.body(HELD_OBJECT).id} if mujoco.mj_name2id(
        model, mujoco.mjtObj.mjOBJ_BODY, HELD_OBJECT) >= 0 else set()
    effort = {int(model.actuator_trnid[a, 0]): float(model.actuator_ctrlrange[a, 1])
              for a in range(model.nu)}

    def rpy(quat) -> str:
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, np.asarray(quat, float))
        return _fmt(pin.rpy.matrixToRpy(mat.reshape(3, 3)))

    def shape(parent: ET.Element, g: int) -> None:
        kind = mujoco.mjtGeom(int(model.geom_type[g]))
        size = model.geom_size[g]
        for tag in ('visual', 'collision'):
            el = ET.SubElement(parent, tag)
            ET.SubElement(el, 'origin', xyz=_fmt(model.geom_pos[g]), rpy=rpy(model.geom_quat[g]))
            geo = ET.SubElement(el, 'geometry')
            if kind == mujoco.mjtGeom.mjGEOM_BOX:
                ET.SubElement(geo, 'box', size=_fmt(2 * size))
            elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
                ET.SubElement(geo, 'sphere', radius=f'{size[0]:.12g}')
            elif kind in (mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_CAPSULE):
                ET.SubElement(geo, 'cylinder', radius=f'{size[0]:.12g}',
                              length=f'{2 * size[1]:.12g}')
            else:
                raise ModelError(f'{mjcf_path}: geom {g} of type {kind.name} has no URDF shape')

    for b in range(1, model.nbody):
        if b in skip:
            continue
        name = model.body(b).name
        link = ET.SubElement(robot, 'link', name=name)
        if model.body_mass[b] > 0:
            inertial = ET.SubElement(link, 'inertial')
            ET.SubElement(inertial, 'origin', xyz=_fmt(model.body_ipos[b]),
                          rpy=rpy(model.body_iquat[b]))
            ET.SubElement(inertial, 'mass', value=f'{model.body_mass[b]:.12g}')
            ixx, iyy, izz = model.body_inertia[b]
            ET.SubElement(inertial, 'inertia', ixx=f'{ixx:.12g}', iyy=f'{iyy:.12g}',
                          izz=f'{izz:.12g}', ixy='0', ixz='0', iyz='0')
        for g in range(model.ngeom):
            if model.geom_bodyid[g] == b:
                shape(link, g)
        parent = int(model.body_parentid[b])
        if parent == 0:
            if model.body_jntnum[b]:
                raise ModelError(f'{mjcf_path}: body {name!r} on the world must be fixed')
            continue                      # the root link (base)
        if model.body_jntnum[b] > 1:
            raise ModelError(f'{mjcf_path}: body {name!r} has {model.body_jntnum[b]} joints')
        joint = ET.SubElement(robot, 'joint')
        ET.SubElement(joint, 'parent', link=model.body(parent).name)
        ET.SubElement(joint, 'child', link=name)
        ET.SubElement(joint, 'origin', xyz=_fmt(model.body_pos[b]), rpy=rpy(model.body_quat[b]))
        if model.body_jntnum[b]:
            j = int(model.body_jntadr[b])
            if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE or \
                    np.any(np.abs(model.jnt_pos[j]) > 1e-12):
                raise ModelError(f'{mjcf_path}: joint {model.joint(j).name!r} must be a hinge '
                                 'at its body origin')
            joint.set('name', model.joint(j).name)
            joint.set('type', 'revolute')
            ET.SubElement(joint, 'axis', xyz=_fmt(model.jnt_axis[j]))
            lo, hi = model.jnt_range[j]
            ET.SubElement(joint, 'limit', lower=f'{lo:.12g}', upper=f'{hi:.12g}',
                          effort=f'{effort.get(j, 0.0):.12g}', velocity='3.0')
        else:
            joint.set('name', f'{name}_joint')
            joint.set('type', 'fixed')
    for s in range(model.nsite):
        if model.site(s).name != spec.hand_frame:
            continue
        ET.SubElement(robot, 'link', name=spec.hand_frame)
        joint = ET.SubElement(robot, 'joint', name=f'{spec.hand_frame}_joint', type='fixed')
        ET.SubElement(joint, 'parent', link=model.body(int(model.site_bodyid[s])).name)
        ET.SubElement(joint, 'child', link=spec.hand_frame)
        ET.SubElement(joint, 'origin', xyz=_fmt(model.site_pos[s]), rpy=rpy(model.site_quat[s]))
    ET.indent(robot)
    return ('<?xml version="1.0"?>\n'
            f'<!-- {spec.robot_name}: generated from {Path(mjcf_path).name} by '
            'tools/mjcf_to_urdf.py; the same kinematics and inertias as URDF -->\n'
            + ET.tostring(robot, encoding='unicode') + '\n')
