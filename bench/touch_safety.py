"""Safe touches: peak force per part, force at detection, detection delay, sim-time cost.

    python bench/touch_safety.py --scenarios config/scenarios out/generated ... \\
        [--limit 65 --limit 30] [--config safe --config default] [--json out/touch_safety.json]
        [--plot docs/touch_safety.png] [--report-only] [--data FILE]

Every scenario is taught (joint-space cost, default optimiser) under each configuration and
force limit; MuJoCo's contact list gives every touch of every session (sim/touches.py: follow,
retract, hold, return), detected or not. Configurations:

- ``safe``: the safe profile (config/safe.yaml: every touch point under its own permissible
  speed, returns and retracts included; detector: 5 samples within 100, or the low-passed
  contact torque);
- ``default``: config/teaching.yaml as shipped: the hand speed capped at force_limit /
  impact_force_per_speed, returns uncapped, 5 consecutive samples to confirm;
- ``hand``: the hand cap with the safe profile's detector.

``--set KEY=VALUE`` (a ``sim`` parameter of config/teaching.yaml, repeatable) changes every
configuration; its results are kept apart (``safe[contact_normal_cone_deg=45]``), e.g. the
normal cone docs/safety.md measures on arm03/arm04.

Results go to ``--json`` after every session, keyed by configuration, limit and scenario file:
a run that is stopped resumes where it was. One process (the machine is shared).
Prints markdown tables: sessions (solved, corrections, sim time against ``default``), peak
force per touching link, detection (force at detection, delay, touches over 10 N detected
within 10 ms, undetected touches and their largest force, the largest force before
detection), touches by phase, and every touch over its limit.
"""

from __future__ import annotations

import argparse
from dataclasses import fields, replace
import json
from pathlib import Path
import statistics
import sys
import time

import numpy as np
import yaml

from contact_path_teach.bench_data import bench_command, write_bench_data
from contact_path_teach.runner import load_params, run_session
from contact_path_teach.scenarios import load_scenario

SAFE_DETECTOR = {'debounce_window': 100, 'filter_factor': 0.7}
CONFIGS = {'safe': {'speed_limit': 'points', **SAFE_DETECTOR},
           'default': {},
           'hand': {'speed_limit': 'hand', **SAFE_DETECTOR}}
CHECK_N = 10.0          # touches over this are to be detected within CHECK_MS
CHECK_MS = 10.0
TOUCH_KEYS = ('link', 'part', 'obstacle', 'phase', 'first_touch_s', 'detected_s',
              'detection_delay_ms', 'force_at_detection_n', 'peak_force_n', 'first_force_n',
              'max_undetected_force_n', 'over_check_s', 'speed_mps', 'approach_speed_mps',
              'effective_mass_kg')


def scenario_files(paths: list[str]) -> list[Path]:
    out: list[Path] = []
    for p in paths:
        p = Path(p)
        out += sorted(p.glob('*.yaml')) if p.is_dir() else [p]
    return out


def parse_sets(items: list[str]) -> dict:
    """``KEY=VALUE`` pairs of ``sim`` parameters, the values read as YAML."""
    from contact_path_teach.sim.arm_sim import SimParams
    known = {f.name for f in fields(SimParams)}
    out = {}
    for item in items:
        key, sep, value = item.partition('=')
        if not sep or key not in known:
            raise SystemExit(f'--set {item!r}: expected KEY=VALUE with KEY a sim parameter '
                             f'(one of {", ".join(sorted(known))})')
        if key == 'force_limit_n':
            raise SystemExit('--set force_limit_n: give the force limit with --limit')
        out[key] = yaml.safe_load(value)
    return out


def config_key(config: str, sets: dict) -> str:
    """A configuration's name in the results: ``safe``, ``safe[key=value]`` with --set."""
    return config + ''.join(f'[{k}={v}]' for k, v in sorted(sets.items()))


def params_for(config: str, limit: float, base, sets: dict | None = None):
    """The SimParams of ``config`` (a CONFIGS name) at ``limit`` [N], ``sets`` on top."""
    return replace(base, force_limit_n=limit, **{**CONFIGS[config], **(sets or {})})


def run_one(path: Path, config: str, limit: float, cost, base, sets: dict | None = None
            ) -> dict:
    params = params_for(config, limit, base, sets)
    report, _ = run_session(load_scenario(path), 'joint', cost_params=cost, sim_params=params)
    return {'scenario': report['scenario'], 'success': report['success'],
            'corrections': report['corrections'], 'sim_time_s': report['total_sim_time_s'],
            'wall_time_s': report['wall_time_s'], 'summary': report['touch_summary'],
            'touches': [{k: t.get(k) for k in TOUCH_KEYS} for t in report['touches']],
            'contacts': [{'part': c['part'], 'link': c['link'], 'true_part': c['true_part'],
                          'true_link': c['true_link']} for c in report['contacts']]}


def _q(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else float('nan')


def _fmt(x: float | None, f: str = '.1f') -> str:
    return '-' if x is None or (isinstance(x, float) and np.isnan(x)) else format(x, f)


def tables(results: dict, files: list[Path], configs: list[str], limits: list[float]) -> str:
    keys = [str(f) for f in files]
    lines = []
    runs = {}
    for c in configs:
        for lim in limits:
            sel = [results.get(f'{c}|{lim:g}|{k}') for k in keys]
            runs[(c, lim)] = [r for r in sel if r is not None]
    # every touch of each (config, limit)'s sessions, gathered once for all the tables
    touches_of = {key: [t for r in rs for t in r['touches']] for key, rs in runs.items()}
    lines.append(f'{len(files)} scenarios; joint-space cost, default optimiser\n')
    lines.append('| config | limit [N] | sessions | solved | corrections | sim time [s] | '
                 'against default | touches over the limit | largest touch [N] |')
    lines.append('|---|---|---|---|---|---|---|---|---|')
    for (c, lim), rs in runs.items():
        if not rs:
            continue
        today = next((t for (c2, l2), t in runs.items()
                      if l2 == lim and c2.split('[')[0] == 'default'), [])
        ratio = (sum(r['sim_time_s'] for r in rs) / sum(r['sim_time_s'] for r in today)
                 if len(today) == len(rs) and today else None)
        touches = touches_of[(c, lim)]
        over = sum(t['peak_force_n'] > lim for t in touches)
        lines.append(f"| {c} | {lim:g} | {len(rs)} | {sum(r['success'] for r in rs)} | "
                     f"{sum(r['corrections'] for r in rs)} | "
                     f"{sum(r['sim_time_s'] for r in rs):.0f} | {_fmt(ratio, '.2f')}x | "
                     f"{over} / {len(touches)} | "
                     f"{max((t['peak_force_n'] for t in touches), default=0):.1f} |")
    lines.append('\nPeak force per touching link (every touch, every phase) [N]:\n')
    lines.append('| config | limit [N] | link | touches | median | 95 % | max | over the limit |')
    lines.append('|---|---|---|---|---|---|---|---|')
    for (c, lim), rs in runs.items():
        touches = touches_of[(c, lim)]
        for link in sorted({t['link'] for t in touches}):
            f = [t['peak_force_n'] for t in touches if t['link'] == link]
            lines.append(f'| {c} | {lim:g} | {link} | {len(f)} | {statistics.median(f):.1f} | '
                         f'{_q(f, 95):.1f} | {max(f):.1f} | {sum(x > lim for x in f)} |')
    lines.append(f'\nDetection (touches over {CHECK_N:g} N: detected within {CHECK_MS:g} ms of '
                 'exceeding it; undetected: never detected; before detection: the largest '
                 'force of any touch on a sample before its detection):\n')
    lines.append('| config | limit [N] | force at detection median / max [N] | delay after '
                 'first touch median / 95 % / max [ms] | over 10 N: detected within 10 ms | '
                 'slowest after exceeding 10 N [ms] | undetected touches (largest force [N]) | '
                 'largest force before detection [N] |')
    lines.append('|---|---|---|---|---|---|---|---|')
    for (c, lim), rs in runs.items():
        touches = touches_of[(c, lim)]
        det = [t for t in touches if t['detected_s'] is not None]
        fd = [t['force_at_detection_n'] for t in det]
        dl = [t['detection_delay_ms'] for t in det]
        over = [t for t in touches if t['over_check_s'] is not None]
        late = [(t['detected_s'] - t['over_check_s']) * 1e3 if t['detected_s'] is not None
                else None for t in over]
        ok = sum(x is not None and x <= CHECK_MS + 1e-6 for x in late)
        und = [t for t in touches if t['detected_s'] is None]
        lines.append(
            f'| {c} | {lim:g} | {_fmt(statistics.median(fd) if fd else None)} / '
            f'{_fmt(max(fd, default=None))} | {_fmt(statistics.median(dl) if dl else None, ".0f")}'
            f' / {_q(dl, 95):.0f} / {_fmt(max(dl, default=None), ".0f")} | {ok} / {len(over)} | '
            f'{"never" if any(x is None for x in late) else _fmt(max(late, default=0.0), ".0f")}'
            f' | {len(und)} ({_fmt(max((t["peak_force_n"] for t in und), default=0.0))}) | '
            f'{_fmt(max((t["max_undetected_force_n"] for t in touches), default=0.0))} |')
    lines.append('\nTouches by phase:\n')
    lines.append('| config | limit [N] | phase | touches | detected | max force [N] |')
    lines.append('|---|---|---|---|---|---|')
    for (c, lim), rs in runs.items():
        touches = touches_of[(c, lim)]
        for phase in ('follow', 'retract', 'hold', 'return', 'reset'):
            sel = [t for t in touches if t['phase'] == phase]
            if sel:
                lines.append(f"| {c} | {lim:g} | {phase} | {len(sel)} | "
                             f"{sum(t['detected_s'] is not None for t in sel)} | "
                             f"{max(t['peak_force_n'] for t in sel):.1f} |")
    lines.append('\nTouches over their limit:\n')
    lines.append('| config | limit [N] | scenario | link | phase | peak [N] | first step [N] |')
    lines.append('|---|---|---|---|---|---|---|')
    for (c, lim), rs in runs.items():
        for r in rs:
            for t in r['touches']:
                if t['peak_force_n'] > lim:
                    lines.append(f"| {c} | {lim:g} | {r['scenario']} | {t['link']} | "
                                 f"{t['phase']} | {t['peak_force_n']:.1f} | "
                                 f"{t['first_force_n']:.1f} |")
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--scenarios', nargs='+', default=['config/scenarios'])
    ap.add_argument('--limit', type=float, action='append')
    ap.add_argument('--config', choices=sorted(CONFIGS), action='append')
    ap.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                    help='a sim parameter for every configuration (kept apart in --json)')
    ap.add_argument('--json', default='out/touch_safety.json')
    ap.add_argument('--report-only', action='store_true', help='print the tables from --json')
    ap.add_argument('--plot', default=None,
                    help='also draw the peak force of every touch per part (PNG and SVG)')
    ap.add_argument('--data', metavar='FILE',
                    help='also write the results with command, date and machine '
                         '(bench/data/NAME.json, for bench/tables.py)')
    args = ap.parse_args(argv)
    limits = args.limit or [65.0]
    sets = parse_sets(args.set)
    configs = [config_key(c, sets) for c in (args.config or ['safe', 'default'])]
    files = scenario_files(args.scenarios)
    out = Path(args.json)
    results = json.loads(out.read_text()) if out.exists() else {}
    cost, base = load_params()
    todo = [(c, lim, f) for c in configs for lim in limits for f in files
            if f'{c}|{lim:g}|{f}' not in results]
    t0 = time.perf_counter()
    for i, (c, lim, f) in enumerate(todo if not args.report_only else []):
        results[f'{c}|{lim:g}|{f}'] = run_one(f, c.split('[')[0], lim, cost, base, sets)
        tmp = out.with_suffix('.tmp')
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(json.dumps(results))
        tmp.replace(out)
        done = time.perf_counter() - t0
        sys.stderr.write(f'\r{i + 1}/{len(todo)} {c} {lim:g} N {f.stem:<34} {done:.0f} s, '
                         f'about {done / (i + 1) * (len(todo) - i - 1):.0f} s to go   ')
        sys.stderr.flush()
    if todo and not args.report_only:
        sys.stderr.write('\n')
    print(tables(results, files, configs, limits))
    if args.plot:
        print(f'plot: {plot(results, files, configs, limits, Path(args.plot))}')
    print(f'\nresults: {out}')
    if args.data:
        keys = {f'{c}|{lim:g}|{f}' for c in configs for lim in limits for f in files}
        write_bench_data(args.data, {'results': {k: v for k, v in results.items() if k in keys},
                                     'files': [str(f) for f in files], 'configs': configs,
                                     'limits': limits}, bench_command())
        print(f'records written to {args.data}')
    return 0


def tables_of(records: dict) -> str:
    """The tables of a result file (``--data``)."""
    return tables(records['results'], [Path(f) for f in records['files']], records['configs'],
                  records['limits'])


def plot(results: dict, files: list[Path], configs: list[str], limits: list[float],
         path: Path) -> Path:
    """Peak force of every touch (every phase, detected or not), one panel per limit, one
    column of dots per touching link and configuration, the limit drawn across."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    keys = [str(f) for f in files]
    every = [t for r in results.values() for t in r['touches']]
    rank = {'object': 0, 'hand': 1}
    links = sorted({(t['part'], t['link']) for t in every},
                   key=lambda pl: (rank.get(pl[0], 2), [-ord(ch) for ch in pl[1]]))
    fig, axes = plt.subplots(1, len(limits), figsize=(5.5 * len(limits), 4.2), squeeze=False)
    rng = np.random.default_rng(0)                       # jitter only
    colours = {'default': 'tab:red', 'safe': 'tab:green', 'hand': 'tab:orange'}
    for ax, lim in zip(axes[0], limits):
        for j, c in enumerate(configs):
            touches = [t for k in keys if (r := results.get(f'{c}|{lim:g}|{k}'))
                       for t in r['touches']]
            for i, pl in enumerate(links):
                f = [t['peak_force_n'] for t in touches if (t['part'], t['link']) == pl]
                x = i + (j - (len(configs) - 1) / 2) * 0.3 + rng.uniform(-0.08, 0.08, len(f))
                ax.scatter(x, f, s=8, alpha=0.6, color=colours.get(c.split('[')[0], 'tab:blue'),
                           label=c if i == 0 else None)
        ax.axhline(lim, color='k', lw=1, ls='--')
        ax.set_yscale('log')
        ax.set_xticks(range(len(links)), [link.replace('_', ' ') for _, link in links])
        ax.set_title(f'force limit {lim:g} N ({len(keys)} scenarios)')
        ax.set_ylabel('peak force of each touch [N] (MuJoCo)')
        ax.legend(loc='upper left')
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    fig.savefig(path.with_suffix('.svg'))
    plt.close(fig)
    return path


if __name__ == '__main__':
    sys.exit(main())
