"""Our part of the loop on any arm: control points in, timed joint trajectories out.

``PathFollower`` is what sits between the planner and a real arm's controller (a ros2_control
``joint_trajectory_controller``: it only takes timed joint trajectories and reports joint
states). It turns control points into the spline's tool-down IK, timed at the hand speed (at
most the force limit's speed cap; with ``speed_limit: points``, every point of the
arm that can touch under its own permissible speed, retract and return included), and sends
it as one trajectory; on a contact it sends the stop at once - a trajectory from where the arm
was at the confirming sample back ``backoff_m`` along the path, then held ``settle_s``
(method.md section 6; the retract reflex of arms with joint torque sensing) - and after a
correction it returns to the start along the executed path, reversed (known to be free), and
follows the corrected path. It knows the arm only through joint samples (stamp, angles) and
what it sent, so the follower node drives a real arm as it drives the simulator, and the
in-process loop uses this same object.

Time is the joint samples' stamps. A trajectory is stamped with the newest sample's stamp
(``stamp_commands``; the controller starts it then) so the reference sample ``i`` of a
trajectory is the controller's reference for the step after ``stamp + i dt``; a sample stamped
``t`` is the state the controller read at the start of step ``(t - stamp) / dt - 1``.

Stop latency (docs/nodes.md, latency budget): for every stop the follower records the newest sample
it had when it sent the stop, and its wall-clock delay from receiving the first sample over
the thresholds (``onset``) to sending the stop.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field, fields
import math
import time
from typing import Any, Callable

import numpy as np

from contact_path_teach.core.controller import TrajectoryCommand
from contact_path_teach.core.errors import ContactPathTeachError
from contact_path_teach.core.robot import ArmModel
from contact_path_teach.core.trajectory import (
    JointTrajectory,
    SpeedLimit,
    limit_speed,
    path_trajectory,
    retime,
)

__all__ = ['AttemptRecord', 'FollowerError', 'FollowerParams', 'FollowerStatus', 'PathFollower',
           'StopRecord', 'IDLE', 'FOLLOWING', 'STOPPED', 'RETURNING', 'REACHED', 'STATE_NAMES',
           'SPEED_LIMITS', 'capped', 'command_from_trajectory']

# how the force limit is kept: 'points' every point of the arm that can touch under
# its own permissible speed (core/speed_limit.py, given to the follower as ``speed_limit``),
# 'hand' the hand speed capped at force_limit_n / impact_force_per_speed, 'off' no limit
SPEED_LIMITS = ('points', 'hand', 'off')

# the FollowState message's codes
IDLE, FOLLOWING, STOPPED, RETURNING, REACHED = 0, 1, 2, 3, 4
STATE_NAMES = {IDLE: 'IDLE', FOLLOWING: 'FOLLOWING', STOPPED: 'STOPPED', RETURNING: 'RETURNING',
               REACHED: 'REACHED'}


class FollowerError(ContactPathTeachError):
    """The follower will not send this (a too fast trajectory, a start the arm is not at)."""


@dataclass
class FollowerParams:
    """How the follower times and stops. SI units: m, m/s, s, rad, rad/s, N, N s/m."""

    hand_speed: float = 0.05              # following speed of the hand [m/s]
    return_speed: float = 0.10            # back to the start along the executed path [m/s]
    ramp_s: float = 0.5                   # cosine speed ramps [s]
    backoff_m: float = 0.005              # retract along the path after a stop [m] (0: hold)
    settle_s: float = 0.3                 # hold after the retract [s]
    return_hold_s: float = 0.1            # hold at the start after the return [s]
    goal_tolerance: float = 0.01          # hand this close to the goal is 'reached' [m]
    log_every: int = 10                   # executed path logged every n samples
    force_limit_n: float = 65.0           # the hand speed is capped at
    impact_force_per_speed: float = 1200.0  # force_limit_n / impact_force_per_speed [m/s]
    point_period_s: float = 0.01          # points of the sent trajectories every [s]
    max_joint_speed: float = 2.0          # a trajectory faster in some joint is refused [rad/s]
    start_tolerance: float = 0.002        # the arm must be this close to a path's start [rad]
    progress_every: int = 100             # status while following every n samples
    stamp_commands: bool = True           # header.stamp = newest sample (False: 0, on receipt)
    speed_limit: str = 'hand'             # SPEED_LIMITS; 'points' needs PathFollower's
    #                                       speed_limit (else it falls back to 'hand')

    def __post_init__(self) -> None:
        if self.speed_limit not in SPEED_LIMITS:
            raise ValueError(f'speed_limit must be one of {SPEED_LIMITS}, '
                             f'got {self.speed_limit!r}')

    @classmethod
    def from_sim(cls, sim: Any, **overrides: Any) -> 'FollowerParams':
        """The follower part of a SimParams (config/teaching.yaml sim:), plus ``overrides``."""
        names = {f.name for f in fields(cls)}
        values = {n: getattr(sim, n) for n in names if hasattr(sim, n)}
        values.update(overrides)
        return cls(**values)

    def speed_cap(self) -> float:
        """Largest hand speed whose impact force stays under ``force_limit_n`` [m/s]."""
        return self.force_limit_n / self.impact_force_per_speed


@dataclass
class FollowerStatus:
    """What ``follow_state`` carries."""

    state: int
    attempt: int
    progress: float
    max_tracking_error: float
    stamp_ns: int

    @property
    def state_name(self) -> str:
        return STATE_NAMES[self.state]


@dataclass
class StopRecord:
    """One stop: on a contact (``contact_ns``) or for a new path (``contact_ns`` None)."""

    attempt: int
    contact_ns: int | None            # confirming sample
    onset_ns: int | None              # first sample of the run over the thresholds
    newest_sample_ns: int             # newest sample the follower had when it sent the stop
    sent_wall_ns: int                 # when it sent it (monotonic clock)
    onset_received_wall_ns: int | None  # when it received the onset sample
    stop_index: int                   # reference sample the arm stopped at
    backed_off_to: int | None         # reference sample it retracted to (None: held)

    @property
    def latency_sim_ms(self) -> float | None:
        """From the onset sample to the newest sample when the stop was sent [ms]."""
        return None if self.onset_ns is None else (self.newest_sample_ns - self.onset_ns) * 1e-6

    @property
    def latency_wall_ms(self) -> float | None:
        if self.onset_received_wall_ns is None:
            return None
        return (self.sent_wall_ns - self.onset_received_wall_ns) * 1e-6

    def to_dict(self) -> dict[str, Any]:
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out.update(latency_sim_ms=self.latency_sim_ms, latency_wall_ms=self.latency_wall_ms)
        return out


@dataclass
class AttemptRecord:
    """One attempt as the follower saw it (joint samples and what it sent)."""

    attempt: int
    points: np.ndarray
    start_ns: int                     # stamp the path trajectory was sent with
    samples: int                      # reference samples of the path (1 per dt)
    reached: bool = False
    stopped_short: bool = False
    stop: StopRecord | None = None
    max_tracking_error: float = 0.0   # largest |FK(theta) - x_ref| while following [m]
    end_ns: int | None = None
    q_log: list[np.ndarray] = field(default_factory=list, repr=False)
    t_log: list[float] = field(default_factory=list, repr=False)   # [s] from start_ns

    def to_dict(self) -> dict[str, Any]:
        return {'attempt': self.attempt, 'points': self.points, 'start_ns': self.start_ns,
                'samples': self.samples, 'reached': self.reached,
                'stopped_short': self.stopped_short,
                'stop': self.stop.to_dict() if self.stop else None,
                'max_tracking_error_m': self.max_tracking_error, 'end_ns': self.end_ns,
                'q_log': np.array(self.q_log), 't_log': np.array(self.t_log)}


def capped(traj: JointTrajectory, cap: float, ramp_s: float) -> JointTrajectory:
    """``traj`` itself, or retimed to the hand speed ``cap`` [m/s] if it is faster."""
    if len(traj.s) < 2 or float(np.max(np.diff(traj.s))) / traj.dt <= cap * (1 + 1e-6):
        return traj
    return retime(traj.q, traj.x, cap, traj.dt, ramp_s)


def command_from_trajectory(joint_names: tuple[str, ...], traj: JointTrajectory,
                            point_period_s: float, start_ns: int = 0,
                            hold_s: float = 0.0) -> TrajectoryCommand:
    """The trajectory as controller points every ``point_period_s`` (and its last sample),
    velocities from the reference, zero at the end, then held ``hold_s`` [s] more."""
    n = len(traj.q)
    dt_ns = int(round(traj.dt * 1e9))
    step = max(1, int(round(point_period_s / traj.dt)))
    index = list(range(0, n, step))
    if index[-1] != n - 1:
        index.append(n - 1)
    index = np.array(index)
    times = index.astype(np.int64) * dt_ns
    pos = traj.q[index].copy()
    vel = traj.qd[index].copy()
    vel[-1] = 0.0                         # Jazzy's JTC refuses a moving last point
    if hold_s > 0:
        times = np.append(times, times[-1] + int(round(hold_s * 1e9)))
        pos = np.vstack([pos, pos[-1]])
        vel = np.vstack([vel, np.zeros(pos.shape[1])])
    return TrajectoryCommand(joint_names, times, pos, vel, None, start_ns)


class PathFollower:
    """Control points -> joint trajectories for a joint_trajectory_controller; see the module
    docstring. ``send(command)`` hands a trajectory to the controller; ``on_status(status)``
    gets every state change (and progress while following); ``log(text)`` the news."""

    def __init__(self, arm: ArmModel, dt: float, params: FollowerParams | None = None,
                 send: Callable[[TrajectoryCommand], None] | None = None,
                 on_status: Callable[[FollowerStatus], None] | None = None,
                 log: Callable[[str], None] | None = None,
                 joint_names: tuple[str, ...] | None = None,
                 clock: Callable[[], int] = time.monotonic_ns,
                 speed_limit: SpeedLimit | None = None) -> None:
        self.arm = arm
        # (q, dq/ds) -> largest path speed per sample: the point speed limit
        # (core.speed_limit.PointSpeedLimit.path_speed_limits), used with speed_limit 'points'
        self.speed_limit = speed_limit
        self.dt = float(dt)
        self.dt_ns = int(round(self.dt * 1e9))
        self.params = params or FollowerParams()
        self.send = send or (lambda cmd: None)
        self.on_status = on_status or (lambda status: None)
        self.log = log or (lambda text: None)
        self.joint_names = tuple(joint_names or arm.joint_names)
        self.clock = clock
        self.phase = 'idle'       # idle, following, backoff, stopped, returning, reached
        self.attempt = 0
        self.attempts: list[AttemptRecord] = []
        self.commands: list[tuple[str, TrajectoryCommand]] = []   # (kind, command) as sent
        self.final_command: TrajectoryCommand | None = None       # the path that reached
        self.last_ns: int | None = None
        self.last_q: np.ndarray | None = None
        self._received: deque = deque(maxlen=4096)      # (stamp, wall) of recent samples
        self._received_at: dict[int, int] = {}
        self._pending: np.ndarray | None = None
        self._traj: JointTrajectory | None = None       # reference of the current attempt
        self._start_point: np.ndarray | None = None
        self._q_start: np.ndarray | None = None
        self._end_ns = 0                                 # end of the running command
        self._hold_from_ns = 0                           # the stop's hold begins (retract done)
        self._status = FollowerStatus(IDLE, 0, 0.0, 0.0, 0)

    # --- inputs -------------------------------------------------------------------------
    def on_joint_state(self, stamp_ns: int, q: np.ndarray) -> None:
        """One measured sample: stamp [ns], joint angles [rad] in ``joint_names`` order."""
        if len(self._received) == self._received.maxlen:
            self._received_at.pop(self._received.popleft(), None)
        self._received.append(stamp_ns)
        self._received_at[stamp_ns] = self.clock()
        self.last_ns, self.last_q = int(stamp_ns), np.asarray(q, float)
        if self.phase == 'idle' and self._pending is not None:
            points, self._pending = self._pending, None
            self._begin_session(points)
        elif self.phase == 'following':
            self._watch(stamp_ns, self.last_q)
        elif self.phase in ('backoff', 'returning') and stamp_ns > self._end_ns:
            self._command_done()

    def on_points(self, points: np.ndarray) -> None:
        """New control points (N, 3) [m]: a new session, or the corrected path."""
        points = np.asarray(points, float).reshape(-1, 3)
        if len(points) < 2 or not np.all(np.isfinite(points)):
            raise FollowerError(f'control points not usable: {len(points)} point(s), need >= 2 '
                                'finite ones')
        new_start = self._start_point is None or \
            float(np.linalg.norm(points[0] - self._start_point)) > 1e-6
        if self.phase == 'idle' or (self.phase == 'reached' and not new_start):
            if self.last_q is None:
                self._pending = points              # started on the first sample
                return
            self._begin_session(points)
        elif new_start:
            raise FollowerError(f'control points start at {points[0].round(4).tolist()}, not at '
                                f'the start of the session in progress '
                                f'{self._start_point.round(4).tolist()}')
        elif self.phase == 'following':
            self._pending = points
            self.log(f'attempt {self.attempt}: new control points while following: stopping')
            self._stop(None, None, None)
        elif self.phase == 'stopped':
            self._pending = points
            self._return()
        else:                                       # backoff, returning: after it
            self._pending = points

    def on_contact(self, stamp_ns: int, theta: np.ndarray, onset_ns: int | None = None
                   ) -> bool:
        """A contact confirmed at sample ``stamp_ns`` with the arm at ``theta``; True if it
        stopped the arm (False: not during this attempt's following, stale)."""
        if self.phase != 'following' or stamp_ns <= self.attempts[-1].start_ns:
            return False
        self._stop(int(stamp_ns), np.asarray(theta, float), onset_ns)
        return True

    # --- the phases ---------------------------------------------------------------------
    def _begin_session(self, points: np.ndarray) -> None:
        """A new taught path: from its start if the arm is there, else back along the last
        executed path if that ended at the goal of the same start; else refused."""
        q_start = self.arm.ik_tool_down(points[0])[0]
        off = float(np.max(np.abs(self.last_q - q_start)))
        same_start = self._start_point is not None and \
            float(np.linalg.norm(points[0] - self._start_point)) <= 1e-6
        if off <= self.params.start_tolerance:
            self.attempt = 0
            self.attempts = []
            self._start_point, self._q_start = points[0].copy(), q_start
            self._attempt(points)
        elif self.phase == 'reached' and same_start:
            self.attempt = 0
            self._pending = points
            self._return()
        else:
            self.phase = 'idle'
            raise FollowerError(f'the arm is not at the start of the path: joints '
                                f'{off:.4f} rad away from its tool-down IK (at most '
                                f'{self.params.start_tolerance} rad); jog it there first')

    def path_command(self, points: np.ndarray, q_start: np.ndarray | None = None,
                     start_ns: int = 0) -> tuple[JointTrajectory, TrajectoryCommand]:
        """The reference and the trajectory that follows the spline through ``points`` from
        ``q_start`` (default: the tool-down IK of ``points[0]``), without sending it.

        Raises UnreachableError (path out of the workspace) or FollowerError (too fast)."""
        p = self.params
        points = np.asarray(points, float).reshape(-1, 3)
        if q_start is None:
            q_start = self.arm.ik_tool_down(points[0])[0]
        traj = path_trajectory(self.arm, points, p.hand_speed, self.dt, q_start)
        traj = self.timed(traj)
        cmd = command_from_trajectory(self.joint_names, traj, p.point_period_s,
                                      start_ns if p.stamp_commands else 0)
        self._check_speed(cmd, 'path')
        return traj, cmd

    def timed(self, traj: JointTrajectory, cap: bool = True) -> JointTrajectory:
        """``traj`` timed to keep the force limit (``params.speed_limit``): every touch point
        under its permissible speed ('points', with ``speed_limit``), or the hand under the
        hand speed cap ('hand'; ``cap`` False: the hand speed as it is, for the retract and the
        return); 'off' as it is."""
        p = self.params
        if p.speed_limit == 'points' and self.speed_limit is not None:
            return limit_speed(traj, self.speed_limit, p.ramp_s)
        if p.speed_limit == 'off' or not cap:
            return traj
        return capped(traj, p.speed_cap(), p.ramp_s)

    def touch_phase(self, stamp_ns: int) -> str:
        """What the arm is doing at sample ``stamp_ns`` in the words of the touch log
        (sim/touches.py PHASES): follow, retract, hold, return."""
        phase = self.phase
        if phase == 'following':
            return 'follow'
        if phase == 'backoff':
            return 'retract' if stamp_ns <= self._hold_from_ns else 'hold'
        if phase == 'returning':
            return 'return'
        return 'hold' if self.attempts else 'reset'

    def _attempt(self, points: np.ndarray) -> None:
        start = self._stamp()
        traj, cmd = self.path_command(points, self._q_start, start)
        self.attempt += 1
        self._traj = traj
        self.attempts.append(AttemptRecord(self.attempt, points.copy(), start, len(traj.q)))
        self.phase = 'following'
        self._status = FollowerStatus(FOLLOWING, self.attempt, 0.0, 0.0, start)
        self._send('path', cmd)
        self.on_status(self._status)
        self.log(f'attempt {self.attempt}: following {len(points)} control points: '
                 f'{traj.duration:.2f} s, {len(cmd.times_ns)} trajectory points')

    def _watch(self, stamp_ns: int, q: np.ndarray) -> None:
        rec = self.attempts[-1]
        i = int(round((stamp_ns - rec.start_ns) / self.dt_ns)) - 1     # the step it came from
        if i < 0:
            return
        traj = self._traj
        n = len(traj.q)
        k = min(i, n - 1)
        diff = self.arm.hand_position(q) - traj.x[k]
        err = math.sqrt(float(diff.dot(diff)))
        rec.max_tracking_error = max(rec.max_tracking_error, err)
        self._status.max_tracking_error = max(self._status.max_tracking_error, err)
        if i % max(1, self.params.log_every) == 0:
            rec.q_log.append(q.copy())
            rec.t_log.append((stamp_ns - rec.start_ns) * 1e-9)
        if i + 1 >= n:
            rec.q_log.append(q.copy())
            rec.t_log.append((stamp_ns - rec.start_ns) * 1e-9)
            rec.end_ns = stamp_ns
            hand = self.arm.hand_position(q)
            if float(np.linalg.norm(hand - traj.x[-1])) <= self.params.goal_tolerance:
                rec.reached = True
                self.phase = 'reached'
                self.final_command = next(c for kind, c in reversed(self.commands)
                                          if kind == 'path')
                self._set_status(REACHED, 1.0, stamp_ns)
                self.log(f'attempt {self.attempt}: goal reached')
            else:
                rec.stopped_short = True
                self.phase = 'stopped'
                self._set_status(STOPPED, 1.0, stamp_ns)
                self.log(f'attempt {self.attempt}: end of the path, hand '
                         f'{np.linalg.norm(hand - traj.x[-1]) * 1e3:.1f} mm from the goal')
        elif (i + 1) % max(1, self.params.progress_every) == 0:
            self._set_status(FOLLOWING, (i + 1) / n, stamp_ns)

    def _stop(self, contact_ns: int | None, theta: np.ndarray | None,
              onset_ns: int | None) -> None:
        """Stops the arm where it was at ``contact_ns`` (a contact) or now (a new path): a
        trajectory from there ``backoff_m`` back along the path, held ``settle_s``."""
        p, traj, rec = self.params, self._traj, self.attempts[-1]
        at = contact_ns if contact_ns is not None else self.last_ns
        q = theta if theta is not None else self.last_q
        n = len(traj.q)
        stop = int(np.clip(round((at - rec.start_ns) / self.dt_ns), 1, n))
        x = self.arm.hand_position(q)
        # the reference sample nearest the arm (it lags its reference; a UR's speed scaling
        # slows it further), never one ahead of the stop
        near = int(np.argmin(np.linalg.norm(traj.x[:stop] - x, axis=1)))
        to = int(np.searchsorted(traj.s, traj.s[near] - p.backoff_m))
        to = min(max(to, 0), near)
        q_back = np.vstack([q, traj.q[to]])
        x_back = np.vstack([x, traj.x[to]])
        # as retime measures it; under 0.1 mm (stopped at the very start) there is no retract
        moves = max(float(np.linalg.norm(x_back[1] - x_back[0])),
                    0.05 * float(np.max(np.abs(q_back[1] - q_back[0])))) >= 1e-4
        if p.backoff_m > 0 and moves:
            back = self.timed(retime(q_back, x_back, p.hand_speed, self.dt, p.ramp_s), False)
            backed = to
        else:
            back = JointTrajectory(self.dt, q[None].copy(), np.zeros((1, len(q))), x[None],
                                   np.zeros(1))
            backed = None
        start = at if p.stamp_commands else 0
        cmd = command_from_trajectory(self.joint_names, back, p.point_period_s, start,
                                      hold_s=p.settle_s)
        self._send('stop', cmd)
        sent = self.clock()
        rec.stop = StopRecord(self.attempt, contact_ns, onset_ns, int(self.last_ns), sent,
                              self._received_at.get(onset_ns) if onset_ns is not None else None,
                              stop, backed)
        if rec.end_ns is None:
            rec.q_log.append(q.copy())
            rec.t_log.append((at - rec.start_ns) * 1e-9)
            rec.end_ns = at
        self._end_ns = at + cmd.duration_ns
        self._hold_from_ns = self._end_ns - int(round(p.settle_s * 1e9))
        self.phase = 'backoff'
        self._set_status(STOPPED, stop / n, at)
        if contact_ns is not None:
            lat = rec.stop
            wall = f', {lat.latency_wall_ms:.1f} ms wall' if lat.latency_wall_ms is not None \
                else ''
            since = f'{lat.latency_sim_ms:.0f} ms after the first sample over the thresholds' \
                if lat.latency_sim_ms is not None else 'sent'
            self.log(f'attempt {self.attempt}: contact at {contact_ns * 1e-9:.3f} s: stop sent '
                     f'{since} (newest sample {self.last_ns * 1e-9:.3f} s{wall}); backing off '
                     f'{p.backoff_m * 1e3:.0f} mm')

    def _return(self) -> None:
        """Back to the start along the executed reference, reversed, then held."""
        p, traj, rec = self.params, self._traj, self.attempts[-1]
        if rec.reached:
            k = len(traj.q)
        elif rec.stop is not None:
            k = rec.stop.stop_index if rec.stop.backed_off_to is None \
                else rec.stop.backed_off_to + 1
        else:
            k = len(traj.q)
        k = max(1, k)
        q_now = self.last_q
        q_back = np.vstack([q_now[None], traj.q[:k][::-1]])
        x_back = np.vstack([self.arm.hand_position(q_now)[None], traj.x[:k][::-1]])
        back = self.timed(retime(q_back, x_back, p.return_speed, self.dt, p.ramp_s), False)
        start = self._stamp()
        cmd = command_from_trajectory(self.joint_names, back, p.point_period_s,
                                      start if p.stamp_commands else 0, hold_s=p.return_hold_s)
        self._check_speed(cmd, 'return')
        self._send('return', cmd)
        self._end_ns = start + cmd.duration_ns
        self.phase = 'returning'
        self._set_status(RETURNING, 0.0, start)

    def _command_done(self) -> None:
        if self.phase == 'backoff':
            self.phase = 'stopped'
            if self._pending is not None:
                self._return()
        elif self.phase == 'returning':
            points, self._pending = self._pending, None
            if self.attempt == 0:                   # back at the start for a new session
                self.attempts = []
            self._attempt(points)

    # --- helpers ------------------------------------------------------------------------
    def _stamp(self) -> int:
        return int(self.last_ns)

    def _send(self, kind: str, cmd: TrajectoryCommand) -> None:
        self.commands.append((kind, cmd))
        self.send(cmd)

    def _set_status(self, state: int, progress: float, stamp_ns: int) -> None:
        self._status = FollowerStatus(state, self.attempt, float(min(max(progress, 0.0), 1.0)),
                                      self._status.max_tracking_error, int(stamp_ns))
        self.on_status(self._status)

    def _check_speed(self, cmd: TrajectoryCommand, what: str) -> None:
        if cmd.velocities is None or len(cmd.velocities) == 0:
            return
        peak = np.max(np.abs(cmd.velocities), axis=0)
        j = int(np.argmax(peak))
        if peak[j] > self.params.max_joint_speed:
            raise FollowerError(f'{what} trajectory needs {peak[j]:.2f} rad/s on '
                                f'{self.joint_names[j]}, over max_joint_speed '
                                f'{self.params.max_joint_speed} rad/s: not sent')

    @property
    def status(self) -> FollowerStatus:
        return self._status
