"""The correction loop of method.md section 6 (paper Fig. 3).

``CorrectionPlanner`` holds the contact history C and the taught path and solves for corrected
control points; the ROS planner node wraps the same object. ``TeachingSession`` runs the loop
in-process with the objects the nodes wrap (core.follower, core.monitor) against an arm behind
a joint_trajectory_controller (the MuJoCo simulator's sim.controlled_arm here).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import time
from typing import Any, Callable, Protocol

import numpy as np

from contact_path_teach.core.body import (
    ArmBody,
    BodyObstacle,
    PlanePatch,
    contact_obstacles,
    contact_surface,
    followed_joint_path,
    grow_repeats,
    lowest_known,
    refute,
    shrink_surface,
    swept_capsules,
)
from contact_path_teach.core.contact import Contact
from contact_path_teach.core.costs import METHODS, CostParams, PathObjective, make_cost_contact
from contact_path_teach.core.errors import UnreachableError
from contact_path_teach.core.follower import (
    FOLLOWING,
    REACHED,
    STOPPED,
    FollowerParams,
    FollowerStatus,
    PathFollower,
)
from contact_path_teach.core.monitor import ContactMonitor
from contact_path_teach.core.optimizers import DEFAULT_OPTIMIZER, OPTIMIZERS, optimize
from contact_path_teach.core.path import pack_via, validate_waypoints
from contact_path_teach.core.robot import ArmModel
from contact_path_teach.core.trajectory import path_trajectory

# refute: a pass refutes the obstacle pieces it came within this share of their radius of
REFUTE_CORE = 0.3

__all__ = ['ControlledArmLike', 'Correction', 'CorrectionPlanner', 'SessionResult',
           'TeachingSession']


@dataclass
class Correction:
    """One solve of X* = argmin L(X, C) after a contact."""

    points: np.ndarray              # corrected control points (N, 3) [m]
    wall_ms: float
    evaluations: int
    fun_init: float
    fun: float
    terms: dict[str, float]


class CorrectionPlanner:
    """Holds C (only grows) and X; each new contact gives corrected control points."""

    def __init__(self, arm: ArmModel, taught_points: np.ndarray, params: CostParams | None = None,
                 method: str = 'joint', optimizer: str = DEFAULT_OPTIMIZER,
                 q_start: np.ndarray | None = None) -> None:
        if method not in METHODS:
            raise ValueError(f'method must be one of {METHODS}, got {method!r}')
        if optimizer not in OPTIMIZERS:
            raise ValueError(f'optimizer must be one of {sorted(OPTIMIZERS)}, got {optimizer!r}')
        self.arm = arm
        self.params = params or CostParams()
        self.method = method
        self.optimizer = optimizer
        self.initial_points = validate_waypoints(taught_points)
        self.points = self.initial_points.copy()          # X_follow
        self.q_start = q_start if q_start is not None else \
            arm.ik_tool_down(self.initial_points[0])[0]
        self.contacts: list[Contact] = []
        self.corrections: list[Correction] = []
        self._body: ArmBody | None = None
        self._obstacles: dict[Any, Any] = {}    # caches of the G7 model, by contact and pass

    @property
    def cap_reached(self) -> bool:
        return len(self.corrections) >= self.params.max_corrections

    @property
    def body(self) -> ArmBody:
        if self._body is None:
            self._body = ArmBody(self.arm)
        return self._body

    def followed_points(self, i: int) -> np.ndarray | None:
        """The control points the arm followed when contact ``i`` happened: the taught path,
        then each correction's; None if the history does not say (contacts set by hand)."""
        if i == 0:
            return self.initial_points
        return self.corrections[i - 1].points if i - 1 < len(self.corrections) else None

    def body_obstacles(self, contacts: list[Contact], followed: list[np.ndarray] | None = None
                       ) -> tuple[list[BodyObstacle], list[PlanePatch]]:
        """G7's obstacle capsules and surfaces of every contact (extension; none when
        alpha_body = 0)."""
        p = self.params
        if p.alpha_body <= 0 or not contacts:
            return [], []
        surfaces: list[PlanePatch] = []
        passes = [followed[i] if followed is not None else self.followed_points(i)
                  for i in range(len(contacts))]
        down = self._down()
        per_contact: list[list[BodyObstacle]] = []
        for i, c in enumerate(contacts):
            if passes[i] is None:               # where it was met is not known: no G7 of it
                per_contact.append([])
                continue
            key = ('obstacle', i, c.theta.tobytes(), c.part, c.link_index,
                   np.asarray(passes[i]).tobytes(), np.asarray(c.force).tobytes())
            # (the parameters are fixed for a planner's life: they need not be in the key)
            if key not in self._obstacles:
                self._obstacles[key] = contact_obstacles(
                    self.body, c.theta, c.part, c.link_index, passes[i], self.q_start,
                    p.body_radius, p.body_lookahead, i,
                    c.force if p.push_direction else None, neighbour=p.body_neighbour)
            per_contact.append(self._obstacles[key])
            if p.plane_radius > 0:
                skey = ('surface',) + key[1:]
                if skey not in self._obstacles:
                    self._obstacles[skey] = contact_surface(
                        self.body, c.theta, c.part, c.link_index, c.force, down,
                        p.plane_angle, p.plane_radius, i)
                if self._obstacles[skey] is not None:
                    surfaces.append(self._obstacles[skey])
        if p.repeat_gain > 0:
            per_contact = grow_repeats(per_contact, p.repeat_gain)
        obstacles = [o for group in per_contact for o in group]
        free = self.free_sweep(contacts, passes) if p.free_space or p.below_weight > 0 \
            else None
        if p.free_space:
            obstacles = refute(obstacles, free)
            surfaces = [shrink_surface(x, free) for x in surfaces]
        if p.below_weight > 0:
            surfaces.append(lowest_known(free, down, p.below_margin, p.below_weight))
        return obstacles, surfaces

    def _down(self) -> np.ndarray:
        g = np.asarray(self.arm.model.gravity.linear, float)
        return g / np.linalg.norm(g) if np.linalg.norm(g) > 0 else np.array([0.0, 0.0, -1.0])

    def objective(self, contacts: list[Contact] | None = None,
                  followed: list[np.ndarray] | None = None) -> PathObjective:
        """L for ``contacts`` (default: the history); ``followed``: the control points each
        was met on (default: the taught path, then each correction's)."""
        contacts = self.contacts if contacts is None else contacts
        cost_contacts = [make_cost_contact(self.arm, c, self.method) for c in contacts]
        obstacles, surfaces = self.body_obstacles(contacts, followed)
        passes = [followed[i] if followed is not None else self.followed_points(i)
                  for i in range(len(contacts))]
        touched = [p for p in passes if p is not None and len(p) == len(self.initial_points)]
        return PathObjective(self.arm, self.params, self.initial_points, cost_contacts,
                             self.q_start, self.body if obstacles or surfaces else None,
                             obstacles, surfaces, touched)

    def free_sweep(self, contacts: list[Contact], passes: list[np.ndarray]
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Capsules the arm is known to have occupied without a touch (extension): the start
        pose, the goal pose (the operator taught it; a goal in contact has no solution) and
        every executed pass up to its contact, about every 1 cm of hand path."""
        parts = []
        for i, c in enumerate(contacts):
            if passes[i] is None:
                continue
            key = ('sweep', np.asarray(passes[i]).tobytes(), c.theta.tobytes())
            if key not in self._obstacles:
                q_path, _ = followed_joint_path(self.arm, passes[i], self.q_start, 0.01)
                stop = int(np.argmin(np.linalg.norm(q_path - c.theta, axis=1)))
                self._obstacles[key] = swept_capsules(self.body, q_path[:stop])
            parts.append(self._obstacles[key])
        if 'ends' not in self._obstacles:
            goal = followed_joint_path(self.arm, self.initial_points, self.q_start, 0.01)[0][-1]
            self._obstacles['ends'] = swept_capsules(
                self.body, np.vstack([self.q_start[None], goal[None]]))
        a1, b1, r1 = self._obstacles['ends']
        a2, b2, r2 = (np.vstack([x[0] for x in parts]), np.vstack([x[1] for x in parts]),
                      np.concatenate([x[2] for x in parts])) if parts else \
            (np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))
        # every path holds the start and goal poses: a piece they would touch at all is
        # gone; on the passes, only pieces passed through (refute)
        core = np.concatenate([np.full(len(r1), -1.0), np.full(len(r2), REFUTE_CORE)])
        return (np.vstack([a1, a2]), np.vstack([b1, b2]), np.concatenate([r1, r2]), core)

    def feasible(self, points: np.ndarray) -> bool:
        """The follower's own check: every point of the dense path reachable, within limits."""
        try:
            path_trajectory(self.arm, points, 1.0, 0.01, self.q_start)
        except UnreachableError:
            return False
        return True

    def add_contact(self, contact: Contact) -> Correction:
        """Appends c to C and solves from the path being followed (method.md section 4).

        Extension: G5 and G6 are soft; if the optimum leaves the workspace or the joint limits
        anyway (seen on a generated scenario: 62 mm out of reach), it is solved again from
        there with G5 and G6 weighted 10x, then 100x (``feasibility_retries``; 0 = off).
        ``Correction.wall_ms`` is the whole step: building L (the contact obstacles of G7)
        and the search.
        """
        t0 = time.perf_counter()
        self.contacts.append(contact)
        obj = self.objective()
        res = optimize(obj, pack_via(self.points), self.optimizer)
        for scale in (10.0, 100.0)[:self.params.feasibility_retries]:
            if self.feasible(obj.points(res.v)):
                break
            a = list(self.params.alpha)
            a[4] *= scale
            stiff = replace(self.params, alpha=tuple(a),
                            alpha_limits=self.params.alpha_limits * scale)
            strict = PathObjective(self.arm, stiff, self.initial_points, obj.contacts,
                                   self.q_start, obj.body, obj.obstacles, obj.surfaces,
                                   obj.touched_points)
            again = optimize(strict, res.v, self.optimizer)
            res = replace(again, wall_ms=res.wall_ms + again.wall_ms,
                          evaluations=res.evaluations + again.evaluations,
                          fun_init=res.fun_init, fun=obj(again.v))
        self.points = obj.points(res.v)
        wall_ms = (time.perf_counter() - t0) * 1e3
        corr = Correction(self.points.copy(), wall_ms, res.evaluations, res.fun_init,
                          res.fun, obj.terms(res.v))
        self.corrections.append(corr)
        return corr


class ControlledArmLike(Protocol):
    """What the loop needs of an arm behind a joint_trajectory_controller (the simulator's
    ControlledArm; over ROS, a real arm's driver): trajectories in, joint samples out."""

    dt: float
    time_ns: int
    last_sample: tuple[int, np.ndarray, np.ndarray, np.ndarray] | None

    def reset(self, q: np.ndarray, settle_s: float = ...) -> None: ...

    def command(self, cmd: Any) -> bool: ...

    def run(self, on_sample: Callable[..., None] | None = ...) -> int: ...


@dataclass
class SessionResult:
    success: bool
    reason: str
    corrections: list[Correction]
    contacts: list[Contact]
    attempts: int
    paths: list[np.ndarray]         # control points of every attempt, taught first
    total_sim_time_s: float
    wall_time_s: float
    final_joint_path: np.ndarray    # (K, n) of the last attempt as executed
    final_joint_times: np.ndarray   # (K,) [s] from the attempt's start
    max_tracking_error: float
    peak_contact_forces_n: list[float] = field(default_factory=list)
    detection_delays_ms: list[float] = field(default_factory=list)
    follower: Any = None            # the PathFollower: attempts, stops, commands as sent
    onsets_ns: list[int | None] = field(default_factory=list)   # per contact


class TeachingSession:
    """Teach -> follow -> (touch -> record -> correct -> return)* -> reach, in-process.

    The objects the ROS nodes wrap, wired as the graph wires them: the arm behind its
    controller (joint samples out, trajectories in: the sim_bridge), the ContactMonitor (the
    contact_detector), the PathFollower (the follower) and the CorrectionPlanner (the
    planner). Each sample goes to the follower, then to the monitor; a contact goes to the
    follower (it stops the arm at once) and to the planner, whose corrected points the
    follower follows once it is back at the start.
    """

    def __init__(self, arm: ControlledArmLike, planner: CorrectionPlanner,
                 monitor: ContactMonitor, follower_params: FollowerParams | None = None,
                 on_event: Callable[[str, dict[str, Any]], None] | None = None,
                 speed_limit: Any = None) -> None:
        self.arm = arm
        self.speed_limit = speed_limit     # PathFollower's point speed limit
        self.planner = planner
        self.monitor = monitor
        self.follower_params = follower_params or FollowerParams()
        self.on_event = on_event or (lambda kind, info: None)

    def run(self) -> SessionResult:
        t_wall = time.perf_counter()
        arm, plan, monitor = self.arm, self.planner, self.monitor
        arm.reset(plan.q_start)
        paths = [plan.points.copy()]
        onsets: list[int | None] = []
        outcome: dict[str, Any] = {}

        def on_status(status: FollowerStatus) -> None:
            if status.state == FOLLOWING:
                if status.progress == 0.0:            # an attempt begins (not its progress)
                    monitor.arm_attempt(status.stamp_ns)
                    self.on_event('follow', {'attempt': status.attempt,
                                             'sim_time_s': status.stamp_ns * 1e-9})
            else:
                monitor.disarm()
                if status.state == REACHED:
                    outcome.update(success=True, reason='goal reached without contact on '
                                   f'attempt {status.attempt}')
                    self.on_event('reached', {'attempt': status.attempt,
                                              'sim_time_s': status.stamp_ns * 1e-9})
                elif status.state == STOPPED and status.progress >= 1.0:
                    outcome.update(success=False, reason=f'attempt {status.attempt}: stopped '
                                   'short of the goal without a contact')

        follower = PathFollower(plan.arm, arm.dt, self.follower_params, send=arm.command,
                                on_status=on_status, speed_limit=self.speed_limit)
        if hasattr(arm, 'phase_of'):
            arm.phase_of = follower.touch_phase     # the touch log's phases (sim/touches.py)

        def on_sample(stamp: int, q: np.ndarray, qd: np.ndarray, tau_s: np.ndarray) -> None:
            follower.on_joint_state(stamp, q)
            contact = monitor.update(stamp, q, qd, tau_s)
            if contact is None:
                return
            onsets.append(monitor.onset_ns)
            follower.on_contact(stamp, contact.theta, monitor.onset_ns)
            self.on_event('contact', {'attempt': follower.attempt, 'contact': contact})
            if plan.cap_reached:
                plan.contacts.append(contact)
                outcome.update(success=False,
                               reason=f'cap of {plan.params.max_corrections} corrections '
                               'reached')
                return
            corr = plan.add_contact(contact)
            paths.append(plan.points.copy())
            self.on_event('correction', {'attempt': follower.attempt, 'correction': corr,
                                         'index': len(plan.corrections)})
            follower.on_points(plan.points)

        stamp, q0, _, _ = arm.last_sample
        follower.on_joint_state(stamp, q0)
        try:
            follower.on_points(plan.points)
            while not outcome and arm.run(on_sample):
                pass
        except UnreachableError as exc:
            outcome.update(success=False, reason=f'attempt {follower.attempt + 1}: {exc}')
        if not outcome:
            outcome.update(success=False, reason=f'attempt {follower.attempt}: the arm stopped '
                           f'({follower.phase}) with nothing more to do')
        records = follower.attempts
        last = records[-1] if records else None
        q_path = np.array(last.q_log) if last is not None and last.q_log else \
            np.zeros((0, len(plan.q_start)))
        t_path = np.array(last.t_log) if last is not None else np.zeros(0)
        max_err = max((r.max_tracking_error for r in records), default=0.0)
        return SessionResult(bool(outcome['success']), outcome['reason'],
                             list(plan.corrections), list(plan.contacts), follower.attempt,
                             paths, arm.time_ns * 1e-9, time.perf_counter() - t_wall, q_path,
                             t_path, max_err, follower=follower, onsets_ns=onsets)
