"""Sensor noise and the contact force limit, measured at the default hand speed.

    python bench/noise_and_force.py [--hours 1.0] [--json out/noise_and_force.json]
                                    [--scenarios config/scenarios] [--data FILE]

For each noise level (none, realistic, twice realistic):

- free motion: every pattern's taught path, forward and back, in its scene with the obstacles
  removed, for ``--hours`` of sim time in all (shared evenly by the patterns); the detector of
  the session (tau_c by inverse dynamics, per-joint thresholds, 5-sample debounce) runs on the
  noisy samples and every confirmation is a false contact (counted, then the detector goes on);
  also the largest |tau_c| / threshold seen, how close free motion comes to a false contact;
- sessions: every pattern taught with the joint-space cost and the default optimiser: solved,
  corrections, detection delay after the first ground-truth touch, peak contact force (MuJoCo's
  contact list, for measuring only), contacts with no real touch behind them.

Then the force limit: the same sessions (realistic noise) with the mechanism off (no speed limit,
no retract), with the earlier hand-speed cap and with every touch point under its own
permissible speed (the safe profile), at the default limit and at a limit below the
uncapped peak.

Realistic noise (sources, also in contact_path_teach/sim/arm_sim.py):

- joint angles 5e-5 rad: the quantisation noise (step / sqrt(12)) of a 0.01 deg link-side joint
  position sensor, DLR Lightweight Robot III ("measures the absolute joint angle at 0,01 deg",
  https://www.dlr.de/rm/en/desktopdefault.aspx/tabid-3978/6178_read-8937/);
- joint torques 0.03 N m: the RMS error 0.0266 N m (3-sigma resolution 0.0224 N m at 1 kHz
  unfiltered) of a cobot joint torque sensor, H.-B. Kim, B.-I. Ham, K.-S. Kim, "Compact Optical
  Single-axis Joint Torque Sensor Using Redundant Photo-Reflectors and Quadratic-Programming
  Calibration", arXiv:2603.16040 (2026), https://arxiv.org/html/2603.16040v1.

Prints markdown tables, writes JSON, shows progress on stderr. One process, one core.
"""

from __future__ import annotations

import argparse
from dataclasses import asdict, replace
import json
from pathlib import Path
import statistics
import sys
import time

import numpy as np

from contact_path_teach.arms import load_arm
from contact_path_teach.bench_data import bench_command, write_bench_data
from contact_path_teach.core.contact import ContactTorque
from contact_path_teach.core.trajectory import path_trajectory, retime
from contact_path_teach.runner import load_params, run_session
from contact_path_teach.scenarios import Scenario, builtin_scenarios, load_scenario, parse_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator, SimParams

# (name, joint angle noise std [rad], joint torque noise std [N m])
NOISE_LEVELS = [('none', 0.0, 0.0), ('realistic', 5e-5, 0.03), ('2x realistic', 1e-4, 0.06)]
REALISTIC = NOISE_LEVELS[1]
LOW_LIMIT_N = 30.0          # below the uncapped peak of pattern04 (58 N) and pattern10 (49 N)


def _progress(text: str) -> None:
    sys.stderr.write(f'\r{text:<78}')
    sys.stderr.flush()


def free_motion(scenario: Scenario, params: SimParams, seconds: float) -> dict:
    """The taught path forward and back without obstacles for ``seconds`` of sim time."""
    free = parse_scenario({'name': f'{scenario.name}_free', 'holds_object': scenario.holds_object,
                           'obstacles': [], 'waypoints': scenario.waypoints.tolist()})
    sim = ArmSimulator(free, params)
    params = sim.params                       # with the arm's gains and thresholds
    q0, _ = sim.arm.ik_tool_down(free.waypoints[0])
    forward = path_trajectory(sim.arm, free.waypoints, params.hand_speed, sim.dt, q0)
    backward = retime(forward.q[::-1], forward.x[::-1], params.hand_speed, sim.dt,
                      params.ramp_s)
    sim.reset(q0)
    residual = ContactTorque(sim.arm, params.estimator, params.torque_source)
    detector = params.detector()
    thresholds = np.asarray(params.thresholds)
    stats = {'samples': 0, 'false_contacts': 0, 'touches': 0, 'max_ratio': 0.0}

    def watch(i, t, q, qd, tau_s):
        tau_c = residual.update(t, q, qd, tau_s)
        stats['samples'] += 1
        stats['max_ratio'] = max(stats['max_ratio'], float(np.max(np.abs(tau_c) / thresholds)))
        if sim.data.ncon and sim.ground_truth():
            stats['touches'] += 1           # not free after all (would void the count)
        if detector.update(tau_c):
            stats['false_contacts'] += 1
            detector.reset()
        return False

    start = sim.time
    leg = 0
    while sim.time - start < seconds:
        sim.follow(forward if leg % 2 == 0 else backward, None, on_step=watch)
        leg += 1
    stats['sim_s'] = sim.time - start
    return stats


def sessions(scenarios: list[Scenario], params: SimParams, label: str) -> dict:
    """Every scenario taught (joint method, default optimiser) with ``params``."""
    out = {'patterns': {}, 'delays_ms': [], 'peaks_n': [], 'false_contacts': 0}
    for k, sc in enumerate(scenarios):
        _progress(f'{label}: session {sc.name} ({k + 1}/{len(scenarios)})')
        report, result = run_session(sc, 'joint', sim_params=params)
        peaks = [f for f in result.peak_contact_forces_n if f > 0]
        out['patterns'][sc.name] = {'success': report['success'],
                                    'corrections': report['corrections'],
                                    'peak_contact_force_n': max(peaks, default=0.0),
                                    'max_touch_force_n':
                                        report['touch_summary']['max_touch_force_n'],
                                    'sim_time_s': report['total_sim_time_s']}
        out['delays_ms'] += list(result.detection_delays_ms)
        out['peaks_n'] += peaks
        out['false_contacts'] += sum(c.true_part is None for c in result.contacts)
    runs = out['patterns'].values()
    out['solved'] = sum(r['success'] for r in runs)
    out['median_corrections'] = statistics.median(r['corrections'] for r in runs
                                                  if r['success']) if out['solved'] else None
    return out


def _med_max(values: list[float], fmt: str = '.0f') -> str:
    if not values:
        return '-'
    return f'{statistics.median(values):{fmt}} / {max(values):{fmt}}'


def tables(results: dict) -> str:
    """The noise levels, then the force limit's mechanisms (blocks apart by a blank line)."""
    limit = results['base_parameters']['force_limit_n']
    n = len(results['noise'][0]['sessions']['patterns']) if results['noise'] else 0
    lines = ['| noise | angle std [rad] | torque std [N m] | free motion [h] | false contacts '
             '(per h) | max abs(tau_c)/threshold, free | detection delay median / max [ms] | '
             f'peak force median / max [N] (limit {limit:g}) | solved | '
             'median corrections | sessions: contacts with no touch |',
             '|---|---|---|---|---|---|---|---|---|---|---|']
    for row in results['noise']:
        f, s = row['free_motion'], row['sessions']
        lines.append(f"| {row['level']} | {row['angle_noise_rad']:g} | "
                     f"{row['torque_noise_nm']:g} | {f['hours']:.2f} | {f['false_contacts']} "
                     f"({f['per_hour']:.1f}) | {f['max_ratio']:.2f} | "
                     f"{_med_max(s['delays_ms'])} | {_med_max(s['peaks_n'])} | "
                     f"{s['solved']}/{n} | {s['median_corrections']} | {s['false_contacts']} |")
    lines += ['', '| force limit (realistic noise) | retract [mm] | peak force of each contact, '
              f'median / max [N] | contacts over {limit:g} N | over {LOW_LIMIT_N:g} N | '
              'largest touch of any session, returns included [N] | solved | '
              'median corrections | sim time [s] |', '|---|---|---|---|---|---|---|---|---|']
    for run in results['force_limit']:
        over = [sum(f > x for f in run['peaks_n']) for x in (limit, LOW_LIMIT_N)]
        runs = run['patterns'].values()
        lines.append(f"| {run['label']} | {run['backoff_m'] * 1e3:g} | "
                     f"{_med_max(run['peaks_n'], '.1f')} | {over[0]}/{len(run['peaks_n'])} | "
                     f"{over[1]}/{len(run['peaks_n'])} | "
                     f"{max(r['max_touch_force_n'] for r in runs):.1f} | "
                     f"{run['solved']}/{len(runs)} | {run['median_corrections']} | "
                     f"{sum(r['sim_time_s'] for r in runs):.0f} |")
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--hours', type=float, default=1.0,
                    help='free motion simulated per noise level [h] (default 1)')
    ap.add_argument('--scenarios', default=None,
                    help='folder of scenarios (default: the ten built-in patterns)')
    ap.add_argument('--json', default='out/noise_and_force.json')
    ap.add_argument('--params', default=None,
                    help='teaching.yaml for the noise rows (default: the shipped one; '
                    'config/safe.yaml: the safe profile)')
    ap.add_argument('--data', metavar='FILE',
                    help='also write the records with command, date and machine '
                         '(bench/data/NAME.json, for bench/tables.py)')
    args = ap.parse_args(argv)
    t_wall = time.perf_counter()
    _, base = load_params(args.params)
    base = base.for_arm(load_arm())           # the reference arm's gains, thresholds, impact
    files = sorted(Path(args.scenarios).glob('*.yaml')) if args.scenarios else \
        builtin_scenarios()
    scenarios = [load_scenario(p) for p in files]
    per_pattern_s = args.hours * 3600.0 / len(scenarios)
    results: dict = {'hand_speed_mps': base.hand_speed, 'hours_per_level': args.hours,
                     'base_parameters': asdict(base), 'noise': [], 'force_limit': []}

    for name, angle, torque in NOISE_LEVELS:
        params = replace(base, angle_noise_rad=angle, torque_noise_nm=torque)
        free = {'samples': 0, 'false_contacts': 0, 'touches': 0, 'max_ratio': 0.0, 'sim_s': 0.0}
        for k, sc in enumerate(scenarios):
            _progress(f'noise {name}: free motion {sc.name} ({k + 1}/{len(scenarios)})')
            one = free_motion(sc, params, per_pattern_s)
            for key in ('samples', 'false_contacts', 'touches', 'sim_s'):
                free[key] += one[key]
            free['max_ratio'] = max(free['max_ratio'], one['max_ratio'])
        hours = free['sim_s'] / 3600.0
        free['hours'] = hours
        free['per_hour'] = free['false_contacts'] / hours
        results['noise'].append({'level': name, 'angle_noise_rad': angle,
                                 'torque_noise_nm': torque, 'free_motion': free,
                                 'sessions': sessions(scenarios, params, f'noise {name}')})

    realistic = replace(base, angle_noise_rad=REALISTIC[1], torque_noise_nm=REALISTIC[2])
    hand = {'speed_limit': 'hand', 'debounce_window': base.debounce,   # the default's
            'filter_factor': 0.0}
    safe = {'speed_limit': 'points', 'debounce_window': 100, 'filter_factor': 0.7}
    limits = [('off (no speed limit, no retract)', replace(realistic, speed_limit='off',
                                                            backoff_m=0.0)),
              (f'hand cap, {base.force_limit_n:g} N', replace(realistic, **hand)),
              (f'every point (safe), {base.force_limit_n:g} N', replace(realistic, **safe)),
              (f'hand cap, {LOW_LIMIT_N:g} N', replace(realistic, force_limit_n=LOW_LIMIT_N,
                                                        **hand)),
              (f'every point (safe), {LOW_LIMIT_N:g} N',
               replace(realistic, force_limit_n=LOW_LIMIT_N, **safe))]
    for label, params in limits:
        run = sessions(scenarios, params, f'force limit {label}')
        run.update(label=label, force_limit_n=params.force_limit_n,
                   speed_limit=params.speed_limit, backoff_m=params.backoff_m)
        results['force_limit'].append(run)
    sys.stderr.write('\n')
    results['wall_time_s'] = time.perf_counter() - t_wall

    print(tables(results))
    print(f"\n{results['wall_time_s']:.0f} s wall time")
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=1, default=float))
    print(f'wrote {out}')
    if args.data:
        write_bench_data(args.data, results, bench_command(), params=args.params)
        print(f'records written to {args.data}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
