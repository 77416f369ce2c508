"""The objective L(X, C) of method.md section 4 (Eq. 3-24), evaluated on batches of paths.

Every function takes a leading batch axis so an optimiser can score many candidate via-point
vectors in one numpy call (no per-point Python loop in the hot path).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field, fields, replace
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np
from scipy.linalg import null_space
from scipy.special import expit
import yaml

from contact_path_teach.core.contact import PART_ARM, Contact, hand_force
from contact_path_teach.core.errors import ScenarioError
from contact_path_teach.core.path import pack_via, path_length, sample_spline, unpack_via
from contact_path_teach.core.robot import ArmModel

if TYPE_CHECKING:
    from contact_path_teach.core.body import ArmBody, BodyObstacle, PlanePatch

__all__ = ['CostContact', 'CostParams', 'METHODS', 'PathObjective', 'g1_window',
           'make_cost_contact', 'repeat_weights']

METHODS = ('joint', 'hand')   # 'joint': with g1^theta; 'hand': the paper's "without"
BOOL_FIELDS = ('free_space', 'push_direction')
# numeric IK inside the search: a point counts as solved this close [m] (a tenth of a mm moves
# g1^theta by about 1e-3 of sigma_theta). Not looser: at 1 mm, points 0.3 mm beyond the reach
# counted as reached, G6 did not see them and the follower refused the path (UR5 pattern06)
IK_SEARCH_TOLERANCE = 1e-4
# chord iterations before damped least squares takes the points still unsolved
CHORD_ITERATIONS = 3
# full-resolution scores PathObjective remembers (its start, result and the last compared)
SCORED_PATHS = 8
# numeric IK inside the search, 6 joints: solved paths kept as warm starts for the next (beside
# the anchor)
IK_SOURCES = 64


@dataclass
class CostParams:
    """Paper Table 1. Lengths in m, angles in rad."""

    alpha: tuple[float, float, float, float, float] = (1.0, 15.0, 10.0, 5.0, 1.0)
    a_x: float = 100.0
    gamma_x: float = 0.15
    sigma_x: float = 0.05
    a_theta: float = 100.0
    gamma_theta: float = math.pi / 6
    sigma_theta: float = math.pi / 18
    a_m: float = 100.0
    n_q: int = 101
    max_corrections: int = 10
    # Extension: an optimum out of the workspace or the joint limits is solved again with G5
    # and G6 weighted 10x, then 100x (CorrectionPlanner.add_contact); 0 = no second solve
    feasibility_retries: int = 2
    # Extension, not in the paper: G6 keeps the IK of the path inside the joint limits, inside
    # the tool-down workspace and away from the base axis (the paper's G5 bounds only the
    # hand's distance from the shoulder); alpha_limits = 0 gives the paper's objective.
    alpha_limits: float = 5.0
    a_limits: float = 50.0          # steepness [1/rad]
    limit_margin: float = 0.1       # the penalty is 0.5 this far inside a limit [rad]
    inner_radius: float = 0.15      # ... and this close to the base axis (joint 1 spins) [m]
    # Extension: a contact within sigma/2 of earlier ones of its space counts
    # 1 + repeat_gain * (their number) times (repeat_weights); 0 = the paper's plain max
    repeat_gain: float = 1.0
    # Extension, G7, the body cost: every part of the arm keeps clear of where each
    # contact puts an obstacle (core/body.py contact_obstacles); alpha_body = 0 = off
    alpha_body: float = 30.0        # weight of G7, the chance of meeting a known obstacle
    a_body: float = 100.0           # steepness of G7 in the clearance [1/m]
    body_radius: float = 0.03       # radius of the obstacle capsule a contact puts ahead [m]
    body_lookahead: float = 0.03    # the touching part's motion over this much hand path [m]
    # share of an arm contact's obstacle put on the next link class out (a forearm touch at
    # the elbow reads as an upper arm one: 17 of 48 upper arm decisions on seeds 1 and 2)
    body_neighbour: float = 0.35
    # the side of the touching part G7 puts the obstacle on: the force estimated from the
    # joint torques (true), or the way the part was moving (false)
    push_direction: bool = True
    # Extension: the arm's sweep on every executed pass (and its start and goal
    # poses) is known free: G7's obstacle pieces inside it are dropped (core/body.py refute)
    free_space: bool = True
    # Extension: a contact that pushed down (within plane_angle of gravity) puts a
    # horizontal surface of plane_radius across under the touching part in G7; 0 = off
    plane_radius: float = 0.3       # [m]
    plane_angle: float = 0.5235987756   # pi/6 [rad]
    # Extension: below the lowest point the arm has been (its start and goal poses
    # and every executed pass), less below_margin, G7 has a soft surface of below_weight:
    # things rest on surfaces, and the space under what is known free is the likeliest to
    # hold one; 0 = off
    below_weight: float = 0.5
    below_margin: float = 0.02      # [m]
    # Extension, G8: a path that touched touches again where it did (the scene
    # does not move): L gets alpha_tabu exp(-d^2 / 2 tabu_width^2) for each followed path that
    # ended in a contact, d the RMS distance of the via points from its; 0 = off
    alpha_tabu: float = 20.0
    tabu_width: float = 0.02        # [m]
    extra: dict[str, Any] = field(default_factory=dict, repr=False)

    @classmethod
    def from_mapping(cls, data: dict[str, Any] | None, source: str = 'parameters'
                     ) -> 'CostParams':
        """Validated parameters; an unknown or bad field raises ScenarioError naming it."""
        data = dict(data or {})
        known = {f.name for f in fields(cls)} - {'extra'}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ScenarioError(f'{source}: unknown cost parameter(s) {unknown}; '
                                f'known: {sorted(known)}')
        kwargs: dict[str, Any] = {}
        for name, value in data.items():
            if name == 'alpha':
                try:
                    alpha = tuple(float(v) for v in value)
                except (TypeError, ValueError):
                    raise ScenarioError(f'{source}: alpha must be 5 numbers, got {value!r}')
                if len(alpha) != 5 or not all(math.isfinite(a) and a >= 0 for a in alpha):
                    raise ScenarioError(f'{source}: alpha must be 5 finite numbers >= 0, '
                                        f'got {value!r}')
                kwargs[name] = alpha
            elif name in BOOL_FIELDS:
                if not isinstance(value, bool):
                    raise ScenarioError(f'{source}: {name} must be true or false, '
                                        f'got {value!r}')
                kwargs[name] = value
            elif name in ('n_q', 'max_corrections', 'feasibility_retries'):
                low = 2 if name == 'n_q' else 0
                high = 2 if name == 'feasibility_retries' else None
                if isinstance(value, bool) or not isinstance(value, int) or value < low \
                        or (high is not None and value > high):
                    raise ScenarioError(f'{source}: {name} must be an integer >= {low}'
                                        + (f' and <= {high}' if high is not None else '')
                                        + f', got {value!r}')
                kwargs[name] = value
            else:
                may_be_zero = name in ('alpha_limits', 'limit_margin', 'inner_radius',
                                       'repeat_gain', 'alpha_body', 'plane_radius',
                                       'body_neighbour',
                                       'below_weight', 'below_margin', 'alpha_tabu')
                low_ok = (lambda x: x >= 0) if may_be_zero else (lambda x: x > 0)
                if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                        not math.isfinite(value) or not low_ok(value):
                    raise ScenarioError(f'{source}: {name} must be a positive number, '
                                        f'got {value!r}')
                kwargs[name] = float(value)
        return cls(**kwargs)

    @classmethod
    def from_yaml(cls, path: str | Path) -> 'CostParams':
        path = Path(path)
        try:
            data = yaml.safe_load(path.read_text())
        except FileNotFoundError:
            raise ScenarioError(f'cost parameter file not found: {path}') from None
        except yaml.YAMLError as exc:
            raise ScenarioError(f'{path}: not valid YAML: {exc}') from exc
        if isinstance(data, dict) and 'costs' in data:
            data = data['costs']
        if data is not None and not isinstance(data, dict):
            raise ScenarioError(f'{path}: expected a mapping of cost parameters')
        return cls.from_mapping(data, str(path))

    def to_dict(self) -> dict[str, Any]:
        return {f.name: (list(getattr(self, f.name)) if f.name == 'alpha'
                         else getattr(self, f.name)) for f in fields(self) if f.name != 'extra'}


@dataclass(frozen=True)
class CostContact:
    """What g1 needs of one contact: its space, centre and frame (d, e_2, .., e_n as rows)."""

    space: str                      # 'hand' (Eq. 6-10) or 'joint' (Eq. 11-17)
    center: np.ndarray              # x_c [m] or theta_c restricted to ``joints`` [rad]
    basis: np.ndarray               # (n, n) orthonormal, first row d (into the obstacle)
    joints: tuple[int, ...] = ()    # joint-space contacts: the joints involved (0-based)
    weight: float = 1.0             # repeats of an earlier contact count more (repeat_weights)


def make_cost_contact(arm: ArmModel, contact: Contact, method: str) -> CostContact:
    """The g1 frame of a contact: hand space for hand/object contacts and for method 'hand',
    the space of joints 1..k for an arm contact on link k with method 'joint'."""
    if method not in METHODS:
        raise ValueError(f'method must be one of {METHODS}, got {method!r}')
    theta, tau = np.asarray(contact.theta, float), np.asarray(contact.tau, float)
    if method == 'joint' and contact.part == PART_ARM:
        joints = tuple(range(contact.link_index))
        direction = tau[list(joints)]
        center = theta[list(joints)]
        space = 'joint'
    else:
        joints = ()
        direction = hand_force(arm, theta, tau)
        center = arm.hand_position(theta)
        space = 'hand'
    norm = np.linalg.norm(direction)
    if not np.isfinite(norm) or norm < 1e-9:
        raise ValueError(f'contact torque gives no direction: tau_c={tau.tolist()}')
    d = direction / norm
    basis = np.vstack([d, null_space(d[None, :]).T]) if d.size > 1 else d[None, :]
    return CostContact(space, center, basis, joints)


def repeat_weights(contacts: Sequence[CostContact], params: CostParams) -> list[CostContact]:
    """Extension, not in the paper: a contact within sigma/2 of earlier contacts of the same
    space counts 1 + (their number) times. G1 takes the max over contacts (Eq. 5), so a contact
    repeated at one place adds nothing, and the optimum can stay on the path that just touched:
    seen on a generated scenario, where the loop then hit the same spot until the cap.
    """
    out = []
    for i, c in enumerate(contacts):
        radius = 0.5 * (params.sigma_x if c.space == 'hand' else params.sigma_theta)
        repeats = sum(1 for e in contacts[:i] if (e.space, e.joints) == (c.space, c.joints)
                      and np.linalg.norm(e.center - c.center) < radius)
        out.append(replace(c, weight=1.0 + params.repeat_gain * repeats))
    return out


def g1_window(z1: np.ndarray, a: float, gamma: float) -> np.ndarray:
    """g11 = s(a z1) - s(a (z1 - gamma)): ~1 in the slab 0 < z1 < gamma, 0.5 at the contact.

    Reading of Eq. (7) (method.md): the printed form is never positive; this is the window its
    text describes.
    """
    return expit(a * z1) - expit(a * (z1 - gamma))


def g1_contact(points: np.ndarray, contact: CostContact, a: float, gamma: float,
               sigma: float) -> np.ndarray:
    """g1(x, c) = g11 * prod_i exp(-z_i^2 / (2 sigma^2)) on (..., n) points (Eq. 6, 11)."""
    z = (points - contact.center) @ contact.basis.T
    across = np.sum(z[..., 1:] ** 2, axis=-1)
    return g1_window(z[..., 0], a, gamma) * np.exp(-across / (2.0 * sigma ** 2))


class PathObjective:
    """L(X, C) = a1 G1 + a2 G2 + a3 G3 + a4 G4 + a5 G5 (Eq. 4) over the via control points.

    ``batch(V)`` scores a (B, 3(N-2)) array of via vectors; ``__call__`` one vector.
    """

    def __init__(self, arm: ArmModel, params: CostParams, initial_points: np.ndarray,
                 contacts: Sequence[CostContact], q_start: np.ndarray | None = None,
                 body: 'ArmBody | None' = None,
                 obstacles: Sequence['BodyObstacle'] = (),
                 surfaces: Sequence['PlanePatch'] = (),
                 touched: Sequence[np.ndarray] = ()) -> None:
        self.arm = arm
        self.params = params
        self.n_samples = params.n_q             # evaluation points; fewer only in coarse()
        self._counter: PathObjective = self     # whose ``evaluations`` counts this one's calls
        self.initial_points = np.asarray(initial_points, float)
        self.start = self.initial_points[0]
        self.goal = self.initial_points[-1]
        self.contacts = repeat_weights(list(contacts), params)
        self.q_start = q_start
        self.hand_contacts = [c for c in self.contacts if c.space == 'hand']
        self.joint_contacts = [c for c in self.contacts if c.space == 'joint']
        # contacts of one space and dimension are scored together: stacked centres and frames
        self._groups: list[tuple[str, tuple[int, ...], np.ndarray, np.ndarray]] = []
        keys = sorted({(c.space, c.joints) for c in self.contacts})
        for space, joints in keys:
            members = [c for c in self.contacts if (c.space, c.joints) == (space, joints)]
            self._groups.append((space, joints, np.array([c.center for c in members]),
                                 np.array([c.basis for c in members]),
                                 np.array([c.weight for c in members])))
        # G7: the arm's capsules against the obstacle capsules the contacts put
        self.body = body
        on = body is not None and params.alpha_body > 0
        self.obstacles = list(obstacles) if on else []
        self.surfaces = list(surfaces) if on else []
        if self.surfaces:
            self._srf_p = np.array([x.point for x in self.surfaces])
            self._srf_n = np.array([x.normal for x in self.surfaces])
            self._srf_r = np.array([x.radius for x in self.surfaces])
            self._srf_w = np.array([x.weight for x in self.surfaces])
        if self.obstacles:
            self._obs_c = np.array([o.center for o in self.obstacles])
            self._obs_r = np.array([o.radius for o in self.obstacles])
            # each contact's pieces share its weight in proportion to their own
            share: dict[int, float] = {}
            for o in self.obstacles:
                share[o.contact] = share.get(o.contact, 0.0) + o.weight
            self._obs_p = np.array([o.weight / share[o.contact] * o.scale
                                    for o in self.obstacles])
        # G8: via vectors of the followed paths that ended in a contact
        self.touched_points = list(touched)
        self.touched = np.array([pack_via(t) for t in touched]) \
            if len(touched) and params.alpha_tabu > 0 else np.zeros((0, 0))
        self.limit_mid = 0.5 * (arm.upper + arm.lower)
        self.limit_half = 0.5 * (arm.upper - arm.lower)
        self.evaluations = 0
        # numeric IK: the joint path of the first path scored (the one the search starts
        # from), shared with coarse() copies; every later path starts its IK from it
        self._ik_anchor: dict[str, np.ndarray] = {}
        self._scored: dict[bytes, dict[str, np.floating]] = {}   # full L of recent paths
        # numeric IK warm starts by sampling: [points, joints, hand, pinv] of solved paths
        self._ik_sources: dict[int, list[list]] = {}

    def coarse(self, n_samples: int) -> 'PathObjective':
        """The same L on ``n_samples`` evaluation points instead of N_q, for a search to
        screen candidates on: the sums over points (G1, G5, G6) are scaled by the
        ratio of sample spacings, (N_q - 1) / (n_samples - 1), so the terms keep their
        balance; G2, G4 and (nearly) G3 do not depend on the sampling. Its evaluations count
        in this objective's ``evaluations``."""
        if not 2 <= n_samples <= self.params.n_q:
            raise ValueError(f'n_samples must be in [2, {self.params.n_q}], got {n_samples}')
        out = copy.copy(self)
        out.n_samples = n_samples
        out._counter = self
        return out

    @property
    def v_init(self) -> np.ndarray:
        return pack_via(self.initial_points)

    def points(self, v: np.ndarray) -> np.ndarray:
        return unpack_via(v, self.start, self.goal)

    def term_batch(self, v: np.ndarray) -> dict[str, np.ndarray]:
        """Each term G1..G5 and L for a (B, D) batch, each (B,).

        On all N_q points, the last few paths scored are remembered: an optimiser's start and
        result are scored again by its caller (a numeric arm's path costs milliseconds).
        """
        v = np.atleast_2d(np.asarray(v, float))
        self._counter.evaluations += v.shape[0]
        if self.n_samples != self.params.n_q:
            return self._term_batch(v)
        keys = [row.tobytes() for row in v]
        todo = [i for i, k in enumerate(keys) if k not in self._scored]
        if todo:
            fresh = self._term_batch(v[todo])
            for j, i in enumerate(todo):
                self._scored[keys[i]] = {name: val[j] for name, val in fresh.items()}
            while len(self._scored) > SCORED_PATHS:
                self._scored.pop(next(iter(self._scored)))
        rows = [self._scored[k] for k in keys]
        return {name: np.array([r[name] for r in rows]) for name in rows[0]}

    def _term_batch(self, v: np.ndarray) -> dict[str, np.ndarray]:
        p = self.params
        pts = self.points(v)                                      # (B, N, 3)
        xq = sample_spline(pts, self.n_samples)                   # (B, Nq, 3)
        need_ik = bool(self.joint_contacts) or p.alpha_limits > 0 or bool(self.obstacles) \
            or bool(self.surfaces)
        theta_q, excess = self.ik(xq) if need_ik else (None, None)
        g1 = np.sum(self.g1_field(xq, theta_q), axis=-1)                          # Eq. 5
        g2 = np.sum(np.linalg.norm(pts - self.initial_points, axis=-1), axis=-1)  # Eq. 18
        g3 = path_length(xq)                                                       # Eq. 19
        dx = np.linalg.norm(np.diff(pts, axis=-2), axis=-1)                        # Eq. 21
        g4 = np.sum(np.abs(dx - dx.mean(axis=-1, keepdims=True)), axis=-1)        # Eq. 20
        reach = np.linalg.norm(xq - self.arm.shoulder, axis=-1) - self.arm.reach
        g5 = np.sum(expit(p.a_m * reach), axis=-1)                                # Eq. 23
        if p.alpha_limits > 0:
            beyond = np.abs(theta_q - self.limit_mid) - (self.limit_half - p.limit_margin)
            g6 = np.sum(expit(p.a_limits * beyond), axis=(-2, -1))
            radius = np.hypot(xq[..., 0], xq[..., 1])       # wrist above the base: singular
            g6 = g6 + np.sum(expit(p.a_m * (p.inner_radius - radius)), axis=-1)
            # the tool-down workspace is smaller than G5's sphere: the wrist centre, 0.12 m
            # above the hand, must be within l2 + l3 + l4 of the shoulder (1 cm margin)
            g6 = g6 + np.sum(expit(p.a_m * (excess + 0.01)), axis=-1)
        else:
            g6 = np.zeros(v.shape[0])
        g7 = self.body_field(theta_q) if self.obstacles or self.surfaces \
            else np.zeros(v.shape[0])
        if self.touched.size:
            n_via = max(1, v.shape[1] // 3)
            d2 = np.sum((v[:, None, :] - self.touched[None]) ** 2, axis=-1) / n_via
            g8 = np.sum(np.exp(-d2 / (2.0 * p.tabu_width ** 2)), axis=-1)
        else:
            g8 = np.zeros(v.shape[0])
        if self.n_samples != p.n_q:                 # coarse(): ratio of sample spacings
            weight = (p.n_q - 1) / (self.n_samples - 1)
            g1, g5, g6 = (weight * g for g in (g1, g5, g6))
        a = p.alpha
        total = a[0] * g1 + a[1] * g2 + a[2] * g3 + a[3] * g4 + a[4] * g5 \
            + p.alpha_limits * g6 + p.alpha_body * g7 + p.alpha_tabu * g8   # Eq. 4 (+G6-G8)
        return {'G1': g1, 'G2': g2, 'G3': g3, 'G4': g4, 'G5': g5, 'G6': g6, 'G7': g7,
                'G8': g8, 'L': total}

    def body_field(self, theta_q: np.ndarray) -> np.ndarray:
        """G7 for (B, K, n) path configurations: the chance that the path meets what the
        contacts say is there, (B,).

        A contact says an obstacle is somewhere along the touching part's capsule (core/body.py
        contact_obstacles): each ball of it holds the obstacle with probability p_i (its
        weight over its contact's, times the contact's weight), and the path meets ball i
        with h_i = max over samples and arm capsules of s(-a_body * clearance), clearance the
        distance between the surfaces [m] (0.5 touching, as g1 at a contact point).
        G7 = sum_i p_i h_i + sum_j w_j h_j over the surface patches j: partly crossing a long
        row of balls costs part of it, and balls every path passes (next to the start or
        goal) cost the same for every path.
        """
        from contact_path_teach.core.body import point_segment_distance
        a, b = self.body.segments(theta_q)                          # (B, K, C, 3)
        total = np.zeros(theta_q.shape[0])
        if self.obstacles:
            # nearest sample of each capsule first (B, C, O): one square root per capsule
            d = np.sqrt(np.min(point_segment_distance(self._obs_c, a, b, squared=True),
                               axis=1))
            clear = np.min(d - self.body.radii[:, None], axis=1) - self._obs_r
            total = total + expit(-self.params.a_body * clear) @ self._obs_p
        if self.surfaces:
            ends = np.stack([a, b], axis=-2)                        # (B, K, C, 2, 3)
            rel = ends[..., None, :] - self._srf_p                  # (B, K, C, 2, S, 3)
            depth = np.einsum('...si,si->...s', rel, self._srf_n)
            lateral = np.sqrt(np.maximum(np.einsum('...i,...i->...', rel, rel) - depth ** 2,
                                         0.0))
            clear = -depth - self.body.radii[:, None, None]
            beyond = np.maximum(lateral - self._srf_r, 0.0)
            g = expit(-self.params.a_body * clear) \
                * np.exp(-beyond ** 2 / (2.0 * self.params.sigma_x ** 2))
            total = total + np.max(g, axis=(1, 2, 3)) @ self._srf_w
        return total

    def g1_field(self, xq: np.ndarray, theta_q: np.ndarray | None = None) -> np.ndarray:
        """max_i w_i g1(x, c_i) at (B, K, 3) hand points (theta_q: their IK) -> (B, K)."""
        p = self.params
        if theta_q is None and self.joint_contacts:
            theta_q = self.ik(xq)[0]
        fields = []
        for space, joints, centers, bases, weights in self._groups:
            if space == 'hand':
                at, a, gamma, sigma = xq, p.a_x, p.gamma_x, p.sigma_x
            else:
                at, a, gamma = theta_q[..., list(joints)], p.a_theta, p.gamma_theta
                sigma = p.sigma_theta
            # z[b, q, c, i] = e_i(c) . (x[b, q] - centre(c))   (Eq. 6-8, 11-14)
            z = np.einsum('bqcn,cin->bqci', at[:, :, None, :] - centers, bases)
            fields.append(weights * g1_window(z[..., 0], a, gamma)
                          * np.exp(-np.sum(z[..., 1:] ** 2, axis=-1) / (2.0 * sigma ** 2)))
        if not fields:
            return np.zeros(xq.shape[:-1])
        return np.max(np.concatenate(fields, axis=-1), axis=-1)

    def ik(self, xq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """theta^q = IK(x^q) (Eq. 11) of (B, K, 3) evaluation points: (theta (B, K, n),
        reach excess (B, K)).

        Closed form: the branch continuous along each path from q_start. Numeric: the path the
        search starts from (``anchor``) is solved along its length from q_start
        (ArmModel.ik_spline); every other path starts its iterations from the nearest path
        already solved at this sampling, at the same spline parameter and moved to first order
        toward its own points, so each stays on the branch at the cost of one to three
        iterations: for 6 joints damped least squares, the sources the anchor and the last
        ``IK_SOURCES`` paths the search scored (its candidates lie a step or two from those);
        for more, chord steps with the anchor's matrix, from the anchor alone.
        """
        if self.arm.spec.ik == 'closed_form':
            return self.arm.ik_tool_down(xq, self.q_start)
        ik = self.arm.numeric_ik
        anchor = self._ik_anchor.get('q')
        if anchor is None:
            anchor = self.arm.ik_spline(self.points(self.v_anchor), self.params.n_q,
                                        self.q_start)[1]
            self._ik_anchor['q'] = anchor
            self._ik_anchor['x'], self._ik_anchor['map'] = ik.first_order(anchor)
        k = xq.shape[-2]
        pool = self._ik_sources.get(k)
        if pool is None:
            rows = np.rint(np.linspace(0.0, anchor.shape[0] - 1, k)).astype(int)
            hand = self._ik_anchor['x'][rows]
            pool = self._ik_sources[k] = [[hand, anchor[rows], hand,
                                           self._ik_anchor['map'][rows]]]
        # nearest source of each path, by mean squared distance of the samples
        src_x = np.array([entry[0] for entry in pool])                      # (S, K, 3)
        gap = np.einsum('bskd,bskd->bs', xq[:, None] - src_x, xq[:, None] - src_x)
        used, which = np.unique(np.argmin(gap, axis=1), return_inverse=True)
        new = [int(i) for i in used if pool[i][3] is None]
        if new:
            hand, pinv = ik.first_order(np.array([pool[i][1] for i in new]))
            for j, i in enumerate(new):
                pool[i][2], pool[i][3] = hand[j], pinv[j]
        q_src, hand, pinv = (np.array([pool[i][f] for i in used])[which] for f in (1, 2, 3))
        guess = q_src + np.einsum('...kij,...kj->...ki', pinv[..., :3], xq - hand)
        if not ik.null_gain:
            q, excess = self.arm.ik_from(xq, guess, iterations=8,
                                         tolerance=IK_SEARCH_TOLERANCE)
        else:
            # more than 6 joints: damped least squares needs the null-space pull spent, a
            # second solve per point and several iterations more; chord steps with the
            # anchor's matrix instead (one FK each), damped least squares without the pull
            # for the points they leave. Neither moves in the null space: the posture
            # continues the anchor's (which the follower's path IK resolves)
            q, err = ik.chord(xq, guess, pinv, CHORD_ITERATIONS, IK_SEARCH_TOLERANCE)
            far = err >= IK_SEARCH_TOLERANCE
            excess = np.full(err.shape, -0.1)
            if far.any():
                q[far], excess[far] = self.arm.ik_from(xq[far], q[far], iterations=8,
                                                       tolerance=IK_SEARCH_TOLERANCE,
                                                       null_space=False)
        # 6 joints: the paths solved everywhere become sources for the next batch (one
        # solution on the branch: a source changes the iterations, not the joints). Not for
        # more: a chain of sources would carry the posture away from the anchor's (tried on
        # the Panda: 8 % less time, but 69 instead of 70 of 70 solved, 96 corrections for 90)
        if not ik.null_gain:
            solved = np.flatnonzero(np.all(excess < 0, axis=-1))
            pool[1:] = (pool[1:] + [[xq[b].copy(), q[b].copy(), None, None] for b in solved]
                        )[len(pool) - 1 + len(solved) - IK_SOURCES:]
        return q, excess

    @property
    def v_anchor(self) -> np.ndarray:
        """The via vector the numeric IK is anchored on (see ``ik``)."""
        return self._ik_anchor.get('v', self.v_init)

    def anchor(self, v: np.ndarray) -> None:
        """Anchors the numeric IK on the path of ``v`` (the path the search starts from)."""
        self._ik_anchor.clear()
        self._ik_anchor['v'] = np.asarray(v, float).copy()
        self._scored.clear()
        self._ik_sources.clear()

    def batch(self, v: np.ndarray) -> np.ndarray:
        return self.term_batch(v)['L']

    def terms(self, v: np.ndarray) -> dict[str, float]:
        return {k: float(val[0]) for k, val in self.term_batch(v).items()}

    def __call__(self, v: np.ndarray) -> float:
        return float(self.batch(v)[0])
