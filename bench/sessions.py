"""Teaching sessions over scenario sets, one worker, resumable: corrections, per obstacle, time.

    python bench/sessions.py --out out/baseline --set patterns --set gen:1:60 --set gen:2:60 \
        [--set gen:3:30 ...] [--method joint] [--optimizer batch-search] [--params FILE] \
        [--profile NAME] [--compare out/other]

A set is ``patterns`` (config/scenarios/pattern*.yaml), ``gen:SEED:COUNT`` (the first COUNT
scenarios of ``contact-path-teach generate --seed SEED``, written to ``out/gen/sSEED`` if not
there yet) or a folder of scenario files. Every session is one in-process run
(``runner.run_session``) and writes ``OUT/runs/<scenario>.json`` (a compact record) at once:
a run that is interrupted continues where it stopped. Prints per set: solved, corrections in
all, per distinct obstacle touched (median, max), total sim time, time per correction
(median), and with ``--compare`` the change against another output folder scenario by
scenario. Writes ``OUT/summary.json``.

Which obstacle each contact is on is MuJoCo's ground truth (``true_obstacle``; for reports
only, the planner never sees it); for records that lack it (runs of older code) the obstacle
nearest to the simulator's contact point is taken.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import statistics
import sys
import time
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def scenario_files(spec: str, gen_root: Path) -> list[Path]:
    """The scenario files of one ``--set``."""
    if spec == 'patterns':
        from contact_path_teach.scenarios import builtin_scenarios
        return list(builtin_scenarios())
    if spec.startswith('gen:'):
        _, seed, count = spec.split(':')
        seed, count = int(seed), int(count)
        folder = gen_root / f's{seed}'
        names = sorted(folder.glob('*.yaml')) if folder.is_dir() else []
        if len(names) < count:
            from contact_path_teach.generate import write_scenarios
            sys.stderr.write(f'generating seed {seed} ({count}) into {folder}\n')
            write_scenarios(seed, count, folder)
            names = sorted(folder.glob('*.yaml'))
        return [p for p in names if int(p.stem.split('_')[2]) < count]
    folder = Path(spec)
    files = sorted(folder.glob('*.yaml'))
    if not files:
        raise SystemExit(f'no scenario files in {folder}')
    return files


def _rotation(quat: list[float]) -> np.ndarray:
    w, x, y, z = quat
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def obstacle_distance(obstacle: dict[str, Any], point: np.ndarray) -> float:
    """Distance of ``point`` from the obstacle's surface region (0 inside) [m]."""
    local = _rotation(obstacle['quaternion']).T @ (np.asarray(point) - obstacle['position'])
    size = np.asarray(obstacle['size'], float)
    if obstacle['type'] == 'box':
        return float(np.linalg.norm(np.maximum(np.abs(local) - size / 2, 0.0)))
    if obstacle['type'] == 'cylinder':
        radial = max(float(np.hypot(local[0], local[1])) - size[0], 0.0)
        axial = max(abs(float(local[2])) - size[1] / 2, 0.0)
        return float(np.hypot(radial, axial))
    return max(float(np.linalg.norm(local)) - size[0], 0.0)


def nearest_obstacle(obstacles: list[dict[str, Any]], point: list[float] | None) -> str | None:
    """The obstacle (or the floor) nearest to a simulator contact point."""
    if point is None:
        return None
    best = ('floor', abs(float(point[2])))
    for obs in obstacles:
        d = obstacle_distance(obs, np.asarray(point, float))
        if d < best[1]:
            best = (obs['name'], d)
    return best[0]


def compact(report: dict[str, Any], wall_s: float) -> dict[str, Any]:
    """What the bench keeps of a session report."""
    contacts = []
    for i, c in enumerate(report['contacts']):
        obstacle = c.get('true_obstacle')
        nearest = nearest_obstacle(report['obstacles'], c.get('true_position'))
        contacts.append({'part': c['part'], 'link_index': c['link_index'],
                         'true_part': c.get('true_part'), 'true_link': c.get('true_link'),
                         'obstacle': obstacle if obstacle is not None else nearest,
                         'nearest_obstacle': nearest,
                         'corrected': i < report['corrections'],
                         'sim_time_s': c['sim_time_s']})
    return {'scenario': report['scenario'], 'scenario_file': report['scenario_file'],
            'method': report['method'], 'optimizer': report['optimizer'],
            'success': report['success'], 'reason': report['reason'],
            'corrections': report['corrections'], 'contacts': contacts,
            'optimization_ms': report['optimization_ms'],
            'total_sim_time_s': report['total_sim_time_s'], 'wall_time_s': wall_s,
            'peak_contact_force_n': report['peak_contact_force_n'],
            'per_obstacle': per_obstacle(contacts),
            'final_control_points': report['final_control_points'],
            'profile': report.get('profile')}


def per_obstacle(contacts: list[dict[str, Any]]) -> dict[str, int]:
    """Corrections caused by contacts on each distinct obstacle touched (None: no truth)."""
    out: dict[str, int] = {}
    for c in contacts:
        key = str(c['obstacle'])
        out[key] = out.get(key, 0) + int(c['corrected'])
    return out


def stats(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Success, corrections (in all, per obstacle), sim time, ms per correction."""
    per_obs = [n for r in records for k, n in r['per_obstacle'].items() if k != 'None']
    # a failed session's last contact caused no correction but its obstacle was met: it
    # counts as one more (it would have needed at least that)
    failed_extra = [n + 1 for r in records if not r['success']
                    for k, n in r['per_obstacle'].items()
                    if k != 'None' and r['contacts'] and str(r['contacts'][-1]['obstacle']) == k]
    ms = [x for r in records for x in r['optimization_ms']]
    return {'sessions': len(records), 'solved': sum(r['success'] for r in records),
            'corrections': sum(r['corrections'] for r in records),
            'max_corrections': max((r['corrections'] for r in records), default=0),
            'obstacles_touched': len(per_obs),
            'per_obstacle_median': statistics.median(per_obs) if per_obs else None,
            'per_obstacle_mean': statistics.mean(per_obs) if per_obs else None,
            'per_obstacle_max': max(per_obs, default=0),
            'per_obstacle_max_failed_plus_one': max(failed_extra, default=0),
            'per_obstacle_over_1': sum(n > 1 for n in per_obs),
            'per_obstacle_over_3': sum(n > 3 for n in per_obs),
            'sim_time_s': sum(r['total_sim_time_s'] for r in records),
            'ms_per_correction_median': statistics.median(ms) if ms else None,
            'ms_per_correction_max': max(ms, default=None),
            'wall_time_s': sum(r['wall_time_s'] for r in records),
            'failed': sorted(r['scenario'] for r in records if not r['success'])}


def format_row(label: str, s: dict[str, Any]) -> str:
    med = s['per_obstacle_median']
    ms = s['ms_per_correction_median']
    return (f'| {label} | {s["solved"]}/{s["sessions"]} | {s["corrections"]} | '
            f'{"-" if med is None else f"{med:g}"} / {s["per_obstacle_max"]} | '
            f'{s["sim_time_s"]:.0f} | {"-" if ms is None else f"{ms:.1f}"} |')


HEADER = ('| set | solved | corrections | per obstacle median / max | sim time [s] | '
          'ms/correction median |\n|---|---|---|---|---|---|')


def run_one(path: Path, method: str, optimizer: str, cost: Any, sim: Any) -> dict[str, Any]:
    """One in-process session; its compact record."""
    from contact_path_teach.runner import run_session
    from contact_path_teach.scenarios import load_scenario
    scenario = load_scenario(path)
    t0 = time.perf_counter()
    report, _ = run_session(scenario, method, optimizer, cost, sim)
    return compact(report, time.perf_counter() - t0)


def run_set(files: list[Path], runs: Path, method: str, optimizer: str, cost: Any, sim: Any,
            progress: Any = None) -> dict[str, dict[str, Any]]:
    """Sessions of ``files``, each written to ``runs/<scenario>.json`` at once and read from
    there when it exists (a run interrupted continues where it stopped)."""
    runs.mkdir(parents=True, exist_ok=True)
    out = {}
    for path in files:
        run_file = runs / f'{path.stem}.json'
        if run_file.exists():
            rec = json.loads(run_file.read_text())
        else:
            rec = run_one(path, method, optimizer, cost, sim)
            tmp = run_file.with_suffix('.tmp')
            tmp.write_text(json.dumps(rec))
            tmp.replace(run_file)
        out[path.stem] = rec
        if progress:
            progress(path.stem, rec)
    return out


def load_settings(args: argparse.Namespace) -> tuple[Any, Any]:
    from contact_path_teach.runner import load_params
    if args.profile:
        from contact_path_teach.profiles import profile  # not in older code
        chosen = profile(args.profile, args.params)
        args.optimizer = args.optimizer or chosen.optimizer
        return chosen.cost, chosen.sim
    return load_params(args.params)


def compare(records: dict[str, dict[str, Any]], other_dir: Path) -> str:
    """Scenario by scenario against another output folder (same scenario names)."""
    lines = []
    more, fewer, worse_by_2 = [], [], []
    for name, r in records.items():
        f = other_dir / 'runs' / f'{name}.json'
        if not f.exists():
            continue
        o = json.loads(f.read_text())
        d = r['corrections'] - o['corrections']
        (more if d > 0 else fewer if d < 0 else []).append(name)
        if d > 1:
            worse_by_2.append(f'{name} ({o["corrections"]} -> {r["corrections"]})')
        if r['success'] != o['success']:
            lines.append(f'  {name}: success {o["success"]} -> {r["success"]}')
    lines.insert(0, f'against {other_dir}: {len(fewer)} scenarios need fewer corrections, '
                    f'{len(more)} more; more than one more: {len(worse_by_2)} '
                    f'{worse_by_2[:20]}')
    return '\n'.join(lines)


def plot_against(records: dict[str, dict[str, Any]], other_dir: Path, path: Path,
                 label: str = 'this run') -> list[Path]:
    """Corrections per distinct obstacle touched and per scenario, this run against another
    (bars side by side), PNG 800x600 and SVG."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    other = {}
    for name in records:
        f = other_dir / 'runs' / f'{name}.json'
        if f.exists():
            other[name] = json.loads(f.read_text())
    fig, axes = plt.subplots(1, 2, figsize=(8.0, 6.0))
    for ax, what in zip(axes, ('per obstacle', 'per scenario')):
        def values(recs: dict[str, dict[str, Any]]) -> list[int]:
            if what == 'per scenario':
                return [r['corrections'] for r in recs.values()]
            return [n for r in recs.values() for k, n in r['per_obstacle'].items()
                    if k != 'None']
        mine, theirs = values({k: records[k] for k in other}), values(other)
        top = max(mine + theirs + [1])
        bins = np.arange(0, top + 1)
        width = 0.4
        for shift, vals, name in ((-width / 2, theirs, f'{other_dir.name} ({sum(theirs)})'),
                                  (width / 2, mine, f'{label} ({sum(mine)})')):
            counts = [sum(v == b for v in vals) for b in bins]
            ax.bar(bins + shift, counts, width, label=name)
        ax.set_xticks(bins)
        ax.set_xlabel(f'corrections {what}')
        ax.set_ylabel('obstacles touched' if what == 'per obstacle' else 'scenarios')
        ax.set_yscale('log')
        ax.legend(fontsize=8)
    fig.suptitle(f'{len(other)} sessions: corrections per distinct obstacle touched '
                 '(MuJoCo ground truth) and per scenario', fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    out = [path.with_suffix('.png'), path.with_suffix('.svg')]
    fig.savefig(out[0], dpi=100)
    fig.savefig(out[1])
    plt.close(fig)
    return out


def slim(record: dict[str, Any]) -> dict[str, Any]:
    """What a result file keeps of a session record (``stats`` needs it)."""
    return {'scenario': record['scenario'], 'success': record['success'],
            'corrections': record['corrections'], 'per_obstacle': record['per_obstacle'],
            'contacts': [{'obstacle': c['obstacle']} for c in record['contacts']],
            'optimization_ms': record['optimization_ms'],
            'total_sim_time_s': record['total_sim_time_s'], 'wall_time_s': record['wall_time_s']}


def tables(sets: dict[str, list[dict[str, Any]]]) -> str:
    """One row per set (and all of them): solved, corrections, per obstacle, sim time."""
    lines = [HEADER]
    for spec, recs in sets.items():
        lines.append(format_row(spec, stats(recs)))
    if len(sets) > 1:
        lines.append(format_row('all', stats([r for recs in sets.values() for r in recs])))
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', required=True)
    ap.add_argument('--set', action='append', required=True, dest='sets')
    ap.add_argument('--method', default='joint')
    ap.add_argument('--optimizer', default=None, help='default: the default optimiser')
    ap.add_argument('--params', default=None, help='teaching.yaml (default config/)')
    ap.add_argument('--profile', default=None, help='a named profile (paper, default, ...)')
    ap.add_argument('--gen-root', default=str(REPO / 'out' / 'gen'))
    ap.add_argument('--compare', default=None, help='another output folder of this bench; '
                    'prints the change scenario by scenario')
    ap.add_argument('--plot', help='with --compare: a figure of both (FILE.png, FILE.svg)')
    ap.add_argument('--quiet', action='store_true')
    ap.add_argument('--data', metavar='FILE',
                    help='also write the sessions per set with command, date and machine '
                         '(bench/data/NAME.json, for bench/tables.py)')
    args = ap.parse_args(argv)
    from contact_path_teach.core.optimizers import DEFAULT_OPTIMIZER
    out = Path(args.out)
    (out / 'runs').mkdir(parents=True, exist_ok=True)
    cost, sim = load_settings(args)
    args.optimizer = args.optimizer or DEFAULT_OPTIMIZER
    sets = {spec: scenario_files(spec, Path(args.gen_root)) for spec in args.sets}
    total = sum(len(v) for v in sets.values())
    done = 0
    t0 = time.perf_counter()
    records: dict[str, dict[str, dict[str, Any]]] = {}

    def progress(name: str, rec: dict[str, Any]) -> None:
        nonlocal done
        done += 1
        if not args.quiet:
            sys.stderr.write(f'\r{done}/{total} {time.perf_counter() - t0:6.0f} s '
                             f'{name:<32} {rec["corrections"]:2d} '
                             f'{"ok" if rec["success"] else "FAILED"}   ')
            sys.stderr.flush()

    for spec, files in sets.items():
        records[spec] = run_set(files, out / 'runs', args.method, args.optimizer, cost, sim,
                                progress)
    if not args.quiet:
        sys.stderr.write('\n')
    summary = {'method': args.method, 'optimizer': args.optimizer, 'params': args.params,
               'profile': args.profile, 'sets': {}}
    for spec, recs in records.items():
        summary['sets'][spec] = stats(list(recs.values()))
    if len(records) > 1:
        summary['all'] = stats([r for recs in records.values() for r in recs.values()])
    sets_records = {spec: [slim(r) for r in recs.values()] for spec, recs in records.items()}
    print(tables(sets_records))
    for spec, recs in records.items():
        failed = summary['sets'][spec]['failed']
        if failed:
            print(f'{spec}: not solved: {failed}')
    if args.compare:
        flat = {k: v for recs in records.values() for k, v in recs.items()}
        print(compare(flat, Path(args.compare)))
        if args.plot:
            print('written:', *plot_against(flat, Path(args.compare), Path(args.plot),
                                            out.name))
    (out / 'summary.json').write_text(json.dumps(summary, indent=1))
    if args.data:
        from contact_path_teach.bench_data import bench_command, write_bench_data
        write_bench_data(args.data, sets_records, bench_command(), method=args.method,
                         optimizer=args.optimizer, params=args.params, profile=args.profile)
        print(f'records written to {args.data}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
