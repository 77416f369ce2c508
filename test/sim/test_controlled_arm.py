"""The MuJoCo arm behind the joint_trajectory_controller (sim/controlled_arm.py) and the
in-process loop over it, against ArmSimulator's own follower."""

from dataclasses import replace

import numpy as np
import pytest

from contact_path_teach.core.follower import FollowerParams, PathFollower
from contact_path_teach.core.monitor import ContactMonitor
from contact_path_teach.runner import load_params
from contact_path_teach.scenarios import load_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator
from contact_path_teach.sim.controlled_arm import ControlledArm


def _first_contact(scenario, point_period_s, joint_names=None):
    """The first contact of the taught path through the controller, as the loop finds it."""
    _, params = load_params()
    sim = ArmSimulator(scenario, params)
    params = sim.params                      # with the arm's gains and thresholds
    arm = ControlledArm(sim, joint_names)
    q0 = sim.arm.ik_tool_down(scenario.waypoints[0])[0]
    arm.reset(q0)
    monitor = ContactMonitor(sim.arm, params.thresholds, params.debounce, params.estimator,
                             scenario.holds_object, torque_source=params.torque_source,
                             **params.monitor_options())
    fparams = replace(FollowerParams.from_sim(params), point_period_s=point_period_s)
    # the follower names the model's joints in model order; the controller takes them by name
    # in its own order
    # timed as ArmSimulator.follow times it (the point speed limit)
    limit = sim.speed_limiter.path_speed_limits if sim.speed_limiter is not None else None
    follower = PathFollower(sim.arm, sim.dt, fparams, send=arm.command, speed_limit=limit)
    found = []

    def on_sample(stamp, q, qd, tau_s):
        follower.on_joint_state(stamp, q)
        contact = monitor.update(stamp, q, qd, tau_s)
        if contact is not None and not found:
            found.append(contact)
            follower.on_contact(stamp, contact.theta, monitor.onset_ns)

    follower.on_joint_state(arm.last_sample[0], arm.last_sample[1])
    follower.on_points(scenario.waypoints)
    monitor.arm_attempt(follower.attempts[0].start_ns)
    arm.run(on_sample)
    return found[0], arm


@pytest.fixture(scope='module')
def pattern01():
    return load_scenario('config/scenarios/pattern01.yaml')


@pytest.fixture(scope='module')
def reference_contact(pattern01):
    """ArmSimulator.follow_path: the dense reference tracked directly, detector inside."""
    _, params = load_params()
    sim = ArmSimulator(pattern01, params)
    return sim.follow_path(pattern01.waypoints,
                           sim.arm.ik_tool_down(pattern01.waypoints[0])[0]).contact


def test_through_the_controller_the_arm_does_what_the_simulator_does(pattern01,
                                                                     reference_contact):
    # a point at every 1 ms reference sample: the controller's reference is the dense one
    # (cubic Hermite hits its knots exactly), so the same physics gives the same contact
    contact, arm = _first_contact(pattern01, 0.001)
    assert contact.sim_time_s == pytest.approx(reference_contact.sim_time_s, abs=1e-9)
    np.testing.assert_array_equal(contact.theta, reference_contact.theta)
    np.testing.assert_array_equal(contact.tau, reference_contact.tau)
    assert all(c.accepted for c in arm.commands)
    # a point every 10 ms (the default): interpolated in between, the same contact sample
    coarse, _ = _first_contact(pattern01, 0.01)
    assert coarse.sim_time_s == pytest.approx(reference_contact.sim_time_s, abs=1e-9)
    np.testing.assert_allclose(coarse.theta, reference_contact.theta, atol=1e-6)
    assert coarse.part == reference_contact.part


def test_joints_matched_by_name_in_any_order(pattern01, reference_contact):
    names = list(reversed(ArmSimulator(pattern01).arm.joint_names))
    contact, arm = _first_contact(pattern01, 0.001, names)
    assert arm.joint_names == tuple(names)
    np.testing.assert_array_equal(contact.theta, reference_contact.theta)


def test_a_rejected_trajectory_is_logged_and_the_arm_holds(pattern01):
    from contact_path_teach.core.controller import TrajectoryCommand
    sim = ArmSimulator(pattern01)
    arm = ControlledArm(sim)
    q0 = sim.arm.ik_tool_down(pattern01.waypoints[0])[0]
    arm.reset(q0)
    bad = TrajectoryCommand(tuple(sim.arm.joint_names), [0, 1_000_000],
                            np.vstack([q0, q0 + 0.1]), np.vstack([q0 * 0, q0 * 0 + 1.0]))
    assert not arm.command(bad)
    assert 'Velocity of last trajectory point' in arm.commands[-1].reason
    assert not arm.active and arm.run() == 0
    np.testing.assert_allclose(sim.joint_positions(), q0, atol=1e-4)
