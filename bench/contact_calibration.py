"""Calibrates the contact model of the point speed limit against measured touches in MuJoCo.

    python bench/contact_calibration.py [--scenarios DIR ...] [--json FILE]

Two kinds of touch, each measured by MuJoCo's contact list (sim/touches.py):

- controlled: for every touch point of the arm (core/speed_limit.py: spheres along each link,
  the corners of the held object) and every joint that moves it, a small sphere (1 cm) is put
  2 mm ahead of the point's leading surface in its direction of motion, and that one joint
  turns at 0.05 and 0.1 rad/s (the others held) until the detector stops the arm: head-on
  touches of the hand, the held object, the upper arm and the forearm, at every lever;
- along paths: the first touch of every scenario's taught path at 0.025, 0.05 and 0.1 m/s
  (no speed limit): touches at the angles real obstacles give.

For each: F (peak), the first step's force, the touching point's speed into the obstacle
(along the contact normal) v_n, and the effective mass there along the normal,
m_n = 1 / (n^T J M^-1 J^T n). MuJoCo's soft contact is a damper scaled by that mass:
F = kappa m_n v_n. Printed per part: F / (m_n v_n) (median, max), the first step's share of
the peak, and the envelope kappa (the largest ratio). ISO/TS 15066's spring (F = v sqrt(m k))
is fitted the same way for comparison: its k would have to change with the mass by a factor of
the mass range, which is why the model uses the damper here (and the spring on a real cell).

On a real cell: the same measurement, with a force gauge of the body region's spring constant
(ISO/TS 15066 Table A.3; a pressure/force measuring device) put where a person could stand,
read at each touch instead of MuJoCo's contact force; m_n from the arm's model as here; then
contact_stiffness = max F^2 / (m v^2) and contact_damping_rate = 0.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
import json
from pathlib import Path
import statistics
import sys
import time

import numpy as np
import pinocchio as pin

from contact_path_teach.bench_data import bench_command, write_bench_data
from contact_path_teach.core.errors import UnreachableError
from contact_path_teach.core.trajectory import JointTrajectory, path_trajectory
from contact_path_teach.runner import load_params
from contact_path_teach.scenarios import Scenario, load_scenario, parse_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator, SimParams
from contact_path_teach.sim.touch_points import touch_points

PARTS = ('hand', 'object', 'upper_arm', 'forearm')
POSE_SHIFT = 0.4             # the second pose: home with every other joint turned this far [rad]
SPEEDS_RAD = (0.05, 0.1)
SPEEDS_PATH = (0.025, 0.05, 0.1)
IMPACT = 0.7                    # an impact: the first step has this share of the peak
GAP = 0.002                     # obstacle surface ahead of the leading point [m]
BALL = 0.01                     # obstacle radius [m]


def part_of(touch, spec) -> str:
    """hand, object, or the arm file's part class of the touched link."""
    if touch.part in ('hand', 'object'):
        return touch.part
    part = spec.part_of_link(touch.link)
    return part.name if part is not None else touch.link


def _row(kind: str, name: str, touch, speed: float, holds: bool, spec) -> dict:
    return {'kind': kind, 'case': name, 'speed': speed, 'part': part_of(touch, spec),
            'holds_object': holds,
            'link': touch.link, 'force_n': touch.peak_force_n,
            'first_force_n': touch.first_force_n, 'normal_speed_mps': touch.normal_speed_mps,
            'normal_effective_mass_kg': touch.normal_effective_mass_kg,
            'speed_mps': touch.speed_mps, 'effective_mass_kg': touch.effective_mass_kg,
            'approach_speed_mps': touch.approach_speed_mps,
            'approach_effective_mass_kg': touch.approach_effective_mass_kg,
            'approach_velocity': touch.approach_velocity, 'position': touch.position,
            'joint_positions': touch.joint_positions,
            'joint_velocities': touch.joint_velocities,
            'detection_delay_ms': touch.detection_delay_ms, 'phase': touch.phase}


def controlled(params: SimParams, holds: bool) -> list[dict]:
    """Head-on touches of every touch point by every joint that moves it."""
    bare = parse_scenario({'name': 'calibration', 'holds_object': holds, 'obstacles': [],
                           'waypoints': [[0.5, 0.0, 0.3], [0.5, 0.1, 0.3]]})
    probe = ArmSimulator(bare, params)
    arm = probe.arm
    nv = arm.model.nv
    rows = []
    points = touch_points(probe.model, arm, params.touch_point_stations)
    limiter = probe.speed_limiter
    home = np.asarray(arm.home, float)
    poses = (home, home + POSE_SHIFT * (np.arange(nv) % 2 == 0))
    for pose_i, q0 in enumerate(poses):
        for k, point in enumerate(points):
            if holds != point.name.startswith('held_object'):
                continue
            for joint in range(nv):
                dq = np.zeros(nv)
                dq[joint] = 1.0
                _, vel, _ = limiter.point_jacobians(q0, dq)
                v = vel[k]
                if np.linalg.norm(v) < 1e-3:            # this joint hardly moves the point
                    continue
                u = v / np.linalg.norm(v)
                data = arm.model.createData()
                pin.forwardKinematics(arm.model, data, q0)
                placement = data.oMi[point.joint]
                centre = placement.act(point.offset)
                lead = centre + point.radius * u
                ball = lead + (GAP + BALL) * u
                if ball[2] - BALL < 0.01:               # under the table
                    continue
                scene = parse_scenario({'name': 'calibration', 'holds_object': holds,
                                        'waypoints': [[0.5, 0.0, 0.3], [0.5, 0.1, 0.3]],
                                        'obstacles': [{'name': 'ball', 'type': 'sphere',
                                                       'position': ball.tolist(),
                                                       'size': [BALL]}]})
                for omega in SPEEDS_RAD:
                    sim = ArmSimulator(scene, params)
                    sim.reset(q0)
                    if sim.touches.touches:             # already touching at rest
                        break
                    n = int(3.0 / sim.dt)
                    t = np.arange(n) * sim.dt
                    q = q0 + np.outer(t * omega, dq)
                    traj = JointTrajectory(sim.dt, q, np.tile(dq * omega, (n, 1)),
                                           np.zeros((n, 3)), np.zeros(n))
                    sim.phase = 'follow'
                    sim.track(traj, sim.params.detector())
                    if sim.touches.touches:
                        rows.append(_row('controlled', f'pose{pose_i} {point.name} joint'
                                         f'{joint + 1}', sim.touches.touches[0], omega, holds,
                                         probe.spec))
    return rows


def along_paths(scenario: Scenario, params: SimParams) -> list[dict]:
    rows = []
    sim = ArmSimulator(scenario, params)
    q0, _ = sim.arm.ik_tool_down(scenario.waypoints[0])
    for speed in SPEEDS_PATH:
        try:
            traj = path_trajectory(sim.arm, scenario.waypoints, speed, sim.dt, q0)
        except UnreachableError:
            return rows
        sim.reset(q0)
        sim.follow(traj, sim.params.detector())
        first = [t for t in sim.touches.touches if t.phase == 'follow']
        if first and first[0].normal_speed_mps > 1e-4:
            rows.append(_row('path', scenario.name, first[0], speed, scenario.holds_object,
                             sim.spec))
    return rows


def _table(rows: list[dict], select) -> tuple[list[str], float]:
    """Per part: the ratios over the impacts ``select`` picks; and the kappa that bounds them."""
    lines = ['| part | touches | impacts | F / (m_u v) at the touch, median [1/s] | max | '
             "F / (the limit's bound at kappa = 1), median | max | pressing touches | "
             'their largest F [N] | ISO k = F^2 / (m_u v^2), min [N/m] | max |',
             '|---|---|---|---|---|---|---|---|---|---|---|']
    for part in PARTS:
        sel = [r for r in rows if select(r) and r['part'] == part
               and r['approach_speed_mps'] > 1e-4]
        if not sel:
            continue
        impact = [r for r in sel if r['first_force_n'] >= IMPACT * r['force_n']]
        press = [r for r in sel if r['first_force_n'] < IMPACT * r['force_n']]
        mv = [r['approach_effective_mass_kg'] * r['approach_speed_mps'] for r in impact]
        ratio = [r['force_n'] / x for r, x in zip(impact, mv)] or [float('nan')]
        need = [r['force_n'] / r['bound_kappa1'] for r in impact] or [float('nan')]
        k_iso = [r['force_n'] ** 2 / (r['approach_effective_mass_kg'] *
                                      r['approach_speed_mps'] ** 2) for r in impact] \
            or [float('nan')]
        lines.append(f'| {part} | {len(sel)} | {len(impact)} | {statistics.median(ratio):.0f} | '
                     f'{max(ratio):.0f} | {statistics.median(need):.0f} | {max(need):.0f} | '
                     f'{len(press)} | {max((r["force_n"] for r in press), default=0):.1f} | '
                     f'{min(k_iso):.0f} | {max(k_iso):.0f} |')
    impact = [r for r in rows if select(r) and r['approach_speed_mps'] > 1e-4
              and r['first_force_n'] >= IMPACT * r['force_n']]
    kappa = max(r['force_n'] / r['bound_kappa1'] for r in impact)
    return lines, kappa


def tables(rows: list[dict]) -> str:
    """Controlled head-on touches, then the first touches along the taught paths."""
    out = []
    for kind, title in (('controlled', 'Controlled head-on touches (one joint turning)'),
                        ('path', 'First touches along the taught paths')):
        lines, kappa = _table(rows, lambda r, kind=kind: r['kind'] == kind)
        n = sum(1 for r in rows if r['kind'] == kind and r['approach_speed_mps'] > 1e-4
                and r['first_force_n'] >= IMPACT * r['force_n'])
        out.append(f'{title}: kappa the limit needs to bound every one of these {n} impacts: '
                   f'{kappa:.0f} 1/s\n\n' + '\n'.join(lines))
    return '\n\n'.join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--scenarios', nargs='*', default=['config/scenarios'])
    ap.add_argument('--json', default='out/contact_calibration.json')
    ap.add_argument('--data', metavar='FILE',
                    help='also write the records with command, date and machine '
                         '(bench/data/NAME.json, for bench/tables.py)')
    args = ap.parse_args(argv)
    t_wall = time.perf_counter()
    _, base = load_params()
    # the raw touch: no speed limit, no retract (the touch is measured up to the stop)
    raw = replace(base, speed_limit='points', force_limit_n=1e9, backoff_m=0.0)
    rows = []
    for holds in (False, True):
        sys.stderr.write(f'\rcontrolled touches, holds object: {holds}      ')
        rows += controlled(raw, holds)
    files = []
    for p in args.scenarios:
        p = Path(p)
        files += sorted(p.glob('*.yaml')) if p.is_dir() else [p]
    free = replace(raw, speed_limit='off')
    for i, path in enumerate(files):
        sys.stderr.write(f'\rpath touches {i + 1}/{len(files)} {path.stem}          ')
        rows += along_paths(load_scenario(path), free)
    sys.stderr.write('\n')

    # what the speed limit needs: F over its own bound at kappa = 1 for the arm's motion at
    # the touch (the worst of all its touch points: m_u times the approach speed)
    unit = replace(raw, force_limit_n=1.0, contact_damping_rate=1.0, contact_stiffness=0.0)
    limiters = {}
    for r in rows:
        holds = r['holds_object']
        if holds not in limiters:
            limiters[holds] = ArmSimulator(parse_scenario(
                {'name': 'calibration', 'holds_object': holds, 'obstacles': [],
                 'waypoints': [[0.5, 0.0, 0.3], [0.5, 0.1, 0.3]]}), unit).speed_limiter
        bound, _ = limiters[holds].force_per_speed(np.array(r['joint_positions']),
                                                   np.array(r['joint_velocities']))
        r['bound_kappa1'] = bound

    print(tables(rows))
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({'touches': rows}, indent=1))
    if args.data:
        write_bench_data(args.data, rows, bench_command())
        print(f'records written to {args.data}')
    print(f'\n{len(rows)} touches; {time.perf_counter() - t_wall:.0f} s wall time; wrote {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
