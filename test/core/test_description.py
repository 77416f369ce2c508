"""One description drives Pinocchio and MuJoCo on every arm; robot_description is URDF."""

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from contact_path_teach.arms import arm_names, find_arm_for_robot, load_arm
from contact_path_teach.core.errors import ModelError, ScenarioError
from contact_path_teach.core.robot import ArmModel
from contact_path_teach.description import robot_description_urdf, urdf_from_mjcf
from contact_path_teach.nodes.common import arm_from_description
from contact_path_teach.scenarios import parse_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator

ARMS = ('arm6', 'ur5', 'panda')


def _scenario(arm, holds=True):
    return parse_scenario({'name': 'd', 'arm': arm, 'holds_object': holds,
                           'waypoints': [[0.45, -0.2, 0.3], [0.45, 0.2, 0.3]]})


def test_builtin_arms():
    assert set(ARMS) <= set(arm_names())
    assert find_arm_for_robot('ur5').name == 'ur5'
    assert find_arm_for_robot('cpt_arm6_pattern01').name == 'arm6'     # a scene MJCF's name
    with pytest.raises(ModelError, match='no arm file for robot'):
        find_arm_for_robot('kuka_iiwa')
    with pytest.raises(ScenarioError, match='unknown arm'):
        load_arm('nonesuch')


@pytest.mark.parametrize('arm', ARMS)
@pytest.mark.parametrize('holds', [False, True])
def test_pinocchio_and_mujoco_agree(arm, holds):
    """FK of the hand, its Jacobian and the gravity torque of the planner's model against the
    simulator's, from the one description (URDF arms: the URDF text; arm6: its MJCF)."""
    sim = ArmSimulator(_scenario(arm, holds))
    m, d = sim.model, sim.data
    model = sim.arm
    rng = np.random.default_rng(2)
    site = m.site(model.hand_site).id
    for _ in range(15):
        q = model.home + rng.uniform(-0.6, 0.6, model.nq)
        q = np.clip(q, model.lower, model.upper)
        d.qpos[sim.qadr] = q
        d.qvel[:] = 0
        mujoco.mj_forward(m, d)
        np.testing.assert_allclose(model.hand_position(q), d.site_xpos[site], atol=1e-9)
        jacp = np.zeros((3, m.nv))
        mujoco.mj_jacSite(m, d, jacp, None, site)
        np.testing.assert_allclose(model.hand_jacobian(q), jacp[:, sim.vadr], atol=1e-9)
        # at rest qfrc_bias is the gravity torque (URDF inertias pass MuJoCo's import to 1e-6)
        np.testing.assert_allclose(model.gravity(q), d.qfrc_bias[sim.vadr], atol=1e-4)
    mass = sum(model.model.inertias[j].mass for j in range(1, model.model.njoints))
    moving = sum(m.body_mass[b] for b in range(m.nbody) if m.body_weldid[b] != 0)
    assert mass == pytest.approx(moving, rel=1e-6)     # MuJoCo gives massless links ~1e-6 kg
    assert (model.held_object_length > 0) == holds


@pytest.mark.parametrize('arm', ARMS)
def test_robot_description_is_urdf_and_gives_the_same_arm(arm):
    sim = ArmSimulator(_scenario(arm))
    text = sim.robot_description
    root = ET.fromstring(text)
    assert root.tag == 'robot' and root.get('name') == load_arm(arm).robot_name
    links = {link.get('name') for link in root.iter('link')}
    assert 'held_object' in links and sim.arm.hand_site in links
    fixed = {j.get('name') for j in root.iter('joint') if j.get('type') == 'fixed'}
    assert set(load_arm(arm).locked_joints) <= fixed           # fingers locked (Panda)
    again = arm_from_description(text)                          # what the nodes build
    rng = np.random.default_rng(5)
    for _ in range(10):
        q = np.clip(sim.arm.home + rng.uniform(-0.5, 0.5, sim.n), sim.arm.lower, sim.arm.upper)
        qd, qdd = rng.uniform(-1, 1, sim.n), rng.uniform(-2, 2, sim.n)
        np.testing.assert_allclose(again.hand_position(q), sim.arm.hand_position(q), atol=1e-12)
        np.testing.assert_allclose(again.inverse_dynamics(q, qd, qdd),
                                   sim.arm.inverse_dynamics(q, qd, qdd), atol=1e-9)
    np.testing.assert_allclose(again.rotor_inertia, sim.arm.rotor_inertia)


def test_reference_urdf_is_the_mjcf_arm():
    """models/arm6.urdf is tools/mjcf_to_urdf.py's output, with the MJCF's kinematics,
    inertias and limits."""
    spec = load_arm('arm6')
    assert spec.urdf.read_text() == urdf_from_mjcf(spec.mjcf, spec), \
        'models/arm6.urdf is stale: python tools/mjcf_to_urdf.py > models/arm6.urdf'
    mjcf = ArmModel(spec.mjcf, spec=spec)
    urdf = ArmModel.from_urdf(robot_description_urdf(spec, holds_object=True), spec)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = rng.uniform(mjcf.lower, mjcf.upper)
        np.testing.assert_allclose(urdf.joint_origins(q), mjcf.joint_origins(q), atol=1e-12)
        np.testing.assert_allclose(urdf.gravity(q), mjcf.gravity(q), atol=1e-12)
        pin.crba(urdf.model, urdf.data, q)
        pin.crba(mjcf.model, mjcf.data, q)
        np.testing.assert_allclose(np.triu(urdf.data.M), np.triu(mjcf.data.M), atol=1e-12)
    np.testing.assert_allclose(urdf.lower, mjcf.lower)
    np.testing.assert_allclose(urdf.effort_limit, [150, 150, 80, 30, 30, 15])


def test_a_missing_urdf_package_or_file_is_named(tmp_path):
    bad = tmp_path / 'bad_arm.yaml'
    bad.write_text(load_arm('ur5').source and open(load_arm('ur5').source).read().replace(
        'robots/ur_description/urdf/ur5_robot.urdf', 'robots/nowhere.urdf'))
    with pytest.raises(ModelError, match='nowhere.urdf'):
        load_arm(bad)
    bad.write_text(open(load_arm('ur5').source).read().replace(
        'urdf_package: example-robot-data', 'urdf_package: no-such-robot-data'))
    with pytest.raises(ModelError, match='no-such-robot-data'):
        load_arm(bad)
