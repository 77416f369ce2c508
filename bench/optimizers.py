"""Optimisers on the same recorded contact histories: time, evaluations, objective, outcome.

    python bench/optimizers.py out/experiment [--optimizer NAME ...] [--json FILE] [--data FILE]

For every correction recorded in the experiment's runs (the paper-faithful optimiser's runs by
default, so every optimiser starts from the same history and the same path being followed), the
objective is rebuilt and each optimiser solves it; the corrected path is then followed once in
MuJoCo: 'succeeds' means it reaches the goal without a contact. Prints a table, writes JSON.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import statistics
import sys

import numpy as np

from contact_path_teach.bench_data import bench_command, write_bench_data
from contact_path_teach.core.contact import Contact
from contact_path_teach.core.errors import UnreachableError
from contact_path_teach.core.optimizers import OPTIMIZERS, optimize
from contact_path_teach.core.path import pack_via
from contact_path_teach.core.teaching import CorrectionPlanner
from contact_path_teach.runner import load_params
from contact_path_teach.scenarios import load_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator


def _follows(sim: ArmSimulator, points: np.ndarray, q0: np.ndarray) -> bool:
    try:
        return sim.follow_path(points, q0).reached
    except UnreachableError:
        return False


BASELINE = 'nelder-mead-paper'


def summarise(rows: list[dict], opts: list[str] | None = None) -> dict[str, dict]:
    """Per optimiser: cases, ms median / max, evaluations, objective sum, against the
    baseline's objective on the same history, corrected paths that succeed, speed-ups."""
    opts = opts or list(dict.fromkeys(r['optimizer'] for r in rows))
    base = {(r['scenario'], r['correction']): r['objective'] for r in rows
            if r['optimizer'] == BASELINE}
    base_ms = {(r['scenario'], r['correction']): r['ms'] for r in rows
               if r['optimizer'] == BASELINE}
    summary = {}
    for name in opts:
        sel = [r for r in rows if r['optimizer'] == name]
        ms = [r['ms'] for r in sel]
        ref = [base.get((r['scenario'], r['correction']), np.inf) for r in sel]
        s = summary[name] = {
            'cases': len(sel), 'ms_median': statistics.median(ms), 'ms_max': max(ms),
            'evaluations_median': statistics.median(r['evaluations'] for r in sel),
            'objective_sum': sum(r['objective'] for r in sel),
            'not_worse_than_baseline': sum(r['objective'] <= b + 1e-3 for r, b in zip(sel, ref)),
            'within_1pct_of_baseline': sum(r['objective'] <= 1.01 * b for r, b in zip(sel, ref)),
            'succeeds': sum(r['succeeds'] for r in sel)}
        if base_ms:
            # three readings of "x times less": ratio of the medians, median of the ratios on
            # each history, ratio of the total times
            per_case = [base_ms[(r['scenario'], r['correction'])] / r['ms'] for r in sel]
            s.update(speedup_of_medians=statistics.median(base_ms.values()) / s['ms_median'],
                     speedup_median_per_history=statistics.median(per_case),
                     speedup_of_totals=sum(base_ms.values()) / sum(ms))
    return summary


def tables(rows: list[dict]) -> str:
    """The optimisers' table, and their time against the baseline's."""
    summary = summarise(rows)
    lines = ['| optimizer | corrections | ms median | ms max | evaluations median | '
             'objective (sum) | <= baseline | within 1 % of baseline | corrected path succeeds '
             '| time: baseline / it, ratio of medians; median per history; of totals |',
             '|---|---|---|---|---|---|---|---|---|---|']
    for name, s in summary.items():
        n = s['cases']
        speed = (f'{s["speedup_of_medians"]:.1f}x; {s["speedup_median_per_history"]:.1f}x; '
                 f'{s["speedup_of_totals"]:.1f}x') if 'speedup_of_medians' in s else '-'
        lines.append(f'| {name} | {n} | {s["ms_median"]:.1f} | {s["ms_max"]:.1f} | '
                     f'{s["evaluations_median"]:.0f} | {s["objective_sum"]:.2f} | '
                     f'{s["not_worse_than_baseline"]}/{n} | {s["within_1pct_of_baseline"]}/{n} | '
                     f'{s["succeeds"]}/{n} | {speed} |')
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('experiment', help='an experiment output folder (with runs/*.json)')
    ap.add_argument('--optimizer', action='append', choices=sorted(OPTIMIZERS))
    ap.add_argument('--source', default='nelder-mead-paper',
                    help='whose recorded histories to replay (optimizer name in run files)')
    ap.add_argument('--method', default='joint')
    ap.add_argument('--json', default=None)
    ap.add_argument('--data', metavar='FILE',
                    help='also write the records with command, date and machine '
                         '(bench/data/NAME.json, for bench/tables.py)')
    args = ap.parse_args(argv)
    opts = args.optimizer or ['batch-search', 'nelder-mead-paper']
    runs = sorted(Path(args.experiment, 'runs').glob(f'*_{args.method}_{args.source}.json'))
    if not runs:
        print(f'no runs *_{args.method}_{args.source}.json in {args.experiment}/runs',
              file=sys.stderr)
        return 2
    cost, sim_params = load_params()
    rows = []
    cases = sum(json.loads(r.read_text())['corrections'] for r in runs)
    done = 0
    for run_file in runs:
        run = json.loads(run_file.read_text())
        scenario = load_scenario(run['scenario_file'])
        sim = ArmSimulator(scenario, sim_params)
        for k in range(1, run['corrections'] + 1):
            planner = CorrectionPlanner(sim.arm, scenario.waypoints, cost, args.method)
            planner.contacts = [Contact.from_dict(c) for c in run['contacts'][:k]]
            # the path each contact was met on (G7 needs it): the recorded attempts
            followed = [np.array(p) for p in run['control_points_per_attempt'][:k]]
            obj = planner.objective(followed=followed)
            v0 = pack_via(followed[-1])
            for name in opts:
                res = optimize(obj, v0, name)
                rows.append({'scenario': scenario.name, 'correction': k, 'optimizer': name,
                             'ms': res.wall_ms, 'evaluations': res.evaluations,
                             'objective': res.fun, 'objective_start': res.fun_init,
                             'succeeds': _follows(sim, obj.points(res.v), planner.q_start)})
            done += 1
            sys.stderr.write(f'\r{done}/{cases} {scenario.name} correction {k}      ')
    sys.stderr.write('\n')
    summary = summarise(rows, opts)
    print(tables(rows))
    if args.json:
        Path(args.json).write_text(json.dumps({'summary': summary, 'rows': rows}, indent=1))
    if args.data:
        write_bench_data(args.data, rows, bench_command(), source=args.source,
                         method=args.method, experiment=args.experiment)
        print(f'records written to {args.data}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
