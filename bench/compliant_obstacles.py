"""What if the obstacle gives: the first taught pass with every obstacle on a spring mount.

    python bench/compliant_obstacles.py [--scenarios config/scenarios/arm03.yaml ...] \\
        [--stiffness 10000 --stiffness 25000 ...] [--mass 0.5] [--json out/compliant.json] \\
        [--data FILE]

MuJoCo's contact is a damper scaled by the effective mass along its normal (docs/safety.md),
so against a rigid obstacle a touch whose normal mass is large (arm03's oblique face, arm04's
toggle) presses hard however it is timed. ISO/TS 15066 Annex A models the other
side of a touch as a spring instead (Table A.3: 10 N/mm for the abdomen to 150 N/mm for the
skull; 25 the chest, 75 the hand). This bench mounts each obstacle on three slide joints of
that stiffness (``--mass`` kg moving with it, gravity compensated, 0.2 of critical damping),
for MuJoCo only (ArmSimulator's ``edit_scene``: the planner's arm model is unchanged), and
follows the scenario's taught path once with the safe profile and with the default, as the
first attempt of a session does. Prints, per touch that peaks highest: the force of its first
step, at detection, the largest before detection, the peak, and the delay from the first
touch to the detection; rigid rows for comparison.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import re
import sys

import numpy as np

from contact_path_teach.bench_data import bench_command, write_bench_data
from contact_path_teach.runner import load_params
from contact_path_teach.scenarios import load_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator
from contact_path_teach.sim.scene import OBSTACLE_PREFIX

DAMPING_RATIO = 0.2
DEFAULT_SCENARIOS = ['config/scenarios/arm03.yaml', 'config/scenarios/arm04.yaml']
ISO_STIFFNESS = [10e3, 25e3, 75e3, 150e3]          # N/m: ISO/TS 15066 Table A.3's range


def mount_obstacles(stiffness: float, mass: float):
    """An ``edit_scene`` putting every obstacle geom of the scene on its own body with three
    slide joints of ``stiffness`` [N/m], the body appended after the arm (its joints, sensors
    and addresses stay as they are)."""
    damping = DAMPING_RATIO * 2.0 * np.sqrt(stiffness * mass)
    pattern = re.compile(r'\s*<geom name="(' + re.escape(OBSTACLE_PREFIX) +
                         r'[^"]+)"([^>]*?) pos="([^"]+)"([^>]*?)/>')

    def edit(xml: str) -> str:
        bodies = []
        for k, m in enumerate(pattern.finditer(xml)):
            name, before, pos, after = m.groups()
            joints = ''.join(f'<joint name="mount{k}_{ax}" type="slide" axis="{axis}" '
                             f'stiffness="{stiffness:g}" damping="{damping:.3g}"/>'
                             for ax, axis in (('x', '1 0 0'), ('y', '0 1 0'), ('z', '0 0 1')))
            bodies.append(f'<body name="mount{k}" pos="{pos}" gravcomp="1">{joints}'
                          f'<geom name="{name}"{before}{after} mass="{mass:g}"/></body>')
        if not bodies:
            raise ValueError('the scene has no obstacle to mount')
        xml = pattern.sub('', xml)
        end = xml.rfind('</worldbody>')
        return xml[:end] + ''.join(bodies) + xml[end:]

    return edit


def first_pass(path: Path, params, stiffness: float | None, mass: float) -> dict:
    """The taught path followed once from its start, watched by the detector."""
    scenario = load_scenario(path)
    sim = ArmSimulator(scenario, params,
                       edit_scene=mount_obstacles(stiffness, mass) if stiffness else None)
    q0, _ = sim.arm.ik_tool_down(scenario.waypoints[0])
    result = sim.follow_path(scenario.waypoints, q0)
    out = {'scenario': scenario.name, 'stiffness_n_per_m': stiffness,
           'detected': result.contact is not None, 'sim_time_s': sim.time}
    if sim.touches.touches:
        t = max(sim.touches.touches, key=lambda t: t.peak_force_n)
        out.update(link=t.link, first_force_n=t.first_force_n,
                   force_at_detection_n=t.force_at_detection_n,
                   max_undetected_force_n=t.max_undetected_force_n,
                   peak_force_n=t.peak_force_n, delay_ms=t.detection_delay_ms)
    return out


def _f(x, fmt='.1f') -> str:
    return '-' if x is None else format(x, fmt)


def tables(rows: list[dict]) -> str:
    """One row per scenario, profile and mount: the forces of the touch that peaks highest."""
    lines = ['| scenario | profile | obstacle | first step [N] | at detection [N] | before '
             'detection [N] | peak [N] | detected after the first touch [ms] |',
             '|---|---|---|---|---|---|---|---|']
    for r in rows:
        k = r.get('stiffness_n_per_m')
        what = 'rigid' if k is None else f'{k / 1e3:g} N/mm'
        lines.append(f"| {r['scenario']} | {r['profile']} | {what} | "
                     f"{_f(r.get('first_force_n'))} | {_f(r.get('force_at_detection_n'))} | "
                     f"{_f(r.get('max_undetected_force_n'))} | {_f(r.get('peak_force_n'))} | "
                     f"{_f(r.get('delay_ms'), '.0f')} |")
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--scenarios', nargs='+', default=DEFAULT_SCENARIOS)
    ap.add_argument('--stiffness', type=float, action='append',
                    help='mount stiffness [N/m] (repeatable; default ISO/TS 15066 Table A.3 '
                         '10, 25, 75, 150 N/mm)')
    ap.add_argument('--mass', type=float, default=0.5, help='mass moving with the obstacle [kg]')
    ap.add_argument('--json', default='out/compliant_obstacles.json')
    ap.add_argument('--data', metavar='FILE',
                    help='also write the records with command, date and machine '
                         '(bench/data/NAME.json, for bench/tables.py)')
    args = ap.parse_args(argv)
    if args.mass <= 0 or any(k <= 0 for k in args.stiffness or []):
        ap.error('--mass and --stiffness must be > 0')
    stiffness = [None] + (args.stiffness or ISO_STIFFNESS)
    _, base = load_params()
    safe = Path(__file__).resolve().parents[1] / 'config' / 'safe.yaml'
    profiles = {'safe': load_params(safe)[1], 'default': base}
    rows = []
    for path in args.scenarios:
        for label, params in profiles.items():
            for k in stiffness:
                r = first_pass(Path(path), params, k, args.mass)
                r['profile'] = label
                rows.append(r)
                sys.stderr.write(f'\r{len(rows)} first passes ({r["scenario"]} {label})   ')
    sys.stderr.write('\n')
    print(tables(rows))
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(rows, indent=1))
    if args.data:
        write_bench_data(args.data, rows, bench_command(), mass_kg=args.mass)
        print(f'records written to {args.data}')
    print(f'\nresults: {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
