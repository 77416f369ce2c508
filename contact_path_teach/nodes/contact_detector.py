"""contact_detector: contacts from ``joint_states`` alone (core ContactMonitor: ContactTorque,
ContactDetector, classify_contact, as the in-process loop uses them).

Per sample: tau_c from (position, velocity, effort x ``effort_gain``) by the core's
ContactTorque (``estimator`` ``gravity``: Eq. 1, effort - tau_g(position);
``inverse_dynamics``: effort - RNEA with the acceleration from successive velocities),
threshold + debounce; on the sample that confirms a contact, its part and link are classified
and a ContactEvent carrying that sample's theta, tau_c, tau_s and stamp (and in ``onset`` the
stamp of the run's first sample over the thresholds) is published. The arm model
(kinematics, gravity, held object) comes from ``robot_description``; nothing here knows of the
simulator, so the node runs unchanged on a real arm's ``joint_states`` (joints matched by
name).

Arming: with ``require_follow_state`` the detector watches only while ``follow_state`` is
FOLLOWING, from the first sample after that state's stamp (samples that arrive before the state
message are kept and replayed), and raises at most one event per attempt, exactly as the
in-process loop starts a new ContactTorque and resets its detector for every attempt. Without
it, it re-arms once |tau_c| is back under the thresholds.

``contact_detector/heartbeat`` (sensor_msgs/TimeReference, time_ref = stamp of the newest
sample dealt with) lets a simulator that runs faster than real time wait for the detector. A
sample over the thresholds is dealt with once its run ends below them or, if it confirmed a
contact, once ``follow_state`` says the follower has stopped the arm (STOPPED): until then the
heartbeat stays at the sample before the run, so a paced simulator runs at most its
``max_lead_s`` past the first sample over the thresholds before the stop reaches it
(docs/nodes.md, latency budget). With ``hold_while_pending`` false (lockstep) only the
confirming sample waits for the stop.
"""

from __future__ import annotations

from collections import deque
import time
from typing import Any

from contact_path_teach_msgs.msg import ContactEvent, FollowState
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState, TimeReference
from std_msgs.msg import String

from contact_path_teach.core.contact import ESTIMATORS, TORQUE_SOURCES
from contact_path_teach.core.monitor import ContactMonitor
from contact_path_teach.nodes.common import (
    CONTACT_HISTORY_DEPTH,
    FRAME_ID,
    Allowed,
    JointStateReader,
    MessageError,
    arm_from_description_message,
    contact_to_event,
    declare,
    latched_qos,
    ns_to_stamp,
    reliable_qos,
    run_node,
    serve_endpoints,
    stamp_to_ns,
)
from contact_path_teach.runner import load_params
from contact_path_teach.sim.arm_sim import SimParams

__all__ = ['ContactDetectorNode', 'main']


class ContactDetectorNode(Node):
    """joint_states -> contact_events; see the module docstring."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('contact_detector', **kwargs)
        params_file = declare(self, 'params_file', '',
                              'teaching.yaml whose sim: values are the defaults of the '
                              'parameters below; empty = the package config/teaching.yaml '
                              "(the in-process detector's values)")
        sim = load_params(params_file or None)[1]
        self.arm_name = declare(self, 'arm', '',
                                'arm file (config/arms/<arm>.yaml, or a path) with what '
                                'robot_description does not say; empty = the one named after '
                                "robot_description's robot [-]")
        self.thresholds_param = declare(
            self, 'thresholds', [float(v) for v in (sim.thresholds or ())] or [0.0],
            '|tau_c| per joint above which a sample counts as touching [N m]; [0.0] = the '
            "arm file's (measured on that arm)", allowed=Allowed(low=0.0))
        torque_source = declare(self, 'torque_source', str(sim.torque_source),
                                f'what joint_states effort holds, one of {list(TORQUE_SOURCES)}:'
                                ' a joint torque sensor (link side) or the motor torque '
                                '(inverse dynamics then adds the rotor inertia) [-]',
                                allowed=Allowed(choices=TORQUE_SOURCES))
        debounce = declare(self, 'debounce', int(sim.debounce),
                           'consecutive samples over a threshold that confirm a contact '
                           '[samples]', allowed=Allowed(low=1, high=1000))
        window = declare(self, 'debounce_window', int(sim.debounce_window),
                         'or debounce samples over a threshold within this many, consecutive '
                         'or not (a grazing touch chatters); = debounce: consecutive only '
                         '[samples]', allowed=Allowed(low=1, high=100000))
        fast_factor = declare(self, 'fast_factor', float(sim.fast_factor),
                              'one sample over this many times a threshold confirms at once; '
                              '0 = off [-]', allowed=Allowed(low=0.0, high=1000.0))
        self.filter_samples = declare(self, 'filter_samples', float(sim.filter_samples),
                                      'or |tau_c| low-passed over this many samples (first '
                                      'order) over filter_factor x a threshold for debounce '
                                      'samples; 0 = off [samples]',
                                      allowed=Allowed(low=0.0, high=10000.0))
        self.filter_factor = declare(self, 'filter_factor', float(sim.filter_factor),
                                     'see filter_samples [-]', allowed=Allowed(low=0.0, high=1.0))
        estimator = declare(self, 'estimator', str(sim.estimator),
                            f'tau_c estimate, one of {list(ESTIMATORS)}: gravity = Eq. 1, '
                            'inverse_dynamics also removes M(q) ddq + C(q, dq) dq [-]',
                            allowed=Allowed(choices=ESTIMATORS))
        self.hb_every = declare(self, 'heartbeat_every', 5,
                                'report the newest sample dealt with on '
                                'contact_detector/heartbeat every n samples [samples]',
                                allowed=Allowed(low=1, high=1000))
        self.hold_pending = declare(self, 'hold_while_pending', True,
                                    'a sample over the thresholds is dealt with only once its '
                                    'run ends or its contact is stopped: the heartbeat stays '
                                    'before it meanwhile [bool] (needs the simulator max_lead_s '
                                    '>= debounce samples; false for lockstep)')
        self.use_follow = declare(self, 'require_follow_state', True,
                                  'detect only while follow_state is FOLLOWING, one event per '
                                  'attempt [bool]; false: always, re-arming when |tau_c| is '
                                  'under the thresholds again')
        gain = declare(self, 'effort_gain', [1.0],
                       'joint torque per unit of joint_states.effort, one per joint or one for '
                       'all [N m per unit]: 1 where effort is a torque (simulator, Franka tau_J); '
                       'a current-to-torque constant where it is a motor current (UR: A)',
                       allowed=Allowed(low=0.0, low_open=True))
        self.frame_id = declare(self, 'frame_id', FRAME_ID, 'frame of contact estimates [-]')
        self.debounce = int(debounce)
        self.window = max(int(window), self.debounce)
        self.fast_factor = float(fast_factor)
        self.torque_source = torque_source
        self.effort_gain = np.asarray(gain, float)
        self.estimator = estimator
        self.monitor: ContactMonitor | None = None
        self.arm = None
        self.reader: JointStateReader | None = None
        self.rejected = 0                          # malformed joint_states messages
        self._last_rejection = ('', 0.0)
        self._following = False
        self._attempt = 0
        self._contacts = 0
        self._samples = 0
        self._processed_ns = 0                     # newest sample dealt with
        self._newest_ns = 0                        # newest sample received
        self._gate_ns: int | None = None           # contact sample the arm is not stopped for
        self._held = False                         # the heartbeat is being held back
        self._buffer: deque = deque(maxlen=5000)   # samples while disarmed, for the next arming
        self._warned: set[str] = set()

        # latched, the whole history: a planner restarted mid-session gets every contact again
        # and keeps those newer than its persisted history (none is lost while it is down)
        self.event_pub = self.create_publisher(ContactEvent, 'contact_events',
                                               latched_qos(CONTACT_HISTORY_DEPTH))
        self.hb_pub = self.create_publisher(TimeReference, 'contact_detector/heartbeat',
                                            reliable_qos(1000))
        self.create_subscription(String, 'robot_description', self._on_description,
                                 latched_qos())
        self.create_subscription(FollowState, 'follow_state', self._on_follow_state,
                                 reliable_qos(500))
        self.create_subscription(JointState, 'joint_states', self._on_joint_state,
                                 reliable_qos(1000))
        serve_endpoints(self)
        self.get_logger().info(f'debounce {debounce} samples in {self.window}, fast factor '
                               f'{fast_factor}, estimator {estimator}, torque source '
                               f'{torque_source}; waiting for robot_description')

    def _warn_once(self, key: str, text: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            self.get_logger().warn(text)

    # --- inputs --------------------------------------------------------------------------
    def _on_description(self, msg: String) -> None:
        arm = arm_from_description_message(self, msg, self.arm_name)
        if arm is None:
            return
        thresholds = np.asarray(self.thresholds_param, float)
        if np.all(thresholds == 0):
            try:
                thresholds = np.asarray(SimParams().for_arm(arm.spec, arm.nq).thresholds)
            except ValueError as exc:
                self.get_logger().error(f'cannot use robot_description: {exc}')
                return
        if thresholds.shape != (arm.nq,) or np.any(thresholds <= 0):
            self.get_logger().error(f'cannot use robot_description: parameter thresholds has '
                                    f'{thresholds.size} value(s) for the {arm.nq} joints of '
                                    f'{arm.spec.name}, all > 0 needed')
            return
        if self.effort_gain.size not in (1, len(arm.joint_names)):
            self.get_logger().error(f'effort_gain has {self.effort_gain.size} values; the arm '
                                    f'has {len(arm.joint_names)} joints: one, or one per joint')
            return
        self.arm = arm
        self.monitor = ContactMonitor(arm, thresholds, self.debounce, self.estimator,
                                      one_per_attempt=self.use_follow,
                                      torque_source=self.torque_source, window=self.window,
                                      fast_factor=self.fast_factor,
                                      filter_samples=self.filter_samples,
                                      filter_factor=self.filter_factor)
        self.reader = JointStateReader(arm.joint_names)
        self.get_logger().info(f'arm model {arm.spec.name}: joints {arm.joint_names}, holds '
                               f'object: {self.monitor.holds_object}; thresholds '
                               f'{thresholds.tolist()} N m')

    def _on_follow_state(self, msg: FollowState) -> None:
        if not self.use_follow:
            return
        if msg.state != FollowState.FOLLOWING:
            self._following = False
            if self.monitor is not None:
                self.monitor.disarm()
            if self._gate_ns is not None and stamp_to_ns(msg.header.stamp) >= self._gate_ns:
                # the arm is stopped: the samples since the contact need nothing more
                self._gate_ns = None
                self._deal(force=True)
            return
        if self._following and msg.attempt == self._attempt:
            return                               # progress of the attempt already armed
        self._following = True
        self._attempt = msg.attempt
        self._gate_ns = None
        if msg.attempt <= 1:
            self._contacts = 0                   # a new session
        if self.monitor is None:
            return
        armed_from = stamp_to_ns(msg.header.stamp)
        self.monitor.arm_attempt(armed_from)
        replay = [s for s in self._buffer if s[0] > armed_from]
        self._buffer.clear()
        for sample in replay:
            if self.monitor.armed:
                self._process(*sample)
        self._deal()

    def _on_joint_state(self, msg: JointState) -> None:
        stamp = stamp_to_ns(msg.header.stamp)
        sample = self._unpack(msg, stamp)
        if sample is None:
            return                               # nothing changes, not even the heartbeat
        self._samples += 1
        self._newest_ns = max(self._newest_ns, stamp)
        if self.monitor.armed:
            self._process(*sample)
        elif self.use_follow:
            self._buffer.append(sample)
        self._deal()

    def _deal(self, force: bool = False) -> None:
        """Every sample received is dealt with unless a contact is not stopped yet (``_gate``)
        or a run over the thresholds is pending (``hold_while_pending``); the heartbeat says
        so every ``heartbeat_every`` samples, and at once when a hold ends."""
        held = self._gate_ns is not None or \
            (self.hold_pending and self.monitor is not None and self.monitor.pending)
        if held:
            self._held = True
            return
        self._processed_ns = max(self._processed_ns, self._newest_ns)
        if force or self._held or self._samples % self.hb_every == 0:
            self._held = False
            hb = TimeReference()
            hb.header.stamp = ns_to_stamp(self._processed_ns)
            hb.time_ref = hb.header.stamp
            hb.source = 'joint_states'
            self.hb_pub.publish(hb)

    def _unpack(self, msg: JointState, stamp: int
                ) -> tuple[int, np.ndarray, np.ndarray, np.ndarray] | None:
        """(stamp, theta, dtheta, tau_s) in the model's joint order, or None if unusable.

        A malformed message (nodes.common.JointStateReader) is rejected whole and logged
        with the reason (at most once a second per reason, at 1 kHz); it changes nothing.
        """
        if self.monitor is None:
            self._warn_once('arm', 'joint_states before robot_description: not checked')
            return None
        try:
            theta, dtheta, tau_s = self.reader.read(msg)
        except MessageError as exc:
            self.rejected += 1
            self._log_rejection(str(exc))
            return None
        if dtheta is None:
            if self.estimator == 'inverse_dynamics':
                self._warn_once('velocity', 'joint_states without velocity: inverse dynamics '
                                'with zero velocity (= gravity only)')
            dtheta = np.zeros(len(theta))
        return stamp, theta, dtheta, tau_s * self.effort_gain

    def _log_rejection(self, reason: str) -> None:
        now = time.monotonic()
        if reason != self._last_rejection[0] or now - self._last_rejection[1] > 1.0:
            self._last_rejection = (reason, now)
            self.get_logger().error(f'joint_states rejected: {reason} ({self.rejected} '
                                    'rejected so far)')

    # --- detection -----------------------------------------------------------------------
    def _process(self, stamp: int, theta: np.ndarray, dtheta: np.ndarray,
                 tau_s: np.ndarray) -> bool:
        """Feeds one sample; True if it confirmed a contact (its event is published)."""
        monitor = self.monitor
        contact = monitor.update(stamp, theta, dtheta, tau_s)
        if contact is None:
            return False
        self._contacts += 1
        if self.use_follow:
            self._gate_ns = stamp                # dealt with once the follower stopped the arm
        event = contact_to_event(contact, ContactEvent, self._contacts, self.arm.joint_names,
                                 stamp, self.frame_id)
        event.onset = ns_to_stamp(monitor.onset_ns if monitor.onset_ns is not None else stamp)
        self.event_pub.publish(event)
        onset = (stamp - monitor.onset_ns) * 1e-6 if monitor.onset_ns is not None else 0.0
        self.get_logger().info(
            f'contact {self._contacts} at {stamp * 1e-9:.3f} s ({onset:.0f} ms after the first '
            f'sample over the thresholds): {contact.part} ({contact.link_name}, link '
            f'{contact.link_index}), |tau_c| {np.round(np.abs(contact.tau), 2).tolist()} N m')
        return True


def main(args: list[str] | None = None) -> int:
    try:
        from rclpy.experimental import EventsExecutor as executor
    except ImportError:  # an rclpy without it
        from rclpy.executors import SingleThreadedExecutor as executor
    return run_node(ContactDetectorNode, args, executor)


if __name__ == '__main__':
    raise SystemExit(main())
