"""A teaching session over ROS 2: every node its own OS process on an isolated domain.

``run_ros_session`` starts the recorder, sim_bridge, contact_detector, planner, follower and
teach as separate processes (``python -m contact_path_teach.nodes.<node> --ros-args ...``,
the nodes and parameters of contact_path_teach.launch_table, which launch/teaching.launch.py
reads too) on a free ROS domain with discovery kept on this machine, publishes the
scenario's waypoints on ``teach_pendant/waypoints`` as a teach pendant would, waits for
``session_status`` SUCCEEDED or FAILED, stops every process (SIGINT, then SIGTERM, then
SIGKILL; also on Ctrl-C, SIGTERM or an error) and writes into ``out_dir``:

- ``report.json``: the keys of ``contact-path-teach run``'s report (report.build_report), from
  the planner's, the follower's and the sim_bridge's state files, plus ``ros`` (domain,
  processes, timing, the graph, the stop latencies);
- ``bag/``: the rosbag2 bag of all session topics;
- ``logs/<node>.log``: each process's output; ``params/<node>.yaml``: its parameters;
- ``state/``: planner_state.json, follower_state.json, sim_state.json, scene.xml.

Faults, as ``launch`` handles them: a node in ``respawn`` (the planner, the one node that
persists everything it knows) that dies is started again (``max_respawns`` times at most) and
resumes from ``state/planner_state.json``; its death and return are in the report
(``ros.respawns``) and the log. Any other node that dies ends the session as a failure naming
it, with its exit code and last log lines. A session that stops progressing ends as a failure
naming what it waited for: the planner's answer to the taught path or to a contact
(``planner_timeout_s``), or ``joint_states`` while the arm should be moving
(``joint_states_timeout_s``), besides the overall ``timeout_s``.
"""

from __future__ import annotations

import os
from pathlib import Path
import random
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from typing import Any, Callable, Sequence

import numpy as np
import yaml

from contact_path_teach import share_path
from contact_path_teach.arms import load_arm
from contact_path_teach.core.contact import Contact
from contact_path_teach.core.errors import ContactPathTeachError
from contact_path_teach.core.optimizers import DEFAULT_OPTIMIZER
from contact_path_teach.launch_table import NODE_NAMES, teaching_nodes
from contact_path_teach.report import apply_ground_truth, build_report, write_report
from contact_path_teach.runner import load_params
from contact_path_teach.scenarios import Scenario, load_scenario

__all__ = ['NODES', 'SessionError', 'free_domain_id', 'ros_env', 'run_ros_session',
           'stop_process', 'unmatched_link']

NODES = NODE_NAMES
DEFAULT_TIMEOUT_S = 600.0
RESPAWN = ('planner',)                  # nodes that resume from their state file
DEFAULT_PLANNER_TIMEOUT_S = 60.0        # for an answer to the taught path or a contact
DEFAULT_JOINT_STATES_TIMEOUT_S = 20.0   # > the sim_bridge's lead_timeout_s (5 s)
# a shared machine can give each user a part of the domain ids, e.g. 140-169
DOMAIN_IDS_ENV = 'CONTACT_PATH_TEACH_DOMAIN_IDS'


class SessionError(ContactPathTeachError):
    """The ROS session could not be started (no free domain, out_dir in use, ...)."""


# --- processes ---------------------------------------------------------------------------------
def _domain_free(domain: int) -> bool:
    """No DDS participant on this machine uses ``domain`` (its first unicast port is free)."""
    for port in (7400 + 250 * domain, 7410 + 250 * domain):
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            try:
                sock.bind(('', port))
            except OSError:
                return False
    return True


def _domain_range() -> tuple[int, int]:
    text = os.environ.get(DOMAIN_IDS_ENV, '').strip()
    if not text:
        return 100, 200
    try:
        low, high = (int(v) for v in text.split('-'))
    except ValueError:
        raise SessionError(f'{DOMAIN_IDS_ENV}={text!r}: expected LOW-HIGH, e.g. 140-169') \
            from None
    if not 0 <= low <= high <= 232:
        raise SessionError(f'{DOMAIN_IDS_ENV}={text!r}: ids must be in 0..232, low <= high')
    return low, high


def free_domain_id(low: int | None = None, high: int | None = None) -> int:
    """A random ROS_DOMAIN_ID in [low, high] that no local participant uses.

    Default range: ``$CONTACT_PATH_TEACH_DOMAIN_IDS`` (``LOW-HIGH``), else 100-200.
    """
    if low is None or high is None:
        low, high = _domain_range()
    ids = list(range(low, high + 1))
    random.shuffle(ids)
    for domain in ids:
        if _domain_free(domain):
            return domain
    raise SessionError(f'no free ROS domain id in {low}..{high}')


def ros_env(domain: int, base: dict[str, str] | None = None) -> dict[str, str]:
    """Environment of a session process: the domain, discovery on this machine only."""
    env = dict(os.environ if base is None else base)
    env.pop('ROS_STATIC_PEERS', None)
    env.pop('ROS_LOCALHOST_ONLY', None)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1', RCUTILS_COLORIZED_OUTPUT='0')
    return env


def stop_process(proc: subprocess.Popen, grace_s: float = 5.0) -> int:
    """SIGINT, then SIGTERM, then SIGKILL, each after ``grace_s`` [s]; returns the exit code."""
    for sig, wait in ((signal.SIGINT, grace_s), (signal.SIGTERM, 3.0), (signal.SIGKILL, 5.0)):
        if proc.poll() is not None:
            break
        try:
            proc.send_signal(sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(timeout=wait)
        except subprocess.TimeoutExpired:
            continue
    return proc.wait()


def _tail(path: Path, lines: int = 15) -> str:
    try:
        text = path.read_text(errors='replace').splitlines()
    except OSError:
        return ''
    return '\n'.join(text[-lines:])


def _file_params(name: str, path: Path) -> dict[str, Any]:
    """The parameters a ``--params-file`` gives node ``name`` (``/**`` and ``<name>``)."""
    params: dict[str, Any] = {}
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise SessionError(f'{path}: cannot read the parameter file: {exc}') from None
    for key in ('/**', name):
        params.update((data.get(key) or {}).get('ros__parameters') or {})
    return params


def _node_params(name: str, overrides: dict[str, Any],
                 files: Sequence[str] = ()) -> dict[str, Any]:
    """config/<name>.yaml's parameters of node ``name``, ``overrides`` on top, then those of
    ``files`` (in the order launch_ros applies them)."""
    params: dict[str, Any] = {}
    path = share_path('config', f'{name}.yaml')
    if path.is_file():
        params.update(_file_params(name, path))
    params.update(overrides)
    for extra in files:
        params.update(_file_params(name, Path(extra)))
    return {name: {'ros__parameters': params}}


class _Process:
    def __init__(self, name: str, out_dir: Path, params: dict[str, Any],
                 env: dict[str, str], files: Sequence[str] = ()) -> None:
        self.name = name
        self.log = out_dir / 'logs' / f'{name}.log'
        self.params_file = out_dir / 'params' / f'{name}.yaml'
        self.params_file.write_text(yaml.safe_dump(_node_params(name, params, files),
                                                   sort_keys=False))
        self.cmd = [sys.executable, '-m', f'contact_path_teach.nodes.{name}', '--ros-args',
                    '-r', f'__node:={name}', '--params-file', str(self.params_file)]
        self.env = env
        self.respawns = 0
        self._log = open(self.log, 'wb')
        self.proc = self._spawn()
        self.code: int | None = None

    def _spawn(self) -> subprocess.Popen:
        # own session: a Ctrl-C in the terminal reaches only the orchestrator, which then
        # stops the nodes in order (the recorder last, so it drains)
        return subprocess.Popen(self.cmd, stdout=self._log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, env=self.env,
                                start_new_session=True)

    def respawn(self) -> None:
        """Starts the node again (same command and parameters), its log appended."""
        self.respawns += 1
        self._log.write(f'\n--- {self.name} exited with code {self.proc.returncode}; '
                        f'respawn {self.respawns} ---\n'.encode())
        self._log.flush()
        self.proc = self._spawn()

    def stop(self, grace_s: float = 5.0) -> int:
        if self.code is None:
            self.code = stop_process(self.proc, grace_s)
            self._log.close()
        return self.code

    def signal(self, sig: int) -> None:
        if self.proc.poll() is None:
            try:
                self.proc.send_signal(sig)
            except ProcessLookupError:
                pass

    def died(self) -> str | None:
        code = self.proc.poll()
        if code is None:
            return None
        return (f'node {self.name} exited with code {code} during the session; last log '
                f'lines ({self.log}):\n{_tail(self.log)}')


def _stop_all(procs: list[_Process], grace_s: float) -> None:
    """SIGINT to all at once, then each escalates (SIGTERM, SIGKILL) on its own."""
    for p in procs:
        p.signal(signal.SIGCONT)             # a paused (SIGSTOP) node could not handle SIGINT
        p.signal(signal.SIGINT)
    deadline = time.monotonic() + grace_s
    for p in procs:
        try:
            p.proc.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            pass
    for p in procs:
        p.stop(grace_s=0.0 if p.proc.poll() is None else grace_s)


# --- the session -------------------------------------------------------------------------------
class _Pendant:
    """The orchestrator's own node, in its own Context: a teach pendant plus status watcher."""

    def __init__(self, domain: int, controller: str = 'joint_trajectory_controller') -> None:
        from contact_path_teach_msgs.msg import ContactEvent, FollowState, SessionStatus
        from geometry_msgs.msg import PoseArray
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import String

        from contact_path_teach.nodes.common import latched_qos, reliable_qos

        self.rclpy = rclpy
        self.command_topic = f'/{controller}/joint_trajectory'
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node('session', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.statuses: list[Any] = []
        self.follow: Any = None
        self.taught = 0
        self.contacts = 0
        self.rejections: list[str] = []
        # for the watchdog (monotonic times): when each input the planner must answer came,
        # when the planner last answered, when the simulation last stepped
        self.taught_at: float | None = None
        self.contact_at: list[float] = []
        self.answered_at: float | None = None
        self.sim_step_at: float | None = None
        self._clients: dict[str, Any] = {}
        self.terminal = SessionStatus.STATE_SUCCEEDED, SessionStatus.STATE_FAILED
        self.pub = self.node.create_publisher(PoseArray, 'teach_pendant/waypoints',
                                              reliable_qos(10))
        self.status_sub = self.node.create_subscription(SessionStatus, 'session_status',
                                                        self._on_status, latched_qos(100))
        # the sim's progress: /clock comes from the same simulation step as joint_states, at a
        # tenth of the rate (watching joint_states itself at 1 kHz cost 30 % of a core here);
        # raw, best-effort, newest only: it only tells that samples still come
        self.node.create_subscription(
            Clock, '/clock', self._on_sim_step,
            QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=ReliabilityPolicy.BEST_EFFORT), raw=True)
        self.node.create_subscription(FollowState, 'follow_state',
                                      lambda m: setattr(self, 'follow', m), reliable_qos(100))
        self.node.create_subscription(PoseArray, 'taught_path', self._on_taught,
                                      latched_qos())
        self.node.create_subscription(ContactEvent, 'contact_events', self._on_contact,
                                      reliable_qos(10))
        self.node.create_subscription(String, 'teach/rejections',
                                      lambda m: self.rejections.append(m.data),
                                      reliable_qos(10))

    def _on_taught(self, msg: Any) -> None:
        self.taught += 1
        self.taught_at = time.monotonic()

    def _on_contact(self, msg: Any) -> None:
        self.contacts += 1
        self.contact_at.append(time.monotonic())

    def _on_status(self, msg: Any) -> None:
        self.statuses.append(msg)
        self.answered_at = time.monotonic()

    def _on_sim_step(self, data: bytes) -> None:
        self.sim_step_at = time.monotonic()

    def stalled(self, planner_timeout_s: float, joint_states_timeout_s: float) -> str | None:
        """What the session has waited for too long, or None.

        The planner must answer the taught path and each contact (a session_status counting
        it); while it has not, the arm holds and no joint_states are due. Otherwise, once the
        planner has answered, the arm moves (or holds) and joint_states must keep coming
        (seen as /clock, which the same simulation step publishes).
        """
        now = time.monotonic()
        answered = max((s.contacts for s in self.statuses), default=0)
        if self.contacts > answered:
            since = self.contact_at[answered]
            if now - since > planner_timeout_s:
                return (f'planner did not answer contact {answered + 1} within '
                        f'{planner_timeout_s:.0f} s (no session_status counting it)')
            return None
        if self.taught_at is not None and not self.statuses:
            if now - self.taught_at > planner_timeout_s:
                return (f'planner did not answer the taught path within '
                        f'{planner_timeout_s:.0f} s (no session_status)')
            return None
        if self.answered_at is None:
            return None
        last = max(self.answered_at, self.sim_step_at or 0.0)
        if now - last > joint_states_timeout_s:
            return (f'no joint_states for {now - last:.0f} s: sim time stopped (no /clock), '
                    'sim_bridge hung or paused?')
        return None

    def spin(self, seconds: float = 0.1) -> None:
        self.executor.spin_once(timeout_sec=seconds)

    def ready(self) -> str | None:
        """None when every node is up and matched with us, else what is still missing."""
        node = self.node
        names = set(node.get_node_names())
        missing = [n for n in NODES if n not in names]
        if missing:
            return f'nodes not up: {missing}'
        checks = (
            (self.pub.get_subscription_count() >= 2,
             'teach and recorder not subscribed to teach_pendant/waypoints'),
            (self.status_sub.get_publisher_count() >= 1, 'planner not publishing'),
            (node.count_publishers('/robot_description') >= 1, 'no robot_description'),
            (node.count_subscribers('/joint_states') >= 2,
             'contact_detector and recorder not subscribed to joint_states'),
            (node.count_subscribers('/sim/ground_truth') >= 1, 'recorder not subscribed'),
            (node.count_subscribers('/control_points') >= 2, 'follower not subscribed'),
            (node.count_subscribers(self.command_topic) >= 2,
             f'sim_bridge and recorder not subscribed to {self.command_topic}'),
            (node.count_publishers('/follow_state') >= 1, 'follower not publishing'),
            (node.count_publishers('/contact_detector/heartbeat') >= 1,
             'contact_detector not publishing'),
        )
        for ok, what in checks:
            if not ok:
                return what
        return self._links_matched()

    def _links_matched(self) -> str | None:
        return unmatched_link(self.node, NODES, self.spin, self._clients,
                              extra_topics=(self.command_topic,))

    def graph(self) -> dict[str, dict[str, list[str]]]:
        """Each node's publications and subscriptions (topic names), as this node sees them."""
        out = {}
        for name in NODES:
            pubs = self.node.get_publisher_names_and_types_by_node(name, '/')
            subs = self.node.get_subscriber_names_and_types_by_node(name, '/')
            out[name] = {'publishes': sorted(t for t, _ in pubs),
                         'subscribes': sorted(t for t, _ in subs)}
        return out

    def publish_waypoints(self, points: np.ndarray) -> None:
        from contact_path_teach.nodes.common import points_to_pose_array
        self.pub.publish(points_to_pose_array(points))

    def done(self) -> Any:
        return next((s for s in self.statuses if s.state in self.terminal), None)

    def waiting_for(self) -> str:
        """What did not happen yet, for a timeout's reason."""
        if not self.taught:
            if self.rejections:
                return f'teach rejected the waypoints: {self.rejections[-1]}'
            return 'teach did not publish a taught_path'
        if not self.statuses:
            return 'planner published no session_status'
        last = self.statuses[-1]
        follow = (f'; follower follow_state {self.follow.state_name} attempt '
                  f'{self.follow.attempt} at {self.follow.progress:.0%}'
                  if self.follow is not None else '; follower published no follow_state')
        return (f'session did not end: last status {last.state_name} ({last.message}), '
                f'{self.contacts} contact event(s){follow}')

    def close(self) -> None:
        try:
            self.executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
        finally:
            self.rclpy.try_shutdown(context=self.context)


def unmatched_link(node: Any, names: Sequence[str], spin: Callable[[float], None],
                   clients: dict[str, Any], extra_topics: Sequence[str] = ()) -> str | None:
    """None when, in each node's own view, every session link is matched at both ends.

    Asks each node's ``~/endpoints`` (nodes.common.serve_endpoints) and compares with the
    graph as ``node`` sees it; else says which link is missing. Discovery between two node
    processes can lag seconds behind our own view of them, and a message on a volatile topic
    sent before the match is lost. ``clients`` caches the service clients between calls.
    """
    import json

    from std_srvs.srv import Trigger

    from contact_path_teach.nodes.recorder import SESSION_TOPICS
    topics = {t if t.startswith('/') else '/' + t for t in (*SESSION_TOPICS, *extra_topics)}
    for name in names:
        client = clients.get(name)
        if client is None:
            client = clients[name] = node.create_client(Trigger, f'/{name}/endpoints')
        if not client.service_is_ready():
            return f'{name}/endpoints not discovered yet'
        future = client.call_async(Trigger.Request())
        deadline = time.monotonic() + 2.0
        while not future.done() and time.monotonic() < deadline:
            spin(0.02)
        if not future.done():
            future.cancel()
            return f'{name}/endpoints did not answer'
        data = json.loads(future.result().message)
        for kind, count in (('subscriptions', node.count_publishers),
                            ('publishers', node.count_subscribers)):
            for topic, matched in data[kind].items():
                if topic in topics and matched < count(topic):
                    other = 'publishers' if kind == 'subscriptions' else 'subscribers'
                    return f'{name} matched {matched} of the {count(topic)} {other} of {topic}'
    return None


def _read_json(path: Path) -> dict[str, Any] | None:
    import json
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def stop_latencies(follower: dict[str, Any], sim: dict[str, Any]) -> list[dict[str, Any]]:
    """Per contact stop: from the first sample over the thresholds (onset) to the stop on the
    controller topic, in sim time where the simulator's controller took it (every later step
    runs under it) and in wall time from the follower's receipt of the onset sample to the
    simulator's receipt of the stop (one monotonic clock on this machine), and as the follower
    saw it (newest sample and wall time when it sent the stop)."""
    out = []
    commands = sim.get('commands', [])
    for attempt in follower.get('attempts', []):
        stop = attempt.get('stop')
        if not stop or stop.get('contact_ns') is None:
            continue
        rec = next((c for c in commands if c['start_ns'] == stop['contact_ns']
                    and c['applied_ns'] >= stop['contact_ns']), None)
        onset = stop.get('onset_ns')
        entry = {'attempt': attempt['attempt'], 'contact_ns': stop['contact_ns'],
                 'onset_ns': onset,
                 'follower_sim_ms': stop.get('latency_sim_ms'),
                 'follower_wall_ms': stop.get('latency_wall_ms')}
        if rec is not None and onset is not None:
            entry['sim_ms'] = (rec['applied_ns'] - onset) * 1e-6
            entry['after_confirming_ms'] = (rec['applied_ns'] - stop['contact_ns']) * 1e-6
            if stop.get('onset_received_wall_ns') is not None:
                entry['wall_ms'] = (rec['received_wall_ns'] -
                                    stop['onset_received_wall_ns']) * 1e-6
        out.append(entry)
    return out


def _session_report(scenario: Scenario, method: str, optimizer: str, params_file: Any,
                    out_dir: Path, success: bool | None, reason: str, wall_s: float,
                    extra: dict[str, Any]) -> dict[str, Any]:
    """report.build_report from planner_state.json, follower_state.json and sim_state.json."""
    cost_params, sim_params = load_params(params_file)
    sim_params = sim_params.for_arm(load_arm(scenario.arm))
    plan = _read_json(out_dir / 'state' / 'planner_state.json') or {}
    follower = _read_json(out_dir / 'state' / 'follower_state.json') or {}
    sim = _read_json(out_dir / 'state' / 'sim_state.json') or {}
    attempts = follower.get('attempts', [])
    contacts = [Contact.from_dict(data) for data in plan.get('contacts', [])]
    peaks, delays = apply_ground_truth(sim.get('truth', []),
                                       [a['start_ns'] for a in attempts], contacts)
    touches, touch_summary = _touches(sim, follower, contacts)
    corrections = plan.get('corrections', [])
    paths = [np.asarray(p, float) for p in plan.get('paths', [])] or [scenario.waypoints]
    last = attempts[-1] if attempts else {}
    if success is None:
        success = bool(plan.get('success', False))
        reason = plan.get('reason', '') or reason
    extra = dict(extra)
    extra['stops'] = [a['stop'] for a in attempts if a.get('stop')]
    extra['ros']['stop_latency'] = stop_latencies(follower, sim)
    extra['ros']['published'] = {**sim.get('published', {}), **plan.get('published', {}),
                                 **{k: v for k, v in follower.get('published', {}).items()
                                    if k != 'joint_trajectory'}}
    controller = follower.get('controller') or sim.get('controller')
    if controller:
        extra['ros']['published'][f'{controller}/joint_trajectory'] = \
            follower.get('published', {}).get('joint_trajectory', 0)
    extra['ros']['controller_rejections'] = sim.get('rejections', [])
    extra['ros']['flow_control_waits'] = sim.get('flow_waits', 0)
    extra['ros']['planner_state'] = plan.get('state')
    n = len(sim.get('joint_names', [])) or 6
    return build_report(
        scenario=scenario, method=method, optimizer=optimizer, success=success, reason=reason,
        contacts=contacts, optimization_ms=[c['wall_ms'] for c in corrections],
        evaluations=[c['evaluations'] for c in corrections], paths=paths,
        total_sim_time_s=sim.get('total_sim_time_s', 0.0), wall_time_s=wall_s,
        joint_names=sim.get('model_joint_names', [f'joint{i}' for i in range(1, n + 1)]),
        hand_site=sim.get('hand_site', 'flange'),
        final_joint_path=np.asarray(last.get('q_log', np.zeros((0, n))), float),
        final_joint_times=np.asarray(last.get('t_log', []), float),
        cost_params=cost_params, sim_params=sim_params,
        max_tracking_error_m=max((a.get('max_tracking_error_m', 0.0) for a in attempts),
                                 default=None),
        peak_contact_forces_n=peaks, detection_delays_ms=delays,
        scene_file=sim.get('scene_file'), touches=touches,
        touch_summary=touch_summary, extra=extra)


def _touches(sim: dict[str, Any], follower: dict[str, Any], contacts: Sequence[Contact]
             ) -> tuple[list[dict[str, Any]] | None, dict[str, Any] | None]:
    """The simulator's touch log (ground truth) with each touch's phase from the
    follower's commands and its detection from the contacts the detector confirmed."""
    state = sim.get('touch_log')
    if state is None:
        return None, None
    from contact_path_teach.sim.touches import TouchLog, phase_from_commands
    log = TouchLog.from_state(state)
    params = follower.get('parameters', {})
    commands = follower.get('commands', [])
    for touch in log.touches:
        touch.phase = phase_from_commands(commands, int(round(touch.first_touch_s * 1e9)),
                                          float(params.get('settle_s', 0.3)),
                                          float(params.get('return_hold_s', 0.1)))
    for contact in sorted(contacts, key=lambda c: c.sim_time_s):
        log.detected(contact.sim_time_s)
    return [t.to_dict() for t in log.touches], log.summary()


def _respawn_or_raise(procs: dict[str, Any], respawn: Sequence[str], max_respawns: int,
                      delay_s: float, respawns: list[dict[str, Any]], t_session: float,
                      say: Callable[[str], None]) -> None:
    """Starts a dead ``respawn`` node again ``delay_s`` after its death (it resumes from its
    state file); any other dead node, or one dead too often, ends the session as a failure
    naming it."""
    now = time.perf_counter() - t_session
    for name, proc in procs.items():
        dead = proc.died()
        if not dead:
            continue
        due = next((r for r in respawns if r['node'] == name and not r['started']), None)
        if due is not None:
            if now >= due['died_at_s'] + delay_s:
                due['started'] = True
                proc.respawn()
            continue
        if name not in respawn or proc.respawns >= max_respawns:
            raise _Failure(dead if name not in respawn else
                           f'{dead}\n(respawned {proc.respawns} time(s) already, the most '
                           'allowed)')
        code = proc.proc.returncode
        later = f' in {delay_s:g} s' if delay_s > 0 else ''
        say(f'node {name} exited with code {code}; respawning it{later} '
            f'({proc.respawns + 1} of at most {max_respawns})')
        respawns.append({'node': name, 'exit_code': code, 'died_at_s': round(now, 3),
                         'back_after_s': None, 'started': delay_s <= 0})
        if delay_s <= 0:
            proc.respawn()


def _note_returns(pendant: _Pendant, respawns: list[dict[str, Any]], t_session: float) -> None:
    """A respawned planner is back when it publishes session_status again."""
    if respawns and respawns[-1]['back_after_s'] is None and respawns[-1]['started'] and \
            pendant.answered_at is not None:
        t_answer = pendant.answered_at - time.monotonic() + time.perf_counter() - t_session
        if t_answer > respawns[-1]['died_at_s']:
            respawns[-1]['back_after_s'] = round(t_answer - respawns[-1]['died_at_s'], 3)


def _raise_if_dead(procs: dict[str, Any]) -> None:
    """Ends the session as a failure naming the first node process that has died."""
    for proc in procs.values():
        dead = proc.died()
        if dead:
            raise _Failure(dead)


def run_ros_session(scenario_path: str | Path, method: str = 'joint',
                    optimizer: str = DEFAULT_OPTIMIZER, out_dir: str | Path | None = None,
                    timeout_s: float = DEFAULT_TIMEOUT_S, params_file: str | Path | None = None,
                    real_time_factor: float = 0.0, startup_timeout_s: float = 60.0,
                    log: Any = None, node_params: dict[str, dict[str, Any]] | None = None,
                    lockstep: bool | None = None, respawn: Sequence[str] = RESPAWN,
                    max_respawns: int = 3, respawn_delay_s: float = 0.0,
                    planner_timeout_s: float = DEFAULT_PLANNER_TIMEOUT_S,
                    joint_states_timeout_s: float = DEFAULT_JOINT_STATES_TIMEOUT_S,
                    controller: str = 'joint_trajectory_controller',
                    arm_params: str | Path | None = None,
                    arm: str | None = None) -> dict[str, Any]:
    """Runs one teaching session over ROS 2 (see the module docstring); returns the report.

    ``arm``: run the scenario on this arm (config/arms/) instead of the one it names; the
    scenario as run is then written to ``params/scenario.yaml`` of the session folder.

    ``real_time_factor``: sim seconds per wall second, 0 = as fast as the contact detector
    keeps up (flow control). ``timeout_s`` [s] bounds the session after the waypoints are
    published; a timeout or a node that dies ends it as a failure saying what did not happen.
    ``log``: a callable taking progress lines (default: none). ``node_params``: more ROS
    parameters per node, e.g. ``{'sim_bridge': {'max_lead_s': 0.0}}``. ``lockstep``: the
    simulator waits for the detector at every sample, so it stops on the very sample of a
    contact as the in-process loop does (about 5x slower); None = only with sensor noise,
    where a stop a few samples late would shift the noise of every later sample.
    ``respawn``: nodes started again ``respawn_delay_s`` [s] after they die mid-session (at
    most ``max_respawns`` times each; launch's ``respawn``, ``respawn_delay``);
    ``planner_timeout_s``, ``joint_states_timeout_s`` [s]: the watchdog (module
    docstring). ``controller``: the name of the simulator's joint_trajectory_controller
    (the follower's commands go to ``<controller>/joint_trajectory``). ``arm_params``: a
    parameter file every node but the simulator and the recorder reads last (launch_table).
    """
    say = log or (lambda text: None)
    from contact_path_teach.core.costs import METHODS
    from contact_path_teach.core.optimizers import OPTIMIZERS
    if method not in METHODS:
        raise SessionError(f'method must be one of {list(METHODS)}, got {method!r}')
    if optimizer not in OPTIMIZERS:
        raise SessionError(f'optimizer must be one of {sorted(OPTIMIZERS)}, got {optimizer!r}')
    scenario_path = Path(scenario_path).resolve()
    scenario = load_scenario(scenario_path)          # ScenarioError before starting anything
    if arm and arm != scenario.arm:
        scenario.arm = load_arm(arm).name if '/' not in arm else arm
    params_path = Path(params_file).resolve() if params_file else None
    cost_params, sim_params = load_params(params_path)
    try:
        sim_params = sim_params.for_arm(load_arm(scenario.arm))
    except ValueError as exc:
        raise SessionError(f'{params_path or "config/teaching.yaml"}: {exc}') from None
    out = Path(out_dir or time.strftime('session_%Y%m%d_%H%M%S')).resolve()
    if (out / 'bag').exists():
        if not (out / 'report.json').is_file():
            raise SessionError(f'{out}/bag exists but is no session of ours (no report.json); '
                               'choose another --out folder')
        say(f'replacing the previous session in {out}')
        for name in ('bag', 'logs', 'params', 'state'):
            shutil.rmtree(out / name, ignore_errors=True)
        (out / 'report.json').unlink()
    for sub in ('logs', 'params', 'state'):
        (out / sub).mkdir(parents=True, exist_ok=True)
    if arm and str(scenario_path) != str(out / 'params' / 'scenario.yaml'):
        # the nodes read the scenario from its file: this one, on the arm asked for
        scenario_path = out / 'params' / 'scenario.yaml'
        scenario_path.write_text(yaml.safe_dump(scenario.to_dict(), sort_keys=False,
                                                default_flow_style=None))
    domain = free_domain_id()
    env = ros_env(domain)
    env['ROS_LOG_DIR'] = str(out / 'logs' / 'ros')
    state_dir = str(out / 'state')
    if lockstep is None:
        lockstep = sim_params.angle_noise_rad > 0 or sim_params.torque_noise_nm > 0
    specs = teaching_nodes(scenario=str(scenario_path), use_sim=True, controller=controller,
                           params_file=str(params_path) if params_path else '', method=method,
                           optimizer=optimizer, real_time_factor=real_time_factor,
                           lockstep=lockstep, session_dir=state_dir, bag_path=str(out / 'bag'),
                           arm_params=str(Path(arm_params).resolve()) if arm_params else '',
                           arm=scenario.arm)
    overrides = {spec.name: dict(spec.parameters) for spec in specs}
    files = {spec.name: spec.files for spec in specs}
    for name, extra_params in (node_params or {}).items():
        if name not in overrides:
            raise SessionError(f'node_params: unknown node {name!r}; nodes: {list(NODES)}')
        overrides[name].update(extra_params)
    unknown = sorted(set(respawn) - set(NODES))
    if unknown:
        raise SessionError(f'respawn: unknown node(s) {unknown}; nodes: {list(NODES)}')
    procs: dict[str, _Process] = {}
    respawns: list[dict[str, Any]] = []
    graph: dict[str, Any] = {}
    pendant: _Pendant | None = None
    success: bool | None = None
    reason = ''
    timing: dict[str, float] = {}
    t0 = time.perf_counter()
    t_session = None
    interrupted: BaseException | None = None
    saved_env = {k: os.environ.get(k)
                 for k in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_STATIC_PEERS',
                           'ROS_LOCALHOST_ONLY')}
    old_term = None
    if threading.current_thread() is threading.main_thread():
        def on_term(signum: int, frame: Any) -> None:
            raise KeyboardInterrupt(f'signal {signum}')
        old_term = signal.signal(signal.SIGTERM, on_term)
    try:
        # our own participant follows the same rules as the nodes
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        os.environ.pop('ROS_STATIC_PEERS', None)
        os.environ.pop('ROS_LOCALHOST_ONLY', None)
        pendant = _Pendant(domain, controller)
        say(f'domain {domain}: starting {", ".join(NODES)}')
        for name in NODES:
            procs[name] = _Process(name, out, overrides[name], env, files[name])
        deadline = time.monotonic() + startup_timeout_s
        while (missing := pendant.ready()) is not None:
            _raise_if_dead(procs)
            if time.monotonic() > deadline:
                raise _Failure(f'startup timed out after {startup_timeout_s:.0f} s: {missing}')
            pendant.spin(0.1)
        for _ in range(5):                       # let the last endpoint matches settle
            pendant.spin(0.1)
        graph = pendant.graph()
        timing['startup_s'] = time.perf_counter() - t0
        say(f'nodes up in {timing["startup_s"]:.1f} s; publishing '
            f'{len(scenario.waypoints)} waypoints on teach_pendant/waypoints')
        t_session = time.perf_counter()
        pendant.publish_waypoints(scenario.waypoints)
        deadline = time.monotonic() + timeout_s
        seen = 0
        while pendant.done() is None:
            _respawn_or_raise(procs, respawn, max_respawns, respawn_delay_s, respawns,
                              t_session, say)
            _note_returns(pendant, respawns, t_session)
            if time.monotonic() > deadline:
                raise _Failure(f'timeout after {timeout_s:.0f} s: {pendant.waiting_for()}')
            stalled = pendant.stalled(planner_timeout_s, joint_states_timeout_s)
            if stalled:
                raise _Failure(f'session stalled: {stalled}; {pendant.waiting_for()}')
            pendant.spin(0.1)
            for status in pendant.statuses[seen:]:
                say(f'status {status.state_name}: {status.message}')
            seen = len(pendant.statuses)
        _note_returns(pendant, respawns, t_session)    # the last status may be its first
        for status in pendant.statuses[seen:]:
            say(f'status {status.state_name}: {status.message}')
        timing['session_s'] = time.perf_counter() - t_session
    except _Failure as exc:
        success, reason = False, str(exc)
        say(f'failed: {reason}')
    except KeyboardInterrupt as exc:
        interrupted = exc
        success, reason = False, 'interrupted (Ctrl-C or SIGTERM) before the session ended'
    except Exception as exc:  # noqa: BLE001 - stop everything, report, then re-raise
        interrupted = exc
        success, reason = False, f'error: {type(exc).__name__}: {exc}'
    finally:
        t_stop = time.perf_counter()
        if pendant is not None:
            pendant.close()
        # everything but the recorder first, then the recorder (it drains what it got)
        _stop_all([p for n, p in procs.items() if n != 'recorder'], grace_s=12.0)
        _stop_all([p for n, p in procs.items() if n == 'recorder'], grace_s=40.0)
        timing['shutdown_s'] = time.perf_counter() - t_stop
        for key, value in saved_env.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)
    wall_s = timing.get('session_s', time.perf_counter() - (t_session or t0))
    extra = {'ros': {'domain_id': domain, 'timing_s': timing, 'bag': str(out / 'bag'),
                     'controller': controller, 'graph': graph,
                     'real_time_factor': real_time_factor, 'lockstep': bool(lockstep),
                     'respawns': respawns,
                     'logs': {n: str(p.log) for n, p in procs.items()},
                     'exit_codes': {n: p.code for n, p in procs.items()}}}
    report = _session_report(scenario, method, optimizer, params_path, out, success, reason,
                             wall_s, extra)
    write_report(report, out / 'report.json')
    try:
        from contact_path_teach.plot import plot_report
        plot_report(report, out)
    except Exception as exc:  # noqa: BLE001 - pictures must not lose the session's report
        say(f'pictures not written: {exc}')
    if interrupted is not None:
        raise interrupted
    return report


class _Failure(Exception):
    pass


def pendant(points: np.ndarray, timeout_s: float = DEFAULT_TIMEOUT_S,
            log: Any = print) -> bool:
    """Acts as the teach pendant of an already running graph (ROS_DOMAIN_ID of the environment).

    Publishes ``points`` on ``teach_pendant/waypoints`` once teach listens, then reports
    ``session_status`` until SUCCEEDED or FAILED; returns success.
    """
    domain = int(os.environ.get('ROS_DOMAIN_ID', '0') or 0)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_STATIC_PEERS', None)
    node = _Pendant(domain)
    try:
        deadline = time.monotonic() + timeout_s
        while node.pub.get_subscription_count() == 0 or \
                node.status_sub.get_publisher_count() == 0:
            if time.monotonic() > deadline:
                log('no teach node on teach_pendant/waypoints or no planner on session_status')
                return False
            node.spin(0.1)
        for _ in range(5):
            node.spin(0.1)
        node.publish_waypoints(points)
        log(f'published {len(points)} waypoints on teach_pendant/waypoints (domain {domain})')
        seen = 0
        while node.done() is None and time.monotonic() < deadline:
            node.spin(0.1)
            for status in node.statuses[seen:]:
                log(f'status {status.state_name}: {status.message}')
            seen = len(node.statuses)
            if node.rejections:
                log(f'rejected: {node.rejections[-1]}')
                return False
        for status in node.statuses[seen:]:
            log(f'status {status.state_name}: {status.message}')
        final = node.done()
        return bool(final is not None and final.success)
    finally:
        node.close()


def main(argv: list[str] | None = None) -> int:
    """``python -m contact_path_teach.session SCENARIO [--method] [--out]`` (until the CLI).

    ``--pendant-only``: start nothing, only publish the scenario's waypoints to nodes already
    running on this ROS_DOMAIN_ID (started by hand) and follow the session.
    """
    import argparse
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('scenario')
    parser.add_argument('--method', default='joint', choices=('joint', 'hand'))
    parser.add_argument('--optimizer', default=DEFAULT_OPTIMIZER)
    parser.add_argument('--out', default=None)
    parser.add_argument('--params', default=None, help='teaching.yaml')
    parser.add_argument('--real-time-factor', type=float, default=0.0)
    parser.add_argument('--timeout', type=float, default=DEFAULT_TIMEOUT_S)
    parser.add_argument('--pendant-only', action='store_true')
    parser.add_argument('--lockstep', action='store_true', default=None,
                        help='sim waits for the detector at every sample (default: with noise)')
    parser.add_argument('--no-respawn', action='store_true',
                        help='a planner that dies ends the session instead of resuming')
    parser.add_argument('--respawn-delay', type=float, default=0.0,
                        help='start a dead planner again after this long [s]')
    parser.add_argument('--planner-timeout', type=float, default=DEFAULT_PLANNER_TIMEOUT_S)
    parser.add_argument('--joint-states-timeout', type=float,
                        default=DEFAULT_JOINT_STATES_TIMEOUT_S)
    parser.add_argument('--controller', default='joint_trajectory_controller')
    parser.add_argument('--arm-params', default=None)
    args = parser.parse_args(argv)
    try:
        if args.pendant_only:
            points = load_scenario(args.scenario).waypoints
            return 0 if pendant(points, args.timeout) else 1
        report = run_ros_session(args.scenario, args.method, args.optimizer, args.out,
                                 args.timeout, args.params, args.real_time_factor,
                                 log=lambda text: print(text, flush=True),
                                 lockstep=args.lockstep,
                                 respawn=() if args.no_respawn else RESPAWN,
                                 respawn_delay_s=args.respawn_delay,
                                 planner_timeout_s=args.planner_timeout,
                                 joint_states_timeout_s=args.joint_states_timeout,
                                 controller=args.controller, arm_params=args.arm_params)
    except KeyboardInterrupt:
        print('interrupted: every node stopped', flush=True)
        return 130
    except ContactPathTeachError as exc:
        print(f'error: {exc}', flush=True)
        return 2
    print(f'{"success" if report["success"] else "FAILED"}: {report["reason"]}; '
          f'{report["corrections"]} correction(s), {report["wall_time_s"]:.1f} s')
    return 0 if report['success'] else 1


if __name__ == '__main__':
    raise SystemExit(main())
