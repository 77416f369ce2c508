"""The node suite over DDS (separate processes) against the in-process loop, and its bag; the
simulator reached only through joint_states and the controller topic; the exported final
path replayed through that topic alone."""

from __future__ import annotations

import json
import time

from node_helpers import builtin_or_fallback, node_graph, wait_for
import numpy as np
import pytest
import yaml

from contact_path_teach.bag import read_bag, topic_counts
from contact_path_teach.runner import run_session
from contact_path_teach.scenarios import load_scenario
from contact_path_teach.session import NODES, run_ros_session

pytest.importorskip('contact_path_teach_msgs.msg')

CONTROLLER_TOPIC = '/joint_trajectory_controller/joint_trajectory'
INFRASTRUCTURE = {'/parameter_events', '/rosout'}


@pytest.fixture(scope='module')
def sessions(tmp_path_factory):
    """(ROS report, in-process report, session folder, scenario file) of the same scenario."""
    tmp = tmp_path_factory.mktemp('ros_session')
    scenario = builtin_or_fallback(tmp)
    out = tmp / 'session'
    ros = run_ros_session(scenario, out_dir=out, timeout_s=240.0, real_time_factor=0.0)
    inproc, _ = run_session(load_scenario(scenario), method=ros['method'],
                            optimizer=ros['optimizer'])
    return ros, inproc, out, scenario


def test_session_matches_inprocess(sessions):
    ros, inproc, out, _ = sessions
    assert ros['ros']['exit_codes'] == {name: 0 for name in NODES}, ros['reason']
    assert set(inproc) <= set(ros), 'the ROS report has every key of the in-process one'
    assert ros['success'] == inproc['success'], (ros['reason'], inproc['reason'])
    assert ros['reason'] == inproc['reason']
    assert ros['corrections'] == inproc['corrections']
    assert len(ros['contacts']) == len(inproc['contacts'])
    for a, b in zip(ros['control_points_per_attempt'], inproc['control_points_per_attempt']):
        np.testing.assert_allclose(a, b, atol=1e-3)
    np.testing.assert_allclose(ros['final_control_points'], inproc['final_control_points'],
                               atol=1e-3)
    # the contacts the planner got are the ones the in-process detector records
    for a, b in zip(ros['contacts'], inproc['contacts']):
        assert (a['part'], a['link_index'], a['link_name']) == \
            (b['part'], b['link_index'], b['link_name'])
        np.testing.assert_allclose(a['theta'], b['theta'], atol=1e-9)
        np.testing.assert_allclose(a['tau'], b['tau'], atol=1e-6)
        assert a['sim_time_s'] == pytest.approx(b['sim_time_s'], abs=1e-6)
        assert a['true_part'] == b['true_part']
    assert ros['max_tracking_error_m'] == pytest.approx(inproc['max_tracking_error_m'],
                                                        abs=1e-5)
    for name in ('report.json', 'state/planner_state.json', 'state/sim_state.json',
                 'state/follower_state.json', 'bag/metadata.yaml',
                 *(f'logs/{n}.log' for n in NODES)):
        assert (out / name).is_file(), name


def test_touch_log_matches_inprocess(sessions):
    """Touch accounting over the node suite: the simulator logs every touch (no
    subscription: sim_state.json), the report gives each its phase from the follower's
    commands and its detection from the planner's contacts - as the in-process loop does."""
    ros, inproc, _, _ = sessions
    assert ros['touch_summary']['touches'] == len(ros['touches']) >= 1
    assert len(ros['touches']) == len(inproc['touches'])
    for a, b in zip(ros['touches'], inproc['touches']):
        assert (a['link'], a['obstacle'], a['phase']) == (b['link'], b['obstacle'], b['phase'])
        assert a['first_touch_s'] == pytest.approx(b['first_touch_s'], abs=1e-6)
        assert a['peak_force_n'] == pytest.approx(b['peak_force_n'], rel=1e-6, abs=1e-6)
        assert (a['detected_s'] is None) == (b['detected_s'] is None)
    for c in ros['contacts']:
        assert c['touch'] is not None
        assert c['touch']['detected_s'] == pytest.approx(c['sim_time_s'], abs=1e-6)
    assert ros['sim_parameters']['speed_limit'] == 'hand'      # the default (safe: points)


def test_simulator_is_reached_only_through_the_controller_topic(sessions):
    """What the follower sends that the simulator takes is the controller topic alone; the
    simulator takes nothing else but the detector's pacing (and no control points, contacts
    or follow state); the follower reads of the arm only joint_states and robot_description."""
    ros, _, out, _ = sessions
    graph = ros['ros']['graph']
    sim_in = set(graph['sim_bridge']['subscribes']) - INFRASTRUCTURE
    follower_out = set(graph['follower']['publishes']) - INFRASTRUCTURE
    assert sim_in == {CONTROLLER_TOPIC, '/contact_detector/heartbeat'}, sim_in
    assert follower_out & sim_in == {CONTROLLER_TOPIC}
    assert set(graph['follower']['subscribes']) - INFRASTRUCTURE - {'/clock'} == \
        {'/joint_states', '/robot_description', '/control_points', '/contact_events'}
    for node in ('contact_detector', 'planner'):
        sim_out = set(graph['sim_bridge']['publishes'])
        reads = (set(graph[node]['subscribes']) - INFRASTRUCTURE - {'/clock'}) & sim_out
        assert reads <= {'/joint_states', '/robot_description'}, (node, reads)
    # everything the follower sent is in the bag, and the simulator took every trajectory
    counts = topic_counts(out / 'bag')
    for topic in follower_out:
        assert counts.get(topic, 0) == ros['ros']['published'][topic.lstrip('/')], topic
    sim = json.loads((out / 'state' / 'sim_state.json').read_text())
    assert len(sim['commands']) == counts[CONTROLLER_TOPIC] >= 3 * ros['corrections'] + 1
    assert all(c['accepted'] for c in sim['commands']), ros['ros']['controller_rejections']


def test_stop_latency(sessions):
    """The stop reaches the simulator's controller at most 10 ms of sim time after the first
    sample over the thresholds (max_lead_s and the detector's hold; docs/nodes.md, latency budget),
    and never before the confirming sample."""
    ros, inproc, _, _ = sessions
    stops = ros['ros']['stop_latency']
    assert len(stops) == len(ros['contacts']) >= 1
    for stop in stops:
        assert 4.0 <= stop['sim_ms'] <= 10.0, stops          # debounce 5: onset + 4 ms
        assert stop['after_confirming_ms'] >= 0.0
        assert stop['wall_ms'] is not None and stop['wall_ms'] > 0.0
    # in-process the stop goes out on the confirming sample itself
    assert [s['latency_sim_ms'] for s in inproc['stops']] == [4.0] * len(inproc['stops'])


def test_bag(sessions):
    ros, _, out, _ = sessions
    bag = out / 'bag'
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9
    assert meta['storage_identifier'] == 'mcap'
    assert [p for p in meta['relative_file_paths'] if p.endswith('.mcap')]
    topics = {t['topic_metadata']['name']: t for t in meta['topics_with_message_count']}
    for name in ('/clock', '/robot_description', '/joint_states', '/contact_events',
                 '/control_points', '/planned_path', '/planner/markers', '/session_status',
                 '/follow_state', '/taught_path', '/teach_pendant/waypoints',
                 '/sim/ground_truth', CONTROLLER_TOPIC, '/follower/final_trajectory'):
        assert name in topics, name
        qos = topics[name]['topic_metadata']['offered_qos_profiles']
        assert isinstance(qos, list) and qos, name
        assert topics[name]['topic_metadata']['type_description_hash'].startswith('RIHS01_')
    for name in ('/robot_description', '/follower/final_trajectory'):
        assert topics[name]['topic_metadata']['offered_qos_profiles'][0]['durability'] in \
            (1, 'transient_local'), name

    counts = topic_counts(bag)
    published = dict(ros['ros']['published'])
    # the simulator's sample republished while paused reaches who has subscribed by then
    paused = published.pop('joint_states (paused)')
    assert published['joint_states'] <= counts['/joint_states'] <= \
        published['joint_states'] + paused
    for topic, n in published.items():
        if topic != 'joint_states':
            assert counts['/' + topic.lstrip('/')] == n, topic
    assert counts['/contact_events'] == len(ros['contacts'])
    assert counts['/taught_path'] == 1
    assert counts['/teach_pendant/waypoints'] == 1
    assert counts['/follower/final_trajectory'] == (1 if ros['success'] else 0)

    messages = read_bag(bag)
    events = [m for topic, _, _, m in messages if topic == '/contact_events']
    for i, (event, contact) in enumerate(zip(events, ros['contacts'])):
        assert event.index == i + 1
        np.testing.assert_array_equal(event.position, contact['theta'])
        np.testing.assert_array_equal(event.effort, contact['tau'])
        np.testing.assert_array_equal(event.measured_effort, contact['tau_measured'])
        assert (event.part, event.link_name, event.link_index) == \
            (contact['part'], contact['link_name'], contact['link_index'])
        stamp = event.header.stamp.sec + event.header.stamp.nanosec * 1e-9
        assert stamp == pytest.approx(contact['sim_time_s'], abs=1e-6)
        onset = event.onset.sec + event.onset.nanosec * 1e-9
        assert onset == pytest.approx(stamp - 0.004, abs=1e-9)     # debounce 5 at 1 kHz
    points = [m for topic, _, _, m in messages if topic == '/control_points']
    last = np.array([[p.position.x, p.position.y, p.position.z] for p in points[-1].poses])
    np.testing.assert_allclose(last, ros['final_control_points'], atol=1e-12)
    statuses = [m for topic, _, _, m in messages if topic == '/session_status']
    assert statuses[-1].state_name == ('SUCCEEDED' if ros['success'] else 'FAILED')
    assert statuses[-1].corrections == ros['corrections']
    states = [m for topic, _, _, m in messages if topic == '/joint_states']
    stamps = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in states])
    assert np.all(np.diff(stamps) >= 0), 'joint_states in order'
    # a stamp repeats only while the simulation is paused: the same sample again
    for i in np.flatnonzero(np.diff(stamps) == 0):
        assert list(states[i].position) == list(states[i + 1].position)
    steps = np.diff(np.unique(stamps))
    assert np.all(steps == 1_000_000), 'one sample per 1 ms step, none lost'


def test_replay_reproduces_corrections_and_commands_from_the_bag(sessions, tmp_path):
    from contact_path_teach.cli import main
    from contact_path_teach.replay import replay_bag
    ros, _, out, _ = sessions
    res = replay_bag(out / 'bag')
    assert res['corrections'] == ros['corrections'] >= 1
    assert res['max_difference_mm'] < 1.0
    # the trajectory of every attempt, computed again from its control points, is in the bag
    assert res['path_commands_found'] == ros['corrections'] + 1
    assert res['path_command_max_rad'] < 1e-9
    # drawn from the bag alone: the obstacles come back from the recorded scene
    assert res['report']['obstacles'] and res['report']['contacts']
    assert res['report']['contacts'][0]['true_part'] == ros['contacts'][0]['true_part']
    assert main(['replay', str(out / 'bag'), '--plot', '--out', str(tmp_path)]) == 0
    assert (tmp_path / 'paths.png').stat().st_size > 10_000
    # a planner that decides differently does not reproduce them
    other = replay_bag(out / 'bag', method='hand', optimizer='nelder-mead-paper')
    assert other['max_difference_mm'] > 1.0


def test_session_folder_has_pictures(sessions):
    from matplotlib import image as mpimg
    _, _, out, _ = sessions
    img = mpimg.imread(out / 'paths.png')
    assert (img.shape[1], img.shape[0]) == (800, 600) and img[..., :3].std() > 0.05
    assert (out / 'paths.svg').exists()


def test_planner_markers_show_the_cost(sessions):
    _, _, out, _ = sessions
    markers = [m for topic, _, _, m in read_bag(out / 'bag') if topic == '/planner/markers']
    last = markers[-1].markers
    assert last[0].action == 3                                    # DELETEALL first
    spaces = {m.ns for m in last}
    assert {'path', 'contacts', 'path_cost'} <= spaces
    path_cost = next(m for m in last if m.ns == 'path_cost')
    assert len(path_cost.points) == len(path_cost.colors) == 101


def _fill(msg, data):
    """What ``ros2 topic pub`` does with its YAML argument (rosidl_runtime_py's
    set_message_fields, not a wheel here): every key a field of the message, recursively."""
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectoryPoint
    for key, value in data.items():
        current = getattr(msg, key)                    # AttributeError: no such field
        if isinstance(value, dict):
            _fill(current, value)
        elif key == 'points':
            points = []
            for item in value:
                point = JointTrajectoryPoint()
                _fill(point, item)
                points.append(point)
            setattr(msg, key, points)
        elif key == 'time_from_start':
            setattr(msg, key, Duration(**value))
        else:
            setattr(msg, key, value)
    return msg


def test_exported_path_through_the_controller_topic_alone_reaches_the_goal(sessions,
                                                                           tmp_path):
    """contact-path-teach export, then the YAML sent to a fresh simulator of the same cell on
    its controller topic, as `ros2 topic pub` would: start to goal, and MuJoCo's contact list
    stays empty all the way."""
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String
    from trajectory_msgs.msg import JointTrajectory

    from contact_path_teach.cli import main
    from contact_path_teach.core.robot import ArmModel
    from contact_path_teach.nodes.common import latched_qos, reliable_qos, stamp_to_ns
    ros, _, out, scenario = sessions
    assert ros['success']
    assert main(['export', str(out), '--out', str(tmp_path)]) == 0
    text = (tmp_path / 'final_path.yaml').read_text()
    rows = (tmp_path / 'final_path.csv').read_text().splitlines()
    data = yaml.safe_load(text)
    assert rows[0].split(',') == ['time_s', *data['joint_names']]
    assert len(rows) == len(data['points']) + 1
    msg = _fill(JointTrajectory(), data)
    duration = stamp_to_ns(msg.points[-1].time_from_start)
    with node_graph(tmp_path, 'export_test', {
            'sim_bridge': {'scenario': str(scenario), 'real_time_factor': 0.0,
                           'flow_control': False}}) as (nodes, node, executor):
        states, touches, description = [], [], []
        node.create_subscription(JointState, 'joint_states', states.append, reliable_qos(5000))
        node.create_subscription(String, 'sim/ground_truth', touches.append,
                                 reliable_qos(1000))
        node.create_subscription(String, 'robot_description', description.append,
                                 latched_qos())
        pub = node.create_publisher(JointTrajectory, CONTROLLER_TOPIC.lstrip('/'),
                                    reliable_qos(10))

        def spin():
            executor.spin_once(timeout_sec=0.05)
        wait_for(lambda: pub.get_subscription_count() >= 1 and states and description, spin,
                 60.0, 'sim_bridge up, its paused sample seen', nodes.procs)
        start = stamp_to_ns(states[-1].header.stamp)
        pub.publish(msg)
        wait_for(lambda: stamp_to_ns(states[-1].header.stamp) > start + duration, spin,
                 120.0, 'the whole exported path run', nodes.procs)
        end = time.monotonic() + 0.5
        while time.monotonic() < end:
            spin()
    assert touches == [], 'the exported path touches nothing'
    final = states[-1]
    names = list(final.name)
    arm = ArmModel(REPO_MODEL)
    q = np.array([final.position[names.index(n)] for n in arm.joint_names])
    goal = load_scenario(scenario).waypoints[-1]
    assert np.linalg.norm(arm.hand_position(q) - goal) < 0.01
    # the simulator pauses after the last point: the arm is ending its (PD) approach
    assert np.max(np.abs(np.array(final.velocity))) < 0.01, 'coming to rest at the goal'


REPO_MODEL = __import__('pathlib').Path(__file__).resolve().parents[2] / 'models' / 'arm6.xml'


def test_thresholds_from_the_free_motion_of_the_bag(sessions):
    """contact-path-teach thresholds: the detector's estimate over the samples while
    following. The attempt that reached the goal stays under the thresholds it ran with; the
    first attempt holds its contact's tau_c."""
    from contact_path_teach.arms import load_arm
    from contact_path_teach.calibrate import free_motion_of_bag
    from contact_path_teach.runner import load_params
    ros, _, out, scenario = sessions
    thresholds = np.array(load_params()[1].for_arm(load_arm(load_scenario(scenario).arm))
                          .thresholds)
    free = free_motion_of_bag(out / 'bag', attempts=[ros['corrections'] + 1])
    assert free['samples'] > 1000
    assert np.all(np.array(free['max_abs_tau_c']) < thresholds)
    touched = free_motion_of_bag(out / 'bag', attempts=[1])
    contact_tau = np.abs(ros['contacts'][0]['tau'])
    assert np.all(np.array(touched['max_abs_tau_c']) >= contact_tau - 1e-9)
    assert np.any(np.array(touched['max_abs_tau_c']) > thresholds)
