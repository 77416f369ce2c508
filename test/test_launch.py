"""launch/teaching.launch.py and `contact-path-teach session` start the same nodes with the
same parameters. launch and launch_ros are not wheels: the launch file runs here against
stand-ins of the few launch classes it uses, which record what it asks for."""

from __future__ import annotations

import importlib.util
from pathlib import Path
import sys
import types

import pytest
import yaml

from contact_path_teach import share_path
from contact_path_teach.launch_table import LAUNCH_ARGUMENTS, NODE_NAMES

REPO = Path(__file__).resolve().parents[1]
LAUNCH_FILE = REPO / 'launch' / 'teaching.launch.py'


class _Recorded:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


class _Configuration:
    def __init__(self, name):
        self.name = name

    def perform(self, context):
        return context.launch_configurations[self.name]


def _load_launch_file(monkeypatch):
    """The launch file as a module, against stand-ins of launch, launch_ros and the index."""
    modules = {
        'launch': types.ModuleType('launch'),
        'launch.actions': types.ModuleType('launch.actions'),
        'launch.substitutions': types.ModuleType('launch.substitutions'),
        'launch_ros': types.ModuleType('launch_ros'),
        'launch_ros.actions': types.ModuleType('launch_ros.actions'),
        'ament_index_python': types.ModuleType('ament_index_python'),
        'ament_index_python.packages': types.ModuleType('ament_index_python.packages'),
    }
    modules['launch'].LaunchDescription = lambda actions: list(actions)
    modules['launch.actions'].DeclareLaunchArgument = type('Declare', (_Recorded,), {})
    modules['launch.actions'].OpaqueFunction = type('Opaque', (_Recorded,), {})
    modules['launch.substitutions'].LaunchConfiguration = _Configuration
    modules['launch_ros.actions'].Node = type('Node', (_Recorded,), {})
    modules['ament_index_python.packages'].get_package_share_directory = \
        lambda package: str(share_path())
    for name, module in modules.items():
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location('teaching_launch', LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _from_file(node, path):
    data = yaml.safe_load(Path(path).read_text()) or {}
    params = {}
    for key in ('/**', node):
        params.update((data.get(key) or {}).get('ros__parameters') or {})
    return params


def _launched(monkeypatch, values):
    """(declared argument defaults, {node: merged parameters}) the launch file gives for the
    argument ``values`` (the others at their defaults)."""
    module = _load_launch_file(monkeypatch)
    description = module.generate_launch_description()
    declared = {a.args[0]: a.kwargs['default_value'] for a in description
                if type(a).__name__ == 'Declare'}
    opaque = next(a for a in description if type(a).__name__ == 'Opaque')
    context = types.SimpleNamespace(launch_configurations={**declared, **values})
    nodes = {}
    for node in opaque.kwargs['function'](context):
        kw = node.kwargs
        assert kw['package'] == 'contact_path_teach' and kw['executable'] == kw['name']
        config, overrides, *files = kw['parameters']
        params = _from_file(kw['name'], config)
        params.update(overrides)
        for extra in files:
            params.update(_from_file(kw['name'], extra))
        nodes[kw['name']] = params
    return declared, nodes


def test_launch_file_and_session_start_the_same_nodes(monkeypatch, tmp_path):
    from contact_path_teach import session
    scenario = REPO / 'config' / 'scenarios' / 'pattern01.yaml'
    out = tmp_path / 'session'
    arm = tmp_path / 'arm.yaml'
    arm.write_text(yaml.safe_dump({'/**': {'ros__parameters': {'frame_id': 'base'}},
                                   'follower': {'ros__parameters': {'dt': 0.002}}}))
    values = {'scenario': str(scenario), 'session_dir': str(out / 'state'),
              'bag_path': str(out / 'bag'), 'arm_params': str(arm)}
    declared, launched = _launched(monkeypatch, values)
    assert set(declared) == set(LAUNCH_ARGUMENTS)
    assert list(launched) == list(NODE_NAMES)

    # the session as it starts its processes (params/<node>.yaml), without starting any
    started = {}

    class Stop(BaseException):              # past the session's own error handling
        pass

    class Process:
        def __init__(self, name, out_dir, params, env, files=()):
            started[name] = session._node_params(name, params, files)[name]['ros__parameters']
            if len(started) == len(NODE_NAMES):
                raise Stop

    class Pendant:
        def __init__(self, *args, **kwargs):
            pass

        def close(self):
            pass

    monkeypatch.setattr(session, '_Process', Process)
    monkeypatch.setattr(session, '_Pendant', Pendant)
    monkeypatch.setattr(session, '_stop_all', lambda procs, grace_s: None)
    with pytest.raises(Stop):
        session.run_ros_session(scenario, out_dir=out, arm_params=arm)
    assert list(started) == list(launched)
    assert launched['follower']['dt'] == 0.002 and launched['planner']['frame_id'] == 'base'
    assert launched['sim_bridge']['frame_id'] == 'world', "the arm file is not the simulator's"
    for name in NODE_NAMES:
        assert started[name] == launched[name], name


def test_launch_without_the_simulator_drives_the_named_controller(monkeypatch):
    _, launched = _launched(monkeypatch, {'use_sim': 'false',
                                          'controller': 'scaled_joint_trajectory_controller'})
    assert 'sim_bridge' not in launched and 'recorder' not in launched
    assert launched['follower']['controller'] == 'scaled_joint_trajectory_controller'
    assert all(p['use_sim_time'] is False for p in launched.values())


def test_follower_config_is_the_in_process_follower():
    """config/follower.yaml sets what teaching.yaml does not; those values must be the ones
    the in-process run uses (core FollowerParams), or `run` and `session` would differ."""
    from contact_path_teach.core.follower import FollowerParams
    config = yaml.safe_load((REPO / 'config' / 'follower.yaml').read_text())
    params = config['follower']['ros__parameters']
    defaults = FollowerParams()
    shared = set(params) & set(FollowerParams.__dataclass_fields__)
    assert shared >= {'point_period_s', 'max_joint_speed', 'start_tolerance', 'stamp_commands'}
    for name in shared:
        assert params[name] == getattr(defaults, name), name
