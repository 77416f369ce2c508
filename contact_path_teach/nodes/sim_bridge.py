"""sim_bridge: the MuJoCo arm behind the interfaces a ros2_control arm offers.

What a real arm's driver with a ``joint_state_broadcaster`` and a
``joint_trajectory_controller`` offers, and nothing of our method: ``joint_states``
(position rad, velocity rad/s, effort = measured joint torque N m; one sample per 1 ms step)
and the controller's topic ``<controller>/joint_trajectory`` (trajectory_msgs/JointTrajectory:
joints matched by name, points interpolated in time, rejected as the Jazzy controller rejects;
core.controller says how). It knows nothing of control points or contacts: the follower node
drives it, as it drives a real arm. ``robot_description`` is the arm's URDF, as a driver's
robot_state_publisher offers it. Only a simulator has the extras: ``/clock``, ``sim/scene``
(the compiled MJCF scene with the obstacles, latched) and ``sim/ground_truth`` (MuJoCo's
contact list at every step with an arm-scene contact, JSON), for reports and pictures only,
and the touch log (sim/touches.py) in sim_state.json: the session report gives each
touch its phase and detection from the follower's and the planner's records.

Time: the simulation steps only while the controller has trajectory points ahead and then
waits, time standing still, for the next trajectory (``pause_when_idle``), republishing its
newest sample every ``idle_publish_s`` of wall time so a follower started later sees where the
arm is. Flow control (``max_lead_s``): the contact_detector reports on
``contact_detector/heartbeat`` the newest sample it has dealt with (a contact only once the arm
is stopped); the simulator never runs more than ``max_lead_s`` of sim time ahead of it, so no
sample is lost when it runs faster than real time, and a stop reaches it within
``max_lead_s`` of the confirming sample (docs/nodes.md, latency budget).

Threads: the simulator runs in a worker thread; the executor spins in the main thread and
queues the trajectories that arrive, which the worker hands to the controller between steps.
"""

from __future__ import annotations

from dataclasses import asdict
import json
from pathlib import Path
import queue
import tempfile
import threading
import time
import traceback
from typing import Any

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, TimeReference
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from contact_path_teach.core.errors import ContactPathTeachError
from contact_path_teach.nodes.common import (
    FRAME_ID,
    Allowed,
    MessageError,
    declare,
    float_array,
    latched_qos,
    message_to_command,
    ns_to_stamp,
    reliable_qos,
    run_node,
    serve_endpoints,
    stamp_to_ns,
    to_plain,
    write_json,
)
from contact_path_teach.runner import load_params
from contact_path_teach.scenarios import load_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator
from contact_path_teach.sim.controlled_arm import ControlledArm

__all__ = ['DEFAULT_CONTROLLER', 'SimBridge', 'main']

# ros2_controllers' generic name; the UR driver's is scaled_joint_trajectory_controller,
# franka_ros2's fr3_arm_controller (docs/real_arm.md)
DEFAULT_CONTROLLER = 'joint_trajectory_controller'
RTF_ALLOWED = Allowed(low=0.0, high=100.0)


class _Shutdown(Exception):
    pass


class SimBridge(Node):
    """Runs the scenario's scene; see the module docstring for topics and behaviour."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('sim_bridge', **kwargs)
        self.exit_code = 0
        scenario_path = declare(self, 'scenario', '',
                                'path of the scenario YAML (scene, obstacles, held object)')
        params_file = declare(self, 'params_file', '',
                              'teaching.yaml with the sim: section (joint PD gains, sensors); '
                              'empty = the package config/teaching.yaml')
        self.controller_name = declare(self, 'controller', DEFAULT_CONTROLLER,
                                       'name of the joint_trajectory_controller: its topic is '
                                       '<controller>/joint_trajectory [-]')
        joint_names = declare(self, 'joint_names', [''],
                              'joint names on joint_states and the controller, one per model '
                              "joint in any order; [''] = the model's [-]")
        initial = declare(self, 'initial_positions', [0.0],
                          'joint angles the arm starts at, in joint_names order [rad]; [0.0] '
                          "= the tool-down IK of the scenario's first waypoint")
        self.settle_s = declare(self, 'settle_s', 0.2,
                                'hold at the initial position before anything is published [s]',
                                allowed=Allowed(low=0.0, high=10.0))
        self.rtf = declare(self, 'real_time_factor', 1.0,
                           'sim seconds per wall second [1]; 0 = as fast as possible',
                           read_only=False, allowed=RTF_ALLOWED)
        self.js_every = declare(self, 'joint_state_every', 1,
                                'publish joint_states every n simulation steps (1 ms each) '
                                '[steps]; keep 1 for the contact detector',
                                allowed=Allowed(low=1, high=1000))
        self.clock_every = declare(self, 'clock_every', 10,
                                   'publish /clock every n simulation steps [steps]',
                                   allowed=Allowed(low=1, high=1000))
        self.pause_when_idle = declare(self, 'pause_when_idle', True,
                                       'stop the simulated time while the controller only holds '
                                       '(no trajectory point ahead) [bool]; false: step on, as '
                                       'a real arm does')
        self.idle_publish_s = declare(self, 'idle_publish_s', 0.5,
                                      'while paused, republish the newest joint_states sample '
                                      'every this much wall time [s]',
                                      allowed=Allowed(low=0.01, high=60.0))
        allow_end = declare(self, 'allow_nonzero_velocity_at_trajectory_end', False,
                            "the controller accepts a last point that moves (Jazzy's JTC: "
                            'false) [bool]')
        empty_holds = declare(self, 'empty_trajectory_holds', False,
                              'an empty trajectory holds the measured position (ROS 1 and '
                              'ros2_controllers before #902); false: it is discarded, as '
                              "Jazzy's JTC does [bool]")
        self.flow_control = declare(self, 'flow_control', True,
                                    'wait for the contact_detector (when one publishes '
                                    'contact_detector/heartbeat) so no sample is lost [bool]')
        self.lead_ns = int(round(declare(
            self, 'max_lead_s', 0.01,
            'flow control: largest sim time the simulator runs ahead of the newest sample the '
            'contact_detector reported dealt with [s]: the stop comes at most this long after '
            'the first sample over the thresholds; at least the debounce and heartbeat_every '
            'samples; 0 = lockstep (heartbeat_every 1, hold_while_pending false)',
            allowed=Allowed(low=0.0, high=10.0)) * 1e9))
        self.lead_timeout = declare(self, 'lead_timeout_s', 5.0,
                                    'wall time to wait for the contact_detector before '
                                    'running on without flow control [s]',
                                    allowed=Allowed(low=0.0, low_open=True, high=3600.0))
        self.frame_id = declare(self, 'frame_id', FRAME_ID, 'frame of the scene (world) [-]')
        session_dir = declare(self, 'session_dir', '',
                              'folder for sim_state.json (controller log, ground truth) and '
                              'scene.xml; empty = none')
        if not scenario_path:
            raise ContactPathTeachError('parameter scenario is required (a scenario YAML)')
        self.scenario = load_scenario(scenario_path)
        _, self.sim_params = load_params(params_file or None)
        self.session_dir = session_dir or None
        self._tmp = None if session_dir else tempfile.TemporaryDirectory(prefix='sim_bridge_')
        scene = Path(session_dir or self._tmp.name) / 'scene.xml'
        self.sim = ArmSimulator(self.scenario, self.sim_params, scene_path=scene)
        names = [n for n in joint_names if n] or list(self.sim.arm.joint_names)
        try:
            self.arm = ControlledArm(self.sim, names, allow_end, empty_holds)
        except ValueError as exc:
            raise ContactPathTeachError(f'parameter joint_names: {exc}') from None
        self.joint_names = list(self.arm.joint_names)
        if initial == [0.0]:
            self.q0 = self.sim.arm.ik_tool_down(self.scenario.waypoints[0])[0]
        elif len(initial) != len(names):
            raise ContactPathTeachError(f'parameter initial_positions: {len(initial)} values '
                                        f'for {len(names)} joints')
        else:
            model = list(self.sim.arm.joint_names)
            self.q0 = np.array([initial[names.index(n)] for n in model], float)
        self._model_index = np.array([list(self.sim.arm.joint_names).index(n)
                                      for n in self.joint_names])
        self.add_on_set_parameters_callback(self._on_params)

        # deep histories: a reliable reader that falls behind (the recorder on a busy machine)
        # gets resent what it missed instead of losing it (10 s of samples at 1 kHz)
        self.js_pub = self.create_publisher(JointState, 'joint_states', reliable_qos(10000))
        self.clock_pub = self.create_publisher(Clock, '/clock', reliable_qos(2000))
        self.desc_pub = self.create_publisher(String, 'robot_description', latched_qos())
        self.truth_pub = self.create_publisher(String, 'sim/ground_truth', reliable_qos(2000))
        # the compiled scene (arm + obstacles, MJCF): for pictures and replays only
        self.scene_pub = self.create_publisher(String, 'sim/scene', latched_qos())
        self.command_topic = f'{self.controller_name}/joint_trajectory'
        # as the JTC subscribes (SystemDefaultsQoS: reliable, volatile, depth 10)
        self.create_subscription(JointTrajectory, self.command_topic, self._on_trajectory,
                                 reliable_qos(10))
        self.ack_sub = self.create_subscription(TimeReference, 'contact_detector/heartbeat',
                                                self._on_ack, reliable_qos(100))

        self._commands: queue.SimpleQueue = queue.SimpleQueue()
        self._wake = threading.Event()
        self._ack_cond = threading.Condition()
        self._acked_ns = 0
        self._flow = False
        self._flow_waits = 0
        self._flow_timeouts = 0
        self._shutdown = threading.Event()
        self._last_ns = 0
        self._anchor = (time.perf_counter(), 0)
        self._js_msg = JointState()
        self._js_msg.name = self.joint_names
        self._published = {'joint_states': 0, '/clock': 0, 'sim/ground_truth': 0,
                           'robot_description': 0, 'sim/scene': 0, 'joint_states (paused)': 0}
        self._rejections: list[str] = []

        serve_endpoints(self)
        self.arm.reset(self.q0, self.settle_s)
        self._last_ns = self.arm.time_ns
        self.desc_pub.publish(String(data=self.sim.robot_description))
        self._published['robot_description'] += 1
        self.scene_pub.publish(String(data=self.sim.scene_path.read_text()))
        self._published['sim/scene'] += 1
        self._worker = threading.Thread(target=self._run, name='sim', daemon=True)
        self._worker.start()
        self.get_logger().info(
            f'scenario {self.scenario.name}: {len(self.scenario.obstacles)} obstacle(s), '
            f'holds object: {self.scenario.holds_object}; scene {self.sim.scene_path}; '
            f'joints {self.joint_names}; controller topic {self.command_topic}; '
            f'real_time_factor {self.rtf}')

    # --- callbacks (executor thread) -----------------------------------------------------
    def _on_params(self, params: list) -> SetParametersResult:
        for p in params:
            if p.name == 'real_time_factor':
                problem = RTF_ALLOWED.violation(p.value)
                if problem is not None:
                    return SetParametersResult(successful=False,
                                               reason=f'{problem}; allowed: {RTF_ALLOWED.text()}')
                self.rtf = float(p.value)
                self._anchor = (time.perf_counter(), self._last_ns)
        return SetParametersResult(successful=True)

    def _on_trajectory(self, msg: JointTrajectory) -> None:
        wall = time.monotonic_ns()
        try:
            cmd = message_to_command(msg)
        except MessageError as exc:
            self.get_logger().error(f'{self.command_topic}: trajectory rejected: {exc}')
            self._rejections.append(str(exc))
            return
        self._commands.put((cmd, wall))
        self._wake.set()

    def _on_ack(self, msg: TimeReference) -> None:
        with self._ack_cond:
            self._acked_ns = max(self._acked_ns, stamp_to_ns(msg.time_ref))
            self._ack_cond.notify_all()

    # --- the worker ----------------------------------------------------------------------
    def _run(self) -> None:
        try:
            self._loop()
        except _Shutdown:
            pass
        except Exception as exc:  # noqa: BLE001 - whatever ends the simulation ends the node
            if not self._shutdown.is_set() and self.context.ok():
                self.get_logger().fatal(f'simulation stopped: {type(exc).__name__}: {exc}\n'
                                        f'{traceback.format_exc()}')
                self.exit_code = 1
                self.context.try_shutdown()

    def _loop(self) -> None:
        arm = self.arm
        while not self._shutdown.is_set():
            self._take_commands()
            if arm.active or not self.pause_when_idle:
                self._resume()
                arm.run(self._sample, hold=not self.pause_when_idle)
                self._write_state()
                continue
            # paused: time stands still; say where the arm is now and then (a subscriber that
            # joins meanwhile gets it; one that joins later than a republish misses that one)
            if self._wake.wait(self.idle_publish_s):
                self._wake.clear()
            elif self.js_pub.get_subscription_count():
                self._publish_joint_state(*arm.last_sample, paused=True)
        raise _Shutdown

    def _take_commands(self) -> None:
        """Hands the trajectories that arrived to the controller (between two steps)."""
        while True:
            try:
                cmd, wall = self._commands.get_nowait()
            except queue.Empty:
                return
            if not self.arm.command(cmd, wall):
                reason = self.arm.commands[-1].reason
                self._rejections.append(reason)
                self.get_logger().error(f'{self.command_topic}: trajectory rejected: {reason}')

    def _resume(self) -> None:
        """Going from holding to moving: flow control with a contact_detector, pacing anew."""
        self._flow = self._detector_present()
        if self._flow:
            with self._ack_cond:
                self._acked_ns = max(self._acked_ns, self._last_ns)
        self._anchor = (time.perf_counter(), self._last_ns)

    def _detector_present(self) -> bool:
        """Flow control only with a contact_detector up and receiving our joint_states."""
        if not self.flow_control or self.ack_sub.get_publisher_count() == 0:
            return False
        deadline = time.monotonic() + self.lead_timeout
        while self.js_pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.01)
        return True

    def _publish_joint_state(self, stamp_ns: int, q: np.ndarray, qd: np.ndarray,
                             tau_s: np.ndarray, paused: bool = False) -> None:
        msg = self._js_msg             # reused: publish() serialises at once
        msg.header.stamp = ns_to_stamp(stamp_ns)
        order = self._model_index
        msg.position = float_array(q[order])
        msg.velocity = float_array(qd[order])
        msg.effort = float_array(tau_s[order])
        self.js_pub.publish(msg)
        self._published['joint_states (paused)' if paused else 'joint_states'] += 1

    def _sample(self, stamp_ns: int, q: np.ndarray, qd: np.ndarray, tau_s: np.ndarray) -> None:
        """After each step: publishes, paces, flow-controls, takes new trajectories."""
        if self._shutdown.is_set():
            raise _Shutdown
        self._last_ns = stamp_ns
        steps = self.arm.steps
        if steps % self.js_every == 0:
            self._publish_joint_state(stamp_ns, q, qd, tau_s)
        if steps % self.clock_every == 0:
            self.clock_pub.publish(Clock(clock=ns_to_stamp(stamp_ns)))
            self._published['/clock'] += 1
        truth = self.arm.truth
        if truth and truth[-1][0] == stamp_ns:
            self.truth_pub.publish(String(data=json.dumps(to_plain(
                {'stamp_ns': stamp_ns, 'contacts': [vars(c) for c in truth[-1][1]]}))))
            self._published['sim/ground_truth'] += 1
        if self.rtf > 0:
            wall0, ns0 = self._anchor
            ahead = (stamp_ns - ns0) * 1e-9 / self.rtf - (time.perf_counter() - wall0)
            if ahead > 0.002:
                time.sleep(ahead)
        if self._flow and stamp_ns - self._acked_ns > self.lead_ns:
            self._wait_for_detector(stamp_ns)
        self._take_commands()

    def _wait_for_detector(self, stamp_ns: int) -> None:
        deadline = time.monotonic() + self.lead_timeout
        with self._ack_cond:
            while stamp_ns - self._acked_ns > self.lead_ns:
                if self._shutdown.is_set():
                    raise _Shutdown
                if time.monotonic() > deadline:
                    self.get_logger().warn(
                        f'contact_detector {self.lead_timeout:.1f} s behind '
                        f'(dealt with {self._acked_ns * 1e-9:.3f} s, sim at '
                        f'{stamp_ns * 1e-9:.3f} s): running on without flow control')
                    self._flow = False
                    self._flow_timeouts += 1
                    return
                self._ack_cond.wait(0.05)
        self._flow_waits += 1

    def _write_state(self) -> None:
        if not self.session_dir:
            return
        arm = self.arm
        write_json(f'{self.session_dir}/sim_state.json', {
            'scenario': self.scenario.name, 'scenario_file': self.scenario.source,
            'scene_file': str(self.sim.scene_path), 'dt': self.sim.dt,
            'joint_names': self.joint_names, 'model_joint_names': list(self.sim.arm.joint_names),
            'hand_site': self.sim.arm.hand_site, 'controller': self.controller_name,
            'sim_parameters': asdict(self.sim_params), 'q_start': self.q0,
            'total_sim_time_s': arm.time_ns * 1e-9, 'steps': arm.steps,
            'commands': [asdict(c) for c in arm.commands], 'rejections': self._rejections,
            'truth': [(ns, [vars(c) for c in touches]) for ns, touches in arm.truth],
            'flow_waits': self._flow_waits, 'flow_control_timeouts': self._flow_timeouts,
            'touch_log': self.sim.touches.state(),
            'published': self._published})

    def on_stop(self, executor: Any = None) -> None:
        """Stops the simulation thread and writes the final state (idempotent)."""
        self._shutdown.set()
        self._wake.set()
        with self._ack_cond:
            self._ack_cond.notify_all()
        if self._worker.is_alive():
            self._worker.join(timeout=5.0)
        self._write_state()                    # final counts, after the last publish

    def destroy_node(self) -> None:
        self.on_stop()
        if self._tmp is not None:
            self._tmp.cleanup()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    return run_node(SimBridge, args)


if __name__ == '__main__':
    raise SystemExit(main())
