"""follower: our part of the loop for any arm (core PathFollower) as a ROS 2 node.

Subscribes to ``control_points`` (the planner's), ``contact_events`` (the contact_detector's),
``joint_states`` and ``robot_description`` (the arm's); publishes the arm's commands on
``<controller>/joint_trajectory`` (trajectory_msgs/JointTrajectory, what a ros2_control
joint_trajectory_controller takes), ``follow_state`` for the planner and the contact detector,
and, once a path reaches the goal, that path on the latched ``follower/final_trajectory`` (what
the arm then runs every cycle; ``contact-path-teach export`` writes it out). Nothing here
knows of the simulator: pointed at a real arm's controller it drives that arm
(docs/real_arm.md).

``--dry-run`` (or ``dry_run:=true``): prints, for each control points message, the trajectory
it would send (YAML that ``ros2 topic pub`` accepts, and a summary) and sends nothing.
"""

from __future__ import annotations

from dataclasses import replace
import sys
from typing import Any

from contact_path_teach_msgs.msg import ContactEvent, FollowState
from geometry_msgs.msg import PoseArray
import numpy as np
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from contact_path_teach.core.errors import ContactPathTeachError
from contact_path_teach.core.follower import (
    IDLE,
    REACHED,
    SPEED_LIMITS,
    STATE_NAMES,
    STOPPED,
    FollowerParams,
    FollowerStatus,
    PathFollower,
)
from contact_path_teach.export import command_to_yaml
from contact_path_teach.nodes.common import (
    FRAME_ID,
    Allowed,
    JointStateReader,
    MessageError,
    arm_from_description_message,
    command_to_message,
    declare,
    latched_qos,
    ns_to_stamp,
    pose_array_to_points,
    reliable_qos,
    run_node,
    serve_endpoints,
    stamp_to_ns,
    write_json,
)
from contact_path_teach.nodes.sim_bridge import DEFAULT_CONTROLLER
from contact_path_teach.runner import load_params
from contact_path_teach.sim.arm_sim import free_space_speed_limit

__all__ = ['FollowerNode', 'main', 'split_dry_run']

TUNABLE = {  # FollowerParams fields that are node parameters: description
    'hand_speed': 'following speed of the hand [m/s] (capped at force_limit_n / '
                  'impact_force_per_speed)',
    'return_speed': 'speed back to the start along the executed path [m/s]',
    'backoff_m': 'retract along the path after a stop [m]; 0 = hold where stopped',
    'settle_s': 'hold after the retract before the next step [s]',
    'point_period_s': 'time between the points of the sent trajectories [s] (the controller '
                      'interpolates between them)',
    'max_joint_speed': 'a trajectory needing more on some joint is not sent [rad/s]',
    'start_tolerance': 'the arm must be this close to the start of a new path [rad]',
    'stamp_commands': 'header.stamp = the newest joint_states stamp (the controller starts '
                      'there); false: 0, start on receipt [bool]',
}


class FollowerNode(Node):
    """control_points + contact_events + joint_states -> <controller>/joint_trajectory."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('follower', **kwargs)
        params_file = declare(self, 'params_file', '',
                              'teaching.yaml whose sim: section gives the defaults (speeds, '
                              'ramps, force limit, back-off); empty = the package '
                              'config/teaching.yaml')
        self.sim_params = load_params(params_file or None)[1]
        defaults = FollowerParams.from_sim(self.sim_params)
        self.tuned = {}
        for name, text in TUNABLE.items():
            default = getattr(defaults, name)
            allowed = None if isinstance(default, bool) else Allowed(low=0.0)
            self.tuned[name] = declare(self, name, default, text, allowed=allowed)
        if self.tuned['hand_speed'] <= 0 or self.tuned['return_speed'] <= 0:
            raise ContactPathTeachError('hand_speed and return_speed must be > 0')
        self.tuned['speed_limit'] = declare(
            self, 'speed_limit', str(defaults.speed_limit),
            f'how the force limit is kept, one of {list(SPEED_LIMITS)}: points = every point '
            "of the arm that can touch under its own permissible speed (the arm's MuJoCo "
            'model), hand = the hand speed capped at force_limit_n / impact_force_per_speed, '
            'off [-]', allowed=Allowed(choices=SPEED_LIMITS))
        self.arm_name = declare(self, 'arm', '',
                                'arm file (config/arms/<arm>.yaml, or a path) with what '
                                'robot_description does not say (the measured impact force '
                                "per speed); empty = the one named after robot_description's "
                                'robot [-]')
        self.params: FollowerParams | None = None      # the arm's values need the arm
        self.controller_name = declare(self, 'controller', DEFAULT_CONTROLLER,
                                       "the arm's joint_trajectory_controller: commands go to "
                                       '<controller>/joint_trajectory [-]')
        self.joint_names_param = declare(self, 'joint_names', [''],
                                         "the arm's names of the model's joints, in model order; "
                                         "[''] = the model's own [-]")
        self.dt = declare(self, 'dt', 0.001,
                          'period of the reference the follower plans on [s] (the controller '
                          'update period: 0.001 simulator and Franka, 0.002 UR e-Series)',
                          allowed=Allowed(low=1e-4, high=0.1))
        self.dry_run = declare(self, 'dry_run', False,
                               'print the trajectory for each control_points message, send '
                               'nothing [bool]')
        self.frame_id = declare(self, 'frame_id', FRAME_ID, 'frame of the control points [-]')
        session_dir = declare(self, 'session_dir', '',
                              'folder for follower_state.json (attempts, stops, what was sent); '
                              'empty = none')
        self.state_file = f'{session_dir}/follower_state.json' if session_dir else None
        self.follower: PathFollower | None = None
        self.reader: JointStateReader | None = None
        self._pending: PoseArray | None = None
        self._last_points_key: tuple[int, bytes] | None = None
        self._published = {'joint_trajectory': 0, 'follow_state': 0,
                           'follower/final_trajectory': 0}
        self._final_sent = False

        self.command_topic = f'{self.controller_name}/joint_trajectory'
        # a dry run has no publisher on the controller topic at all
        self.cmd_pub = None if self.dry_run else \
            self.create_publisher(JointTrajectory, self.command_topic, reliable_qos(10))
        # latched: a node (re)started mid-session learns what the arm is doing now
        self.state_pub = self.create_publisher(FollowState, 'follow_state', latched_qos(500))
        self.final_pub = self.create_publisher(JointTrajectory, 'follower/final_trajectory',
                                               latched_qos())
        self.create_subscription(String, 'robot_description', self._on_description,
                                 latched_qos())
        self.create_subscription(PoseArray, 'control_points', self._on_points, latched_qos())
        # created before joint_states: the executor serves it first when both are ready
        self.create_subscription(ContactEvent, 'contact_events', self._on_contact,
                                 reliable_qos(10))
        self.create_subscription(JointState, 'joint_states', self._on_joint_state,
                                 reliable_qos(1000))
        serve_endpoints(self)
        self.get_logger().info(f'controller topic {self.command_topic}'
                               + (' (dry run: nothing is sent)' if self.dry_run else '')
                               + '; waiting for robot_description')

    # --- inputs ------------------------------------------------------------------------
    def _on_description(self, msg: String) -> None:
        arm = arm_from_description_message(self, msg, self.arm_name)
        if arm is None:
            return
        try:
            sim = self.sim_params.for_arm(arm.spec, arm.nq)
        except ValueError as exc:
            self.get_logger().error(f'cannot use robot_description: {exc}')
            return
        self.params = FollowerParams.from_sim(sim, **self.tuned)
        names = [n for n in self.joint_names_param if n] or list(arm.joint_names)
        if len(names) != len(arm.joint_names):
            self.get_logger().error(f'joint_names has {len(names)} names, the model '
                                    f'{len(arm.joint_names)} joints')
            return
        self.reader = JointStateReader(names, need_effort=False)
        limit = None
        if self.params.speed_limit == 'points':
            # every touch point under its permissible speed: the arm's own model
            try:
                # the node's speed_limit parameter may differ from params_file's sim:
                limiter = free_space_speed_limit(arm.spec.name, arm.held_object_length > 0,
                                                 replace(sim, speed_limit='points'))
                limit = limiter.path_speed_limits if limiter is not None else None
            except Exception as exc:          # noqa: BLE001 - fall back to the hand cap
                self.get_logger().warn(f'point speed limit unavailable ({exc}): the hand '
                                       'speed cap keeps the force limit')
        self.follower = PathFollower(arm, self.dt, self.params, send=self._send,
                                     on_status=self._on_status, log=self.get_logger().info,
                                     joint_names=tuple(names), speed_limit=limit)
        self.get_logger().info(f'arm model: joints {list(arm.joint_names)} (on the arm: '
                               f'{names})')
        if self._pending is not None:
            pending, self._pending = self._pending, None
            self._on_points(pending)

    def _on_points(self, msg: PoseArray) -> None:
        if self.follower is None:
            self._pending = msg
            return
        points = pose_array_to_points(msg)
        # a restarted planner republishes its latest control points with their original
        # stamp: the same message again, not a new path
        key = (stamp_to_ns(msg.header.stamp), points.tobytes())
        if key == self._last_points_key:
            self.get_logger().info('control_points received again (same stamp and points, '
                                   'a restarted planner): nothing to do')
            return
        self._last_points_key = key
        if self.dry_run:
            self._print_dry_run(points)
            return
        try:
            self.follower.on_points(points)
        except ContactPathTeachError as exc:
            self.get_logger().error(f'control points not followed: {exc}')
            self._publish_state(FollowerStatus(IDLE, self.follower.attempt, 0.0, 0.0,
                                               self.follower.last_ns or 0))
        self._write_state()

    def _on_contact(self, msg: ContactEvent) -> None:
        if self.follower is None or self.dry_run:
            return
        onset = stamp_to_ns(msg.onset) or None
        if self.follower.on_contact(stamp_to_ns(msg.header.stamp),
                                    np.array(msg.position, float), onset):
            self._write_state()

    def _on_joint_state(self, msg: JointState) -> None:
        if self.follower is None:
            return
        try:
            theta, _, _ = self.reader.read(msg)
        except MessageError as exc:
            self.get_logger().error(f'joint_states rejected: {exc}', throttle_duration_sec=1.0)
            return
        try:
            self.follower.on_joint_state(stamp_to_ns(msg.header.stamp), theta)
        except ContactPathTeachError as exc:
            self.get_logger().error(f'next attempt not started: {exc}')
            self._write_state()

    # --- outputs -----------------------------------------------------------------------
    def _send(self, cmd: Any) -> None:
        self.cmd_pub.publish(command_to_message(cmd))
        self._published['joint_trajectory'] += 1

    def _on_status(self, status: FollowerStatus) -> None:
        self._publish_state(status)
        if status.state in (STOPPED, REACHED):   # news worth keeping
            self._write_state()
        if status.state == REACHED and self.follower.final_command is not None:
            self.final_pub.publish(command_to_message(self.follower.final_command))
            self._published['follower/final_trajectory'] += 1

    def _publish_state(self, status: FollowerStatus) -> None:
        msg = FollowState()
        msg.header.stamp = ns_to_stamp(status.stamp_ns)
        msg.header.frame_id = self.frame_id
        msg.state = status.state
        msg.state_name = STATE_NAMES[status.state]
        msg.attempt = status.attempt
        msg.progress = float(status.progress)
        msg.max_tracking_error = float(status.max_tracking_error)
        self.state_pub.publish(msg)
        self._published['follow_state'] += 1

    def _print_dry_run(self, points: np.ndarray) -> None:
        f = self.follower
        try:
            traj, cmd = f.path_command(points)
        except ContactPathTeachError as exc:
            self.get_logger().error(f'dry run: no trajectory for these control points: {exc}')
            return
        q0 = f.arm.ik_tool_down(points[0])[0]
        where = ''
        if f.last_q is not None:
            where = (f'; the arm is {np.max(np.abs(f.last_q - q0)):.4f} rad from its start '
                     f'(at most {self.params.start_tolerance} to be followed)')
        print(f'# dry run: would send on {self.command_topic}: {len(cmd.times_ns)} points, '
              f'{cmd.duration_ns * 1e-9:.2f} s, hand path {traj.length:.3f} m at '
              f'{traj.length / max(traj.duration, 1e-9):.3f} m/s mean{where}', flush=True)
        sys.stdout.write(command_to_yaml(cmd))
        sys.stdout.flush()

    def _write_state(self) -> None:
        f = self.follower
        if not self.state_file or f is None:
            return
        write_json(self.state_file, {
            'controller': self.controller_name, 'joint_names': list(f.joint_names),
            'dt': self.dt, 'parameters': vars(f.params), 'phase': f.phase,
            'attempt': f.attempt, 'attempts': [a.to_dict() for a in f.attempts],
            'commands': [{'kind': kind, 'start_ns': c.start_ns, 'points': len(c.times_ns),
                          'duration_ns': c.duration_ns} for kind, c in f.commands],
            'published': self._published})

    def on_stop(self, executor: Any = None) -> None:
        self._write_state()


def split_dry_run(argv: list[str]) -> tuple[list[str], list[Parameter]]:
    """``--dry-run`` out of the command line, as the parameter override it stands for."""
    argv = list(argv)
    if '--dry-run' not in argv:
        return argv, []
    argv.remove('--dry-run')
    return argv, [Parameter('dry_run', value=True)]


def main(args: list[str] | None = None) -> int:
    argv, overrides = split_dry_run(sys.argv[1:] if args is None else args)
    try:   # 1 kHz joint_states: the experimental EventsExecutor keeps up, the default does not
        from rclpy.experimental import EventsExecutor as executor
    except ImportError:  # an rclpy without it
        from rclpy.executors import SingleThreadedExecutor as executor
    return run_node(lambda: FollowerNode(parameter_overrides=overrides),
                    [sys.argv[0], *argv], executor)


if __name__ == '__main__':
    raise SystemExit(main())
