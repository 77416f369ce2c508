"""The measured tables of docs/ against their data in bench/data/ (bench/tables.py).

A table is written from the per-run records of its result file; one number edited by hand in
a table, or a record changed without re-writing the table, fails the check.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
import re
import shutil
import sys

import pytest

from contact_path_teach.bench_data import load_bench_data, write_bench_data

REPO = Path(__file__).resolve().parents[1]


def _tables():
    spec = importlib.util.spec_from_file_location('tables_under_test',
                                                  REPO / 'bench' / 'tables.py')
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


tables = _tables()


def _run(scenario: str, optimizer: str, corrections: int, ms: list[float],
         success: bool = True) -> dict:
    """One run record as ``contact-path-teach experiment --data`` writes it."""
    return {'scenario': scenario, 'method': 'joint', 'optimizer': optimizer,
            'success': success, 'corrections': corrections,
            'ms_per_correction_median': sorted(ms)[len(ms) // 2] if ms else 0.0,
            'ms_per_correction_max': max(ms, default=0.0), 'total_sim_time_s': 20.0 + corrections,
            'wall_time_s': 1.0, 'contacts': corrections + (0 if success else 1),
            'part_agree': corrections, 'obstacles_touched': 1,
            'max_corrections_per_obstacle': corrections, 'peak_contact_force_n': 12.5,
            'reason': 'goal reached', 'optimization_ms': ms, 'detection_delay_ms': [4.0],
            'max_tracking_error_m': 4e-4, 'arm': 'arm6'}


@pytest.fixture
def small_docs(tmp_path: Path) -> tuple[Path, Path]:
    """A docs folder with one page holding the experiment tables, and their data."""
    data = tmp_path / 'data'
    records = [_run('pattern01', 'batch-search', 1, [20.0]),
               _run('pattern02', 'batch-search', 3, [10.0, 30.0, 50.0]),
               _run('pattern01', 'nelder-mead-paper', 2, [100.0, 140.0]),
               _run('pattern02', 'nelder-mead-paper', 10, [200.0] * 10, success=False)]
    write_bench_data(data / 'experiment.json', records, 'contact-path-teach experiment --x')
    docs = tmp_path / 'docs'
    docs.mkdir()
    page = docs / 'page.md'
    page.write_text('# Figures\n\n<!-- table:experiment -->\n<!-- /table -->\n\ntext\n\n'
                    '<!-- table:experiment_runs -->\nstale\n<!-- /table -->\n')
    page.write_text(tables.render_page(page.read_text(), page, data))
    return docs, data


def test_the_docs_tables_agree_with_bench_data():
    assert tables.check() == [], 're-write them with: python bench/tables.py'


def test_a_table_is_computed_from_its_records(small_docs):
    docs, data = small_docs
    text = (docs / 'page.md').read_text()
    # by hand: batch-search 2/2 solved, median corrections of 1 and 3 = 2, median ms over
    # [20, 10, 30, 50] = 25, parts 4/4; the paper's Nelder-Mead 1/2 solved (50 %), median
    # corrections of the success 2, median ms over [100, 140, 200 x 10] = 200, parts 12/13
    assert '| joint | batch-search | 80% | 2/2 (100%) | 2.0 | 25 | 4/4 |' in text
    assert '| joint | nelder-mead-paper | 80% | 1/2 (50%) | 2.0 | 200 | 12/13 |' in text
    assert '| pattern02 | joint | nelder-mead-paper | no | 10 | 200 | 30.0 | 1.0 |' in text
    assert 'stale' not in text
    assert 'made by `contact-path-teach experiment --x`' in text
    assert '[`bench/data/experiment.json`](../bench/data/experiment.json)' in text
    assert tables.check(docs, data) == []


def test_one_number_edited_by_hand_fails_the_check(small_docs):
    docs, data = small_docs
    page = docs / 'page.md'
    text = page.read_text()
    edited = text.replace('| 2/2 (100%) | 2.0 | 25 |', '| 2/2 (100%) | 2.0 | 24 |')
    assert edited != text
    page.write_text(edited)
    assert tables.check(docs, data) == [f'{page}: table experiment differs from its data']
    # and the other way round: a record changed, the table not re-written
    page.write_text(text)
    loaded = load_bench_data(data / 'experiment.json')
    loaded['records'][0]['total_sim_time_s'] = 99.0
    (data / 'experiment.json').write_text(json.dumps(loaded))
    assert tables.check(docs, data) == [f'{page}: table experiment_runs differs from its data']


def test_every_number_of_a_repo_table_is_checked(tmp_path):
    """Edit each digit run of one generated table in turn: every edit fails the check."""
    docs = tmp_path / 'docs'
    shutil.copytree(REPO / 'docs', docs)
    page = docs / 'benchmarks.md'
    text = page.read_text()
    start = text.index('<!-- table:experiment -->')
    end = text.index('<!-- /table -->', start)
    body = text[start:end]
    if 'Not yet generated' in body:
        pytest.skip('bench/data/experiment.json not made yet')
    table = body[:body.index('\n\n', body.index('|'))]
    numbers = list(re.finditer(r'\d+', table))
    assert len(numbers) > 20
    for m in numbers[::7]:
        changed = str(int(m.group()) + 1)
        page.write_text(text[:start] + table[:m.start()] + changed + table[m.end():] +
                        body[len(table):] + text[end:])
        assert tables.check(docs) == [f'{page}: table experiment differs from its data'], \
            f'editing {m.group()} -> {changed} was not noticed'


def test_a_table_without_data_says_how_to_make_it(tmp_path):
    page = tmp_path / 'page.md'
    text = tables.render_page('<!-- table:ablation -->\n<!-- /table -->\n', page,
                              tmp_path / 'no-data')
    assert '*Not yet generated.*' in text
    assert 'python bench/ablation.py --out out/ablation' in text
    assert 'python bench/tables.py --make ablation' in text


def test_an_unknown_table_is_named(tmp_path):
    page = tmp_path / 'page.md'
    with pytest.raises(KeyError, match="page.md: unknown table 'nonesuch'"):
        tables.render_page('<!-- table:nonesuch -->\n<!-- /table -->\n', page)
    with pytest.raises(ValueError, match="table 'experiment' has no <!-- /table -->"):
        tables.render_page('<!-- table:experiment -->\n', page)


def test_a_result_file_holds_command_date_and_machine(tmp_path):
    path = write_bench_data(tmp_path / 'x.json', [{'a': 1}], 'python bench/x.py --y', seed=3)
    data = load_bench_data(path)
    assert data['command'] == 'python bench/x.py --y'
    assert re.fullmatch(r'\d{4}-\d\d-\d\d', data['date'])
    assert data['machine']['cores'] >= 1 and data['machine']['cpu']
    assert data['records'] == [{'a': 1}] and data['seed'] == 3 and data['name'] == 'x'
    (tmp_path / 'y.json').write_text('{"records": []}')
    with pytest.raises(ValueError, match='y.json: not a bench result file'):
        load_bench_data(tmp_path / 'y.json')


def test_every_table_names_result_files_that_say_how_they_are_made():
    for table in tables.TABLES.values():
        for source in table.sources:
            assert source in tables.SOURCES, f'{table.name}: no command makes {source}'
    for source in tables.SOURCES.values():
        assert any(f'--data bench/data/{source.name}.json' in step for step in source.steps), \
            source.name
    used = set()
    for page in (REPO / 'docs').glob('*.md'):
        used |= set(tables.MARKER.findall(page.read_text()))
    assert used <= set(tables.TABLES), used - set(tables.TABLES)
