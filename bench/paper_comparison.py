"""Why the hand-space cost clears arm contacts here: the paper's central comparison, measured.

    contact-path-teach experiment --profile paper --method joint --method hand \
        --scenarios DIR --out out/paper_DIR --workers 1 --no-plots     # for each set
    python bench/paper_comparison.py out/paper_patterns out/paper_s1 ... [--json FILE]

The paper reports 80 % success with the joint-space cost (g1^theta) against 50 % with the
hand-space cost alone. This reads experiment folders run with the paper's profile (every
extension off) and both methods, and prints:

1. per method and scenario kind: solved, corrections, arm contacts, and how often an arm
   contact is followed by another contact on the same obstacle (ground truth);
2. the mechanism, on every arm contact (ground truth: an arm link touched) of the hand-space
   runs: the paper's hand-space cost pushes the hand against the hand-equivalent force
   f = lstsq(J_v^T, tau_c) (Eq. 9-10). With the hand's orientation held (tool down), moving
   the hand by dx changes the joints by dtheta = IK(x + dx) - IK(x), and by virtual work the
   touching point moves along the force on the obstacle by tau_c . dtheta / |F| (quasi-static
   tau_c = J_p^T F). Negative: the hand-space correction takes the touching point off the
   obstacle, wherever on the arm the touch is. The ratio of that clearance to the hand's own
   move is the lever that decides how far a hand-space cost of width sigma_x pushes the arm.
"""

from __future__ import annotations

import argparse
from collections import defaultdict
import json
from pathlib import Path
import statistics
import sys

import numpy as np

from contact_path_teach.bench_data import bench_command, write_bench_data
from contact_path_teach.core.contact import hand_force
from contact_path_teach.core.robot import ArmModel
from contact_path_teach.scenarios import load_scenario
from contact_path_teach.sim.scene import scenario_arm


def kind(name: str) -> str:
    if name.startswith('gen_'):
        return name.split('_', 3)[3]
    return 'pattern'


def clearance_per_hand_move(arm: ArmModel, contact: dict, step: float = 0.005
                            ) -> float | None:
    """How far the touching point moves off the obstacle (along -F) per metre the hand
    moves against the hand-equivalent force, orientation held (tool down)."""
    theta = np.asarray(contact['theta'], float)
    tau = np.asarray(contact['tau'], float)
    force = contact.get('true_force_n')
    f = hand_force(arm, theta, tau)
    if not force or np.linalg.norm(f) < 1e-9:
        return None
    x = arm.hand_position(theta)
    d = f / np.linalg.norm(f)
    q_plus = arm.ik_tool_down(x - step * d, theta)[0]
    q_minus = arm.ik_tool_down(x + step * d, theta)[0]
    dtheta = 0.5 * (q_plus - q_minus)            # central difference of a move of `step`
    return float(-(tau @ dtheta) / force / step)


def records_of(runs: list[dict]) -> list[dict]:
    """Per session: method, scenario kind, solved, corrections, and each arm contact (ground
    truth) with its link, whether the next contact was on the same obstacle, and (hand-space
    runs) the touching point's clearance per metre of hand move."""
    arms: dict[str, ArmModel] = {}
    out = []
    for r in runs:
        contacts = r['contacts']
        arm_contacts = []
        for i, c in enumerate(contacts):
            if c.get('true_part') != 'arm':
                continue
            again = i + 1 < len(contacts) and \
                contacts[i + 1].get('true_obstacle') == c.get('true_obstacle')
            lever = None
            if r['method'] == 'hand':
                if r['scenario_file'] not in arms:
                    arms[r['scenario_file']] = scenario_arm(load_scenario(r['scenario_file']))
                lever = clearance_per_hand_move(arms[r['scenario_file']], c)
            arm_contacts.append({'link': c.get('true_link') or '?', 'again': bool(again),
                                 'lever': lever})
        out.append({'method': r['method'], 'scenario': r['scenario'],
                    'kind': kind(r['scenario']), 'success': bool(r['success']),
                    'corrections': r['corrections'], 'arm_contacts': arm_contacts})
    return out


def tables(records: list[dict]) -> str:
    """Per method and scenario kind; then the lever on every arm contact of the hand-space
    runs (blocks apart by a blank line)."""
    kinds = sorted({r['kind'] for r in records})
    lines = ['| method | scenarios | solved | corrections | arm contacts | followed by the same '
             'obstacle |', '|---|---|---|---|---|---|']
    for method in ('joint', 'hand'):
        for k in kinds + ['all']:
            sel = [r for r in records if r['method'] == method and (k == 'all' or r['kind'] == k)]
            if not sel:
                continue
            arm = [c for r in sel for c in r['arm_contacts']]
            lines.append(f'| {method} | {k} ({len(sel)}) | {sum(r["success"] for r in sel)} | '
                         f'{sum(r["corrections"] for r in sel)} | {len(arm)} | '
                         f'{sum(c["again"] for c in arm)} |')
    levers: dict[str, list[float]] = defaultdict(list)
    for r in records:
        for c in r['arm_contacts']:
            if r['method'] == 'hand' and c['lever'] is not None:
                levers[c['link']].append(c['lever'])
    lines += ['', '| touching link (hand-space runs) | arm contacts | touching point moves off '
              'the obstacle | clearance per metre of hand move, median (min) |',
              '|---|---|---|---|']
    every = []
    for link in sorted(levers):
        v = levers[link]
        every += v
        lines.append(f'| {link} | {len(v)} | {sum(x > 0 for x in v)}/{len(v)} | '
                     f'{statistics.median(v):.2f} ({min(v):.2f}) |')
    if every:
        lines.append(f'| all | {len(every)} | {sum(x > 0 for x in every)}/{len(every)} | '
                     f'{statistics.median(every):.2f} ({min(every):.2f}) |')
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('experiments', nargs='+')
    ap.add_argument('--json')
    ap.add_argument('--data', metavar='FILE',
                    help='also write the records with command, date and machine '
                         '(bench/data/NAME.json, for bench/tables.py)')
    args = ap.parse_args(argv)
    runs = []
    for folder in args.experiments:
        runs += [json.loads(p.read_text()) for p in sorted(Path(folder, 'runs').glob('*.json'))]
    if not runs:
        print('no runs found', file=sys.stderr)
        return 2
    records = records_of(runs)
    print(tables(records))
    if args.json:
        Path(args.json).write_text(json.dumps(records, indent=1))
    if args.data:
        write_bench_data(args.data, records, bench_command(), experiments=args.experiments)
        print(f'records written to {args.data}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
