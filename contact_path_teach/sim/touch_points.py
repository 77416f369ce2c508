"""The points of the arm that can touch, from the collision geometry of the MuJoCo model.

Every geom on a body that a joint moves and that can collide (contype or conaffinity set):
a capsule or a cylinder gives spheres of its radius at ``stations`` points of its axis, from
1/stations of it (measured from the end nearer its joint) to its far end; a sphere gives
itself; anything else (a box such as the held object, a mesh) the corners of its bounding box
(MuJoCo's ``geom_aabb``, any geom type). Each point is expressed in the frame of the joint that
moves its body (Pinocchio's joint of the same name), so the planner's model moves it. The
innermost 1/stations of each capsule, next to its joint, is left out (docs/limits.md).
"""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pinocchio as pin

from contact_path_teach.core.robot import ArmModel
from contact_path_teach.core.speed_limit import TouchPoint

__all__ = ['touch_points']


def _moving_joint(model: mujoco.MjModel, body: int) -> int | None:
    """The MuJoCo joint that moves ``body`` (its own, else its nearest ancestor's)."""
    while body > 0:
        if model.body_jntnum[body] > 0:
            return int(model.body_jntadr[body] + model.body_jntnum[body] - 1)
        body = int(model.body_parentid[body])
    return None


def _geom_points(model: mujoco.MjModel, data: mujoco.MjData, g: int, joint_origin: np.ndarray,
                 stations: int) -> list[tuple[np.ndarray, float]]:
    """(point in the world at qpos0, radius) of one geom.

    A capsule or a cylinder: spheres of its radius at ``stations`` points of its axis, at
    fractions 1/stations .. 1 from the end nearer the joint that moves it (a capsule is the
    hull of the spheres along its axis; a cylinder lies inside the same hull). A sphere: itself.
    Anything else (box, mesh): the corners of its bounding box.
    """
    kind = int(model.geom_type[g])
    size = model.geom_size[g]
    rot = data.geom_xmat[g].reshape(3, 3)
    if kind in (int(mujoco.mjtGeom.mjGEOM_CAPSULE), int(mujoco.mjtGeom.mjGEOM_CYLINDER)):
        ends = data.geom_xpos[g] + np.outer([-size[1], size[1]], rot[:, 2])
        near, far = ends if np.linalg.norm(ends[0] - joint_origin) <= \
            np.linalg.norm(ends[1] - joint_origin) else ends[::-1]
        return [(near + f * (far - near), float(size[0]))
                for f in np.arange(1, stations + 1) / stations]
    if kind == int(mujoco.mjtGeom.mjGEOM_SPHERE):
        return [(data.geom_xpos[g].copy(), float(size[0]))]
    centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    corners = centre + half * signs
    return [(c, 0.0) for c in corners @ rot.T + data.geom_xpos[g]]


def touch_points(model: mujoco.MjModel, arm: ArmModel, stations: int = 4) -> list[TouchPoint]:
    """The points of the arm's collision geoms that can touch, in Pinocchio joint frames."""
    if stations < 1:
        raise ValueError(f'stations must be >= 1, got {stations}')
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)                  # qpos = qpos0
    q0 = np.zeros(arm.model.nq)
    for name in arm.joint_names:
        jid = model.joint(name).id
        q0[arm.model.joints[arm.model.getJointId(name)].idx_q] = \
            data.qpos[model.jnt_qposadr[jid]]
    pdata = arm.model.createData()
    pin.forwardKinematics(arm.model, pdata, q0)
    out: list[TouchPoint] = []
    for g in range(model.ngeom):
        if not (model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        joint = _moving_joint(model, int(model.geom_bodyid[g]))
        if joint is None:
            continue
        name = model.joint(joint).name
        if not arm.model.existJointName(name):
            continue
        placement = pdata.oMi[arm.model.getJointId(name)]
        gname = model.geom(g).name or f'geom{g}'
        for i, (world, radius) in enumerate(_geom_points(model, data, g, placement.translation,
                                                         stations)):
            local = (world - placement.translation) @ placement.rotation
            out.append(TouchPoint(arm.model.getJointId(name), f'{gname}[{i}]', local, radius))
    return out
