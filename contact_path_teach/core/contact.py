"""Contact information from joint angles and torques (method.md section 3, Eq. 1-2).

``tau_c = tau_s - tau_g(theta)``: measured joint torque minus the gravity torque of the arm and
held object. At quasi-static equilibrium ``tau_c = J_c^T F_push``, with F_push the force the arm
exerts on the obstacle, pointing into it.

Contact part (the project's rule, its accuracy measured against MuJoCo's contact list):
a force on link k loads no joint distal to k, so each part is a hypothesis scored by the torque
it cannot explain, in units of the torque noise, and the more proximal explanation is preferred
(parsimony: a distal contact would load the distal joints). The arm file lists the parts
(config/arms/<arm>.yaml ``parts``), proximal first; on the reference arm:

- upper arm (link 2): torque on joints 1-2 only;
- forearm line (link 4): torque on joints 1-4 only. The elbow (link 3) and the forearm (link
  4) lie on one line (joint 3 - joint 5) split only by the roll joint 4, which a force through
  that line does not load: torques cannot tell them apart, so both are the forearm line, and
  its cost uses joints 1-4 (joint 4 stays 0 along tool-down paths, paper Fig. 6 uses 1-3);
- hand / held object: otherwise; a force of any direction at a point on the tool axis, from
  the last joint to the end of the held object, fitted by weighted least squares, tells which.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from contact_path_teach.core.robot import ArmModel

__all__ = ['Contact', 'ContactDetector', 'ContactEstimate', 'ContactTorque', 'ESTIMATORS',
           'TORQUE_SOURCES',
           'PART_ARM', 'PART_HAND', 'PART_OBJECT', 'classify_contact', 'hand_force']

PART_HAND = 'hand'
PART_OBJECT = 'object'
PART_ARM = 'arm'


@dataclass
class ContactEstimate:
    """Where the contact is, decided from (theta_c, tau_c) alone."""

    part: str                       # PART_HAND, PART_OBJECT or PART_ARM
    link_index: int                 # k, the link moved by joint k
    position: np.ndarray            # estimated contact point [m]
    force: np.ndarray               # estimated force on the obstacle [N]
    residuals: dict[str, float] = field(default_factory=dict)  # relative fit residual per part


@dataclass
class Contact:
    """One entry c_i = (theta_c, tau_c) of the contact history C (Eq. 2), with its estimate.

    ``true_*`` come from the simulator's contact list: for reports and tests only, never read by
    the planner.
    """

    theta: np.ndarray               # joint angles at detection [rad]
    tau: np.ndarray                 # tau_c = tau_s - tau_g [N m]
    tau_measured: np.ndarray        # tau_s [N m]
    part: str
    link_index: int
    link_name: str
    position: np.ndarray            # estimated contact point [m]
    force: np.ndarray               # estimated force [N]
    sim_time_s: float = 0.0
    true_part: str | None = None
    true_link: str | None = None
    true_link_index: int | None = None
    true_position: list[float] | None = None
    true_force_n: float | None = None
    true_obstacle: str | None = None    # the scene geom touched (obstacle name, or 'floor')

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        for key, value in out.items():
            if isinstance(value, np.ndarray):
                out[key] = value.tolist()
        out['link'] = out['link_name']
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> 'Contact':
        names = cls.__dataclass_fields__.keys()
        kwargs = {k: data[k] for k in names if k in data}
        n = len(data.get('theta', ())) or 6
        for key in ('theta', 'tau', 'tau_measured', 'position', 'force'):
            kwargs[key] = np.asarray(kwargs.get(key, np.zeros(3 if key in ('position', 'force')
                                                             else n)), float)
        return cls(**kwargs)


ESTIMATORS = ('inverse_dynamics', 'gravity')
TORQUE_SOURCES = ('joint_sensor', 'motor')


class ContactTorque:
    """tau_c from one joint-state sample at a time.

    - ``gravity``: the paper's Eq. 1, tau_c = tau_s - tau_g(theta) (slow motion: inertia and
      Coriolis neglected).
    - ``inverse_dynamics`` (default): tau_c = tau_s - RNEA(theta, dtheta, ddtheta), the
      acceleration taken from successive velocity samples. At an impact the arm decelerates
      hard, and the quasi-static estimate then carries M ddtheta (measured in
      test/sim/test_sim.py): this removes it, and with it false torques on the wrist joints.

    ``torque_source``: what tau_s is. A joint torque sensor (``joint_sensor``) reads the links'
    side of the joint; the motor torque (``motor``, e.g. from currents) also accelerates the
    rotor, so its inverse dynamics adds the rotor inertia times ddtheta.
    """

    def __init__(self, arm: ArmModel, estimator: str = 'inverse_dynamics',
                 torque_source: str = 'joint_sensor') -> None:
        if estimator not in ESTIMATORS:
            raise ValueError(f'estimator must be one of {ESTIMATORS}, got {estimator!r}')
        if torque_source not in TORQUE_SOURCES:
            raise ValueError(f'torque_source must be one of {TORQUE_SOURCES}, got '
                             f'{torque_source!r}')
        self.arm = arm
        self.estimator = estimator
        self.rotor = arm.rotor_inertia if torque_source == 'motor' else None
        self.reset()

    def reset(self) -> None:
        self._t: float | None = None
        self._qd: np.ndarray | None = None

    def update(self, t: float, q: np.ndarray, qd: np.ndarray, tau_s: np.ndarray) -> np.ndarray:
        """tau_c [N m] for the sample at time ``t`` [s]."""
        if self.estimator == 'gravity':
            return tau_s - self.arm.gravity(q)
        if self._t is None or t <= self._t:
            qdd = np.zeros(len(qd))
        else:
            qdd = (qd - self._qd) / (t - self._t)
        self._t, self._qd = t, np.array(qd, float)
        tau = self.arm.inverse_dynamics(q, qd, qdd)
        if self.rotor is not None:
            tau = tau + self.rotor * qdd
        return tau_s - tau


class ContactDetector:
    """Threshold and debounce on |tau_c| per joint.

    A contact is raised when some joint's |tau_c| exceeds its threshold for ``debounce``
    consecutive samples; thresholds sit above the free-motion residual of slow PD following
    (measured by bench/detector_noise.py) so free motion raises nothing.

    Three extensions (off by default, here and in config/teaching.yaml; on in the safe
    profile, config/safe.yaml; bench/touch_safety.py measures them):

    - ``window`` > ``debounce``: ``debounce`` samples over a threshold within the last
      ``window`` samples confirm, consecutive or not. A grazing touch chatters (the part
      bounces off the surface every 20-50 ms; each contact lasts 1-2 ms and lifts |tau_c|
      over the thresholds for one sample), which never makes ``debounce`` in a row.
    - ``fast_factor`` > 0: one sample over ``fast_factor`` times a threshold confirms at once
      (a hard touch; free-motion noise stays far below it).
    - ``filter_factor`` > 0: |tau_c| low-passed (first order over ``filter_samples``) over
      ``filter_factor`` times a threshold for ``debounce`` samples in a row confirms. A gentle
      touch whose torque sits at a threshold (the upper arm touching at 10 N under a 30 N
      limit) crosses it only now and then; the low-pass, with the noise averaged down, does
      not need the full threshold.
    """

    def __init__(self, thresholds: np.ndarray, debounce: int = 5, window: int | None = None,
                 fast_factor: float = 0.0, filter_samples: float = 0.0,
                 filter_factor: float = 0.0) -> None:
        self.thresholds = np.asarray(thresholds, float)
        if self.thresholds.ndim != 1 or not self.thresholds.size or \
                np.any(~(self.thresholds > 0)):
            raise ValueError(f'thresholds must be positive torques [N m], one per joint, got '
                             f'{thresholds}')
        if debounce < 1:
            raise ValueError(f'debounce must be >= 1 sample, got {debounce}')
        self.debounce = int(debounce)
        self.window = self.debounce if window is None else int(window)
        if self.window < self.debounce:
            raise ValueError(f'window must be >= debounce ({self.debounce}), got {window}')
        if not (np.isfinite(fast_factor) and (fast_factor == 0 or fast_factor > 1)):
            raise ValueError(f'fast_factor must be 0 (off) or > 1, got {fast_factor}')
        self.fast_factor = float(fast_factor)
        if not (np.isfinite(filter_samples) and filter_samples >= 0 and
                np.isfinite(filter_factor) and 0 <= filter_factor <= 1):
            raise ValueError('filter_samples must be >= 0 and filter_factor in [0, 1], got '
                             f'{filter_samples}, {filter_factor}')
        self.filter_alpha = 1.0 / filter_samples if filter_samples >= 1 else 0.0
        self.filter_factor = float(filter_factor) if self.filter_alpha > 0 else 0.0
        self._inv_thresholds = 1.0 / self.thresholds
        self.reset()

    def reset(self) -> None:
        self.count = 0
        self.run = 0          # samples over a threshold in a row, up to the newest one
        self._hits = np.zeros(self.window, bool)     # ring buffer of over-threshold samples
        self._i = 0
        self._latched = False
        self._filtered = np.zeros_like(self.thresholds)
        self._filter_count = 0

    def update(self, tau_c: np.ndarray) -> bool:
        """Feeds one sample; True on the sample that confirms a contact."""
        if self.window == self.debounce and self.fast_factor == 0 and \
                self.filter_factor == 0:                                  # the original rule
            if np.any(np.abs(tau_c) > self.thresholds):
                self.count += 1
            else:
                self.count = 0
            self.run = self.count
            return self.count == self.debounce
        ratio = float((np.abs(tau_c) * self._inv_thresholds).max())
        over = ratio > 1.0
        self.run = self.run + 1 if over else 0
        k = self._i % self.window
        self.count += int(over) - int(self._hits[k])
        self._hits[k] = over
        self._i += 1
        slow = low = False
        if self.filter_factor > 0:
            self._filtered += self.filter_alpha * (tau_c - self._filtered)
            low = float((np.abs(self._filtered) * self._inv_thresholds).max()) > \
                self.filter_factor
            self._filter_count = self._filter_count + 1 if low else 0
            slow = self._filter_count >= self.debounce
        if self.count == 0 and not low:
            self._latched = False             # quiet for a whole window, filtered too: re-arm
        if self._latched:
            return False
        if (over and self.count >= self.debounce) or slow or \
                (self.fast_factor > 0 and ratio > self.fast_factor):
            self._latched = True
            return True
        return False


def hand_force(arm: ArmModel, theta: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """f_c with tau_c = J_v(theta_c)^T f_c in the least-squares sense (Eq. 9-10) [N]."""
    jv = arm.hand_jacobian(theta)
    return np.linalg.lstsq(jv.T, tau, rcond=None)[0]


# Torque noise per joint in tau_c: a floor (the arm file's residual_floor: about half the
# free-motion residual of slow PD following, 0.15, 0.15, 0.12, 0.03, 0.03, 0.03 N m on the
# reference arm) plus a share of |tau_c| for friction and impact transients. PARSIMONY is the
# score a more distal hypothesis must win by. The constants were chosen on the contacts of the
# ten built-in patterns (84 of 87 right) and are checked on generated scenarios
# (docs/benchmarks.md).
RESIDUAL_SHARE = 0.05
PARSIMONY = 0.5


def classify_contact(arm: ArmModel, theta: np.ndarray, tau: np.ndarray,
                     holds_object: bool, samples: int = 24) -> ContactEstimate:
    """Decides the contact part from (theta_c, tau_c); see the module docstring for the rule.

    Each hypothesis is scored by the torque it leaves unexplained, in units of the noise
    sigma_j = residual_floor_j + RESIDUAL_SHARE |tau_c| (root sum of squares): an arm part that
    loads joints 1..k, the torques on joints k+1..n; hand or held object, the residual of the best
    force at a point on the tool axis. The lowest score wins, each more distal hypothesis
    paying PARSIMONY more. A torque on joint 1 alone (a force parallel to the pitch axes, e.g.
    a sideways sweep) fits every link; it goes to the most proximal part.
    """
    theta = np.asarray(theta, float)
    tau = np.asarray(tau, float)
    n = arm.nq
    parts = arm.spec.parts
    sigma = np.asarray(arm.spec.residual_floor) + RESIDUAL_SHARE * float(np.linalg.norm(tau))
    pts = arm.joint_origins(theta)
    tool = arm.tool_axis(theta)
    hand = pts[n]
    # hand / held object: a force of any direction at a point on the tool axis
    tip = hand + tool * (arm.held_object_length if holds_object else 0.0)
    best_h = (np.inf, hand, np.zeros(3))
    for s in np.linspace(0.0, 1.0, samples):
        p = pts[n - 1] + s * (tip - pts[n - 1])
        a = arm.point_jacobian(theta, n, p).T
        f = np.linalg.lstsq(a / sigma[:, None], tau / sigma, rcond=None)[0]
        res = float(np.linalg.norm((tau - a @ f) / sigma))
        if res < best_h[0]:
            best_h = (res, p, f)
    scores = {part.name: float(np.linalg.norm(tau[part.loads:] / sigma[part.loads:]))
              + i * PARSIMONY for i, part in enumerate(parts)}
    scores['hand'] = best_h[0] + len(parts) * PARSIMONY
    chosen = min(scores, key=scores.get)
    if chosen == 'hand':
        along = float(np.dot(best_h[1] - hand, tool))
        part = PART_OBJECT if holds_object and along > 1e-3 else PART_HAND
        return ContactEstimate(part, n, hand.copy() if part == PART_HAND else best_h[1],
                               best_h[2], scores)
    spec_part = arm.spec.part(chosen)
    k = spec_part.joints
    a, b = spec_part.segment
    start, end = pts[a - 1], pts[b - 1]
    # k torques do not fix the force's point on the link; report the point that explains
    # them with the least force
    best = (np.inf, start, np.zeros(3))
    for s in np.linspace(0.05, 1.0, samples):
        p = start + s * (end - start)
        f = np.linalg.lstsq(arm.point_jacobian(theta, k, p).T[:k], tau[:k], rcond=None)[0]
        if np.linalg.norm(f) < best[0]:
            best = (float(np.linalg.norm(f)), p, f)
    return ContactEstimate(PART_ARM, k, best[1], best[2], scores)
