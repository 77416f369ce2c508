"""Safe touches: touch accounting, the point speed limit in MuJoCo, light touches."""

from dataclasses import replace

import numpy as np
import pytest

from contact_path_teach.core.errors import ScenarioError
from contact_path_teach.core.trajectory import retime
from contact_path_teach.runner import load_params, run_session, sim_params_from_mapping
from contact_path_teach.scenarios import load_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator, GroundTruthContact, SimParams
from contact_path_teach.sim.touches import PHASES

# the safe profile's opt-in settings (config/safe.yaml); the default: hand cap, 5 in a row
SAFE = {'speed_limit': 'points', 'debounce_window': 100, 'filter_factor': 0.7}


def _first_follow(name, params):
    scenario = load_scenario(f'config/scenarios/{name}.yaml')
    sim = ArmSimulator(scenario, params)
    q0, _ = sim.arm.ik_tool_down(scenario.waypoints[0])
    return sim, sim.follow_path(scenario.waypoints, q0)


def test_touch_log_follows_one_touch_from_first_step_to_detection():
    sim, result = _first_follow('pattern02', SimParams(**SAFE))
    touches = sim.touches.touches
    assert len(touches) == 1
    t = touches[0]
    assert (t.link, t.part, t.phase) == ('link6', 'hand', 'follow')
    assert t.first_touch_s == pytest.approx(result.first_touch_s)
    assert t.detected_s == pytest.approx(result.contact.sim_time_s)
    assert 0 < t.detection_delay_ms <= 10.0
    series = dict(sim.touches._series[0])
    assert t.force_at_detection_n == pytest.approx(series[t.detected_s])
    assert t.max_undetected_force_n == pytest.approx(
        max(f for s, f in series.items() if s < t.detected_s - 1e-9))
    assert t.first_force_n == series[t.first_touch_s] > 0
    assert t.peak_force_n == max(series.values())
    # the hand reaches it at the reference's speed there (the point limit slowed it from
    # 0.05 m/s), head-on (pattern02 comes down on a box)
    followed = result.trajectory
    k = int(round((t.first_touch_s - result.t_log[0]) / sim.dt))
    assert t.speed_mps == pytest.approx(np.gradient(followed.s, sim.dt)[k], rel=0.15)
    assert t.speed_mps < 0.045
    assert 0.5 < t.normal_speed_mps / t.speed_mps <= 1.0
    assert 0.5 < t.effective_mass_kg < 20.0
    summary = sim.touches.summary()
    assert summary['max_touch_force_n'] == t.peak_force_n
    assert summary['undetected_touches'] == 0


def test_a_detection_is_given_to_the_touches_of_its_moment_only():
    sim, _ = _first_follow('pattern02', SimParams(**SAFE))
    log = sim.touches
    log.clear()
    body = sim.model.body('link6').id
    geom = sim.model.geom('link6_geom').id

    def touch(t, force):
        return [GroundTruthContact('link6', 6, 'hand', 'box', [0.5, 0.0, 0.2], force, t,
                                   [0.0, 0.0, -1.0], body, geom)]

    qvel = np.zeros(sim.model.nv)
    for k in range(3):                                       # 1.000 .. 1.002 s
        log.record(1.0 + k * 1e-3, 'follow', touch(1.0 + k * 1e-3, 5.0 + k), sim.model,
                   sim.data, qvel)
    log.record(1.2, 'follow', touch(1.2, 20.0), sim.model, sim.data, qvel)   # a new touch
    log.detected(1.3)                                        # 100 ms after the second
    assert len(log.touches) == 2
    assert log.touches[0].detected_s is None                  # ended 298 ms before
    assert log.touches[1].detected_s == pytest.approx(1.3)
    assert log.touches[1].force_at_detection_n == 0.0        # over by then (a bounce)
    assert log.touches[1].max_undetected_force_n == 20.0
    assert log.summary()['undetected_touches'] == 1
    assert log.summary()['max_detection_after_check_force_ms'] == pytest.approx(100.0)


def test_the_hand_cap_lets_the_upper_arm_press_over_the_limit_the_point_limit_does_not():
    """arm01: the hand drawn in lifts the upper arm into a beam. Capping the hand speed
    leaves it over the limit (65.4 N at 65 N, 32.2 N at 30 N, measured); every point under
    its own permissible speed keeps it under (35.0 N, 16.3 N)."""
    for limit in (65.0, 30.0):
        sim, _ = _first_follow('arm01', SimParams(force_limit_n=limit))
        hand = max(t.peak_force_n for t in sim.touches.touches)
        sim, result = _first_follow('arm01', SimParams(force_limit_n=limit, **SAFE))
        points = max(t.peak_force_n for t in sim.touches.touches)
        assert hand > limit > points, (limit, hand, points)
        assert result.contact is not None and result.contact.true_link == 'link2'


def test_returns_and_retracts_are_timed_under_the_point_limit():
    params = SimParams(force_limit_n=30.0, **SAFE)
    sim, result = _first_follow('pattern04', params)
    assert result.contact is not None
    followed = result.trajectory
    k = result.backed_off_to + 1
    plain = retime(np.vstack([sim.joint_positions()[None], followed.q[:k][::-1]]),
                   np.vstack([sim.hand_position()[None], followed.x[:k][::-1]]),
                   params.return_speed, sim.dt, params.ramp_s)
    t0 = sim.time
    sim.return_to_start(followed, result)
    assert sim.time - t0 > plain.duration * 1.2               # slower than 0.1 m/s throughout
    assert np.linalg.norm(sim.hand_position() - followed.x[0]) < 2e-3
    assert all(t.phase != 'return' for t in sim.touches.touches)


def test_a_grazing_touch_is_caught_by_the_windowed_debounce():
    """graze01: the held box bounces along a fixture (contacts of 1-2 ms every 20-50 ms,
    each lifting |tau_c| over a threshold for one sample): 5 samples in a row take 527 ms
    (measured), 5 within 100 samples 45 ms. The force stays light throughout."""
    sim, consecutive = _first_follow('graze01', SimParams(speed_limit='off'))
    slow = consecutive.contact.sim_time_s - sim.touches.touches[0].first_touch_s
    light = max(t.peak_force_n for t in sim.touches.touches)
    sim, windowed = _first_follow('graze01', SimParams(**{**SAFE, 'speed_limit': 'off'}))
    fast = windowed.contact.sim_time_s - sim.touches.touches[0].first_touch_s
    assert slow > 0.4 and fast < 0.1
    assert windowed.contact.true_part == 'object'
    assert light < 10.0 and max(t.peak_force_n for t in sim.touches.touches) < 10.0


def test_report_gives_every_touch_and_each_contact_its_touch():
    report, result = run_session(load_scenario('config/scenarios/pattern02.yaml'), 'joint')
    assert report['sim_parameters']['speed_limit'] == 'hand'          # the default
    report, result = run_session(load_scenario('config/scenarios/pattern02.yaml'), 'joint',
                                 sim_params=replace(load_params()[1], **SAFE))
    assert report['touch_summary']['touches'] == len(report['touches']) >= 1
    for c in report['contacts']:
        touch = c['touch']
        assert touch is not None and touch['detected_s'] == pytest.approx(c['sim_time_s'])
        assert touch['first_touch_s'] < touch['detected_s']
        assert touch['peak_force_n'] >= touch['force_at_detection_n'] > 0
    assert report['sim_parameters']['speed_limit'] == 'points'


@pytest.mark.parametrize('field, value', [('speed_limit', 'fast'), ('touch_point_stations', 0),
                                          ('debounce_window', 3), ('fast_factor', 0.5),
                                          ('contact_damping_rate', -1.0),
                                          ('contact_normal_cone_deg', 95.0)])
def test_bad_speed_limit_parameters_are_named(field, value):
    with pytest.raises(ScenarioError, match=f'x.yaml: sim: .*{field}'):
        sim_params_from_mapping({field: value}, 'x.yaml: sim')


def test_the_earlier_cap_is_still_selectable():
    params = sim_params_from_mapping({'speed_limit': 'hand', 'force_limit_n': 30.0})
    sim, result = _first_follow('pattern04', params)
    followed = result.trajectory
    assert np.max(np.diff(followed.s)) / followed.dt <= 30.0 / 1200.0 * 1.001
    off = replace(params, speed_limit='off')
    sim, result = _first_follow('pattern04', off)
    assert result.trajectory.duration < followed.duration


def test_in_process_loop_keeps_both_sides_report_keys():
    """The follower (core/follower.py) times the paths under
    the point limit, the touch log is filled where MuJoCo steps (sim/controlled_arm.py) with
    the follower's phases, and the report has the session keys and the touch keys."""
    report, result = run_session(load_scenario('config/scenarios/pattern04.yaml'), 'joint',
                                 sim_params=replace(load_params()[1], **SAFE))
    for key in ('touches', 'touch_summary', 'stops', 'per_obstacle', 'part_agreement'):
        assert key in report, key
    assert report['touches'] and {t['phase'] for t in report['touches']} <= set(PHASES)
    assert any(t['phase'] == 'follow' for t in report['touches'])
    assert report['touch_summary']['undetected_touches'] == 0 or \
        report['touch_summary']['max_undetected_force_n'] < 10.0
    for c in report['contacts']:
        assert c['touch'] is not None and c['true_obstacle'] is not None
    follower = result.follower
    assert follower.params.speed_limit == 'points' and follower.speed_limit is not None


def test_touch_safety_bench_set_overrides_every_configuration():
    """bench/touch_safety.py --set: a sim parameter on top of each configuration, results
    kept apart by name; a key that is not a sim parameter is refused by name."""
    bench = _bench('touch_safety')
    sets = bench.parse_sets(['contact_normal_cone_deg=45', 'fast_factor=3'])
    assert sets == {'contact_normal_cone_deg': 45, 'fast_factor': 3}
    assert bench.config_key('safe', sets) == 'safe[contact_normal_cone_deg=45][fast_factor=3]'
    assert bench.config_key('safe', {}) == 'safe'
    _, base = load_params()
    p = bench.params_for('safe', 30.0, base, sets)
    assert (p.force_limit_n, p.speed_limit, p.contact_normal_cone_deg, p.fast_factor,
            p.debounce_window) == (30.0, 'points', 45, 3, 100)
    assert bench.params_for('default', 65.0, base).speed_limit == base.speed_limit == 'hand'
    for bad in (['contact_cone=45'], ['contact_normal_cone_deg']):
        with pytest.raises(SystemExit, match='expected KEY=VALUE'):
            bench.parse_sets(bad)
    with pytest.raises(SystemExit, match='--limit'):
        bench.parse_sets(['force_limit_n=30'])


def _bench(name):
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parents[2] / 'bench' / f'{name}.py'
    spec = importlib.util.spec_from_file_location(f'{name}_under_test', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_obstacle_on_a_spring_mount_bounds_the_toggle():
    """bench/compliant_obstacles.py: ArmSimulator's edit_scene mounts arm04's column on
    three 25 N/mm slide joints for MuJoCo alone; the arm's joints keep their addresses, the
    column gives way under the touch, and the toggle that presses 472 N against the rigid
    column (the default profile) stays under 10 N: the spring, not the normal mass, sets the
    force (F = v sqrt(m k))."""
    bench = _bench('compliant_obstacles')
    scenario = load_scenario('config/scenarios/arm04.yaml')
    rigid = ArmSimulator(scenario, SimParams())
    sprung = ArmSimulator(scenario, SimParams(), edit_scene=bench.mount_obstacles(25e3, 0.5))
    assert sprung.model.nq == rigid.model.nq + 3
    assert list(sprung.qadr) == list(rigid.qadr) and list(sprung.tau_adr) == list(rigid.tau_adr)
    assert sprung.model.geom('obstacle/column').bodyid == sprung.model.body('mount0').id
    hard = bench.first_pass('config/scenarios/arm04.yaml', SimParams(), None, 0.5)
    soft = bench.first_pass('config/scenarios/arm04.yaml', SimParams(), 25e3, 0.5)
    assert hard['detected'] and soft['detected']
    assert hard['peak_force_n'] > 200.0 > 10.0 > soft['peak_force_n'] > 1.0
    with pytest.raises(ValueError, match='no obstacle'):
        bench.mount_obstacles(25e3, 0.5)('<mujoco><worldbody></worldbody></mujoco>')
