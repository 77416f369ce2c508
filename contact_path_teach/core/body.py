"""The arm's own volume as capsules, posed for whole batches of joint configurations.

Extension, not in the paper: the costs of the paper live in hand space or in the
space of a few joints, so a correction that clears a contact of the hand can bring the forearm
onto the same obstacle. The body cost (``costs.py``, G7) needs where every part of the arm is
along a candidate path: this module gives each collision geometry of the robot description as
a capsule (a segment and a radius) on its joint, and poses them with a forward kinematics
vectorised over any batch of configurations (Pinocchio poses one configuration per call; the
optimiser scores thousands per batch).

Robot data only: geometries fixed to the world (the base, and in a scene file the obstacles)
are left out, so nothing of the environment reaches the planner. Arm-agnostic: any serial
chain of revolute joints; boxes, cylinders, capsules, spheres and meshes (their bounding box)
become capsules along their longest axis.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from contact_path_teach.core.errors import ModelError
from contact_path_teach.core.robot import ArmModel

__all__ = ['ArmBody', 'Capsule', 'segment_distance']

_AXES = {'X': (1.0, 0.0, 0.0), 'Y': (0.0, 1.0, 0.0), 'Z': (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class Capsule:
    """A segment [a, b] in the frame of joint ``joint`` (1-based, Pinocchio's id) and a radius."""

    name: str
    joint: int
    a: np.ndarray
    b: np.ndarray
    radius: float


def _local_box(geom) -> tuple[np.ndarray, np.ndarray]:
    """The bounding box (lower, upper corner) of a collision geometry in its own frame."""
    kind = type(geom).__name__
    if kind == 'Box':
        return -np.asarray(geom.halfSide, float), np.asarray(geom.halfSide, float)
    if kind in ('Capsule', 'Cylinder', 'Sphere'):
        r = float(geom.radius)
        h = r if kind == 'Sphere' else float(geom.halfLength) + (r if kind == 'Capsule' else 0.0)
        return -np.array([r, r, h]), np.array([r, r, h])
    geom.computeLocalAABB()                 # meshes, convex hulls
    return np.asarray(geom.aabb_local.min_, float), np.asarray(geom.aabb_local.max_, float)


def _box_capsule(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """The capsule holding a box: (centre, half segment along the longest axis, radius)."""
    centre, extent = 0.5 * (lo + hi), 0.5 * (hi - lo)
    axis = int(np.argmax(extent))
    others = [i for i in range(3) if i != axis]
    half = np.zeros(3)
    half[axis] = extent[axis]               # to the end faces; the radius holds the corners
    return centre, half, float(np.hypot(*extent[others]))


def _capsule(obj: pin.GeometryObject) -> Capsule:
    """The capsule that holds a collision geometry: its longest axis and the radius across."""
    geom = obj.geometry
    kind = type(geom).__name__
    centre = np.zeros(3)
    if kind in ('Capsule', 'Cylinder'):
        half = np.array([0.0, 0.0, float(geom.halfLength)])
        radius = float(geom.radius)
    elif kind == 'Sphere':
        half, radius = np.zeros(3), float(geom.radius)
    else:
        centre, half, radius = _box_capsule(*_local_box(geom))
    place = obj.placement
    return _canonical(Capsule(obj.name, int(obj.parentJoint), place.act(centre - half),
                              place.act(centre + half), radius))


def _link_capsule(objs: list[pin.GeometryObject], link: pin.SE3) -> Capsule:
    """One capsule for a link made of several collision geometries (the Panda's fingers: four
    boxes each): the capsule of their joint bounding box in the link's own frame. G7 costs
    per capsule, and a finger's four 2 cm boxes are one part of the arm."""
    rot, pos = np.asarray(link.rotation), np.asarray(link.translation)
    corners = []
    for o in objs:
        lo, hi = _local_box(o.geometry)
        box = np.array([[(lo, hi)[i][0], (lo, hi)[j][1], (lo, hi)[k][2]]
                        for i in (0, 1) for j in (0, 1) for k in (0, 1)])
        corners.append(box @ np.asarray(o.placement.rotation).T
                       + np.asarray(o.placement.translation))      # joint frame
    local = (np.vstack(corners) - pos) @ rot                          # link frame
    centre, half, radius = _box_capsule(local.min(axis=0), local.max(axis=0))
    a, b = rot @ (centre - half) + pos, rot @ (centre + half) + pos
    name = objs[0].name.rsplit('_', 1)[0] + '_0'
    return _canonical(Capsule(name, int(objs[0].parentJoint), a, b, radius))


def _canonical(c: Capsule) -> Capsule:
    """End a nearer the joint's origin: an MJCF capsule and the URDF cylinder made of it (its
    axis may be flipped) give the same capsule, and the same rows of obstacle balls."""
    if np.linalg.norm(c.b) < np.linalg.norm(c.a) - 1e-12:
        return Capsule(c.name, c.joint, c.b, c.a, c.radius)
    return c


class ArmBody:
    """Capsules of the arm's collision geometry and their poses for batches of configurations.

    ``capsules`` come from the robot description's collision geometry on the arm's moving
    joints (never the world-fixed ones); ``segments(q)`` poses them for (..., nq) joint
    configurations in one numpy pass.
    """

    def __init__(self, arm: ArmModel, geometry: pin.GeometryModel | None = None) -> None:
        self.arm = arm
        model = arm.model
        if geometry is None:
            geometry = getattr(arm, 'collision_geometry', None) or \
                _collision_geometry(model, arm.path)
        by_link: dict[int, list[pin.GeometryObject]] = {}
        for o in geometry.geometryObjects:
            if o.parentJoint > 0:
                by_link.setdefault(int(o.parentFrame), []).append(o)
        self.capsules = [_capsule(objs[0]) if len(objs) == 1 else
                         _link_capsule(objs, model.frames[link].placement)
                         for link, objs in by_link.items()]
        if not self.capsules:
            raise ModelError(f"{arm.path}: no collision geometry on the arm's joints")
        self.n_joints = model.njoints - 1
        self._parents = [int(model.parents[i]) for i in range(1, model.njoints)]
        self._placement_r = np.array([model.jointPlacements[i].rotation
                                      for i in range(1, model.njoints)])
        self._placement_p = np.array([model.jointPlacements[i].translation
                                      for i in range(1, model.njoints)])
        self._axes = np.array([_joint_axis(model, i) for i in range(1, model.njoints)])
        self._q_index = [int(model.joints[i].idx_q) for i in range(1, model.njoints)]
        self._identity = [bool(np.array_equal(r, np.eye(3))) for r in self._placement_r]
        self._principal = []
        for axis in self._axes:
            k = np.flatnonzero(np.abs(axis) > 1 - 1e-12)
            self._principal.append((int(k[0]), float(np.sign(axis[k[0]]))) if k.size == 1
                                   else (-1, 0.0))
        self.joint_of = np.array([c.joint for c in self.capsules])
        self.radii = np.array([c.radius for c in self.capsules])
        self._a = np.array([c.a for c in self.capsules])
        self._b = np.array([c.b for c in self.capsules])
        self.names = [c.name for c in self.capsules]
        # capsules by joint, their ends as the columns a_0 b_0 a_1 b_1 ... of one matrix
        self._per_joint = []
        for j in sorted(set(int(x) for x in self.joint_of)):
            caps = np.flatnonzero(self.joint_of == j)
            local = np.stack([self._a[caps], self._b[caps]], axis=-1)        # (m, 3, 2)
            self._per_joint.append((j - 1, caps, np.ascontiguousarray(
                np.transpose(local, (1, 0, 2)).reshape(3, -1))))

    def joint_frames(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World rotations (..., n, 3, 3) and origins (..., n, 3) of every joint frame."""
        q = np.asarray(q, float)
        shape = q.shape[:-1]
        flat = q.reshape(-1, q.shape[-1])
        n = flat.shape[0]
        rot = np.empty((n, self.n_joints, 3, 3))
        pos = np.empty((n, self.n_joints, 3))
        for i in range(self.n_joints):
            parent = self._parents[i] - 1
            if parent < 0:
                r0 = np.broadcast_to(self._placement_r[i], (n, 3, 3))
                p0 = np.broadcast_to(self._placement_p[i], (n, 3))
            else:
                rp = rot[:, parent]
                r0 = rp if self._identity[i] else _matmul(rp, self._placement_r[i])
                p0 = pos[:, parent] + (rp.reshape(-1, 3) @ self._placement_p[i]).reshape(n, 3)
            angle = flat[:, self._q_index[i]]
            k, sign = self._principal[i]
            if k >= 0:                  # about a principal axis: two columns mix
                u, w = (k + 1) % 3, (k + 2) % 3
                c, s = np.cos(angle)[:, None], sign * np.sin(angle)[:, None]
                out = rot[:, i]
                out[:, :, k] = r0[:, :, k]
                out[:, :, u] = c * r0[:, :, u] + s * r0[:, :, w]
                out[:, :, w] = c * r0[:, :, w] - s * r0[:, :, u]
            else:
                rot[:, i] = _rotate_columns(r0, self._axes[i], angle)
            pos[:, i] = p0
        return (rot.reshape(shape + (self.n_joints, 3, 3)),
                pos.reshape(shape + (self.n_joints, 3)))

    def segments(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Capsule end points in the world for (..., nq) configurations: two (..., C, 3)."""
        rot, pos = self.joint_frames(q)
        shape = rot.shape[:-3]
        rot = rot.reshape((-1,) + rot.shape[-3:])
        pos = pos.reshape((-1,) + pos.shape[-2:])
        n, count = rot.shape[0], len(self.capsules)
        a, b = np.empty((n, count, 3)), np.empty((n, count, 3))
        for j, caps, local in self._per_joint:          # one product per joint, (3, 2m)
            world = (np.ascontiguousarray(rot[:, j]).reshape(-1, 3) @ local
                     ).reshape(n, 3, len(caps), 2)
            a[:, caps] = pos[:, j, None] + np.swapaxes(world[..., 0], 1, 2)
            b[:, caps] = pos[:, j, None] + np.swapaxes(world[..., 1], 1, 2)
        return a.reshape(shape + (count, 3)), b.reshape(shape + (count, 3))

    def select(self, joints: set[int] | None = None, names: set[str] | None = None
               ) -> np.ndarray:
        """Indices of the capsules on the given joints (1-based) or with the given names."""
        out = [i for i, c in enumerate(self.capsules)
               if (joints is not None and c.joint in joints)
               or (names is not None and c.name in names)]
        return np.array(out, dtype=int)


def _collision_geometry(model: pin.Model, path: Path) -> pin.GeometryModel:
    try:
        if Path(path).suffix.lower() == '.urdf':
            return pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.COLLISION)
        return pin.buildGeomFromMJCF(model, str(path), pin.GeometryType.COLLISION)
    except Exception as exc:  # noqa: BLE001 - Pinocchio raises plain RuntimeError/ValueError
        raise ModelError(f'{path}: Pinocchio cannot read the collision geometry: {exc}') from exc


def _joint_axis(model: pin.Model, i: int) -> np.ndarray:
    joint = model.joints[i]
    name = joint.shortname()
    if joint.nq != 1 or joint.nv != 1:
        raise ModelError(f'joint {model.names[i]} ({name}): the body model needs revolute '
                         'joints with one coordinate')
    for prefix in ('JointModelR', 'JointModelRUB'):
        if name.startswith(prefix) and name[-1] in _AXES and len(name) == len(prefix) + 1:
            return np.array(_AXES[name[-1]])
    if name == 'JointModelRevoluteUnaligned':
        data = joint.createData()
        joint.calc(data, np.zeros(model.nq))
        return np.asarray(data.S)[3:, 0].copy()
    raise ModelError(f'joint {model.names[i]} ({name}): the body model needs revolute joints')


def _matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N, 3, 3) @ (3, 3) as one (3N, 3) @ (3, 3) product (stacked 3x3 products are slow)."""
    return (np.ascontiguousarray(a).reshape(-1, 3) @ b).reshape(a.shape)


def _rotate_columns(r: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """r @ Rot(axis, angle) for (N, 3, 3) r: for a principal axis, two columns mix."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    principal = np.flatnonzero(np.abs(axis) > 1 - 1e-12)
    if principal.size == 1:
        k = int(principal[0])
        i, j = (k + 1) % 3, (k + 2) % 3
        sign = float(np.sign(axis[k]))
        out = np.empty_like(r) if r.flags.writeable else np.empty(r.shape)
        out[:, :, k] = r[:, :, k]
        out[:, :, i] = c * r[:, :, i] + sign * s * r[:, :, j]
        out[:, :, j] = -sign * s * r[:, :, i] + c * r[:, :, j]
        return out
    skew = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                     [-axis[1], axis[0], 0.0]])
    rk = _matmul(r, skew)
    return r + s[..., None] * rk + (1.0 - c)[..., None] * _matmul(rk, skew)


def segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray
                     ) -> np.ndarray:
    """Distance between segments [p1, q1] and [p2, q2], broadcast over leading axes (..., 3).

    The closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9),
    vectorised; degenerate segments (points) are handled.
    """
    d1, d2 = q1 - p1, q2 - p2
    r = p1 - p2
    a = np.einsum('...i,...i->...', d1, d1)
    e = np.einsum('...i,...i->...', d2, d2)
    f = np.einsum('...i,...i->...', d2, r)
    c = np.einsum('...i,...i->...', d1, r)
    b = np.einsum('...i,...i->...', d1, d2)
    eps = 1e-12
    safe_a = np.where(a > eps, a, 1.0)
    safe_e = np.where(e > eps, e, 1.0)
    denom = a * e - b * b
    # both proper segments: the closest points of the lines, s clamped, then t
    s = np.where(denom > eps, np.clip((b * f - c * e) / np.where(denom > eps, denom, 1.0),
                                      0.0, 1.0), 0.0)
    t = (b * s + f) / safe_e
    # t outside [0, 1]: clamp it and recompute s for the clamped end
    s = np.where(t < 0.0, np.clip(-c / safe_a, 0.0, 1.0),
                 np.where(t > 1.0, np.clip((b - c) / safe_a, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    # the second is a point: t = 0, s from the first; the first is a point: s = 0
    s = np.where(e <= eps, np.clip(-c / safe_a, 0.0, 1.0), s)
    t = np.where(e <= eps, 0.0, t)
    t = np.where(a <= eps, np.clip(f / safe_e, 0.0, 1.0), t)
    s = np.where(a <= eps, 0.0, s)
    t = np.where((a <= eps) & (e <= eps), 0.0, t)
    c1 = p1 + s[..., None] * d1
    c2 = p2 + t[..., None] * d2
    return np.linalg.norm(c1 - c2, axis=-1)


def point_segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray,
                           squared: bool = False) -> np.ndarray:
    """Distances of (P, 3) points from segments [a, b] of shape (..., 3): (..., P), or their
    squares (``squared``: for a minimum over many segments, one square root after it).

    Two matrix products carry the batch (|a - p|^2 = |a|^2 - 2 a.p + |p|^2), so many
    segments against a few points cost about one pass over the segments.
    """
    points = np.asarray(points, float)
    d = b - a
    dd = np.maximum(np.einsum('...i,...i->...', d, d), 1e-18)[..., None]
    ad = np.einsum('...i,...i->...', a, d)[..., None]
    aa = np.einsum('...i,...i->...', a, a)[..., None]
    pd = d @ points.T                                              # (..., P)
    ap = a @ points.T
    pp = np.einsum('ij,ij->i', points, points)
    t = np.clip((pd - ad) / dd, 0.0, 1.0)
    # |a + t d - p|^2 = |a - p|^2 + 2 t d.(a - p) + t^2 |d|^2
    sq = np.maximum(aa - 2.0 * ap + pp + 2.0 * t * (ad - pd) + t * t * dd, 0.0)
    return sq if squared else np.sqrt(sq)


@dataclass(frozen=True)
class BodyObstacle:
    """Where a contact says an obstacle may be, in the world: a ball of ``radius`` at
    ``center`` against the side of the part that touched (see ``contact_obstacles``)."""

    center: np.ndarray
    radius: float
    contact: int                    # index of the contact in the history
    weight: float = 1.0             # prior of the obstacle being here, among its contact's
    scale: float = 1.0              # the contact's weight (repeats count more)


def contacted_capsules(body: ArmBody, part: str, link_index: int) -> np.ndarray:
    """The capsules of the part a contact was decided on (core/contact.py's classes).

    Held object: its own geometry; hand: the last two links but the held object; arm link k:
    links k - 1 and k (the forearm line k = 4 of the reference arm is links 3 and 4; for the
    upper arm k = 2 link 1 turns in place about its axis, and a capsule that does not move
    along the path is dropped by ``contact_obstacles``). A forearm touch at the elbow reads as
    an upper arm one; taking the next link as a full part of the obstacle was tried (with an
    earlier G7) and made upper arm corrections too wide, 80 instead of 30 corrections on 30
    generated upper arm scenarios: ``contact_obstacles`` gives it a share (``neighbour``).
    """
    from contact_path_teach.core.contact import PART_ARM, PART_OBJECT
    held = {c.name for c in body.capsules if c.name.startswith('held_object')}
    if part == PART_OBJECT:
        return body.select(names=held)
    k = body.n_joints if part != PART_ARM else int(link_index)
    joints = {k - 1, k}
    return np.array([i for i in body.select(joints=joints)
                     if body.capsules[i].name not in held], dtype=int)


def followed_joint_path(arm: ArmModel, points: np.ndarray, q_start: np.ndarray | None,
                        spacing: float = 0.005) -> tuple[np.ndarray, np.ndarray]:
    """The path a set of control points makes the arm follow: joint samples (M, n) about
    ``spacing`` [m] of hand travel apart, and the hand's path length at each (M,)."""
    from contact_path_teach.core.path import sample_spline
    coarse = sample_spline(points, 101)
    length = float(np.sum(np.linalg.norm(np.diff(coarse, axis=0), axis=1)))
    dense, q, _ = arm.ik_spline(points, max(21, int(length / spacing) + 1), q_start)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    return q, s


@dataclass(frozen=True)
class PlanePatch:
    """A surface a contact suggests: the half-space beyond ``point`` along ``normal`` (into the
    obstacle), within ``radius`` of ``point`` across the normal."""

    point: np.ndarray
    normal: np.ndarray
    radius: float
    contact: int
    weight: float = 1.0


def contact_obstacles(body: ArmBody, theta: np.ndarray, part: str, link_index: int,
                      followed: np.ndarray, q_start: np.ndarray | None, radius: float,
                      lookahead: float, index: int = 0, force: np.ndarray | None = None,
                      piece: float = 0.04, slow: float = 1.0 / 3.0,
                      weigh_by_speed: bool = True, neighbour: float = 0.0
                      ) -> list[BodyObstacle]:
    """Obstacle balls from one contact: against the side of the touching part it pushed.

    The arm stopped at ``theta`` on the path through the control points ``followed``. The
    side of each capsule of the touching part (``contacted_capsules``) that met the obstacle
    is given by the estimated force on the obstacle (``force``, from the joint torques:
    within about 25 degrees of MuJoCo's contact normal on the generated scenarios),
    taken across the capsule's axis; without a usable force, by the direction the part was
    moving in over the next ``lookahead`` [m] of the hand's path. The obstacle is a row of
    balls of ``radius``, at most ``piece`` [m] apart, against that side, along the whole
    capsule (joint torques do not tell where along a link the touch is, core/contact.py), so
    that ``refute`` can take away those the arm is known to have passed through. A ball that
    barely moves along the path (less than ``slow`` of its capsule's fastest point: near the
    axis the link turns about, which any path turning that joint sweeps) is left out; the
    others weigh in proportion to how fast they move (a fast point sweeps more space, and
    meets an obstacle placed anywhere in it more often). ``neighbour``: for an arm contact,
    this share of the chance goes on a row along the next link class out.
    """
    q_path, s = followed_joint_path(body.arm, followed, q_start)
    theta = np.asarray(theta, float)
    i = int(np.argmin(np.linalg.norm(q_path - theta, axis=1)))
    n = q_path.shape[1]
    ahead = float(min(s[i] + lookahead, s[-1]))
    # at the very end of the path the motion is the one that led there
    frm = s[i] if ahead - s[i] >= 0.5 * lookahead else float(max(s[i] - lookahead, 0.0))
    q_from = np.array([np.interp(frm, s, q_path[:, j]) for j in range(n)])
    q_to = np.array([np.interp(ahead, s, q_path[:, j]) for j in range(n)])
    push = None
    if force is not None and np.all(np.isfinite(force)) and np.linalg.norm(force) > 1e-6:
        push = np.asarray(force, float) / np.linalg.norm(force)
    frames = (body.segments(theta), body.segments(q_from), body.segments(q_to))
    caps = contacted_capsules(body, part, link_index)
    out = _balls(body, caps, frames, push, radius, index, piece, slow, weigh_by_speed)
    from contact_path_teach.core.contact import PART_ARM
    if part == PART_ARM and neighbour > 0:
        # the next class out: a touch near the joint between them reads as this class
        held = {c.name for c in body.capsules if c.name.startswith('held_object')}
        k = int(link_index)
        nxt = np.array([i for i in body.select(joints={k + 1, k + 2})
                        if body.capsules[i].name not in held], dtype=int)
        more = _balls(body, nxt, frames, push, radius, index, piece, slow, weigh_by_speed)
        if more and out:
            own = sum(o.weight for o in out)
            other = sum(o.weight for o in more)
            out = [replace(o, weight=o.weight * (1.0 - neighbour) / own) for o in out] + \
                [replace(o, weight=o.weight * neighbour / other) for o in more]
    return out


def _balls(body: ArmBody, caps: np.ndarray, frames: tuple, push: np.ndarray | None,
           radius: float, index: int, piece: float, slow: float, weigh_by_speed: bool
           ) -> list[BodyObstacle]:
    """contact_obstacles' rows of balls for the capsules ``caps``."""
    (a_c, b_c), (a0, b0), (a1, b1) = frames
    moves = {c: (a1[c] - a0[c], b1[c] - b0[c]) for c in caps}
    most = max((max(np.linalg.norm(da), np.linalg.norm(db)) for da, db in moves.values()),
               default=0.0)
    out: list[BodyObstacle] = []
    if most < 1e-6:
        return out
    for c in caps:
        da, db = moves[c]
        na, nb = float(np.linalg.norm(da)), float(np.linalg.norm(db))
        if max(na, nb) < 0.1 * most:          # turns in place (link 1 about its axis)
            continue
        ua = da / na if na >= 0.25 * max(na, nb) else db / nb
        ub = db / nb if nb >= 0.25 * max(na, nb) else da / na
        if push is not None:
            axis = b_c[c] - a_c[c]
            length = float(np.linalg.norm(axis))
            side = push - (push @ axis) * axis / length ** 2 if length > 1e-9 else push
            if np.linalg.norm(side) > 0.3:    # not a push on an end cap along the axis
                ua = ub = side / np.linalg.norm(side)
            else:
                ua = ub = push
        offset = body.radii[c] + radius
        a, b = a_c[c] + offset * ua, b_c[c] + offset * ub
        pieces = max(1, int(np.ceil(np.linalg.norm(b - a) / piece)))
        u = np.linspace(0.0, 1.0, pieces + 1)
        centres = a + u[:, None] * (b - a)
        # how far each point moves: one near the axis the link turns about barely moves
        # toward anything, and every path turning that joint sweeps it
        speed = np.linalg.norm(da[None] + u[:, None] * (db - da)[None], axis=1)
        out += [BodyObstacle(centres[k], radius, index,
                             float(speed[k] / max(na, nb)) if weigh_by_speed else 1.0)
                for k in range(pieces + 1) if speed[k] >= slow * max(na, nb)]
    return out


def contact_surface(body: ArmBody, theta: np.ndarray, part: str, link_index: int,
                    force: np.ndarray | None, down: np.ndarray, max_angle: float,
                    radius: float, index: int = 0) -> PlanePatch | None:
    """A horizontal surface under a contact that pushed down (within ``max_angle`` [rad] of
    ``down``, the direction of gravity): things rest on surfaces, and a table or shelf seen at
    one point is most likely wide. The patch is at the touching part's lowest point, of
    ``radius`` [m] across; None for any other push."""
    if force is None or not np.all(np.isfinite(force)) or np.linalg.norm(force) < 1e-6:
        return None
    push = np.asarray(force, float) / np.linalg.norm(force)
    if float(push @ down) < np.cos(max_angle):
        return None
    caps = contacted_capsules(body, part, link_index)
    if caps.size == 0:
        return None
    a, b = body.segments(np.asarray(theta, float))
    # the touching part's lowest point: each capsule's support point along ``down``
    support = [(a[c] if a[c] @ down >= b[c] @ down else b[c]) + body.radii[c] * down
               for c in caps]
    end = max(support, key=lambda x: float(x @ down))
    return PlanePatch(end, np.asarray(down, float), radius, index)


def swept_capsules(body: ArmBody, configurations: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                         np.ndarray]:
    """The arm's capsules at each of (M, n) configurations: ends (M*C, 3) twice, radii."""
    a, b = body.segments(np.asarray(configurations, float))
    m = a.shape[0]
    return a.reshape(-1, 3), b.reshape(-1, 3), np.tile(body.radii, m)


def refute(obstacles: list[BodyObstacle],
           free: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
           tolerance: float = 0.005) -> list[BodyObstacle]:
    """The obstacle balls the arm has not passed through.

    ``free``: capsules the arm is known to have occupied without a touch (ends, radii, and a
    share ``core`` of each: ``CorrectionPlanner.free_sweep``). A piece of radius rho is the
    space an obstacle of up to that size may take; one whose axis a free capsule came within
    its own radius plus core rho of was passed through: the obstacle is not there. Passes
    count with a core under 1: an obstacle smaller than a piece, next to the arm where it
    stopped, would go with it. ``core`` < 0 stands for all of rho less ``tolerance`` [m]:
    the start and goal poses, which every path holds.
    """
    if not obstacles:
        return []
    fa, fb, fr, fcore = free
    centres = np.array([o.center for o in obstacles])
    orad = np.array([o.radius for o in obstacles])
    keep = np.ones(len(obstacles), bool)
    for start in range(0, len(fa), 4096):            # bounded memory on long histories
        sl = slice(start, start + 4096)
        d = point_segment_distance(centres, fa[sl], fb[sl]).T        # (O, F)
        reach = np.where(fcore[None, sl] < 0, orad[:, None] - tolerance,
                         fcore[None, sl] * orad[:, None])
        keep &= ~np.any(d < fr[None, sl] + reach, axis=1)
    return [o for k, o in enumerate(obstacles) if keep[k]]


def shrink_surface(patch: PlanePatch, free: tuple[np.ndarray, ...],
                   tolerance: float = 0.005, least: float = 0.05) -> PlanePatch:
    """The patch no wider than the free space allows: where the arm has been beyond the
    surface (more than ``tolerance``), the surface is not; the patch keeps at least ``least``
    [m] of radius, the contact itself."""
    fa, fb, fr = free[:3]
    ends = np.vstack([fa, fb])
    depth = (ends - patch.point) @ patch.normal + np.concatenate([fr, fr])
    beyond = ends[depth > tolerance]
    if beyond.size == 0:
        return patch
    rel = beyond - patch.point
    lateral = np.linalg.norm(rel - np.outer(rel @ patch.normal, patch.normal), axis=1)
    radius = float(np.clip(lateral.min() - least, least, patch.radius))
    return replace(patch, radius=radius)


def lowest_known(free: tuple[np.ndarray, ...], down: np.ndarray,
                 margin: float, weight: float) -> PlanePatch:
    """A soft surface ``margin`` [m] under the lowest point of the known free space, of any
    width, ``weight`` < 1: under what the arm has swept nothing is known, and that is where
    tables and shelves are (gravity). ``contact`` = -1: no contact of its own."""
    fa, fb, fr = free[:3]
    depth = np.maximum(fa @ down, fb @ down) + fr
    k = int(np.argmax(depth))
    ends = fa[k] if fa[k] @ down >= fb[k] @ down else fb[k]
    point = ends + (fr[k] + margin) * down
    return PlanePatch(point, np.asarray(down, float), 1e3, -1, weight)


def grow_repeats(per_contact: list[list[BodyObstacle]], gain: float = 1.0
                 ) -> list[list[BodyObstacle]]:
    """Repeated contacts close together: a contact whose pieces come within their radius of
    an earlier contact's weighs 1 + gain * (number of such earlier contacts) (as
    repeat_weights does for g1): the obstacle is surely there, and larger than one contact
    shows."""
    out = []
    for j, group in enumerate(per_contact):
        repeats = 0
        for earlier in per_contact[:j]:
            if not group or not earlier:
                continue
            c1 = np.array([o.center for o in group])[:, None]
            c2 = np.array([o.center for o in earlier])[None]
            reach = np.array([o.radius for o in group])[:, None] \
                + np.array([o.radius for o in earlier])[None]
            if np.any(np.linalg.norm(c1 - c2, axis=-1) < reach):
                repeats += 1
        scale = 1.0 + gain * repeats
        out.append([replace(o, scale=o.scale * scale) for o in group] if repeats else group)
    return out
