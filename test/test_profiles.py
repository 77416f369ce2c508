"""The paper profile and the list of extensions (profiles.py), and what the new terms do on a
recorded case where the old cost leaves the path where the arm touches again."""

from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

from contact_path_teach import profiles
from contact_path_teach.arms import load_arm
from contact_path_teach.cli import main
from contact_path_teach.core.costs import CostParams
from contact_path_teach.core.errors import ScenarioError
from contact_path_teach.core.teaching import CorrectionPlanner
from contact_path_teach.profiles import EXTENSIONS, Extension, profile, settings
from contact_path_teach.runner import load_params
from contact_path_teach.scenarios import load_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator, SimParams

DATA = Path(__file__).resolve().parent / 'data'
# the default of commit 9a52276: its extensions, none of the newer ones
BEFORE_14 = ['inverse_dynamics', 'backoff', 'speed_cap', 'batch_search', 'g6_limits',
             'feasibility_retries', 'repeats']


def test_every_extension_switches_real_parameters():
    cost_names = {f.name for f in fields(CostParams)}
    sim_names = {f.name for f in fields(SimParams)}
    default = settings()
    for ext in EXTENSIONS:
        assert ext.needs == () or set(ext.needs) <= {e.name for e in EXTENSIONS}
        for key, value in ext.off.items():
            section, _, name = key.partition('.')
            assert key == 'optimizer' or name in {'costs': cost_names, 'sim': sim_names}[section]
            now = default.optimizer if key == 'optimizer' else \
                getattr(default.cost if section == 'costs' else default.sim, name)
            if ext.opt_in:      # off in the default, on in the safe profile
                assert now == value, f'{ext.name}: opt-in but the default has {key} = {now!r}'
                assert ext.on[key] != value
            else:
                assert now != value, f'{ext.name}: the default already has {key} = {value!r}'


def test_paper_profile_is_the_papers_method_and_the_shipped_file():
    paper = profile('paper')
    c, s = paper.cost, paper.sim
    assert paper.optimizer == 'nelder-mead-paper' and paper.extensions_on == ()
    assert (c.alpha_limits, c.repeat_gain, c.alpha_body, c.alpha_tabu) == (0, 0, 0, 0)
    assert c.feasibility_retries == 0 and not c.free_space
    assert s.estimator == 'gravity' and s.backoff_m == 0.0
    assert s.for_arm(load_arm()).speed_cap() > 1e3
    # Table 1 untouched
    table1 = CostParams()
    for name in ('alpha', 'a_x', 'gamma_x', 'sigma_x', 'a_theta', 'a_m', 'n_q',
                 'max_corrections'):
        assert getattr(c, name) == getattr(table1, name)
    shipped = load_params(profiles.profile_file('paper'))
    assert profiles.same_settings(profiles.Settings(*shipped, 'nelder-mead-paper'), paper)
    default = profile('default')
    assert profiles.same_settings(profiles.Settings(*load_params(), 'batch-search'), default)


def test_safe_profile_is_the_default_with_the_opt_in_extensions_and_the_shipped_file():
    safe, default = profile('safe'), profile('default')
    assert safe.label() == 'safe' and default.label() == 'default'
    assert set(safe.extensions_on) - set(default.extensions_on) == \
        {'point_speed_limit', 'windowed_debounce', 'low_pass'}
    assert (safe.sim.speed_limit, safe.sim.debounce_window, safe.sim.filter_factor) == \
        ('points', 100, 0.7)
    assert (default.sim.speed_limit, default.sim.debounce_window,
            default.sim.filter_factor) == ('hand', 5, 0.0)
    assert safe.cost == default.cost and safe.optimizer == default.optimizer
    shipped = load_params(profiles.profile_file('safe'))
    assert profiles.same_settings(profiles.Settings(*shipped, 'batch-search'), safe)


def test_an_extension_brings_what_it_needs_and_a_new_one_joins():
    s = settings(['free_space'])
    assert set(s.extensions_on) == {'free_space', 'body_cost'}
    assert s.cost.alpha_body > 0 and s.cost.free_space and s.cost.alpha_limits == 0
    with pytest.raises(ScenarioError, match='unknown extension'):
        settings(['no_such_thing'])
    ext = Extension('test_only_slow_hand', 'a slower hand', {'sim.hand_speed': 0.05})
    before = list(EXTENSIONS)
    try:
        profiles.register(ext)
        with pytest.raises(ValueError, match='already'):
            profiles.register(ext)
        profiles.EXTENSIONS[-1] = Extension(ext.name, ext.what, {'sim.return_speed': 0.05})
        assert profile('paper').sim.return_speed == 0.05       # off in the paper ...
        assert profile('default').sim.return_speed == 0.10     # ... on in the default
    finally:
        profiles.EXTENSIONS[:] = before


def test_cli_profile_paper_runs_the_papers_optimizer(tmp_path, capsys):
    report = tmp_path / 'r.json'
    assert main(['run', 'config/scenarios/pattern02.yaml', '--profile', 'paper',
                 '--report', str(report), '--no-plots']) == 0
    out = capsys.readouterr().out
    assert '[joint, nelder-mead-paper]' in out
    import json
    data = json.loads(report.read_text())
    assert data['sim_parameters']['estimator'] == 'gravity'
    assert data['cost_parameters']['alpha_body'] == 0.0


def test_new_terms_move_the_path_out_of_where_the_old_cost_left_it():
    """Generated scenario seed 1 #16: the hand touches a hanging post from below. The cost of
    before (hand space, G1..G6) moves the hand 18 cm down and sideways - out of the hand
    contact's cost, but the forearm, above the hand, runs into the same post (MuJoCo). With
    the body cost (every part of the arm keeps off the post's estimate) the corrected path
    reaches the goal without a touch."""
    scenario = load_scenario(DATA / 'gen_s1_016_hand.yaml')
    outcome = {}
    for label, on in (('before', BEFORE_14), ('now', None)):
        chosen = settings(on)
        sim = ArmSimulator(scenario, chosen.sim)
        planner = CorrectionPlanner(sim.arm, scenario.waypoints, chosen.cost, 'joint',
                                    chosen.optimizer)
        first = sim.follow_path(planner.points, planner.q_start).contact
        assert first is not None and first.part == 'hand' and first.true_obstacle == 'obstacle'
        correction = planner.add_contact(first)
        outcome[label] = (sim.follow_path(planner.points, planner.q_start), correction)
    again, _ = outcome['before']
    assert not again.reached
    assert again.contact.true_obstacle == 'obstacle'
    assert again.contact.true_link in ('link3', 'link4')            # the forearm line
    run, correction = outcome['now']
    assert run.reached and run.contact is None
    assert correction.terms['G7'] < 0.5 * profiles.settings().cost.alpha_body
    # the body cost is what tells the two apart: the path of before pays it
    chosen = settings()
    sim = ArmSimulator(scenario, chosen.sim)
    planner = CorrectionPlanner(sim.arm, scenario.waypoints, chosen.cost)
    planner.contacts = [first]
    obj = planner.objective()
    before_points = outcome['before'][1].points
    assert obj.terms(before_points[1:-1].ravel())['G7'] > 2 * correction.terms['G7']


def test_g8_keeps_off_a_path_that_touched(arm):
    from contact_path_teach.core.costs import PathObjective
    taught = np.array([[0.45, -0.2, 0.3], [0.45, 0.0, 0.35], [0.45, 0.2, 0.3]])
    params = CostParams(alpha_limits=0.0)
    obj = PathObjective(arm, params, taught, [], touched=[taught])
    assert obj.terms(obj.v_init)['G8'] == pytest.approx(1.0)
    # 2 cm RMS away (one via point moved 2 cm): exp(-1/2)
    moved = obj.v_init + np.array([0.02, 0.0, 0.0])
    assert obj.terms(moved)['G8'] == pytest.approx(np.exp(-0.5), rel=1e-9)
    t = obj.terms(moved)
    base = PathObjective(arm, params, taught, []).terms(moved)
    assert t['L'] - base['L'] == pytest.approx(params.alpha_tabu * np.exp(-0.5), rel=1e-9)


@pytest.mark.parametrize('data, field', [
    ({'free_space': 1}, 'free_space'),
    ({'push_direction': 'yes'}, 'push_direction'),
    ({'feasibility_retries': 3}, 'feasibility_retries'),
    ({'alpha_body': -1.0}, 'alpha_body'),
    ({'body_radius': 0.0}, 'body_radius'),
])
def test_bad_extension_parameters_named(data, field):
    with pytest.raises(ScenarioError, match=field):
        CostParams.from_mapping(data)


def test_ablation_adds_the_opt_in_extensions_to_the_default():
    """bench/ablation.py: opt-in extensions are not in the default, so it adds them to it
    (``default + X``) instead of taking them away, and names the sets it ran against it."""
    import importlib.util
    path = Path(__file__).resolve().parents[1] / 'bench' / 'ablation.py'
    spec = importlib.util.spec_from_file_location('ablation_under_test', path)
    ablation = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ablation)
    configs = dict(ablation.configurations())
    default = profiles.default_extensions()
    assert set(configs['default']) == default
    for name in ('point_speed_limit', 'windowed_debounce', 'low_pass'):
        assert f'default - {name}' not in configs
        assert set(configs[f'default + {name}']) == default | {name}
        assert configs[f'paper + {name}'] == [name]
    assert 'point_speed_limit' not in default and 'body_cost' in default
    assert ablation._shown(default | {'low_pass'}, default) == 'all + low_pass'
    assert ablation._shown(default - {'tabu'}, default) == 'all but tabu'
    assert ablation._shown({'tabu'}, default) == 'tabu'
    chosen = settings(configs['default + point_speed_limit'])
    assert chosen.sim.speed_limit == 'points' and chosen.sim.debounce_window == 5
