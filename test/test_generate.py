"""Generated scenarios: any seed gives valid, solvable files (witness re-checked), reproducibly."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np

from contact_path_teach.generate import (
    CLEARANCE,
    KINDS,
    first_parts,
    generate_scenario,
    write_scenarios,
)
from contact_path_teach.scenarios import load_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator
from contact_path_teach.sim.sweep import sweep_path


@settings(max_examples=6, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), index=st.integers(0, 400),
       arm=st.sampled_from(['arm6', 'arm6', 'ur5', 'panda']))
def test_any_seed_gives_a_solvable_scenario(tmp_path_factory, seed, index, arm):
    scenario = generate_scenario(seed, index, arm)
    # round trip through the file format, then check it again from the file alone
    out = tmp_path_factory.mktemp('gen')
    path = out / 'scenario.yaml'
    import yaml
    path.write_text(yaml.safe_dump(scenario.to_dict()))
    loaded = load_scenario(path)
    sim = ArmSimulator(loaded)
    kind = KINDS[index % len(KINDS)]
    taught = sweep_path(sim, loaded.waypoints)
    assert taught.reachable and taught.first_hit is not None
    assert loaded.arm == arm
    assert {p[0] for p in taught.first_parts} <= first_parts(sim, kind)
    witness = np.vstack([loaded.waypoints[:1], loaded.witness, loaded.waypoints[-1:]])
    clear = sweep_path(sim, witness, margin=0.9 * CLEARANCE)
    assert clear.free, 'the witness path is not free: the scenario is not proven solvable'


def test_same_seed_same_files(tmp_path):
    a = write_scenarios(7, 3, tmp_path / 'a')
    b = write_scenarios(7, 3, tmp_path / 'b')
    assert [p.read_text() for p in a] == [p.read_text() for p in b]
    assert [p.name for p in a] == ['gen_s7_000_hand.yaml', 'gen_s7_001_object.yaml',
                                   'gen_s7_002_upper_arm.yaml']
    c = write_scenarios(7, 2, tmp_path / 'c', arm='ur5')
    assert [p.name for p in c] == ['ur5_gen_s7_000_hand.yaml', 'ur5_gen_s7_001_object.yaml']


def test_first_parts_of_the_reference_arm():
    """The bodies each kind must touch first; on the reference arm as before arms were data."""
    from contact_path_teach.scenarios import parse_scenario
    sim = ArmSimulator(parse_scenario({'name': 'f', 'holds_object': True,
                                       'waypoints': [[0.4, 0, 0.3], [0.5, 0, 0.3]]}))
    assert first_parts(sim, 'hand') == {'link6'}
    assert first_parts(sim, 'object') == {'held_object'}
    assert first_parts(sim, 'upper_arm') == {'link2'}
    assert first_parts(sim, 'forearm') == {'link3', 'link4'}
