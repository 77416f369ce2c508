"""Sensitivity of the teaching outcome to the cost parameters, one parameter at a time.

    python bench/sensitivity.py [--json out/sensitivity.json] [--plot-dir out]
                                [--runs out/sensitivity_runs] [--workers 2] [--data FILE]
    python bench/sensitivity.py --from-json out/sensitivity.json   # figure again, no runs

For each parameter below, each value is run with every other cost parameter at its default
(config/teaching.yaml ``costs:``, paper Table 1): the in-process experiment
(``contact_path_teach.cli.run_experiment``, a pool of worker processes) on the 10 built-in
patterns plus the 60 generated scenarios of seed 1 (``out/generated``; generated with
``contact-path-teach generate --seed 1 --count 60 --out out/generated`` if missing), joint-space
cost, the default optimiser. The defaults are run once and reused for the default value of
every parameter.

- sigma_x {0.025, 0.05*, 0.1} m, gamma_x {0.075, 0.15*, 0.3} m (hand-space cost: hand and
  held-object contacts);
- sigma_theta {pi/36, pi/18*, pi/9}, gamma_theta {pi/12, pi/6*, pi/3} rad (joint-space cost:
  arm contacts);
- value sets: Table 1*, Table 1 with a_x = a_theta = 50, and all the values of the paper's
  Fig. 7/8 (a 50, gamma_x 0.30, sigma_x 0.05; a_theta 50, gamma_theta pi/18, sigma_theta pi/6);
- alpha2, the weight of G2 (control point displacement) {5, 15*, 30}.

Per setting: successes / runs, median and mean corrections of the successes, max corrections
(all runs), corrections in all, scenarios needing more / fewer than with the defaults, median
ms per correction. Prints a markdown table, writes JSON and one figure
(PNG 800x600 + SVG). Progress on stderr.
"""

from __future__ import annotations

import argparse
from dataclasses import fields, replace
import json
import math
from pathlib import Path
import re
import statistics
import sys
import time
from typing import Any

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import yaml  # noqa: E402

from contact_path_teach import share_path  # noqa: E402
from contact_path_teach.bench_data import bench_command, write_bench_data  # noqa: E402
from contact_path_teach.cli import main as cli_main  # noqa: E402
from contact_path_teach.cli import run_experiment  # noqa: E402
from contact_path_teach.core.costs import CostParams  # noqa: E402
from contact_path_teach.core.optimizers import DEFAULT_OPTIMIZER  # noqa: E402
from contact_path_teach.plot import DPI, FIGURE_SIZE  # noqa: E402
from contact_path_teach.runner import load_params  # noqa: E402
from contact_path_teach.scenarios import builtin_scenarios  # noqa: E402

PI = math.pi
# the values the paper's Fig. 7 and Fig. 8 show, all together (method.md section 4)
FIG_7_8 = {'a_x': 50.0, 'gamma_x': 0.30, 'sigma_x': 0.05,
           'a_theta': 50.0, 'gamma_theta': PI / 18, 'sigma_theta': PI / 6}


def _alpha2(default: CostParams, v: float) -> dict[str, Any]:
    alpha = list(default.alpha)
    alpha[1] = v
    return {'alpha': tuple(alpha)}


# (key, axis label, [(value label, value)], value -> CostParams changes)
PARAMETERS: list[tuple[str, str, list[tuple[str, float]], Any]] = [
    ('sigma_x', 'sigma_x [m]', [('0.025', 0.025), ('0.05', 0.05), ('0.1', 0.1)],
     lambda d, v: {'sigma_x': v}),
    ('gamma_x', 'gamma_x [m]', [('0.075', 0.075), ('0.15', 0.15), ('0.3', 0.3)],
     lambda d, v: {'gamma_x': v}),
    ('sigma_theta', 'sigma_theta [rad]',
     [('pi/36', PI / 36), ('pi/18', PI / 18), ('pi/9', PI / 9)],
     lambda d, v: {'sigma_theta': v}),
    ('gamma_theta', 'gamma_theta [rad]',
     [('pi/12', PI / 12), ('pi/6', PI / 6), ('pi/3', PI / 3)],
     lambda d, v: {'gamma_theta': v}),
    ('value set', 'value set', [('Table 1', 0), ('a = 50', 1), ('Fig. 7/8', 2)],
     lambda d, v: [{}, {'a_x': 50.0, 'a_theta': 50.0}, FIG_7_8][int(v)]),
    ('alpha2', 'alpha2 (G2 weight)', [('5', 5.0), ('15', 15.0), ('30', 30.0)], _alpha2),
]


def _same(a: CostParams, b: CostParams) -> bool:
    """Equal up to rounding (the YAML holds pi/18 to 10 digits)."""
    for f in fields(CostParams):
        if f.name == 'extra':
            continue
        x, y = getattr(a, f.name), getattr(b, f.name)
        xs, ys = (x, y) if isinstance(x, tuple) else ((x,), (y,))
        if not all(math.isclose(u, v, rel_tol=1e-9) for u, v in zip(xs, ys)):
            return False
    return True


def _write_params(cost: CostParams, sim_section: dict[str, Any], path: Path) -> None:
    """A teaching.yaml with ``cost`` as its costs: section; checked by reading it back."""
    costs = {}
    for f in fields(CostParams):
        if f.name == 'extra':
            continue
        value = getattr(cost, f.name)
        costs[f.name] = list(value) if isinstance(value, tuple) else value
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump({'costs': costs, 'sim': sim_section}, sort_keys=False))
    back, _ = load_params(path)
    if replace(back, extra={}) != replace(cost, extra={}):
        raise RuntimeError(f'{path}: parameters did not round-trip')


def _summarise(summary: dict[str, Any], seconds: float) -> dict[str, Any]:
    group = next(iter(summary['groups'].values()))
    runs = summary['runs']
    ok = [r['corrections'] for r in runs if r['success']]
    return {'runs': len(runs), 'successes': len(ok),
            'success_rate': len(ok) / len(runs) if runs else 0.0,
            'median_corrections_successful': statistics.median(ok) if ok else None,
            'mean_corrections_successful': statistics.mean(ok) if ok else None,
            'max_corrections': max((r['corrections'] for r in runs), default=0),
            'median_ms_per_correction': group['median_ms_per_correction'],
            'corrections_total': sum(r['corrections'] for r in runs),
            'corrections_per_scenario': {r['scenario']: r['corrections'] for r in runs},
            'failed': sorted(r['scenario'] for r in runs if not r['success']),
            'wall_time_s': seconds}


def tables(records: dict[str, Any]) -> str:
    """The table of a result file (``--data``): its settings' results."""
    return format_table(records['results'])


def format_table(results: list[dict[str, Any]]) -> str:
    base = next(r['stats'] for r in results if r['default'])['corrections_per_scenario']
    lines = ['| parameter | value | successes | median corrections (successes) | '
             'mean corrections (successes) | max corrections | corrections in all | '
             'scenarios needing more / fewer than with the defaults | median ms/correction |',
             '|---|---|---|---|---|---|---|---|---|']
    for r in results:
        s = r['stats']
        med = s['median_corrections_successful']
        mean = s['mean_corrections_successful']
        per = s['corrections_per_scenario']
        more = sum(per[k] > base[k] for k in per if k in base)
        fewer = sum(per[k] < base[k] for k in per if k in base)
        value = f'**{r["label"]}** (default)' if r['default'] else r['label']
        lines.append(f'| {r["parameter"]} | {value} | {s["successes"]}/{s["runs"]} | '
                     f'{"-" if med is None else f"{med:g}"} | '
                     f'{"-" if mean is None else f"{mean:.2f}"} | {s["max_corrections"]} | '
                     f'{s["corrections_total"]} | {more} / {fewer} | '
                     f'{s["median_ms_per_correction"] or 0:.0f} |')
    return '\n'.join(lines)


def plot(results: list[dict[str, Any]], out: Path) -> list[Path]:
    """One panel per parameter: success rate (bars), mean corrections of successes (points)."""
    fig, axes = plt.subplots(2, 3, figsize=FIGURE_SIZE)
    for ax, (key, axis_label, _, _) in zip(axes.flat, PARAMETERS):
        rows = [r for r in results if r['parameter'] == key]
        xs = range(len(rows))
        rates = [100 * r['stats']['success_rate'] for r in rows]
        colours = ['tab:green' if r['default'] else 'tab:blue' for r in rows]
        ax.bar(xs, rates, color=colours, alpha=0.6, width=0.6)
        ax.set_ylim(0, 105)
        ax.set_xticks(list(xs), [r['label'] for r in rows], fontsize=8)
        ax.set_xlabel(axis_label, fontsize=8)
        ax.tick_params(axis='y', labelsize=7)
        for x, rate in zip(xs, rates):
            ax.text(x, rate / 2, f'{rate:.0f}%', ha='center', fontsize=7)
        twin = ax.twinx()
        means = [r['stats']['mean_corrections_successful'] for r in rows]
        twin.plot(xs, [m if m is not None else float('nan') for m in means], 'o-',
                  color='tab:red')
        top = max([m for m in (r['stats']['mean_corrections_successful'] for r in results)
                   if m is not None], default=1.0)
        twin.set_ylim(0, 1.15 * top)
        twin.tick_params(axis='y', labelsize=7, colors='tab:red')
        if ax in axes[:, -1]:
            twin.set_ylabel('mean corrections', fontsize=8, color='tab:red')
    for ax in axes[:, 0]:
        ax.set_ylabel('success [%]', fontsize=8)
    n = results[0]['stats']['runs'] if results else 0
    fig.suptitle(f'Cost parameter sensitivity, {n} scenarios, joint-space cost: success '
                 '(bars; default green)\nand mean corrections of the successes '
                 '(red points, right axis)', fontsize=10)
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / 'sensitivity.png', out / 'sensitivity.svg']
    fig.savefig(paths[0], dpi=DPI)
    fig.savefig(paths[1])
    plt.close(fig)
    return paths


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--json', default='out/sensitivity.json')
    ap.add_argument('--plot-dir', default='out', help='sensitivity.png / .svg go here')
    ap.add_argument('--runs', default='out/sensitivity_runs',
                    help='per-setting experiment folders (reports, summary.json)')
    ap.add_argument('--generated', default='out/generated')
    ap.add_argument('--workers', type=int, default=2)
    ap.add_argument('--limit', type=int, default=0,
                    help='only the first N scenarios (a quick check); 0 = all')
    ap.add_argument('--from-json', metavar='FILE',
                    help='no runs: table and figure again from an earlier --json')
    ap.add_argument('--data', metavar='FILE',
                    help='also write the results with command, date and machine '
                         '(bench/data/NAME.json, for bench/tables.py)')
    args = ap.parse_args(argv)

    if args.from_json:
        results = json.loads(Path(args.from_json).read_text())['results']
        print(format_table(results))
        print(f'written: {", ".join(str(p) for p in plot(results, Path(args.plot_dir)))}')
        return 0

    generated = Path(args.generated)
    if not generated.is_dir() or not any(generated.glob('*.yaml')):
        cli_main(['generate', '--seed', '1', '--count', '60', '--out', str(generated)])
    scenarios = list(builtin_scenarios()) + sorted(generated.glob('*.yaml'))
    if args.limit:
        scenarios = scenarios[:args.limit]
    default_cost, _ = load_params()
    raw = yaml.safe_load(share_path('config', 'teaching.yaml').read_text())
    runs_dir = Path(args.runs)

    settings: list[tuple[str, CostParams]] = [('default', default_cost)]
    plan: list[tuple[str, str, bool, str]] = []      # parameter, label, default?, setting
    for key, _, values, changes in PARAMETERS:
        for label, value in values:
            cost = replace(default_cost, **changes(default_cost, value))
            if _same(cost, default_cost):
                plan.append((key, label, True, 'default'))
            else:
                name = re.sub(r'[^A-Za-z0-9]+', '_', f'{key}_{label}')   # a folder name
                settings.append((name, cost))
                plan.append((key, label, False, name))

    t_all = time.perf_counter()
    stats: dict[str, dict[str, Any]] = {}
    for k, (name, cost) in enumerate(settings, 1):
        sys.stderr.write(f'setting {k}/{len(settings)}: {name} '
                         f'({len(scenarios)} scenarios, {args.workers} workers)\n')
        params = runs_dir / name / 'teaching.yaml'
        _write_params(cost, raw.get('sim') or {}, params)
        t0 = time.perf_counter()
        summary = run_experiment(scenarios, ['joint'], [DEFAULT_OPTIMIZER], runs_dir / name,
                                 str(params), args.workers)
        stats[name] = _summarise(summary, time.perf_counter() - t0)
        s = stats[name]
        sys.stderr.write(f'  {s["successes"]}/{s["runs"]} solved, '
                         f'{s["wall_time_s"]:.0f} s\n')
    wall = time.perf_counter() - t_all

    results = [{'parameter': key, 'label': label, 'default': is_default, 'setting': name,
                'cost_params': {f.name: getattr(dict(settings)[name], f.name)
                                for f in fields(CostParams) if f.name != 'extra'},
                'stats': stats[name]} for key, label, is_default, name in plan]
    text = format_table(results)
    print(text)
    print(f'\n{len(settings)} settings x {len(scenarios)} scenarios, joint-space cost, '
          f'{DEFAULT_OPTIMIZER}: {wall:.0f} s on {args.workers} worker process(es).')
    out = {'scenarios': [str(s) for s in scenarios], 'method': 'joint',
           'optimizer': DEFAULT_OPTIMIZER, 'workers': args.workers, 'wall_time_s': wall,
           'results': results}
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(out, indent=1))
    paths = plot(results, Path(args.plot_dir))
    print(f'written: {args.json}, {", ".join(str(p) for p in paths)}')
    if args.data:
        write_bench_data(args.data, out, bench_command())
        print(f'records written to {args.data}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
