"""The arm from its MJCF through Pinocchio: FK, Jacobians, gravity, and tool-down IK.

The MuJoCo simulator loads the same file, so kinematics and gravity cannot drift apart
(test/core/test_robot.py checks both against MuJoCo).

IK is closed form for the reference geometry (a vertical articulated arm whose joints 3, 4, 5
lie on one line, with the tool pointing straight down and joint 4 at zero): it runs on whole
batches of points at once, which the optimisers need (method.md Eq. 11-17: theta^q = IK(x^q)
for every evaluation point of every candidate path). The link lengths are read from the model,
and the structure is checked when the model is loaded.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

from contact_path_teach.core.errors import ModelError

__all__ = ['ArmModel', 'LinkSegment', 'TOOL_DOWN']

# Fixed hand orientation while teaching: tool axis along -z (Ry(pi)), tool x along -x.
TOOL_DOWN = np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])


@dataclass(frozen=True)
class LinkSegment:
    """A link as the segment its contact points lie on, at one configuration [m]."""

    link_index: int          # k: the link moved by joint k
    name: str
    start: np.ndarray        # (3,)
    end: np.ndarray          # (3,)


class ArmModel:
    """A 6-DOF arm loaded from MJCF: kinematics and gravity by Pinocchio.

    Angles in rad, lengths in m, torques in N m. ``hand_site`` is the MJCF site at the hand point
    (the tool flange); it is a Pinocchio operational frame of the same name.
    """

    def __init__(self, mjcf_path: str | Path, hand_site: str = 'flange') -> None:
        path = Path(mjcf_path)
        if not path.is_file():
            raise ModelError(f'robot model file not found: {path}')
        try:
            self.model = pin.buildModelFromMJCF(str(path))
        except Exception as exc:  # noqa: BLE001 - Pinocchio raises plain RuntimeError/ValueError
            raise ModelError(f'Pinocchio cannot load {path}: {exc}') from exc
        self.path = path
        self.data = self.model.createData()
        if self.model.nq != 6:
            raise ModelError(f'{path}: expected a 6-DOF arm, the model has nq={self.model.nq}')
        if not self.model.existFrame(hand_site):
            raise ModelError(f'{path}: no site named {hand_site!r} (the hand point)')
        self.hand_site = hand_site
        self.hand_frame = self.model.getFrameId(hand_site)
        self.joint_names = [self.model.names[i] for i in range(1, self.model.njoints)]
        self.link_names = [self.model.frames[self._body_frame(j)].name for j in range(1, 7)]
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()
        self._read_geometry()
        self.held_object_length = _held_object_length(path)
        # collision geometry (core/body.py), read now: a robot_description file may be
        # temporary
        try:
            self.collision_geometry = pin.buildGeomFromMJCF(self.model, str(path),
                                                            pin.GeometryType.COLLISION)
        except Exception:  # noqa: BLE001 - the body cost then names the problem when used
            self.collision_geometry = None

    # --- model structure -------------------------------------------------------------------
    def _body_frame(self, joint_id: int) -> int:
        for fid, frame in enumerate(self.model.frames):
            if frame.parentJoint == joint_id and frame.type == pin.FrameType.BODY:
                return fid
        raise ModelError(f'{self.path}: joint {joint_id} moves no body')

    def _read_geometry(self) -> None:
        """Link lengths from the joint placements; checks the geometry the IK assumes."""
        q0 = np.zeros(6)
        pin.forwardKinematics(self.model, self.data, q0)
        pin.updateFramePlacements(self.model, self.data)
        origins = np.array([self.data.oMi[j].translation for j in range(1, 7)])
        axes = self.joint_axes(q0)
        hand = self.data.oMf[self.hand_frame].translation
        expected = [(0, 0, 1), (0, 1, 0), (0, 1, 0), (0, 0, 1), (0, 1, 0), (0, 0, 1)]
        if not np.allclose(np.abs(axes), np.abs(np.array(expected, float)), atol=1e-9):
            raise ModelError(f'{self.path}: joint axes at zero pose are {axes.tolist()}, '
                             'the closed-form IK needs z, y, y, z, y, z (arm straight up)')
        chain = np.vstack([origins, hand])
        if not np.allclose(chain[:, :2], 0.0, atol=1e-9):
            raise ModelError(f'{self.path}: joints and hand point must lie on the z axis '
                             'at zero pose')
        z = chain[:, 2]
        self.shoulder = origins[1].copy()                 # x_l2 in Eq. 24
        self.upper_arm = z[2] - z[1]                      # l2
        self.forearm = z[4] - z[2]                        # l3 + l4 (joints 3, 4, 5 on one line)
        self.wrist_to_hand = z[6] - z[4]                  # l5 + l6
        self.reach = z[6] - z[1]                          # sum l2..l6 (Eq. 23)
        self.link_lengths = np.diff(np.concatenate([[0.0], z]))  # l0+... per joint step

    # --- kinematics and dynamics -----------------------------------------------------------
    def hand_position(self, q: np.ndarray) -> np.ndarray:
        """Hand point (flange) position FK(theta) [m]."""
        pin.forwardKinematics(self.model, self.data, np.asarray(q, float))
        return pin.updateFramePlacement(self.model, self.data, self.hand_frame).translation.copy()

    def hand_pose(self, q: np.ndarray) -> pin.SE3:
        pin.forwardKinematics(self.model, self.data, np.asarray(q, float))
        return pin.updateFramePlacement(self.model, self.data, self.hand_frame).copy()

    def point_jacobian(self, q: np.ndarray, link_index: int, point: np.ndarray) -> np.ndarray:
        """3x6 translational Jacobian of a world point rigidly attached to link k."""
        q = np.asarray(q, float)
        pin.computeJointJacobians(self.model, self.data, q)
        jac = pin.getJointJacobian(self.model, self.data, link_index,
                                   pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        r = np.asarray(point, float) - self.data.oMi[link_index].translation
        # v_point = v_origin + omega x r = v_origin - [r]x omega
        return jac[:3] - pin.skew(r) @ jac[3:]

    def hand_jacobian(self, q: np.ndarray) -> np.ndarray:
        """J_v: 3x6 translational Jacobian of the hand point (Eq. 9)."""
        return self.point_jacobian(q, 6, self.hand_position(q))

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """tau_g(theta): joint torque that holds the arm (and held object) still [N m]."""
        return pin.computeGeneralizedGravity(self.model, self.data, np.asarray(q, float)).copy()

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """RNEA: joint torque for the motion (links only; rotor inertia is motor side) [N m]."""
        return pin.rnea(self.model, self.data, np.asarray(q, float), np.asarray(qd, float),
                        np.asarray(qdd, float)).copy()

    def joint_origins(self, q: np.ndarray) -> np.ndarray:
        """(7, 3): origins of joints 1..6 and the hand point, world frame [m]."""
        pin.forwardKinematics(self.model, self.data, np.asarray(q, float))
        pts = [self.data.oMi[j].translation.copy() for j in range(1, 7)]
        pts.append(pin.updateFramePlacement(self.model, self.data, self.hand_frame).translation)
        return np.array(pts)

    def joint_axes(self, q: np.ndarray) -> np.ndarray:
        """(6, 3): joint axes in the world frame."""
        # the angular rows of the world-aligned joint Jacobian are the joint axes
        pin.computeJointJacobians(self.model, self.data, np.asarray(q, float))
        jac = pin.getJointJacobian(self.model, self.data, 6,
                                   pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return jac[3:].T.copy()

    def link_segments(self, q: np.ndarray) -> list[LinkSegment]:
        """Each link as the segment from its joint to the next joint (link 6 to the hand)."""
        pts = self.joint_origins(q)
        return [LinkSegment(k, self.link_names[k - 1], pts[k - 1], pts[k]) for k in range(1, 7)]

    def tool_axis(self, q: np.ndarray) -> np.ndarray:
        return self.hand_pose(q).rotation[:, 2].copy()

    # --- closed-form IK, tool pointing down --------------------------------------------------
    def ik_tool_down(self, x: np.ndarray, q_ref: np.ndarray | None = None
                     ) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles putting the hand at ``x`` (..., 3) with the tool pointing down.

        Branch: elbow up, front reach, joint 4 at 0; joints 1 and 6 unwrapped along the last
        axis before ``...`` so a sampled path stays on one continuous branch, starting near
        ``q_ref`` (the configuration the path is warm-started from).
        Returns (q (..., 6), reach_excess (...)): reach_excess > 0 [m] where the point is out of
        reach (q is then the arm stretched toward it) - the optimiser's G5 keeps paths inside.
        """
        x = np.asarray(x, float)
        wc = x.copy()
        wc[..., 2] += self.wrist_to_hand                  # wrist centre (joint 5)
        phi = np.arctan2(wc[..., 1], wc[..., 0])
        r = np.hypot(wc[..., 0], wc[..., 1])
        h = wc[..., 2] - self.shoulder[2]
        a, b = self.upper_arm, self.forearm
        dist = np.hypot(r, h)
        excess = dist - (a + b)
        c3 = np.clip((dist ** 2 - a * a - b * b) / (2 * a * b), -1.0, 1.0)
        q3 = np.arccos(c3)
        q2 = np.arctan2(r, h) - np.arctan2(b * np.sin(q3), a + b * np.cos(q3))
        q5 = np.pi - q2 - q3
        if x.ndim >= 2:
            # np.unwrap along the path, without its generality's overhead
            jumps = np.diff(phi, axis=-1)
            turns = np.round(jumps / (2 * np.pi))
            if turns.any():
                phi = phi.copy()
                phi[..., 1:] -= 2 * np.pi * np.cumsum(turns, axis=-1)
        if q_ref is not None:
            # shift the whole branch by 2 pi k so it starts nearest the reference
            first = phi[..., :1] if x.ndim >= 2 else phi
            phi = phi - 2 * np.pi * np.round((first - q_ref[0]) / (2 * np.pi))
        q = np.stack([phi, q2, q3, np.zeros_like(phi), q5, phi], axis=-1)
        return q, excess

    def within_limits(self, q: np.ndarray, margin: float = 0.0) -> np.ndarray:
        q = np.asarray(q, float)
        return np.all((q >= self.lower + margin) & (q <= self.upper - margin), axis=-1)


def _held_object_length(path: Path) -> float:
    """Length along the tool axis of the held object's box (0 if the model holds none) [m]."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ModelError(f'{path}: not valid XML: {exc}') from exc
    for geom in root.iter('geom'):
        if geom.get('name') == 'held_object_geom':
            size = [float(v) for v in geom.get('size', '0 0 0').split()]
            return 2.0 * size[-1]
    return 0.0
