"""The benches' table functions on hand-made records: what bench/tables.py puts in docs/."""

from __future__ import annotations

import importlib.util
from pathlib import Path
import sys

import pytest

REPO = Path(__file__).resolve().parents[1]


def _bench(name: str):
    spec = importlib.util.spec_from_file_location(f'{name}_tables_under_test',
                                                  REPO / 'bench' / f'{name}.py')
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    sys.path.insert(0, str(REPO / 'bench'))
    spec.loader.exec_module(module)
    return module


def test_optimizer_speed_ups_three_ways():
    bench = _bench('optimizers')
    rows = []
    for k, (fast, slow) in enumerate([(10.0, 100.0), (20.0, 60.0), (40.0, 80.0)], 1):
        rows.append({'scenario': 'p', 'correction': k, 'optimizer': 'batch-search', 'ms': fast,
                     'evaluations': 10, 'objective': 1.0, 'succeeds': k != 2})
        rows.append({'scenario': 'p', 'correction': k, 'optimizer': 'nelder-mead-paper',
                     'ms': slow, 'evaluations': 30, 'objective': 1.0 + (k == 3),
                     'succeeds': True})
    s = bench.summarise(rows)['batch-search']
    # medians 20 and 80 ms: 4x; per history 10x, 3x, 2x: median 3x; totals 240 / 70
    assert s['speedup_of_medians'] == pytest.approx(4.0)
    assert s['speedup_median_per_history'] == pytest.approx(3.0)
    assert s['speedup_of_totals'] == pytest.approx(240 / 70)
    assert s['not_worse_than_baseline'] == 3 and s['succeeds'] == 2
    assert '| batch-search | 3 | 20.0 | 40.0 | 10 | 3.00 | 3/3 | 3/3 | 2/3 | 4.0x; 3.0x; 3.4x |' \
        in bench.tables(rows)


def test_stop_latency_table_from_the_stops():
    bench = _bench('stop_latency')
    records = {'scenarios': [{'scenario': 'a', 'same': True, 'max_control_point_difference_mm':
                              0.0, 'session_s': 10.0, 'sim_s': 20.0},
                             {'scenario': 'b', 'same': False, 'max_control_point_difference_mm':
                              1.5, 'session_s': 30.0, 'sim_s': 40.0}],
               'stops': [{'sim_ms': 7.0, 'after_confirming_ms': 3.0, 'wall_ms': 20.0},
                         {'sim_ms': 9.0, 'after_confirming_ms': 5.0, 'wall_ms': None}]}
    text = bench.tables(records)
    assert "| sim time, to where the simulator's controller took the stop [ms] | 8.0 | 9.0 |" \
        in text
    assert '| 2 | 1/2 | 1.500 | 20.0 | 30.0 |' in text


def test_paper_comparison_counts_arm_contacts_and_levers():
    bench = _bench('paper_comparison')
    records = [{'method': 'hand', 'scenario': 'gen_s1_000_forearm', 'kind': 'forearm',
                'success': True, 'corrections': 2,
                'arm_contacts': [{'link': 'link4', 'again': True, 'lever': 0.4},
                                 {'link': 'link4', 'again': False, 'lever': -0.1}]},
               {'method': 'joint', 'scenario': 'pattern04', 'kind': 'pattern',
                'success': False, 'corrections': 10, 'arm_contacts': []}]
    first, second = bench.tables(records).split('\n\n')
    assert '| hand | forearm (1) | 1 | 2 | 2 | 1 |' in first
    assert '| joint | pattern (1) | 0 | 10 | 0 | 0 |' in first
    assert '| link4 | 2 | 1/2 | 0.15 (-0.10) |' in second


def test_ablation_table_puts_each_method_side_by_side():
    bench = _bench('ablation')

    def run(name, corrections, success=True):
        return {'scenario': name, 'success': success, 'corrections': corrections,
                'per_obstacle': {'box': corrections}, 'contacts': [{'obstacle': 'box'}],
                'optimization_ms': [5.0] * corrections, 'total_sim_time_s': 10.0 * corrections,
                'wall_time_s': 1.0}
    records = {'methods': ['joint', 'hand'], 'rows': [
        {'label': 'default', 'method': 'joint', 'runs': [run('a', 1), run('b', 2)]},
        {'label': 'default', 'method': 'hand', 'runs': [run('a', 1), run('b', 3, False)]}]}
    assert '| **default** | 2/2 | 3 | 2 | 30 | 1/2 | 4 | 3 | 40 | 5 |' in bench.tables(records)
