"""`contact-path-teach`: run, session, experiment, generate, calibrate, thresholds, plot, replay,
export.

Also `python -m contact_path_teach`.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor, as_completed
import csv
import json
import os
from pathlib import Path
import statistics
import sys
import time
from typing import Any

from contact_path_teach.arms import DEFAULT_ARM, load_arm
from contact_path_teach.core.costs import METHODS
from contact_path_teach.core.errors import ContactPathTeachError
from contact_path_teach.core.optimizers import DEFAULT_OPTIMIZER, OPTIMIZERS
from contact_path_teach.report import write_report
from contact_path_teach.scenarios import builtin_scenarios, load_scenario, load_scenario_for

__all__ = ['main']

PROFILE_NAMES = ('default', 'paper', 'safe')
PROFILE_HELP = ("'paper': the paper's method, every extension off (profiles.py), with the "
                "paper's optimiser unless --optimizer; 'default': ours; 'safe': ours with "
                "every point of the arm under its own permissible speed and gentle-touch "
                "detection (config/safe.yaml)")
ARM_HELP = ("arm file of config/arms/ (arm6, ur5, panda) or a path; default: the scenario's "
            'arm: (arm6 if it names none)')

PAPER = {'success': {'joint': 0.8, 'hand': 0.5},
         'example': {'joint': {'corrections': 2, 'ms': 1448, 'total_s': 137.4},
                     'hand': {'corrections': 23, 'ms': 185, 'total_s': 367.5}}}


def _print_event(kind: str, info: dict[str, Any]) -> None:
    if kind == 'contact':
        c = info['contact']
        truth = f' (simulator: {c.true_part}/{c.true_link} on {c.true_obstacle})' \
            if c.true_link else ''
        print(f'  t={c.sim_time_s:7.2f} s  contact #{len(info.get("history", [])) or ""}'
              f'on attempt {info["attempt"]}: {c.part} / {c.link_name}{truth}', flush=True)
    elif kind == 'correction':
        c = info['correction']
        print(f'  correction {info["index"]}: {c.wall_ms:.0f} ms, {c.evaluations} evaluations, '
              f'L {c.fun_init:.2f} -> {c.fun:.2f}', flush=True)
    elif kind == 'reached':
        print(f'  t={info["sim_time_s"]:7.2f} s  goal reached on attempt {info["attempt"]}',
              flush=True)


def _summary(report: dict[str, Any]) -> str:
    ms = report['optimization_ms']
    med = f'{statistics.median(ms):.0f} ms/correction' if ms else 'no correction'
    agree = report['part_agreement']
    per = (report.get('per_obstacle') or {}).get('obstacles', {})
    per_obstacle = ', '.join(f'{k}: {v["corrections"]}' for k, v in per.items()) or 'none'
    return (f'{report["scenario"]} [{report["method"]}, {report["optimizer"]}]: '
            f'{"SUCCESS" if report["success"] else "FAILURE"} after {report["corrections"]} '
            f'correction(s), {med}; sim {report["total_sim_time_s"]:.1f} s, wall '
            f'{report["wall_time_s"]:.1f} s; parts agree with ground truth '
            f'{agree["part_and_link_agree"]}/{agree["with_ground_truth"]}; corrections per '
            f'obstacle touched {per_obstacle}; {report["reason"]}')


def cmd_run(args: argparse.Namespace) -> int:
    from contact_path_teach.runner import run_session
    from contact_path_teach.sim.scene import write_scene
    scenario = load_scenario_for(args.scenario, args.arm)
    cost, sim, args.optimizer = _settings(args)
    if args.viewer:
        from contact_path_teach.render import viewer_available
        ok, why = viewer_available()
        if not ok:
            raise ContactPathTeachError(why)
    if args.render and not args.report:
        raise ContactPathTeachError('--render writes beside the report: give --report FILE')
    scene_file = args.export_scene
    if args.render and not scene_file:
        scene_file = str(Path(args.report).parent / 'scene.xml')
    if scene_file:
        write_scene(scenario, scene_file)
    if args.export_scene:
        write_scene(scenario, args.export_scene)
        print(f'scene written to {args.export_scene}')
    print(f'teaching {scenario.name} on arm {scenario.arm}: {len(scenario.waypoints)} '
          f'waypoints, {len(scenario.obstacles)} obstacle(s) unknown to the planner', flush=True)
    report, _ = run_session(scenario, args.method, args.optimizer, cost, sim,
                            on_event=_print_event, scene_path=scene_file,
                            viewer=args.viewer)
    print(_summary(report))
    if args.report:
        write_report(report, args.report)
        print(f'report written to {args.report}')
        if not args.no_plots:
            from contact_path_teach.plot import plot_report
            pictures = plot_report(report, Path(args.report).parent)
            print(f'{len(pictures)} pictures written to {Path(args.report).parent}')
        if args.render:
            from contact_path_teach.render import render_final_run
            frames = render_final_run(report, scene_file, Path(args.report).parent)
            print(f'final run rendered (MuJoCo offscreen, EGL): {frames[-1]}')
    return 0 if report['success'] else 1


def _settings(args: argparse.Namespace) -> tuple[Any, Any, str]:
    """Cost and simulator parameters and the optimiser of --params / --profile / --optimizer:
    a profile switches extensions off in the parameter file (profiles.py) and brings its
    optimiser, which --optimizer overrides."""
    from contact_path_teach.runner import load_params
    if getattr(args, 'profile', None):
        from contact_path_teach.profiles import profile
        s = profile(args.profile, args.params)
        return s.cost, s.sim, args.optimizer or s.optimizer
    cost, sim = load_params(args.params)
    return cost, sim, args.optimizer or DEFAULT_OPTIMIZER


def _experiment_job(path: str, method: str, optimizer: str, params: str | None,
                    out: str, arm: str | None = None) -> dict[str, Any]:
    from contact_path_teach.runner import load_params, run_session
    scenario = load_scenario_for(path, arm)
    cost, sim = load_params(params)
    report, _ = run_session(scenario, method, optimizer, cost, sim)
    write_report(report, Path(out) / 'runs' / f'{scenario.name}_{method}_{optimizer}.json')
    return report


def _progress(done: int, total: int, label: str, t0: float) -> None:
    width = 30
    filled = int(width * done / total)
    sys.stderr.write(f'\r[{"#" * filled}{"." * (width - filled)}] {done}/{total} '
                     f'{time.perf_counter() - t0:5.0f} s  {label:<48}')
    sys.stderr.flush()


def run_experiment(scenarios: list[Path], methods: list[str], optimizers: list[str],
                   out: Path, params: str | None = None, workers: int = 2,
                   arm: str | None = None) -> dict[str, Any]:
    """Every scenario x method x optimiser (on ``arm``, else each scenario's own);
    summary.json, runs.csv, one report per run."""
    out.mkdir(parents=True, exist_ok=True)
    jobs = [(str(s), m, o) for o in optimizers for m in methods for s in scenarios]
    reports: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(_experiment_job, s, m, o, params, str(out), arm): (s, m, o)
                   for s, m, o in jobs}
        for i, fut in enumerate(as_completed(futures), 1):
            s, m, o = futures[fut]
            reports.append(fut.result())
            _progress(i, len(jobs), f'{Path(s).stem} {m} {o}', t0)
    sys.stderr.write('\n')
    wall = time.perf_counter() - t0
    rows = []
    for r in sorted(reports, key=lambda r: (r['optimizer'], r['method'], r['scenario'])):
        ms = r['optimization_ms']
        rows.append({'scenario': r['scenario'], 'method': r['method'],
                     'optimizer': r['optimizer'], 'success': r['success'],
                     'corrections': r['corrections'],
                     'ms_per_correction_median': statistics.median(ms) if ms else 0.0,
                     'ms_per_correction_max': max(ms) if ms else 0.0,
                     'total_sim_time_s': r['total_sim_time_s'], 'wall_time_s': r['wall_time_s'],
                     'contacts': len(r['contacts']),
                     'part_agree': r['part_agreement']['part_and_link_agree'],
                     'obstacles_touched': r['per_obstacle']['distinct_obstacles_touched'],
                     'max_corrections_per_obstacle':
                         r['per_obstacle']['max_corrections_per_obstacle'],
                     'peak_contact_force_n': r['peak_contact_force_n'], 'reason': r['reason']})
    with open(out / 'runs.csv', 'w', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    by_run = {(r['scenario'], r['method'], r['optimizer']): r for r in reports}
    for row in rows:
        r = by_run[(row['scenario'], row['method'], row['optimizer'])]
        row.update(optimization_ms=list(r['optimization_ms']),
                   detection_delay_ms=list(r['detection_delay_ms']),
                   max_tracking_error_m=r['max_tracking_error_m'],
                   arm=r['arm'])
    summary = {'groups': experiment_groups(rows, methods, optimizers), 'runs': rows,
               'paper': PAPER, 'wall_time_s': wall,
               'workers': workers, 'scenarios': [str(s) for s in scenarios]}
    (out / 'summary.json').write_text(json.dumps(summary, indent=1))
    return summary


def experiment_groups(rows: list[dict[str, Any]], methods: list[str] | None = None,
                      optimizers: list[str] | None = None) -> dict[str, Any]:
    """Per method and optimiser (in the order given, else as in ``rows``): runs, successes,
    median corrections of the successes, median and max ms per correction (over every
    correction), contacts, contact parts right, the largest peak force."""
    optimizers = optimizers or list(dict.fromkeys(r['optimizer'] for r in rows))
    methods = methods or list(dict.fromkeys(r['method'] for r in rows))
    groups: dict[str, Any] = {}
    for o in optimizers:
        for m in methods:
            sel = [r for r in rows if r['method'] == m and r['optimizer'] == o]
            if not sel:
                continue
            ms = [x for r in sel for x in r['optimization_ms']]
            ok = [r for r in sel if r['success']]
            groups[f'{m}/{o}'] = {
                'method': m, 'optimizer': o, 'runs': len(sel), 'successes': len(ok),
                'success_rate': len(ok) / len(sel),
                'median_corrections_successful': statistics.median(
                    [r['corrections'] for r in ok]) if ok else None,
                'median_ms_per_correction': statistics.median(ms) if ms else None,
                'max_ms_per_correction': max(ms) if ms else None,
                'contacts': sum(r['contacts'] for r in sel),
                'part_agree': sum(r['part_agree'] for r in sel),
                'peak_contact_force_n': max((r['peak_contact_force_n'] for r in sel),
                                            default=0.0)}
    return groups


def format_tables(summary: dict[str, Any]) -> str:
    lines = ['Table 2 - success rate (cap of 10 corrections)',
             '| method | optimizer | paper | ours | median corrections (successes) | '
             'median ms/correction | contact parts right |',
             '|---|---|---|---|---|---|---|']
    for g in summary['groups'].values():
        paper = PAPER['success'][g['method']] if g['optimizer'] == 'nelder-mead-paper' or \
            True else None
        med = g['median_corrections_successful']
        lines.append(f'| {g["method"]} | {g["optimizer"]} | {paper:.0%} | '
                     f'{g["successes"]}/{g["runs"]} ({g["success_rate"]:.0%}) | '
                     f'{med if med is not None else "-"} | '
                     f'{g["median_ms_per_correction"] or 0:.0f} | '
                     f'{g["part_agree"]}/{g["contacts"]} |')
    lines += ['', 'Table 3 - per pattern: corrections, ms per correction (median), simulated '
              'and wall time',
              '| pattern | method | optimizer | success | corrections | ms/corr | sim s '
              '| wall s |',
              '|---|---|---|---|---|---|---|---|']
    for r in summary['runs']:
        lines.append(f'| {r["scenario"]} | {r["method"]} | {r["optimizer"]} | '
                     f'{"yes" if r["success"] else "no"} | {r["corrections"]} | '
                     f'{r["ms_per_correction_median"]:.0f} | {r["total_sim_time_s"]:.1f} | '
                     f'{r["wall_time_s"]:.1f} |')
    ex = PAPER['example']
    lines += ['', f'Paper (Table 3, one example): with g1^theta {ex["joint"]["corrections"]} '
              f'corrections, {ex["joint"]["ms"]} ms/correction, {ex["joint"]["total_s"]} s; '
              f'without {ex["hand"]["corrections"]} corrections, {ex["hand"]["ms"]} ms, '
              f'{ex["hand"]["total_s"]} s.',
              f'Experiment wall time: {summary["wall_time_s"]:.0f} s on {summary["workers"]} '
              'worker process(es).']
    return '\n'.join(lines)


def cmd_experiment(args: argparse.Namespace) -> int:
    if args.scenarios:
        scenarios = sorted(Path(args.scenarios).glob('*.yaml'))
    else:
        scenarios = builtin_scenarios(args.arm)
    if not scenarios:
        raise ContactPathTeachError(f'no scenario files found in {args.scenarios or "built-ins"}'
                                    + (f' of arm {args.arm}' if args.arm else ''))
    if args.arm:
        load_arm(args.arm)                    # an unknown arm fails before anything runs
    for s in scenarios:
        load_scenario(s)                      # fail early, naming the bad file
    params, optimizers = args.params, args.optimizer or [DEFAULT_OPTIMIZER]
    if args.profile:
        from contact_path_teach.profiles import profile, write_params
        chosen = profile(args.profile, args.params)
        params = str(write_params(chosen, Path(args.out) / f'params_{args.profile}.yaml',
                                  f'# profile {args.profile} (contact_path_teach/profiles.py)\n'))
        optimizers = args.optimizer or [chosen.optimizer]
    summary = run_experiment(scenarios, args.method or list(METHODS), optimizers,
                             Path(args.out), params, args.workers, args.arm)
    text = format_tables(summary)
    (Path(args.out) / 'tables.md').write_text(text + '\n')
    print(text)
    if args.data:
        from contact_path_teach.bench_data import bench_command, write_bench_data
        write_bench_data(args.data, summary['runs'],
                         bench_command(['contact-path-teach', *args.argv],
                                       program='contact-path-teach'),
                         workers=args.workers, wall_time_s=summary['wall_time_s'],
                         paper=PAPER)
        print(f'records written to {args.data}')
    if not args.no_plots:
        from contact_path_teach.plot import plot_experiment, plot_report
        plot_experiment(summary, Path(args.out))
        runs = sorted((Path(args.out) / 'runs').glob(f'*_joint_{DEFAULT_OPTIMIZER}.json'))
        t0 = time.perf_counter()
        for i, run in enumerate(runs, 1):
            plot_report(json.loads(run.read_text()), Path(args.out) / 'plots' / run.stem)
            _progress(i, len(runs), f'plots {run.stem}', t0)
        sys.stderr.write('\n')
    print(f'\nwritten: {args.out}/summary.json, runs.csv, tables.md, runs/*.json')
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    from contact_path_teach.plot import plot_experiment, plot_report
    src = Path(args.source)
    out = Path(args.out) if args.out else (src if src.is_dir() else src.parent)
    if src.is_dir() and (src / 'summary.json').exists():
        pictures = plot_experiment(json.loads((src / 'summary.json').read_text()), out)
    else:
        report_file = src / 'report.json' if src.is_dir() else src
        if not report_file.exists():
            raise ContactPathTeachError(f'no report found at {report_file}')
        pictures = plot_report(json.loads(report_file.read_text()), out)
    for p in pictures:
        print(p)
    return 0


def cmd_replay(args: argparse.Namespace) -> int:
    from contact_path_teach.replay import replay_bag
    res = replay_bag(args.bag, args.params, args.method, args.optimizer)
    for i, d in enumerate(res['per_correction_mm'], 1):
        print(f'correction {i}: re-solved control points differ by {d:.3f} mm')
    ok = res['max_difference_mm'] <= args.tolerance_mm
    print(f'{res["corrections"]} correction(s) replayed from {args.bag}: max difference '
          f'{res["max_difference_mm"]:.3f} mm -> {"REPRODUCED" if ok else "DIFFERENT"} '
          f'(tolerance {args.tolerance_mm} mm)')
    if res['commands']:
        worst = res['path_command_max_rad']
        print(f'{res["commands"]} commanded trajectories recorded; the path trajectory of '
              f'{res["path_commands_found"]} of {res["corrections"] + 1} attempts computed '
              'again and found among them' +
              (f' (max difference {worst:.1e} rad)' if worst is not None else ''))
    if args.plot:
        from contact_path_teach.plot import plot_report
        out = Path(args.out or Path(args.bag).parent / 'replay')
        for p in plot_report(res['report'], out):
            print(p)
    return 0 if ok else 1


def cmd_export(args: argparse.Namespace) -> int:
    from contact_path_teach.export import export_session
    res = export_session(args.session, args.out)
    print(f'final path from {res["source"]}: {res["points"]} points, '
          f'{res["duration_s"]:.2f} s, joints {res["joint_names"]}')
    print(f'written: {res["yaml"]}\n         {res["csv"]}')
    print('send it (the arm at rest at the taught start): ros2 topic pub --once '
          f'/{args.controller}/joint_trajectory trajectory_msgs/msg/JointTrajectory '
          f'"$(cat {res["yaml"]})"')
    return 0


def cmd_thresholds(args: argparse.Namespace) -> int:
    from contact_path_teach.calibrate import free_motion_of_bag
    res = free_motion_of_bag(args.bag, args.estimator, args.effort_gain or [1.0],
                             args.attempt or None, args.torque_source, args.arm or '')
    print(f'{res["samples"]} samples while following ({res["estimator"]} estimate):')
    for name, peak in zip(res['joint_names'], res['max_abs_tau_c']):
        print(f'  {name}: max |tau_c| {peak:.3f} N m -> threshold {args.margin * peak:.3f}')
    print('thresholds: [' + ', '.join(f'{args.margin * p:.3f}' for p in res['max_abs_tau_c'])
          + ']   # contact_detector thresholds [N m]')
    return 0


def cmd_generate(args: argparse.Namespace) -> int:
    from contact_path_teach.generate import write_scenarios
    t0 = time.perf_counter()
    paths = write_scenarios(args.seed, args.count, args.out,
                            progress=lambda i, n, name: _progress(i, n, name, t0),
                            arm=args.arm or DEFAULT_ARM, kinds=args.kinds,
                            resume=args.resume)
    sys.stderr.write('\n')
    print(f'{len(paths)} scenarios (seed {args.seed}, arm {args.arm or DEFAULT_ARM}) written to '
          f'{args.out}')
    return 0


def cmd_calibrate(args: argparse.Namespace) -> int:
    from contact_path_teach.calibrate import calibrate_thresholds
    from contact_path_teach.runner import load_params
    _, sim = load_params(args.params)
    t0 = time.perf_counter()
    res = calibrate_thresholds(args.arm or DEFAULT_ARM, sim, args.seconds, margin=args.margin,
                               progress=lambda text: sys.stderr.write(f'\r{text:<70}'))
    sys.stderr.write('\n')
    spec = load_arm(res['arm'])
    print(f'arm {res["arm"]}: {res["free_motion_s"]:.0f} s of free motion along its patterns '
          f'at angle noise {res["noise"]["angle_rad"]:g} rad, torque noise '
          f'{res["noise"]["torque_nm"]:g} N m ({time.perf_counter() - t0:.0f} s)')
    print('| joint | max abs(tau_c) free [N m] | suggested threshold [N m] | now [N m] |')
    print('|---|---|---|---|')
    now = sim.for_arm(spec).thresholds
    for name, peak, thr, cur in zip(_joint_names(res['arm']), res['max_abs_tau_c'],
                                    res['thresholds'], now):
        print(f'| {name} | {peak:.3f} | {thr:.1f} | {cur:g} |')
    for check in res['checks']:
        print(f'check with these thresholds at {check["noise_factor"]:g}x the noise, '
              f'{check["sim_s"]:.0f} s: {check["false_contacts"]} false contact(s), largest '
              f'abs(tau_c)/threshold {check["max_ratio"]:.2f}')
    print(f'for {spec.source} sim: thresholds: {res["thresholds"]}')
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(res, indent=1))
    return 0 if all(c['false_contacts'] == 0 for c in res['checks']) else 1


def _joint_names(arm: str) -> list[str]:
    from contact_path_teach.scenarios import parse_scenario
    from contact_path_teach.sim.scene import scenario_arm
    return scenario_arm(parse_scenario({'name': 'names', 'arm': arm, 'waypoints':
                                        [[0.4, 0, 0.3], [0.5, 0, 0.3]]})).joint_names


def cmd_session(args: argparse.Namespace) -> int:
    from contact_path_teach.session import RESPAWN, run_ros_session
    params, optimizer = args.params, args.optimizer or DEFAULT_OPTIMIZER
    if args.profile:
        from contact_path_teach.profiles import profile, write_params
        chosen = profile(args.profile, args.params)
        params = str(write_params(chosen, Path(args.out) / 'params' / f'profile_{args.profile}'
                                  '.yaml', f'# profile {args.profile}\n').resolve())
        optimizer = args.optimizer or chosen.optimizer
    report = run_ros_session(args.scenario, method=args.method, optimizer=optimizer,
                             arm=args.arm, out_dir=args.out, params_file=params,
                             real_time_factor=args.real_time_factor, timeout_s=args.timeout,
                             lockstep=True if args.lockstep else None,
                             respawn=() if args.no_respawn else RESPAWN,
                             planner_timeout_s=args.planner_timeout,
                             joint_states_timeout_s=args.joint_states_timeout,
                             controller=args.controller, arm_params=args.arm_params,
                             log=lambda line: print(line, flush=True))
    print(_summary(report))
    print(f'session folder: {args.out}')
    return 0 if report['success'] else 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='contact-path-teach', description=__doc__)
    sub = parser.add_subparsers(dest='command', required=True)
    run = sub.add_parser('run', help='one teaching session in-process (MuJoCo)')
    run.add_argument('scenario')
    run.add_argument('--method', choices=METHODS, default='joint')
    run.add_argument('--optimizer', choices=sorted(OPTIMIZERS), default=None,
                     help=f"default: the profile's, else {DEFAULT_OPTIMIZER}")
    run.add_argument('--params', help='parameter YAML (default config/teaching.yaml)')
    run.add_argument('--profile', choices=PROFILE_NAMES, help=PROFILE_HELP)
    run.add_argument('--arm', help=ARM_HELP)
    run.add_argument('--report', help='write the JSON report here')
    run.add_argument('--export-scene', help='write the compiled MuJoCo scene (MJCF) here')
    run.add_argument('--no-plots', action='store_true', help='no pictures beside the report')
    run.add_argument('--render', action='store_true',
                     help='render the final run headless (PNG key frames + GIF, EGL)')
    run.add_argument('--viewer', action='store_true',
                     help='watch in the MuJoCo viewer (needs a display)')
    run.set_defaults(func=cmd_run)
    ses = sub.add_parser('session', help='one session as separate ROS 2 node processes')
    ses.add_argument('scenario')
    ses.add_argument('--method', choices=METHODS, default='joint')
    ses.add_argument('--optimizer', choices=sorted(OPTIMIZERS), default=None,
                     help=f"default: the profile's, else {DEFAULT_OPTIMIZER}")
    ses.add_argument('--params', help='parameter YAML (default config/teaching.yaml)')
    ses.add_argument('--profile', choices=PROFILE_NAMES, help=PROFILE_HELP)
    ses.add_argument('--arm', help=ARM_HELP)
    ses.add_argument('--out', default='out/session')
    ses.add_argument('--real-time-factor', type=float, default=0.0,
                     help='sim seconds per wall second; 0 = as fast as the detector keeps up')
    ses.add_argument('--timeout', type=float, default=600.0,
                     help='end the session as a failure after this long [s]')
    ses.add_argument('--lockstep', action='store_true',
                     help='the sim waits for the detector on every sample (exact stops)')
    ses.add_argument('--no-respawn', action='store_true',
                     help='a planner that dies ends the session (default: it is started '
                     'again and resumes from state/planner_state.json)')
    ses.add_argument('--planner-timeout', type=float, default=60.0,
                     help='fail if the planner does not answer a contact for this long [s]')
    ses.add_argument('--joint-states-timeout', type=float, default=20.0,
                     help='fail if no joint_states come for this long while the arm should '
                     'move [s]')
    ses.add_argument('--controller', default='joint_trajectory_controller',
                     help="name of the simulator's joint_trajectory_controller")
    ses.add_argument('--arm-params', help='parameter file every node but the simulator and '
                     'the recorder reads last (as launch arm_params:=)')
    ses.set_defaults(func=cmd_session)
    ex = sub.add_parser('export', help='the final path of a session as JointTrajectory YAML '
                        'and CSV')
    ex.add_argument('session', help='a session folder (with bag/ or report.json), a bag or '
                    'a report.json')
    ex.add_argument('--out', help='folder for final_path.yaml and final_path.csv (default: '
                    'the session folder)')
    ex.add_argument('--controller', default='joint_trajectory_controller',
                    help='controller name for the printed ros2 topic pub line')
    ex.set_defaults(func=cmd_export)
    th = sub.add_parser('thresholds', help='contact thresholds from the bag of a free-motion '
                        'run')
    th.add_argument('bag', help='the bag of a session with no obstacle in reach')
    th.add_argument('--estimator', choices=('inverse_dynamics', 'gravity'),
                    default='inverse_dynamics')
    th.add_argument('--effort-gain', type=float, nargs='+',
                    help='N m per unit of joint_states.effort (one, or one per joint)')
    th.add_argument('--margin', type=float, default=2.0,
                    help='thresholds = margin x the largest |tau_c| of free motion')
    th.add_argument('--attempt', type=int, action='append',
                    help='only this attempt (repeatable; default: every attempt)')
    th.add_argument('--torque-source', choices=('joint_sensor', 'motor'),
                    default='joint_sensor', help='what joint_states effort holds')
    th.add_argument('--arm', help="arm file (config/arms/); default: robot_description's robot")
    th.set_defaults(func=cmd_thresholds)
    plo = sub.add_parser('plot', help='pictures of a report, a session or an experiment folder')
    plo.add_argument('source', help='report.json, a session folder or an experiment folder')
    plo.add_argument('--out', help='folder for the pictures (default: beside the source)')
    plo.set_defaults(func=cmd_plot)
    rep = sub.add_parser('replay', help='re-run the planner on a recorded session bag')
    rep.add_argument('bag', help='the bag folder of a session (DIR/bag)')
    rep.add_argument('--params', help="planner parameters (default: the session's "
                     'params/planner.yaml beside the bag)')
    rep.add_argument('--method', choices=METHODS)
    rep.add_argument('--optimizer', choices=sorted(OPTIMIZERS))
    rep.add_argument('--tolerance-mm', type=float, default=1.0)
    rep.add_argument('--plot', action='store_true', help='draw the session from the bag alone')
    rep.add_argument('--out', help='folder for the pictures (default: DIR/replay)')
    rep.set_defaults(func=cmd_replay)
    gen = sub.add_parser('generate', help='write generated, solvable test scenarios')
    gen.add_argument('--seed', type=int, default=1)
    gen.add_argument('--count', type=int, default=60)
    gen.add_argument('--out', default='out/generated')
    gen.add_argument('--arm', help='arm the scenarios are for (config/arms/); default arm6')
    gen.add_argument('--kinds', choices=('mixed', 'drawn-in'), default='mixed',
                     help='mixed: hand, held object, upper arm, forearm in turn (default); '
                          'drawn-in: upper arm or forearm contacts while the hand is drawn in '
                          'toward the base')
    gen.add_argument('--resume', action='store_true',
                     help='keep the scenario files already in --out, write the missing ones')
    gen.set_defaults(func=cmd_generate)
    cal = sub.add_parser('calibrate', help="contact thresholds from a free-motion run of an "
                         "arm's patterns")
    cal.add_argument('--arm', help='arm (config/arms/); default arm6')
    cal.add_argument('--seconds', type=float, default=60.0,
                     help='free motion per pattern and per noise level [s]')
    cal.add_argument('--margin', type=float, default=2.0,
                     help='threshold = margin x the largest free-motion abs(tau_c)')
    cal.add_argument('--params', help='parameter YAML (default config/teaching.yaml)')
    cal.add_argument('--json', help='write the figures here')
    cal.set_defaults(func=cmd_calibrate)

    exp = sub.add_parser('experiment', help="every pattern x method; the paper's tables")
    exp.add_argument('--out', default='out/experiment')
    exp.add_argument('--scenarios', help='folder of scenario YAML files (default: built-ins)')
    exp.add_argument('--method', action='append', choices=METHODS)
    exp.add_argument('--optimizer', action='append', choices=sorted(OPTIMIZERS))
    exp.add_argument('--params', help='parameter YAML (default config/teaching.yaml)')
    exp.add_argument('--profile', choices=PROFILE_NAMES, help=PROFILE_HELP)
    exp.add_argument('--arm', help='run on this arm (config/arms/); without --scenarios: its '
                     'built-in patterns (default arm6: config/scenarios/pattern*.yaml)')
    exp.add_argument('--workers', type=int, default=min(2, os.cpu_count() or 1))
    exp.add_argument('--no-plots', action='store_true')
    exp.add_argument('--data', metavar='FILE',
                     help='also write the per-run records with the command, date and machine '
                          '(bench/data/NAME.json: bench/tables.py renders docs tables from it)')
    exp.set_defaults(func=cmd_experiment)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)    # for result files' command
    try:
        return args.func(args)
    except ContactPathTeachError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print('interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())
