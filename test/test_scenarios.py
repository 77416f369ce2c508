"""Scenario files: built-ins are valid and well posed; malformed files name the field."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from contact_path_teach.core.errors import ScenarioError
from contact_path_teach.generate import CLEARANCE, first_parts
from contact_path_teach.scenarios import builtin_scenarios, load_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator
from contact_path_teach.sim.sweep import sweep_path


def test_ten_builtin_patterns_cover_the_parts(pattern_paths):
    assert [p.stem for p in builtin_scenarios()] == [f'pattern{i:02d}' for i in range(1, 11)]
    scenarios = [load_scenario(p) for p in pattern_paths]
    parts = [s.expect.get('part') for s in scenarios]
    assert sum(p in ('hand', 'object') for p in parts) >= 3
    assert sum(p == 'arm' for p in parts) >= 4
    assert sum(len(s.obstacles) >= 2 for s in scenarios) >= 2


def test_patterns_are_well_posed(pattern_paths):
    """Start and goal are reachable and free; the taught path touches what it says."""
    for path in pattern_paths:
        sim = ArmSimulator(load_scenario(path))
        wp = sim.scenario.waypoints
        q, excess = sim.arm.ik_tool_down(wp)
        assert np.all(excess < 0) and np.all(sim.arm.within_limits(q)), path.name
        for qi in (q[0], q[-1]):
            sim.data.qpos[sim.qadr] = qi
            mujoco.mj_forward(sim.model, sim.data)
            assert sim.ground_truth() == [], f'{path.name}: start or goal in collision'


ARM_CELLS = sorted((Path(__file__).parents[1] / 'config' / 'scenarios').glob('[ag]*.yaml'))


@pytest.mark.parametrize('path', ARM_CELLS, ids=lambda p: p.stem)
def test_arm_contact_cells_are_well_posed(path):
    """arm01-04 and graze01: start and goal 15 mm clear, the taught path's first
    contact on the part named, the witness path 15 mm clear."""
    scenario = load_scenario(path)
    sim = ArmSimulator(scenario)
    wp = scenario.waypoints
    for p in (wp[0], wp[-1]):
        assert sweep_path(sim, np.array([p, p + 1e-3]), samples=2, margin=0.015).free
    taught = sweep_path(sim, wp)
    link = scenario.expect.get('link', 'held_object' if scenario.expect['part'] == 'object'
                               else 'link6')
    assert taught.first_hit is not None and {p[0] for p in taught.first_parts} == {link}
    witness = np.vstack([wp[:1], scenario.witness, wp[-1:]])
    assert sweep_path(sim, witness, margin=0.015).free


def test_arm_cells_are_not_patterns():
    assert len(ARM_CELLS) == 5 and not set(ARM_CELLS) & set(builtin_scenarios())


@pytest.mark.parametrize('arm', ['ur5', 'panda'])
def test_each_arm_has_ten_patterns_as_designed(arm):
    """The ten patterns of another arm (tools/design_arm_patterns.py): the same kinds of
    contact as the reference arm's; start and goal clear, the taught path's first contact on
    the intended part, the witness path free (checked in MuJoCo)."""
    paths = builtin_scenarios(arm)
    assert [p.stem for p in paths] == [f'pattern{i:02d}' for i in range(1, 11)]
    reference = [load_scenario(p).expect['part'] for p in builtin_scenarios()]
    for path, ref_part in zip(paths, reference):
        scenario = load_scenario(path)
        # pattern09 (box for the hand, pipe for the upper arm) may meet the pipe first on an
        # arm whose upper arm stands over the base (tools/design_arm_patterns.py)
        allowed = {ref_part, 'arm'} if path.stem == 'pattern09' else {ref_part}
        assert scenario.arm == arm and scenario.expect['part'] in allowed, path
        sim = ArmSimulator(scenario)
        pts = scenario.waypoints
        for p in (pts[0], pts[-1]):
            assert sweep_path(sim, np.array([p, p + 1e-3]), samples=2,
                              margin=0.9 * CLEARANCE).free, f'{path}: start or goal'
        taught = sweep_path(sim, pts)
        kind = scenario.expect['part']
        if kind == 'arm':
            kind = sim.spec.part_of_link(scenario.expect['link']).name
        assert taught.first_hit is not None, path
        assert {b for b, _ in taught.first_parts} <= first_parts(sim, kind), path
        witness = np.vstack([pts[:1], scenario.witness, pts[-1:]])
        assert sweep_path(sim, witness, margin=0.9 * CLEARANCE).free, f'{path}: witness'
        # followed in MuJoCo (PD, the arm's thresholds), the first touch is on that part too
        result = sim.follow_path(pts, sim.arm.ik_tool_down(pts[0])[0])
        contact = result.contact
        assert contact is not None and contact.true_part == scenario.expect['part'], path
        assert contact.true_link in first_parts(sim, kind), path


@pytest.mark.parametrize('text, field', [
    ('obstacles: []\n', 'waypoints'),
    ('waypoints: [[0.4, 0, 0.3]]\n', 'at least a start and a goal'),
    ('waypoints: [[0.4, 0, 0.3], [0.5, 0, .nan]]\n', 'not a finite number'),
    ('waypoints: [[0.4, 0, 0.3], [0.4, 0, 0.3]]\n', 'repeat'),
    ('waypoints: [[0.4, 0, 0.3], [0.5, 0]]\n', r'waypoints\[1\]'),
    ('waypoints: [[0.4, 0, 0.3], [0.5, 0, 0.3]]\nobstacles: [{type: cone, position: [0, 0, 0],'
     ' size: [1]}]\n', r'obstacles\[0\].type'),
    ('waypoints: [[0.4, 0, 0.3], [0.5, 0, 0.3]]\nobstacles: [{type: box, position: [0, 0, 0],'
     ' size: [1, 1]}]\n', r'obstacles\[0\].size'),
    ('waypoints: [[0.4, 0, 0.3], [0.5, 0, 0.3]]\nobstacles: [{type: box, position: [0, 0, 0],'
     ' size: [1, 1, -1]}]\n', r'obstacles\[0\].size'),
    ('waypoints: [[0.4, 0, 0.3], [0.5, 0, 0.3]]\ncolour: red\n', 'colour'),
    ('waypoints: [[0.4, 0, 0.3], [0.5, 0, 0.3]]\nholds_object: maybe\n', 'holds_object'),
    ('waypoints: [[0.4, 0, 0.3], [0.5, 0', 'not valid YAML'),
    ('- just\n- a list\n', 'expected a mapping'),
])
def test_malformed_scenario_named(tmp_path, text, field):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ScenarioError, match=field):
        load_scenario(path)


def test_missing_scenario_file(tmp_path):
    with pytest.raises(ScenarioError, match='not found'):
        load_scenario(tmp_path / 'nope.yaml')
