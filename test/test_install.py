"""The package as colcon installs an ament_python package: ``setup.py install`` into a prefix,
not editable. From that prefix alone (the source tree and its editable install hidden) every
module imports, every file of config/, launch/ and models/ is under share/contact_path_teach, a
node runs from lib/contact_path_teach, and a teaching session of the launch table's nodes runs.
A module or data file missing from the install fails here, not in a user's ``ros2 launch``."""

from __future__ import annotations

import json
import os
from pathlib import Path
import subprocess
import sys
import time

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = 'contact_path_teach'
SHARED_FOLDERS = ('config', 'launch', 'models')

# Imported by every Python of the install's environment (``site`` runs it after the .pth
# files): drops the editable install's finder and the source tree, so that nothing is found
# unless the prefix holds it.
HIDE_SOURCE = """\
import sys
_source = {source!r}
sys.meta_path[:] = [f for f in sys.meta_path
                    if not getattr(f, '__module__', '').startswith('__editable__')]
sys.path[:] = [p for p in sys.path if p not in ('', '.', _source)]
"""

IMPORT_EVERY_MODULE = """\
import importlib, importlib.util, json, pkgutil
import contact_path_teach
names = [m.name for m in pkgutil.walk_packages(contact_path_teach.__path__,
                                               'contact_path_teach.')]
files = {}
for name in ['contact_path_teach', *names]:
    if name.endswith('__main__'):      # runs the command line when imported: found only
        files[name] = importlib.util.find_spec(name).origin
    else:
        files[name] = importlib.import_module(name).__file__
from contact_path_teach import share_path
print(json.dumps({'files': files, 'share': str(share_path('config', 'teaching.yaml'))}))
"""


def _source_modules() -> set[str]:
    root = REPO / PACKAGE
    names = set()
    for path in root.rglob('*.py'):
        parts = path.relative_to(REPO).with_suffix('').parts
        names.add('.'.join(parts[:-1] if parts[-1] == '__init__' else parts))
    return names


def _shared_files() -> list[Path]:
    return sorted(p.relative_to(REPO) for folder in SHARED_FOLDERS
                  for p in (REPO / folder).rglob('*')
                  if p.is_file() and '__pycache__' not in p.parts)


@pytest.fixture(scope='module')
def install(tmp_path_factory):
    """(prefix, environment of the install alone, a working folder outside the source)."""
    root = tmp_path_factory.mktemp('install')
    prefix = root / 'prefix'
    # what colcon's ament_python build runs; build products outside the source tree
    cmd = [sys.executable, 'setup.py', '-q', 'egg_info', '--egg-base', str(root), 'build',
           '--build-base', str(root / 'build'), 'install', '--prefix', str(prefix),
           '--single-version-externally-managed', '--record', str(root / 'record.txt')]
    done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    hide = root / 'hide'
    hide.mkdir()
    (hide / 'sitecustomize.py').write_text(HIDE_SOURCE.format(source=str(REPO)))
    site = prefix / 'lib' / f'python{sys.version_info[0]}.{sys.version_info[1]}' / \
        'site-packages'
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([str(site), str(hide)])
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(
        [str(prefix), *filter(None, [env.get('AMENT_PREFIX_PATH', sys.prefix)])])
    work = root / 'work'
    work.mkdir()
    return prefix, env, work


def test_every_module_imports_from_the_prefix(install):
    prefix, env, work = install
    done = subprocess.run([sys.executable, '-c', IMPORT_EVERY_MODULE], cwd=work, env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    found = json.loads(done.stdout.strip().splitlines()[-1])
    assert set(found['files']) == _source_modules()
    outside = {n: f for n, f in found['files'].items() if not f.startswith(str(prefix))}
    assert not outside, f'imported from outside the install: {outside}'
    assert found['share'] == str(prefix / 'share' / PACKAGE / 'config' / 'teaching.yaml')


def test_every_data_file_is_in_share(install):
    prefix, _env, _work = install
    share = prefix / 'share' / PACKAGE
    files = _shared_files()
    assert any(p.parts[:3] == ('config', 'scenarios', 'ur5') for p in files)
    assert any(p.parts[:3] == ('config', 'scenarios', 'panda') for p in files)
    missing = [str(p) for p in files if not (share / p).is_file()]
    assert not missing, f'not installed: {missing}'
    differ = [str(p) for p in files if (share / p).read_bytes() != (REPO / p).read_bytes()]
    assert not differ, differ
    assert (share / 'package.xml').is_file()
    assert (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / PACKAGE).is_file()
    from contact_path_teach.launch_table import NODE_NAMES
    for name in (*NODE_NAMES, 'contact-path-teach'):
        assert os.access(prefix / 'lib' / PACKAGE / name, os.X_OK), name


def test_an_installed_node_runs(install, tmp_path):
    """sim_bridge from lib/contact_path_teach, with its parameter file and a scenario from
    share: it loads the installed model and publishes the arm over DDS."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String

    from contact_path_teach.nodes.common import latched_qos
    from contact_path_teach.session import free_domain_id, ros_env, stop_process

    prefix, env, work = install
    share = prefix / 'share' / PACKAGE
    domain = free_domain_id()
    log = tmp_path / 'sim_bridge.log'
    cmd = [str(prefix / 'lib' / PACKAGE / 'sim_bridge'), '--ros-args', '--params-file',
           str(share / 'config' / 'sim_bridge.yaml'), '-p',
           f'scenario:={share / "config" / "scenarios" / "pattern05.yaml"}']
    with open(log, 'wb') as out:
        proc = subprocess.Popen(cmd, cwd=work, env=ros_env(domain, env), stdout=out,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True)
    context = rclpy.Context()
    try:
        rclpy.init(context=context, domain_id=domain,
                   signal_handler_options=SignalHandlerOptions.NO)
        node = rclpy.create_node('install_test', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        description, states = [], []
        node.create_subscription(String, 'robot_description', description.append,
                                 latched_qos())
        node.create_subscription(JointState, 'joint_states', states.append, 10)
        deadline = time.monotonic() + 60
        while not (description and states) and time.monotonic() < deadline:
            assert proc.poll() is None, log.read_text(errors='replace')[-3000:]
            executor.spin_once(timeout_sec=0.1)
        assert description and states, log.read_text(errors='replace')[-3000:]
        assert '<robot' in description[0].data
        assert list(states[-1].name) == [f'joint{i}' for i in range(1, 7)]
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
        code = stop_process(proc)
    assert code == 0, log.read_text(errors='replace')[-3000:]


def test_a_session_of_the_launch_tables_nodes_runs_from_the_install(install):
    """``contact-path-teach session`` from the install (every node a process over DDS, the
    nodes and parameters of the launch table) teaches pattern05 to the goal."""
    prefix, env, work = install
    share = prefix / 'share' / PACKAGE
    out = work / 'session'
    done = subprocess.run([str(prefix / 'lib' / PACKAGE / 'contact-path-teach'), 'session',
                           str(share / 'config' / 'scenarios' / 'pattern05.yaml'), '--out',
                           str(out)], cwd=work, env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, (done.stdout + done.stderr)[-4000:]
    report = json.loads((out / 'report.json').read_text())
    assert report['success'] and report['corrections'] >= 1
    from contact_path_teach.launch_table import NODE_NAMES
    assert sorted(p.stem for p in (out / 'logs').glob('*.log')) == sorted(NODE_NAMES)
