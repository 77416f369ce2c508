"""Sensor noise (realistic level) and the contact force limit (sim/arm_sim.py)."""

from dataclasses import replace

import numpy as np
import pytest

from contact_path_teach.arms import load_arm
from contact_path_teach.core.errors import ScenarioError
from contact_path_teach.core.trajectory import path_trajectory
from contact_path_teach.runner import run_session, sim_params_from_mapping
from contact_path_teach.scenarios import load_scenario, parse_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator, SimParams

# bench/noise_and_force.py gives the sources: 0.01 deg encoder quantisation, cobot torque sensor
REALISTIC = SimParams(angle_noise_rad=5e-5, torque_noise_nm=0.03, noise_seed=3)
FREE = parse_scenario({'name': 'free', 'holds_object': True, 'obstacles': [],
                       'waypoints': [[0.45, -0.35, 0.3], [0.55, 0.0, 0.35], [0.25, 0.45, 0.2],
                                     [-0.2, 0.4, 0.45]]})


def _first_follow(scenario, params):
    sim = ArmSimulator(scenario, params)
    q0, _ = sim.arm.ik_tool_down(scenario.waypoints[0])
    sim.reset(q0)
    traj = path_trajectory(sim.arm, scenario.waypoints, params.hand_speed, sim.dt, q0)
    return sim, traj, sim.follow(traj, sim.params.detector())     # the shipped detector


def test_realistic_noise_raises_no_false_contact_in_free_motion():
    sim, traj, result = _first_follow(FREE, REALISTIC)
    assert traj.duration > 20.0                        # a stretch: 20 000 noisy samples
    assert result.contact is None and result.reached


def test_the_free_motion_check_can_fail():
    """Ten times the realistic torque noise does raise a contact: the detector is not blind."""
    _, _, result = _first_follow(FREE, replace(REALISTIC, torque_noise_nm=0.3))
    assert result.contact is not None and result.contact.true_part is None


def test_real_contact_still_detected_with_realistic_noise():
    scenario = load_scenario('config/scenarios/pattern02.yaml')
    _, _, result = _first_follow(scenario, REALISTIC)
    contact = result.contact
    assert contact is not None and contact.true_part == 'hand' == contact.part
    delay_ms = (contact.sim_time_s - result.first_touch_s) * 1e3
    assert 0 < delay_ms <= 10.0


def test_pattern_solved_with_realistic_noise():
    report, result = run_session(load_scenario('config/scenarios/pattern06.yaml'), 'joint',
                                 sim_params=REALISTIC)
    assert report['success'], report['reason']
    assert all(c.true_part is not None for c in result.contacts)   # every contact was real


def test_low_force_limit_keeps_the_peak_force_under_it():
    """pattern04's upper arm meets its pipe at 58 N uncapped; a 30 N limit caps the hand
    speed (``speed_limit: hand``, the hand cap; the point limit: test_touch_safety).

    Tolerance: 5 % over the limit (the cap uses the worst impact force per speed measured on
    the built-in patterns, 1200 N s/m, and pattern04 is that worst case).
    """
    scenario = load_scenario('config/scenarios/pattern04.yaml')
    limit = 30.0
    _, _, off = _first_follow(scenario, SimParams(speed_limit='off', backoff_m=0.0))
    assert off.contact is not None and off.peak_contact_force_n > 1.5 * limit
    sim, traj, capped = _first_follow(scenario, SimParams(force_limit_n=limit,
                                                          speed_limit='hand'))
    assert capped.contact is not None and capped.contact.true_part == 'arm'   # still detected
    assert capped.peak_contact_force_n <= 1.05 * limit
    followed = capped.trajectory
    assert np.max(np.diff(followed.s)) / followed.dt <= limit / 1200.0 * 1.001
    np.testing.assert_allclose(followed.x[-1], traj.x[-1], atol=1e-9)   # same path, slower


def test_default_limit_leaves_the_default_speed_alone():
    params = SimParams().for_arm(load_arm('arm6'))
    assert params.speed_cap() >= params.hand_speed


def test_retract_after_a_stop_and_return_from_there():
    scenario = load_scenario('config/scenarios/pattern02.yaml')
    sim, _, result = _first_follow(scenario, SimParams())
    assert result.contact is not None
    traj = result.trajectory                  # as followed (retimed by the speed limit)
    back = result.backed_off_to
    assert back is not None and back < result.stop_index
    backed = traj.s[result.stop_index - 1] - traj.s[back]
    assert 0.004 <= backed <= 0.0051
    assert np.linalg.norm(sim.hand_position() - traj.x[back]) < 1e-3
    assert sim.ground_truth() == []                    # no longer pressing
    sim.return_to_start(traj, result)
    assert np.linalg.norm(sim.hand_position() - traj.x[0]) < 2e-3


@pytest.mark.parametrize('value', [0.0, -5.0, float('nan'), float('inf')])
def test_force_limit_must_be_positive_and_finite(value):
    with pytest.raises(ValueError, match='force_limit_n'):
        ArmSimulator(FREE, SimParams(force_limit_n=value))
    if np.isfinite(value) and value >= 0:
        with pytest.raises(ScenarioError, match='x.yaml: sim: force_limit_n'):
            sim_params_from_mapping({'force_limit_n': value}, 'x.yaml: sim')
