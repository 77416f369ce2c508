"""A speed limit for every point of the arm that can touch (power and force limiting).

ISO/TS 15066:2016 Annex A (transient contact with a fixed obstacle): the arm brings its
effective mass at the touching point into the touch,

    m_u = 1 / (u^T J_p M^-1 J_p^T u)                       (J_p: the point's Jacobian,
                                                             M: the joint-space mass matrix,
                                                             u: the direction of motion)

and the contact takes it as a spring of stiffness k: the kinetic energy 1/2 m_u v^2 becomes
F^2 / (2 k), so F = v sqrt(m_u k), and the permissible speed is v = F_max / sqrt(m_u k).

MuJoCo's soft contacts (the default ``solref``) are a spring-damper whose stiffness and damping
both scale with the effective mass of the constraint: damping b = kappa m (kappa =
2 d / (d_max timeconst), about 95 1/s with the default solref/solimp). The force of a touch is
then set by the damper: kappa m v in the first millisecond (measured: 92-110 1/s head-on,
bench/contact_calibration.py), and it stays there while the joint controller keeps driving. A
spring-damper touched at speed v presses with k x + b dx/dt <= v (sqrt(m k) + b) while it is
compressed (the energy bounds k x, the speed only falls), so the one model used here is

    F <= v (sqrt(m_u k) + kappa m_u)          v_permissible = F_max / (sqrt(m_u k) + kappa m_u)

with ``stiffness`` k [N/m] (ISO's spring; 0 for MuJoCo's contacts, whose peak is the damper's)
and ``damping_rate`` kappa [1/s] (0 on a real cell, where the spring is what ISO/TS 15066
tabulates and measures). Both are calibrated against measured touches (docs/safety.md).

The points (sim/touch_points.py): spheres along every link's capsule (its radius, at 1/n .. n/n
of its axis from the joint that moves it) and the corners of the held object's box (any other
geom: its bounding box corners). A sphere approaches an obstacle at its centre's velocity
(turning about its centre sweeps no new space) and touches with its leading point, where m_u
is taken. Under MuJoCo's damper the force of a touch at a given joint speed grows toward the
joint's axis (kappa I omega / r), so the stations along the links matter, not only the ends.
The trajectory is then timed so that at every sample each point stays under the permissible
speed for its own effective mass in its own direction of motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from contact_path_teach.core.robot import ArmModel

__all__ = ['ContactModel', 'PointSpeedLimit', 'TouchPoint']


@dataclass(frozen=True)
class ContactModel:
    """The force a touch at speed v [m/s] can reach with effective mass m [kg]:

        F <= v (sqrt(m k) + kappa m)
    """

    force_limit_n: float                 # F_max [N]
    stiffness_n_per_m: float = 0.0       # k: ISO/TS 15066 A.3 spring constant [N/m]
    damping_rate_per_s: float = 0.0      # kappa: contact damping per effective mass [1/s]

    def __post_init__(self) -> None:
        for name in ('force_limit_n', 'stiffness_n_per_m', 'damping_rate_per_s'):
            value = getattr(self, name)
            if isinstance(value, bool) or not (np.isfinite(value) and value >= 0):
                raise ValueError(f'{name} must be a finite number >= 0, got {value!r}')
        if self.force_limit_n <= 0:
            raise ValueError(f'force_limit_n must be > 0, got {self.force_limit_n!r}')
        if self.stiffness_n_per_m == 0 and self.damping_rate_per_s == 0:
            raise ValueError('the contact model needs a stiffness or a damping rate > 0')

    def force_per_speed(self, mass: np.ndarray) -> np.ndarray:
        """Peak force per approach speed [N s/m] of a touch with effective mass ``mass`` [kg]."""
        m = np.asarray(mass, float)
        out = self.damping_rate_per_s * m
        if self.stiffness_n_per_m > 0:                  # (0 * inf would be nan)
            out = out + np.sqrt(m * self.stiffness_n_per_m)
        return out

    def permissible_speed(self, mass: np.ndarray) -> np.ndarray:
        """Largest approach speed [m/s] whose touch stays under ``force_limit_n``."""
        return self.force_limit_n / self.force_per_speed(mass)


@dataclass(frozen=True)
class TouchPoint:
    """A point that can touch, fixed on the body moved by joint ``joint`` (Pinocchio index);
    with ``radius`` > 0 a sphere, whose leading point (``radius`` ahead of the centre in the
    centre's direction of motion) is the one checked."""

    joint: int
    name: str                 # geom and corner, for reports
    offset: np.ndarray        # (3,) in that joint's frame [m]
    radius: float = 0.0       # [m]


class PointSpeedLimit:
    """The largest path speed at which every touch point stays under its permissible speed."""

    def __init__(self, arm: ArmModel, points: list[TouchPoint], contact: ContactModel,
                 normal_cone_deg: float = 0.0) -> None:
        """``normal_cone_deg``: the obstacle's surface normal is not known; the limit holds
        for any normal within this angle of the direction of approach (0: head-on only)."""
        if not points:
            raise ValueError('no touch points: the arm has no collision geometry')
        if not (np.isfinite(normal_cone_deg) and 0.0 <= normal_cone_deg < 90.0):
            raise ValueError(f'normal_cone_deg must be in [0, 90), got {normal_cone_deg}')
        self.arm = arm
        self.points = points
        self.contact = contact
        self.normal_cone_deg = float(normal_cone_deg)
        joints = np.array([p.joint for p in points])
        self._offsets = np.array([p.offset for p in points])
        self._radii = np.array([p.radius for p in points], float)
        self._joints = [int(j) for j in np.unique(joints)]
        self._group = np.searchsorted(self._joints, joints)     # point -> its joint's row
        self._data = arm.model.createData()
        # the rotor inertia (MuJoCo's armature) moves with the joint in a touch: it is in M
        rotor = getattr(arm, 'rotor_inertia', None)
        self._rotor = np.diag(np.zeros(arm.model.nv) if rotor is None
                              else np.asarray(rotor, float))

    def _kinematics(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per touch point at ``q``: rotation of its joint frame, that joint's world-aligned
        Jacobian (6, nv); and the mass matrix (Pinocchio crba plus the rotor inertia)."""
        model, data = self.arm.model, self._data
        pin.computeJointJacobians(model, data, q)
        mass = pin.crba(model, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T + self._rotor   # crba fills the upper half
        rot = np.empty((len(self._joints), 3, 3))
        jac6 = np.empty((len(self._joints), 6, model.nv))
        for i, joint in enumerate(self._joints):
            rot[i] = data.oMi[joint].rotation
            jac6[i] = pin.getJointJacobian(model, data, joint,
                                           pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return rot[self._group], jac6[self._group], mass

    def point_jacobians(self, q: np.ndarray, dq_ds: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For the motion ``dq_ds`` at ``q``: the (P, 3, nv) translational Jacobians of the
        points where they would touch, their (P, 3) approach velocities per unit path speed,
        and the mass matrix (nv, nv).

        A sphere touches with its leading point (``radius`` ahead of its centre along the
        centre's motion) and approaches at its centre's velocity: turning about its centre a
        sphere sweeps no new space (the normal speed of a surface point is that of the
        centre), so a sphere on a joint axis does not approach anything by that joint.
        """
        rot, jac6, mass = self._kinematics(q)
        jac, vel = self._batch(rot[None], jac6[None], np.asarray(dq_ds, float)[None])
        return jac[0], vel[0], mass

    def _batch(self, rot: np.ndarray, jac6: np.ndarray, dq_ds: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
        """(K, P, 3, nv) Jacobians at the touching points and (K, P, 3) approach velocities
        for K configurations at once."""
        r = np.einsum('kpij,pj->kpi', rot, self._offsets)         # joint origin -> point
        omega = np.einsum('kpin,kn->kpi', jac6[:, :, 3:], dq_ds)
        vel = np.einsum('kpin,kn->kpi', jac6[:, :, :3], dq_ds) + np.cross(omega, r)
        norm = np.linalg.norm(vel, axis=-1, keepdims=True)
        r = r + self._radii[None, :, None] * np.divide(vel, norm, out=np.zeros_like(vel),
                                                       where=norm > 1e-12)
        # omega x r = -[r]x omega, for every point and joint column at once
        skew = np.zeros(r.shape + (3,))
        skew[..., 0, 1], skew[..., 0, 2], skew[..., 1, 2] = -r[..., 2], r[..., 1], -r[..., 0]
        skew[..., 1, 0], skew[..., 2, 0], skew[..., 2, 1] = r[..., 2], -r[..., 1], r[..., 0]
        return jac6[:, :, :3] - skew @ jac6[:, :, 3:], vel

    def _forces(self, jac: np.ndarray, vel: np.ndarray, mass: np.ndarray) -> np.ndarray:
        """(K, P) peak force per unit path speed of every point: for a contact normal n,
        (n . v) (sqrt(m_n k) + kappa m_n) with m_n = 1 / (n^T J M^-1 J^T n) at the touching
        point; the largest over n = u (the direction of approach) and, with a normal cone,
        over normals on two rings around u (half the cone angle and the full)."""
        speed = np.linalg.norm(vel, axis=-1)
        u = np.divide(vel, speed[..., None], out=np.zeros_like(vel),
                      where=speed[..., None] > 1e-12)
        normals = [(u, 1.0)]
        if self.normal_cone_deg > 0:
            a = np.cross(u, np.array([1.0, 0.0, 0.0]))
            a = np.where(np.linalg.norm(a, axis=-1, keepdims=True) < 0.1,
                         np.cross(u, np.array([0.0, 1.0, 0.0])), a)
            a /= np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-12)
            b = np.cross(u, a)
            for angle in np.radians([self.normal_cone_deg / 2, self.normal_cone_deg]):
                for phi in np.linspace(0.0, 2 * np.pi, 8, endpoint=False):
                    n = np.cos(angle) * u + np.sin(angle) * (np.cos(phi) * a + np.sin(phi) * b)
                    normals.append((n, float(np.cos(angle))))
        worst = np.zeros(speed.shape)
        for n, cos in normals:
            jn = np.einsum('kpi,kpin->kpn', n, jac)               # n^T J_p
            minv = np.linalg.solve(mass, np.swapaxes(jn, 1, 2))    # (K, nv, P)
            m_n = 1.0 / np.maximum(np.einsum('kpn,knp->kp', jn, minv), 1e-12)
            worst = np.maximum(worst, cos * speed * self.contact.force_per_speed(m_n))
        return np.where(speed > 1e-12, worst, 0.0)

    def force_per_speed(self, q: np.ndarray, dq_ds: np.ndarray) -> tuple[float, int]:
        """Worst peak force per unit path speed over the points [N per m/s] and that point.

        ``dq_ds``: joint motion per unit of the path parameter; each point's approach speed
        and direction come from it (point_jacobians), then v (sqrt(m_u k) + kappa m_u).
        """
        jac, vel, mass = self.point_jacobians(q, dq_ds)
        worst = self._forces(jac[None], vel[None], mass[None])[0]
        k = int(np.argmax(worst))
        return float(worst[k]), k

    def path_speed_limits(self, q: np.ndarray, dq_ds: np.ndarray) -> np.ndarray:
        """(K,) largest path speed at each sample [path units/s] (inf where nothing moves)."""
        kin = [self._kinematics(qi) for qi in q]
        rot = np.array([k[0] for k in kin])
        jac6 = np.array([k[1] for k in kin])
        mass = np.array([k[2] for k in kin])
        jac, vel = self._batch(rot, jac6, np.asarray(dq_ds, float))
        worst = self._forces(jac, vel, mass).max(axis=1)
        return np.where(worst > 0, self.contact.force_limit_n / np.maximum(worst, 1e-300),
                        np.inf)
