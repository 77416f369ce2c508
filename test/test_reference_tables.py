"""The reference tables of docs/ against the code (tools/reference_tables.py): every node's
parameters as it declares them, the launch arguments, the command line, the extensions."""

from __future__ import annotations

import importlib.util
from pathlib import Path
import shutil
import sys

import pytest

REPO = Path(__file__).resolve().parents[1]


def _reference():
    spec = importlib.util.spec_from_file_location('reference_under_test',
                                                  REPO / 'tools' / 'reference_tables.py')
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


ref = _reference()


@pytest.fixture(autouse=True)
def _local_dds(monkeypatch):
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


def test_the_docs_reference_tables_agree_with_the_code(capsys):
    assert ref.main(['--check']) == 0, capsys.readouterr().out


def test_a_node_table_is_what_the_node_declares():
    follower = {p['name']: p for p in ref.declared('follower')}
    assert follower['dt']['default'] == 0.001
    assert follower['dt']['allowed'] == '0.0001 <= x <= 0.1, finite'
    assert '[s]' in follower['dt']['description']
    table = ref.node_table('follower')
    assert '| `dt` | double | `0.001` |' in table
    assert '| `speed_limit` | string | `hand` |' in table
    # the planner's defaults are the package teaching.yaml's (paper Table 1)
    planner = ref.node_table('planner')
    assert '| `gamma_theta` | double | `0.5236 (pi/6)` |' in planner
    assert '| `alpha` | double[] | `[1, 15, 10, 5, 1]` |' in planner


def test_a_default_edited_by_hand_fails_the_check(tmp_path, capsys):
    docs = tmp_path / 'docs'
    shutil.copytree(REPO / 'docs', docs)
    page = docs / 'nodes.md'
    text = page.read_text()
    edited = text.replace('| `dt` | double | `0.001` |', '| `dt` | double | `0.002` |')
    assert edited != text
    page.write_text(edited)
    assert ref.main(['--check', '--docs', str(docs)]) == 1
    assert 'nodes.md: reference tables differ from the code' in capsys.readouterr().out
    assert ref.main(['--docs', str(docs)]) == 0          # written again
    assert page.read_text() == text


def test_the_command_line_and_the_extensions_tables():
    cli = ref.cli_tables()
    assert '### experiment' in cli and '| `--data FILE` |' in cli
    assert '| `--workers WORKERS` |' in cli
    ext = ref.extensions_table()
    assert '| `body_cost` |' in ext and '`alpha_body: 0`' in ext
    assert '| `point_speed_limit` (opt-in) |' in ext and '`speed_limit: points`' in ext


def test_an_unknown_reference_table_is_named(tmp_path):
    with pytest.raises(KeyError, match="unknown reference table 'nonesuch'"):
        ref.render('<!-- ref:nonesuch -->\n<!-- /ref -->\n', tmp_path / 'page.md')
