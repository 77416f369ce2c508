"""core.follower.PathFollower against an ideal arm behind a joint_trajectory_controller (no
physics: the arm is where the controller's reference is): what it sends, when, and where
that leaves the arm."""

from dataclasses import replace

import numpy as np
import pytest

from contact_path_teach.core.controller import TrajectoryController
from contact_path_teach.core.follower import (
    FOLLOWING,
    REACHED,
    RETURNING,
    STOPPED,
    FollowerError,
    FollowerParams,
    PathFollower,
)

POINTS = np.array([[0.45, -0.2, 0.3], [0.5, 0.0, 0.3], [0.45, 0.2, 0.3]])
DT = 0.001


class IdealArm:
    """Position-controlled perfectly: each step the arm takes the controller's reference; the
    sample stamped t holds the angles commanded for the step that ended at t."""

    def __init__(self, names, q0):
        self.controller = TrajectoryController(names)
        self.time_ns = 0
        self.q = np.array(q0, float)
        self.controller.hold(self.q, 0)
        self.sent = []

    def command(self, cmd):
        self.sent.append(cmd)
        self.controller.command(cmd, self.time_ns, self.q, np.zeros_like(self.q))

    def step(self):
        self.q = self.controller.sample(self.time_ns)[0]
        self.time_ns += int(DT * 1e9)
        return self.time_ns, self.q.copy()

    @property
    def active(self):
        return self.time_ns <= self.controller.end_ns


@pytest.fixture
def rig(arm):
    statuses = []
    q0 = arm.ik_tool_down(POINTS[0])[0]
    ideal = IdealArm(tuple(arm.joint_names), q0)
    params = FollowerParams(hand_speed=0.1, point_period_s=0.01)
    follower = PathFollower(arm, DT, params, send=ideal.command, on_status=statuses.append)
    follower.on_joint_state(0, q0)
    return follower, ideal, statuses


def _run(follower, ideal, until=None, limit=200_000):
    for _ in range(limit):
        if not ideal.active or (until is not None and until()):
            return
        follower.on_joint_state(*ideal.step())
    raise AssertionError('did not finish')


def test_follows_to_the_goal_with_one_trajectory(rig, arm):
    follower, ideal, statuses = rig
    follower.on_points(POINTS)
    _run(follower, ideal)
    assert [s.state for s in statuses][0] == FOLLOWING and statuses[-1].state == REACHED
    assert len(ideal.sent) == 1 and follower.final_command is ideal.sent[0]
    cmd = ideal.sent[0]
    assert cmd.start_ns == 0 and cmd.times_ns[0] == 0
    assert np.all(np.diff(cmd.times_ns) <= 10_000_000)           # a point every 10 ms
    np.testing.assert_array_equal(cmd.velocities[-1], 0.0)        # Jazzy: last point at rest
    np.testing.assert_allclose(arm.hand_position(ideal.q), POINTS[-1], atol=1e-6)
    rec = follower.attempts[0]
    assert rec.reached and rec.max_tracking_error < 1e-3
    assert len(rec.q_log) >= rec.samples // 10


def test_contact_stops_backs_off_returns_and_follows_again(rig, arm):
    follower, ideal, statuses = rig
    follower.on_points(POINTS)
    _run(follower, ideal, until=lambda: ideal.time_ns >= 1_500_000_000)
    stamp, theta = ideal.time_ns, ideal.q.copy()
    x_contact = arm.hand_position(theta)
    assert follower.on_contact(stamp, theta, onset_ns=stamp - 4_000_000)
    stop = ideal.sent[-1]
    # the stop: from where the arm was at the confirming sample, started at that sample
    assert stop.start_ns == stamp and stop.times_ns[0] == 0
    np.testing.assert_array_equal(stop.positions[0], theta)
    assert statuses[-1].state == STOPPED
    assert follower.attempts[0].stop.latency_sim_ms == 4.0
    _run(follower, ideal)
    # held backoff_m behind along the path, settled
    back = np.linalg.norm(arm.hand_position(ideal.q) - x_contact)
    assert back == pytest.approx(follower.params.backoff_m, abs=5e-4)
    assert stop.duration_ns - stop.times_ns[-2] == int(follower.params.settle_s * 1e9)
    assert follower.phase == 'stopped'
    corrected = POINTS + np.array([0.0, 0.0, 0.05])
    corrected[0], corrected[-1] = POINTS[0], POINTS[-1]
    follower.on_points(corrected)
    assert statuses[-1].state == RETURNING
    _run(follower, ideal, until=lambda: follower.attempt == 2)
    # back at the start, exactly, when attempt 2 begins
    np.testing.assert_allclose(ideal.q, arm.ik_tool_down(POINTS[0])[0], atol=1e-12)
    assert statuses[-1].state == FOLLOWING and statuses[-1].progress == 0.0
    _run(follower, ideal)
    assert statuses[-1].state == REACHED and statuses[-1].attempt == 2
    assert [kind for kind, _ in follower.commands] == ['path', 'stop', 'return', 'path']


def test_contact_outside_the_attempt_is_stale(rig):
    follower, ideal, _ = rig
    follower.on_points(POINTS)
    assert not follower.on_contact(0, ideal.q)                  # before the attempt began
    _run(follower, ideal)
    assert not follower.on_contact(ideal.time_ns + 1, ideal.q)  # after the goal


def test_new_points_while_following_stop_the_arm_first(rig):
    follower, ideal, statuses = rig
    follower.on_points(POINTS)
    _run(follower, ideal, until=lambda: ideal.time_ns >= 1_000_000_000)
    follower.on_points(POINTS)
    assert [kind for kind, _ in follower.commands] == ['path', 'stop']
    assert follower.attempts[0].stop.contact_ns is None
    _run(follower, ideal, until=lambda: follower.attempt == 2)
    assert [kind for kind, _ in follower.commands] == ['path', 'stop', 'return', 'path']


def test_refuses_a_start_the_arm_is_not_at(arm):
    follower = PathFollower(arm, DT, FollowerParams())
    follower.on_joint_state(0, arm.ik_tool_down(POINTS[0])[0] + 0.01)
    with pytest.raises(FollowerError, match='not at the start'):
        follower.on_points(POINTS)
    assert follower.commands == []


def test_a_too_fast_trajectory_is_not_sent(arm):
    sent = []
    follower = PathFollower(arm, DT, replace(FollowerParams(), max_joint_speed=0.05),
                            send=sent.append)
    follower.on_joint_state(0, arm.ik_tool_down(POINTS[0])[0])
    with pytest.raises(FollowerError, match='over max_joint_speed'):
        follower.on_points(POINTS)
    assert sent == []


def test_the_point_speed_limit_times_path_retract_and_return(arm):
    """speed_limit 'points': the follower times with the limit it is given - the
    path, the retract and the return - and names the phases for the touch log."""
    slow = 0.02                                                 # [m/s] everywhere

    def limit(q, dq_ds):
        return np.full(len(q), slow)

    q0 = arm.ik_tool_down(POINTS[0])[0]
    params = FollowerParams(hand_speed=0.1, point_period_s=0.01, speed_limit='points')
    plain, _ = PathFollower(arm, DT, replace(params, speed_limit='off')).path_command(POINTS)
    ideal = IdealArm(tuple(arm.joint_names), q0)
    follower = PathFollower(arm, DT, params, send=ideal.command, speed_limit=limit)
    follower.on_joint_state(0, q0)
    assert follower.touch_phase(0) == 'reset'
    follower.on_points(POINTS)
    traj = follower._traj
    speed = np.gradient(traj.s, DT)
    assert speed.max() <= slow * 1.02 and traj.duration > 3 * plain.duration
    assert follower.touch_phase(ideal.time_ns) == 'follow'
    _run(follower, ideal, until=lambda: ideal.time_ns >= 3_000_000_000)
    follower.on_contact(ideal.time_ns, ideal.q.copy())
    stop = follower.commands[-1][1]
    moving = stop.times_ns[-2] * 1e-9                           # the retract, before the hold
    assert moving >= follower.params.backoff_m / slow * 0.9     # under the limit too
    assert follower.touch_phase(ideal.time_ns + 1) == 'retract'
    assert follower.touch_phase(ideal.time_ns + stop.duration_ns) == 'hold'
    _run(follower, ideal)
    follower.on_points(POINTS)
    ret = follower.commands[-1]
    assert ret[0] == 'return' and follower.touch_phase(ideal.time_ns) == 'return'
    # back over about 3 s of path at 0.02 m/s, not at return_speed 0.1 m/s
    assert ret[1].duration_ns * 1e-9 > 2.5


def test_speed_limit_mode_is_checked():
    with pytest.raises(ValueError, match='speed_limit'):
        FollowerParams(speed_limit='fast')
