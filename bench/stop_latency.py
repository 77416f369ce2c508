"""Stop latency over DDS, and the DDS sessions against the in-process loop, on the patterns.

    python bench/stop_latency.py [--out out/stop_latency] [--scenario FILE]... [--lockstep]
                                 [--data FILE]

For each scenario (default: the ten built-in patterns) one ``contact-path-teach session``
(every node its own process) and one in-process ``run``, one after the other. Prints per
contact the latency budget (docs/nodes.md): from the first sample over the thresholds (onset)
to the stop on the controller topic - in sim time where the simulator's controller took it, and in
wall time from the follower's receipt of the onset sample to the simulator's receipt of the
stop - and per scenario whether the DDS session equals the in-process run (outcome,
corrections, control points). Writes ``OUT/stop_latency.json`` and with ``--data FILE`` the
same records with the command, date and machine (bench/tables.py reads them).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import statistics
import sys
import time

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from contact_path_teach.bench_data import bench_command, write_bench_data  # noqa: E402
from contact_path_teach.runner import run_session  # noqa: E402
from contact_path_teach.scenarios import load_scenario  # noqa: E402
from contact_path_teach.session import run_ros_session  # noqa: E402


def _median_max(values: list[float]) -> str:
    if not values:
        return '- | -'
    return f'{statistics.median(values):.1f} | {max(values):.1f}'


def tables(records: dict) -> str:
    """The latency budget over every stop, and the DDS sessions against the in-process runs."""
    rows, stops = records['scenarios'], records['stops']
    sim_ms = [s['sim_ms'] for s in stops if 'sim_ms' in s]
    wall_ms = [s['wall_ms'] for s in stops if s.get('wall_ms') is not None]
    after = [s['after_confirming_ms'] for s in stops if 'after_confirming_ms' in s]
    fsim = [s['follower_sim_ms'] for s in stops if s.get('follower_sim_ms') is not None]
    fwall = [s['follower_wall_ms'] for s in stops if s.get('follower_wall_ms') is not None]
    diff = max((r['max_control_point_difference_mm'] for r in rows), default=0.0)
    lines = [f'| stop latency from the first sample over the thresholds ({len(stops)} stops) '
             '| median | max |', '|---|---|---|',
             f"| sim time, to where the simulator's controller took the stop [ms] | "
             f'{_median_max(sim_ms)} |',
             f'| ... of it after the confirming sample [ms] | {_median_max(after)} |',
             f"| wall time, the follower's receipt of the onset sample to the simulator's "
             f'receipt of the stop [ms] | {_median_max(wall_ms)} |',
             f'| the follower alone: newest sample when it sent the stop, sim time [ms] | '
             f'{_median_max(fsim)} |',
             f'| the follower alone: wall time from the onset sample to sending [ms] | '
             f'{_median_max(fwall)} |',
             '',
             '| scenarios | the same as in-process (outcome, corrections, control points) | '
             'largest control point difference [mm] | session wall time, median [s] | '
             'sim time, median [s] |', '|---|---|---|---|---|',
             f'| {len(rows)} | {sum(r["same"] for r in rows)}/{len(rows)} | {diff:.3f} | '
             f'{statistics.median(r["session_s"] or 0.0 for r in rows):.1f} | '
             f'{statistics.median(r["sim_s"] for r in rows):.1f} |']
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', default='out/stop_latency')
    parser.add_argument('--scenario', action='append')
    parser.add_argument('--lockstep', action='store_true')
    parser.add_argument('--data', metavar='FILE',
                        help='also write the records with command, date and machine '
                             '(bench/data/NAME.json, for bench/tables.py)')
    args = parser.parse_args(argv)
    scenarios = [Path(s) for s in args.scenario] if args.scenario else \
        sorted((REPO / 'config' / 'scenarios').glob('pattern*.yaml'))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, stops = [], []
    for path in scenarios:
        t0 = time.perf_counter()
        ros = run_ros_session(path, out_dir=out / path.stem, timeout_s=600.0,
                              lockstep=True if args.lockstep else None)
        inproc, _ = run_session(load_scenario(path), ros['method'], ros['optimizer'])
        diff = max((float(np.max(np.abs(np.asarray(a) - np.asarray(b))))
                    for a, b in zip(ros['control_points_per_attempt'],
                                    inproc['control_points_per_attempt'])), default=0.0)
        same = (ros['success'] == inproc['success'] and ros['reason'] == inproc['reason']
                and ros['corrections'] == inproc['corrections']
                and len(ros['control_points_per_attempt']) ==
                len(inproc['control_points_per_attempt']))
        for s in ros['ros']['stop_latency']:
            stops.append({'scenario': path.stem, **s})
        row = {'scenario': path.stem, 'same': same, 'success': ros['success'],
               'corrections': ros['corrections'], 'inprocess_corrections': inproc['corrections'],
               'max_control_point_difference_mm': diff * 1e3,
               'session_s': ros['ros']['timing_s'].get('session_s'),
               'sim_s': ros['total_sim_time_s'], 'wall_s': time.perf_counter() - t0}
        rows.append(row)
        lat = ', '.join(f'{s["sim_ms"]:.0f}/{s.get("wall_ms", float("nan")):.1f}'
                        for s in ros['ros']['stop_latency'])
        print(f'{path.stem}: {"same" if same else "DIFFERENT"} as in-process '
              f'({ros["corrections"]} vs {inproc["corrections"]} corrections, control points '
              f'within {diff * 1e3:.3f} mm); session {row["session_s"]:.1f} s for '
              f'{row["sim_s"]:.1f} s sim; stops sim/wall ms: {lat}', flush=True)
    records = {'scenarios': rows, 'stops': stops}
    print()
    print(tables(records))
    (out / 'stop_latency.json').write_text(json.dumps(records, indent=1))
    if args.data:
        write_bench_data(args.data, records, bench_command(), lockstep=args.lockstep)
        print(f'records written to {args.data}')
    return 0 if all(r['same'] for r in rows) else 1


if __name__ == '__main__':
    raise SystemExit(main())
