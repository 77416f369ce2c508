"""Nothing lost: the planner SIGKILLed mid-session is respawned, resumes from its state file,
and the session ends as an uninterrupted one does.

The respawn is delayed (launch's respawn_delay) so that the next contact happens while no
planner runs: the follower must stop the arm and wait, and the contact must reach the new
planner through the contact_detector's latched history."""

from __future__ import annotations

import json
import os
from pathlib import Path
import re
import signal
import time

from node_helpers import REPO, session_process
import numpy as np
import pytest

from contact_path_teach.bag import read_bag
from contact_path_teach.runner import run_session
from contact_path_teach.scenarios import load_scenario

pytest.importorskip('contact_path_teach_msgs.msg')

# needs 2 corrections with the default settings (docs/benchmarks.md, Table 3: pattern09 joint)
SCENARIO = REPO / 'config' / 'scenarios' / 'pattern09.yaml'
RESPAWN_DELAY_S = 12.0          # contact 2 comes about 4 s after contact 1 here


def _log_time(log: str, words: str) -> float:
    """Wall time [s] of the first rclpy log line containing ``words``."""
    for line in log.splitlines():
        if words in line:
            return float(re.search(r'\[(\d+\.\d+)\]', line).group(1))
    raise AssertionError(f'no log line with {words!r}')


def _state(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


@pytest.fixture(scope='module')
def killed_session(tmp_path_factory):
    """(report of a session whose planner was SIGKILLed after contact 1, kill info, folder)."""
    if not SCENARIO.is_file():
        pytest.skip('pattern09 not in this checkout')
    out = tmp_path_factory.mktemp('planner_restart') / 'session'
    log = out.parent / 'session.log'
    state_file = out / 'state' / 'planner_state.json'
    killed = None
    with session_process(SCENARIO, out, log, '--timeout', '240',
                         '--respawn-delay', str(RESPAWN_DELAY_S)) as proc:
        deadline = time.monotonic() + 180.0
        while killed is None and time.monotonic() < deadline and proc.poll() is None:
            state = _state(state_file)
            # after correction 1 is out (the arm follows attempt 2), so contact 2 comes while
            # no planner runs
            if state and len(state['contacts']) >= 1 and \
                    'following attempt 2' in log.read_text(errors='replace'):
                os.kill(state['pid'], signal.SIGKILL)
                killed = {'pid': state['pid'], 'contacts': len(state['contacts']),
                          'corrections': len(state['corrections']), 'at': time.monotonic()}
            time.sleep(0.02)
        proc.wait(timeout=300)
    text = log.read_text(errors='replace')
    assert killed is not None, f'no contact recorded before the session ended:\n{text[-3000:]}'
    report = json.loads((out / 'report.json').read_text())
    return report, killed, out, text


@pytest.fixture(scope='module')
def uninterrupted():
    report, _ = run_session(load_scenario(SCENARIO))
    return report


def test_killed_planner_resumes_and_session_ends_the_same(killed_session, uninterrupted):
    ros, killed, out, log = killed_session
    ref = uninterrupted
    assert ref['corrections'] >= 2, 'the scenario must need a correction after the restart'
    assert killed['contacts'] == 1, killed
    # the orchestrator saw the death, said so, and started the planner again
    respawns = ros['ros']['respawns']
    assert [r['node'] for r in respawns] == ['planner'], respawns
    assert respawns[0]['exit_code'] == -signal.SIGKILL
    assert respawns[0]['back_after_s'] is not None and respawns[0]['back_after_s'] < 30.0
    assert 'node planner exited with code -9; respawning it' in log
    planner_log = (out / 'logs' / 'planner.log').read_text()
    assert 'resumed the session' in planner_log
    # contact 2 stopped the arm while no planner ran; the follower held it and waited
    follower_log = (out / 'logs' / 'follower.log').read_text()
    assert _log_time(follower_log, 'attempt 2: contact at') < \
        _log_time(planner_log, 'resumed the')
    # ... and did not start attempt 2 again when the new planner republished its points (it
    # sees them again, or only the next correction if that came out before the match)
    assert follower_log.count('attempt 2: following') == 1
    assert follower_log.count('attempt 1: following') == 1
    state = json.loads((out / 'state' / 'planner_state.json').read_text())
    assert state['restarts'] == 1 and state['pid'] != killed['pid']
    # same outcome as the uninterrupted in-process run
    assert ros['success'] == ref['success'] is True, ros['reason']
    assert ros['reason'] == ref['reason']
    assert ros['corrections'] == ref['corrections']
    np.testing.assert_allclose(ros['final_control_points'], ref['final_control_points'],
                               atol=1e-3)
    assert len(ros['control_points_per_attempt']) == len(ref['control_points_per_attempt'])
    for a, b in zip(ros['control_points_per_attempt'], ref['control_points_per_attempt']):
        np.testing.assert_allclose(a, b, atol=1e-3)
    # no contact lost, none doubled
    assert len(ros['contacts']) == len(ref['contacts'])
    for a, b in zip(ros['contacts'], ref['contacts']):
        assert (a['part'], a['link_index']) == (b['part'], b['link_index'])
        np.testing.assert_allclose(a['theta'], b['theta'], atol=1e-6)
    # the bag stays readable and holds every contact once
    events = [m for topic, _, _, m in read_bag(out / 'bag') if topic == '/contact_events']
    assert [e.index for e in events] == list(range(1, len(ref['contacts']) + 1))
