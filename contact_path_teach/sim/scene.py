"""The MuJoCo scene of a scenario: the arm plus work surface and obstacles.

- The reference arm (an MJCF arm): its MJCF, compiled with MjSpec and written out as one
  self-contained MJCF; the simulator and Pinocchio both load that file, so the held object's
  mass is in both or in neither.
- A URDF arm: the URDF text that Pinocchio loads (description.robot_description_urdf, with the
  held object as a fixed link when the scenario holds one), imported by MjSpec with its STL
  collision meshes (visual DAE meshes dropped), and given in code what a simulator needs and a
  URDF does not hold: a joint torque sensor, angle sensor and motor per joint, the hand site,
  the teaching timestep and integrator, the collision filter (arm against scene only).
"""

from __future__ import annotations

from pathlib import Path
import tempfile
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

from contact_path_teach.arms import ArmSpec, load_arm
from contact_path_teach.core.errors import ModelError
from contact_path_teach.core.robot import ArmModel
from contact_path_teach.description import HELD_OBJECT, mujoco_urdf, robot_description_urdf
from contact_path_teach.scenarios import Scenario

__all__ = ['DEFAULT_MODEL', 'OBSTACLE_PREFIX', 'build_scene_xml', 'scenario_arm', 'scene_spec',
           'write_scene']

DEFAULT_MODEL = 'models/arm6.xml'
OBSTACLE_PREFIX = 'obstacle/'
_GEOM_TYPES = {'box': mujoco.mjtGeom.mjGEOM_BOX, 'cylinder': mujoco.mjtGeom.mjGEOM_CYLINDER,
               'sphere': mujoco.mjtGeom.mjGEOM_SPHERE}
ARM_COLOUR = [0.85, 0.55, 0.15, 1.0]
HELD_COLOUR = [0.2, 0.6, 0.9, 1.0]


def default_model_path() -> Path:
    return load_arm().mjcf


def _mjcf_arm(scenario: Scenario, path: Path) -> mujoco.MjSpec:
    if not path.is_file():
        raise ModelError(f'robot model file not found: {path}')
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except Exception as exc:  # noqa: BLE001 - MuJoCo raises ValueError with its parser text
        raise ModelError(f'MuJoCo cannot load {path}: {exc}') from exc
    if not scenario.holds_object:
        held = spec.body(HELD_OBJECT)
        if held is not None:
            spec.delete(held)
    return spec


def _axis_quat(axis: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) turning z onto ``axis``."""
    z = np.array([0.0, 0.0, 1.0])
    a = axis / np.linalg.norm(axis)
    c = float(np.dot(z, a))
    if c < -1 + 1e-12:
        return np.array([0.0, 1.0, 0.0, 0.0])
    v = np.cross(z, a)
    q = np.array([1.0 + c, *v])
    return q / np.linalg.norm(q)


def _urdf_arm(scenario: Scenario, arm: ArmSpec) -> mujoco.MjSpec:
    text = mujoco_urdf(arm, robot_description_urdf(arm, scenario.holds_object))
    try:
        spec = mujoco.MjSpec.from_string(text)
    except Exception as exc:  # noqa: BLE001 - MuJoCo raises ValueError with its parser text
        raise ModelError(f'MuJoCo cannot import the URDF of {arm.name} ({arm.urdf}): '
                         f'{exc}') from exc
    spec.modelname = arm.robot_name
    spec.compiler.fusestatic = False          # keep tool frame and held object as bodies
    spec.compiler.autolimits = True
    spec.option.timestep = 0.001
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [0.0, 0.0, -9.81]
    movable = [j for j in spec.joints if j.type != mujoco.mjtJoint.mjJNT_FREE]
    if len(movable) != arm.n_joints:
        raise ModelError(f'{arm.urdf}: {len(movable)} movable joints after locking '
                         f'{sorted(arm.locked_joints)}, arm file {arm.source} has '
                         f'{arm.n_joints}')
    for g in spec.geoms:
        body = g.parent
        on_base = body.name in ('world', '') or body == spec.worldbody
        # arm geoms touch only the scene (contype 1 / conaffinity 0), the base nothing
        g.contype, g.conaffinity = (0, 0) if on_base else (1, 0)
        g.condim = 3
        g.friction = [0.5, 0.005, 0.0001]
        g.rgba = HELD_COLOUR if body.name == HELD_OBJECT else ARM_COLOUR
        if body.name == HELD_OBJECT:
            g.name = 'held_object_geom'
    for k, joint in enumerate(movable, start=1):
        joint.armature = arm.armature
        body = joint.parent
        # joint torque sensor: the wrench the child body carries, projected on the joint axis
        body.add_site(name=f'torque_site{k}', pos=joint.pos, quat=_axis_quat(np.array(joint.axis)),
                      size=[0.01, 0, 0], group=4)
        spec.add_sensor(name=f'angle{k}', type=mujoco.mjtSensor.mjSENS_JOINTPOS,
                        objtype=mujoco.mjtObj.mjOBJ_JOINT, objname=joint.name)
        spec.add_sensor(name=f'joint_torque{k}', type=mujoco.mjtSensor.mjSENS_TORQUE,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=f'torque_site{k}')
        spec.add_sensor(name=f'motor_torque{k}', type=mujoco.mjtSensor.mjSENS_JOINTACTFRC,
                        objtype=mujoco.mjtObj.mjOBJ_JOINT, objname=joint.name)
    hand = spec.body(arm.hand_frame)
    if hand is None:
        raise ModelError(f'{arm.urdf}: no body {arm.hand_frame!r} for the hand site')
    hand.add_site(name=arm.hand_frame, pos=[0, 0, 0], size=[0.01, 0, 0], group=4)
    efforts = _urdf_efforts(text)
    for k, joint in enumerate(movable, start=1):
        if efforts.get(joint.name, 0.0) <= 0:
            raise ModelError(f'{arm.urdf}: joint {joint.name!r} has no effort limit (the '
                             'motor torque limit)')
        limit = efforts[joint.name]
        spec.add_actuator(name=f'motor{k}', target=joint.name,
                          trntype=mujoco.mjtTrn.mjTRN_JOINT, ctrlrange=[-limit, limit],
                          ctrllimited=True)
    spec.add_key(name='home', qpos=list(arm.home))
    return spec


def _urdf_efforts(text: str) -> dict[str, float]:
    """Effort limits [N m] of the URDF's joints."""
    out = {}
    for el in ET.fromstring(text).iter('joint'):
        limit = el.find('limit')
        if limit is not None:
            out[el.get('name')] = float(limit.get('effort', 0))
    return out


def scene_spec(scenario: Scenario, model_path: str | Path | None = None) -> mujoco.MjSpec:
    """MjSpec of arm + floor + obstacles (+ held object when the scenario holds one)."""
    arm = load_arm(scenario.arm)
    if model_path is not None or not arm.is_urdf:
        spec = _mjcf_arm(scenario, Path(model_path) if model_path else arm.mjcf)
    else:
        spec = _urdf_arm(scenario, arm)
    spec.modelname = f'{spec.modelname}_{scenario.name}'
    world = spec.worldbody
    world.add_light(name='top', pos=[0, 0, 2.5], dir=[0, 0, -1], diffuse=[0.8, 0.8, 0.8])
    world.add_geom(name='floor', type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1.5, 1.5, 0.05],
                   contype=0, conaffinity=1, rgba=[0.75, 0.75, 0.72, 1])
    for obs in scenario.obstacles:
        size = np.asarray(obs.size, float)
        if obs.type == 'box':
            msize = np.append(size / 2.0, [])           # MuJoCo box: half lengths
        elif obs.type == 'cylinder':
            msize = np.array([size[0], size[1] / 2.0, 0])
        else:
            msize = np.array([size[0], 0, 0])
        world.add_geom(name=OBSTACLE_PREFIX + obs.name, type=_GEOM_TYPES[obs.type],
                       size=np.resize(msize, 3), pos=obs.position, quat=obs.quaternion,
                       contype=0, conaffinity=1, rgba=[0.45, 0.5, 0.6, 0.9])
    return spec


def build_scene_xml(scenario: Scenario, model_path: str | Path | None = None) -> str:
    """MJCF text of the scene (see scene_spec)."""
    spec = scene_spec(scenario, model_path)
    spec.compile()
    return spec.to_xml()


def scenario_arm(scenario: Scenario) -> ArmModel:
    """The planner's model of the scenario's arm (with the held object if it holds one), as
    ArmSimulator builds it, without a simulator."""
    spec = load_arm(scenario.arm)
    if spec.is_urdf:
        return ArmModel.from_urdf(robot_description_urdf(spec, scenario.holds_object), spec,
                                  f'{spec.urdf} ({scenario.name})')
    return ArmModel(write_scene(scenario), spec=spec)


def write_scene(scenario: Scenario, out: str | Path | None = None,
                model_path: str | Path | None = None) -> Path:
    """Writes the compiled scene MJCF; a temporary file when ``out`` is None."""
    xml = build_scene_xml(scenario, model_path)
    if out is None:
        handle = tempfile.NamedTemporaryFile('w', suffix=f'_{scenario.name}.xml', delete=False)
        with handle:
            handle.write(xml)
        return Path(handle.name)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(xml)
    return out
