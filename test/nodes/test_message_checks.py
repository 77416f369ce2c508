"""The checks of incoming messages (nodes.common), fuzzed on the real rclpy message classes,
and the parameter ranges the nodes refuse to start outside of."""

from __future__ import annotations

import math
import subprocess
import sys

from geometry_msgs.msg import Pose, PoseArray
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from node_helpers import REPO
import numpy as np
import pytest
import rclpy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
import yaml

from contact_path_teach.nodes.common import (
    Allowed,
    JointStateReader,
    MessageError,
    ParameterRangeError,
    arm_from_description_message,
    check_parameter,
    waypoints_from_pose_array,
)

JOINTS = tuple(f'joint{i}' for i in range(1, 7))
FUZZ = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])

any_float = st.floats(allow_nan=True, allow_infinity=True, width=64)
finite = st.floats(-10.0, 10.0, allow_nan=False)


def joint_state(names, position, velocity, effort) -> JointState:
    msg = JointState()
    msg.name = list(names)
    msg.position, msg.velocity, msg.effort = list(position), list(velocity), list(effort)
    return msg


# --- joint_states --------------------------------------------------------------------------
@st.composite
def any_joint_state(draw):
    """Names drawn from the model's and others, arrays of any length, any float."""
    names = draw(st.lists(st.sampled_from(JOINTS + ('gripper', 'joint7', '')), max_size=9))
    sizes = [len(names)] * 3
    for i in range(3):
        if draw(st.booleans()):
            sizes[i] = draw(st.integers(0, 9))
    values = [draw(st.lists(st.one_of(finite, any_float), min_size=n, max_size=n))
              for n in sizes]
    return joint_state(names, *values)


@FUZZ
@given(any_joint_state())
def test_joint_state_reader_takes_whole_messages_or_says_why(msg):
    reader = JointStateReader(JOINTS)
    names = list(msg.name)
    try:
        theta, dtheta, tau = reader.read(msg)
    except MessageError as exc:
        assert str(exc), 'a rejection says why'
        return
    # accepted: then it was whole, and the values are the named joints' own
    assert len(set(names)) == len(names) and set(JOINTS) <= set(names)
    assert len(msg.position) == len(msg.effort) == len(names)
    assert len(msg.velocity) in (0, len(names))
    for j, name in enumerate(JOINTS):
        k = names.index(name)
        assert theta[j] == msg.position[k] and tau[j] == msg.effort[k]
        if dtheta is not None:
            assert dtheta[j] == msg.velocity[k]
    assert np.all(np.isfinite(theta)) and np.all(np.isfinite(tau))
    assert dtheta is None or np.all(np.isfinite(dtheta))


@FUZZ
@given(st.permutations(JOINTS + ('gripper',)), st.lists(finite, min_size=7, max_size=7),
       st.booleans())
def test_joint_state_reader_matches_joints_by_name(names, values, with_velocity):
    msg = joint_state(names, values, values if with_velocity else [], [2 * v for v in values])
    theta, dtheta, tau = JointStateReader(JOINTS).read(msg)
    expected = [values[names.index(n)] for n in JOINTS]
    np.testing.assert_array_equal(theta, expected)
    np.testing.assert_array_equal(tau, 2 * np.array(expected))
    assert (dtheta is not None) == with_velocity


GOOD_NAMES = list(JOINTS)
GOOD = [0.1] * 6


@pytest.mark.parametrize('msg, words', [
    (joint_state([], GOOD, GOOD, GOOD), 'no joint names'),
    (joint_state(GOOD_NAMES[:5], GOOD, GOOD, GOOD), '5 joint names but 6 position'),
    (joint_state(GOOD_NAMES, GOOD[:5], GOOD, GOOD), '6 joint names but 5 position'),
    (joint_state(GOOD_NAMES, GOOD, GOOD[:3], GOOD), '6 joint names but 3 velocity'),
    (joint_state(GOOD_NAMES, GOOD, GOOD, []), '6 joint names but 0 effort'),
    (joint_state(GOOD_NAMES[:5] + ['gripper'], GOOD, GOOD, GOOD), "['joint6'] of the model"),
    (joint_state(GOOD_NAMES[:5] + ['joint1'], GOOD, GOOD, GOOD), "['joint1'] given more"),
    (joint_state(GOOD_NAMES, GOOD[:2] + [math.nan] + GOOD[3:], GOOD, GOOD),
     "position of ['joint3'] not finite"),
    (joint_state(GOOD_NAMES, GOOD, GOOD, GOOD[:5] + [math.inf]),
     "effort of ['joint6'] not finite"),
])
def test_joint_state_rejections_name_the_problem(msg, words):
    with pytest.raises(MessageError, match=words.replace('[', r'\[').replace(']', r'\]')):
        JointStateReader(JOINTS).read(msg)


def test_joint_state_reader_is_not_changed_by_a_rejection():
    reader = JointStateReader(JOINTS)
    good = joint_state(GOOD_NAMES, GOOD, GOOD, GOOD)
    reader.read(good)
    with pytest.raises(MessageError):
        reader.read(joint_state(list(reversed(GOOD_NAMES))[:5], GOOD[:5], [], GOOD[:5]))
    np.testing.assert_array_equal(reader.read(good)[0], GOOD)


# --- teach_pendant/waypoints ---------------------------------------------------------------
def pose_array(points, orientations=None, frame='world') -> PoseArray:
    msg = PoseArray()
    msg.header.frame_id = frame
    for i, p in enumerate(points):
        pose = Pose()
        pose.position.x, pose.position.y, pose.position.z = (float(v) for v in p)
        if orientations is not None:
            o = orientations[i]
            pose.orientation.x, pose.orientation.y = o[0], o[1]
            pose.orientation.z, pose.orientation.w = o[2], o[3]
        msg.poses.append(pose)
    return msg


@FUZZ
@given(st.lists(st.lists(st.one_of(finite, any_float), min_size=3, max_size=3), max_size=6),
       st.lists(st.lists(st.one_of(finite, any_float), min_size=4, max_size=4), min_size=6,
                max_size=6),
       st.sampled_from(['world', '', 'camera']))
def test_waypoints_from_pose_array_takes_usable_messages_or_says_why(points, quats, frame):
    msg = pose_array(points, quats[:len(points)], frame)
    try:
        out = waypoints_from_pose_array(msg, 'world')
    except MessageError as exc:
        assert str(exc)
        return
    assert frame in ('world', '') and len(points) >= 2
    np.testing.assert_array_equal(out, np.array(points, float).reshape(-1, 3))
    assert np.all(np.isfinite(out))
    assert all(math.isfinite(v) for q in quats[:len(points)] for v in q)


@pytest.mark.parametrize('msg, words', [
    (pose_array([[0.4, 0.0, 0.3]]), '1 waypoint(s): need at least a start and a goal'),
    (pose_array([]), '0 waypoint(s)'),
    (pose_array([[0.4, 0.0, 0.3], [0.4, math.nan, 0.3]]), 'waypoint 1 position'),
    (pose_array([[0.4, 0.0, 0.3], [0.4, 0.1, 0.3]], [[0, 1, 0, 0], [0, math.inf, 0, 0]]),
     'waypoint 1 orientation'),
    (pose_array([[0.4, 0.0, 0.3], [0.4, 0.1, 0.3]], frame='camera'), "frame 'camera'"),
])
def test_waypoint_rejections_name_the_problem(msg, words):
    with pytest.raises(MessageError) as info:
        waypoints_from_pose_array(msg)
    assert words in str(info.value)


# --- parameters ----------------------------------------------------------------------------
@pytest.mark.parametrize('value, allowed, ok', [
    (0.0, Allowed(low=0.0), True),
    (0.0, Allowed(low=0.0, low_open=True), False),
    (-1.0, Allowed(low=0.0), False),
    (math.nan, Allowed(low=0.0), False),
    (math.inf, Allowed(low=0.0), False),
    (5, Allowed(low=1, high=1000), True),
    (0, Allowed(low=1, high=1000), False),
    ([1.0] * 6, Allowed(low=0.0, low_open=True, length=6), True),
    ([1.0] * 5, Allowed(low=0.0, low_open=True, length=6), False),
    ([1.0] * 5 + [-1.0], Allowed(low=0.0, low_open=True, length=6), False),
    ('joint', Allowed(choices=('joint', 'hand')), True),
    ('both', Allowed(choices=('joint', 'hand')), False),
])
def test_allowed(value, allowed, ok):
    assert (allowed.violation(value) is None) == ok


def test_check_parameter_names_node_parameter_value_and_range():
    with pytest.raises(ParameterRangeError) as info:
        check_parameter('sim_bridge', 'real_time_factor', -1.0, Allowed(low=0.0, high=100.0))
    text = str(info.value)
    for words in ('sim_bridge.real_time_factor', '-1.0', 'below the minimum',
                  '0 <= x <= 100'):
        assert words in text, text


BAD_PARAMS = [  # node, parameters, words of the message
    ('sim_bridge', {'scenario': str(REPO / 'config/scenarios/pattern01.yaml'),
                    'real_time_factor': -1.0}, 'sim_bridge.real_time_factor = -1.0'),
    ('contact_detector', {'thresholds': [1.5, 1.5, 1.0, 0.5, 0.5, -0.3]},
     'contact_detector.thresholds'),
    ('contact_detector', {'debounce': 0}, 'contact_detector.debounce = 0'),
    ('planner', {'a_x': -100.0}, 'a_x must be a positive number'),
    ('planner', {'method': 'both'}, "planner.method = 'both'"),
    ('teach', {'min_separation': -0.001}, 'teach.min_separation = -0.001'),
    ('recorder', {'queue_depth': 0}, 'recorder.queue_depth = 0'),
]


@pytest.mark.parametrize('node, params, words', BAD_PARAMS,
                         ids=[f'{n}-{list(p)[-1]}' for n, p, _ in BAD_PARAMS])
def test_node_refuses_to_start_with_a_parameter_out_of_range(tmp_path, node, params, words):
    from contact_path_teach.session import free_domain_id, ros_env
    config = yaml.safe_load((REPO / 'config' / f'{node}.yaml').read_text())
    config[node]['ros__parameters'].update(params)
    if node == 'recorder':
        config[node]['ros__parameters']['bag_path'] = str(tmp_path / 'bag')
    params_file = tmp_path / f'{node}.yaml'
    params_file.write_text(yaml.safe_dump(config))
    proc = subprocess.run(
        [sys.executable, '-m', f'contact_path_teach.nodes.{node}', '--ros-args',
         '--params-file', str(params_file)], capture_output=True, text=True, timeout=60,
        env=ros_env(free_domain_id()))
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert words in proc.stderr, proc.stderr
    assert 'Traceback' not in proc.stderr


def test_robot_description_message_gives_the_arm_or_logs_why(monkeypatch, capfd):
    """The real model file gives the 6-joint arm; text that is not MJCF gives None and the
    node's log says why (the node goes on waiting for a usable description)."""
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('description_check', context=context)
    try:
        arm = arm_from_description_message(
            node, String(data=(REPO / 'models' / 'arm6.xml').read_text()))
        assert arm is not None and tuple(arm.joint_names) == JOINTS
        assert arm_from_description_message(node, String(data='robot: arm6')) is None
        assert 'cannot use robot_description: robot_description is not XML' in \
            capfd.readouterr().err
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)
