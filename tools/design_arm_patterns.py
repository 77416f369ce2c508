"""Designs the ten patterns for an arm other than the reference one: config/scenarios/<arm>/.

    python tools/design_arm_patterns.py ur5 [panda ...] [pattern04 ...]   (default: all ten)

The same kinds of contact as the reference arm's ten (docs/scenarios.md): the hand and
held-object patterns keep the reference geometry (their obstacles stand where the hand goes);
the arm-contact patterns place their obstacle on the arm's own part, where the taught path puts
it: a hanging pipe beside the upper arm (04, 09), a block over the forearm (05, 06) and over the
elbow (10). Each pattern is accepted only when, checked in MuJoCo (sim/sweep.py), start and goal
keep generate.CLEARANCE from the obstacles, the taught path's first contact is on the intended
part, and a witness path (the via points moved sideways, up or radially) keeps CLEARANCE all
along; the witness is written into the file. test/test_scenarios.py re-checks every file.
The candidates are tried in a fixed order, so the files come out the same on every machine.
"""

from __future__ import annotations

from pathlib import Path
import sys

import numpy as np
import yaml

from contact_path_teach.arms import load_arm
from contact_path_teach.core.path import sample_spline
from contact_path_teach.generate import CLEARANCE, detour_axes, expectation, first_parts
from contact_path_teach.scenarios import load_scenario, parse_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator
from contact_path_teach.sim.sweep import sweep_path

REPO = Path(__file__).resolve().parents[1]
HAND_PATTERNS = ('pattern01', 'pattern02', 'pattern03', 'pattern07', 'pattern08')
# arm patterns: (part, obstacle shapes, path fractions u to try, fractions f along the part)
ARM_PATTERNS = {
    # an upper arm that stands over the base (Panda) cannot get past a pipe beside it: then a
    # block in front of it, where it leans in as the hand goes by
    'pattern04': ('upper_arm', ('pipe', 'block_front'), (0.5, 0.45, 0.55),
                  (0.5, 0.65, 0.35, 0.8)),
    'pattern05': ('forearm', ('block_above',), (0.7, 0.6, 0.8, 0.5), (0.5, 0.35, 0.65)),
    'pattern06': ('forearm', ('block_above', 'block_below'), (0.6, 0.7, 0.5, 0.8, 0.4),
                  (0.5, 0.35, 0.65, 0.2)),
    'pattern09': ('upper_arm', ('pipe', 'block_front'), (0.75, 0.85, 0.9, 0.7),
                  (0.8, 0.9, 0.65, 0.5)),
    'pattern10': ('forearm', ('block_above',), (0.5, 0.4, 0.6, 0.3), (0.1, 0.2, 0.05, 0.3)),
}
DETOURS = (0.12, 0.18, 0.25)          # witness: via points moved this far [m]
# the reference waypoints fit the reference arm's links; another arm's links may need the path
# further out or higher: (radial scale, height offset [m]) of the waypoints, tried in turn
VARIANTS = ((1.0, 0.0), (1.25, 0.0), (1.0, 0.1), (1.25, 0.1), (1.5, 0.0), (0.85, 0.0),
            (1.5, 0.1), (1.25, -0.05))
# an upper arm that stands straight over the base (Panda) sweeps nothing sideways until the
# hand is far out
ARM_VARIANTS = VARIANTS + ((1.75, 0.0), (1.75, -0.05), (2.0, -0.05))
# ... or until the sweep is wide: start and goal turned further apart about the base [rad];
# or every waypoint at one radius R from the base axis (a sweep at R [m]), height offset dz
ARCS = (0.0, 0.4, 0.8)
RADII = ((0.6, -0.05), (0.7, -0.1), (0.65, 0.0), (0.7, -0.05))


def _part_point(sim: ArmSimulator, points: np.ndarray, u: float, part: str, f: float
                ) -> np.ndarray:
    """The point at fraction f of the part's segment when the hand is at fraction u."""
    dense = sample_spline(points, 101)
    q0 = sim.arm.ik_tool_down(points[0])[0]
    q, _ = sim.arm.ik_tool_down(dense, q0)
    joints = sim.arm.joint_origins(q[int(round(u * 100))])
    a, b = sim.spec.part(part).segment
    return joints[a - 1] + f * (joints[b - 1] - joints[a - 1])


def _obstacle(kind: str, point: np.ndarray, name: str, lift: float) -> dict:
    x, y, z = (round(float(v), 4) for v in point)
    if kind == 'pipe':          # vertical, hanging from the ceiling, bottom below the point
        return {'name': name, 'type': 'cylinder', 'position': [x, y, round(z + 0.23, 4)],
                'size': [0.025, 0.56]}
    if kind == 'block_front':        # horizontally out from the base axis
        out = np.array([x, y]) / max(np.hypot(x, y), 1e-9)
        return {'name': 'block', 'type': 'box', 'size': [0.05, 0.08, 0.05],
                'yaw': round(float(np.arctan2(out[1], out[0])), 4) + 0.0,
                'position': [round(float(x + lift * out[0]), 4),
                             round(float(y + lift * out[1]), 4), z]}
    sign = -1.0 if kind == 'block_below' else 1.0
    return {'name': name, 'type': 'box', 'size': [0.05, 0.08, 0.05],
            'position': [x, y, round(z + sign * lift, 4)]}


def _moved(points: np.ndarray, scale: float, dz: float, arc: float = 0.0) -> np.ndarray:
    out = np.asarray(points) * np.array([scale, scale, 1.0]) + np.array([0.0, 0.0, dz])
    if arc:
        # start and goal turned apart about the base axis, each by ``arc``
        for i, sign in ((0, -1.0), (-1, 1.0)):
            c, s = np.cos(sign * arc), np.sin(sign * arc)
            out[i, :2] = [c * out[i, 0] - s * out[i, 1], s * out[i, 0] + c * out[i, 1]]
    return out


def _moved_obstacle(obstacle: dict, scale: float, dz: float, lower: float = 0.0) -> dict:
    """An obstacle moved out with the path by ``scale``; one standing on the table grows by
    ``dz`` (its top follows the path) less ``lower`` [m], one above it is lifted by ``dz``."""
    out = dict(obstacle)
    x, y, z = out['position']
    height = out['size'][2] if out['type'] == 'box' else out['size'][-1]
    if out['type'] != 'sphere' and z - height / 2 < 1e-3:
        top = height + dz - lower
        out['position'] = [x * scale, y * scale, top / 2]
        out['size'] = list(out['size'][:-1]) + [top]
    else:
        out['position'] = [x * scale, y * scale, z + dz]
    return out


def _witness(sim: ArmSimulator, points: np.ndarray) -> np.ndarray | None:
    side, radial = detour_axes(points)
    up = np.array([0.0, 0.0, 1.0])
    directions = (side, -side, up, radial, -radial, -up, (radial - up) / np.sqrt(2.0),
                  (-radial + up) / np.sqrt(2.0))
    for d in DETOURS:
        for direction in directions:
            via = points[1:-1] + d * direction
            path = np.vstack([points[:1], via, points[-1:]])
            if sweep_path(sim, path, margin=CLEARANCE).free:
                return via
    return None


def _check(data: dict, kind: str) -> tuple[bool, str, dict]:
    scenario = parse_scenario(data, data['name'])
    sim = ArmSimulator(scenario)
    pts = scenario.waypoints
    for p in (pts[0], pts[-1]):
        if not sweep_path(sim, np.array([p, p + 1e-3]), samples=2, margin=CLEARANCE).free:
            return False, 'start or goal too close to an obstacle', data
    taught = sweep_path(sim, pts)
    if not taught.reachable:
        return False, 'taught path out of reach', data
    if taught.first_hit is None:
        return False, 'taught path touches nothing', data
    touched = {p[0] for p in taught.first_parts}
    want = first_parts(sim, kind)
    if touched - want:
        return False, f'first contact on {sorted(touched)}, not {sorted(want)}', data
    witness = _witness(sim, pts)
    if witness is None:
        return False, 'no free witness path', data
    data = dict(data, expect=expectation(sim.spec, kind, sim.arm.link_names),
                witness=witness.round(4).tolist())
    return True, f'first contact at sample {taught.first_hit} on {sorted(touched)}', data


def _arm_pattern(name: str, ref, base: dict, out: Path) -> list[tuple[bool, str, dict]]:
    if name == 'pattern10':
        # an elbow that only moves forward as the hand reaches out (Panda) sweeps the spot of
        # any block near it all along the path: then pattern06's cell, the object held
        candidates = _arm_pattern_kind(name, ref, base, 'forearm', VARIANTS[:4])
        if candidates[-1][0] or not (out / 'pattern06.yaml').is_file():
            return candidates
        cell = yaml.safe_load((out / 'pattern06.yaml').read_text())
        data = dict(base, waypoints=cell['waypoints'], obstacles=cell['obstacles'])
        ok, why, data = _check(data, 'forearm')
        return candidates + [(ok, why, dict(data, **{'from': 'pattern06'}))]
    if name != 'pattern09':
        return _arm_pattern_kind(name, ref, base, ARM_PATTERNS[name][0])
    # two obstacles, the hand's box first; an upper arm that stands over the base reaches a
    # pipe beside it early in any sweep: then the pipe first, the box after it
    candidates = _arm_pattern_kind(name, ref, base, 'hand')
    if candidates[-1][0]:
        return candidates
    return candidates + _arm_pattern_kind(name, ref, base, 'upper_arm')


def _arm_pattern_kind(name: str, ref, base: dict, kind: str,
                      only: tuple | None = None) -> list[tuple[bool, str, dict]]:
    part, shapes, us, fs = ARM_PATTERNS[name]
    candidates: list[tuple[bool, str, dict]] = []
    variants = [(0.0, v, None) for v in ARM_VARIANTS] + \
        [(0.0, (1.0, dz), radius) for radius, dz in RADII] + \
        [(a, v, None) for a in ARCS[1:] for v in ARM_VARIANTS]
    if only is not None:
        variants = [(0.0, v, None) for v in only]
    for arc, (scale, dz), radius in variants:
        points = _moved(ref.waypoints, scale, dz, arc)
        if radius is not None:
            points[:, :2] *= radius / np.linalg.norm(points[:, :2], axis=1, keepdims=True)
        if name == 'pattern09':
            box = _moved_obstacle(ref.obstacles[0].to_dict(), scale, dz)
        variant = dict(base, waypoints=points.round(4).tolist())
        try:
            sim = ArmSimulator(parse_scenario(dict(variant, obstacles=[]), name))
        except Exception as exc:  # noqa: BLE001 - an unusable variant is one more reason
            candidates.append((False, f'variant unusable: {exc}', variant))
            continue
        if not sweep_path(sim, points).reachable:
            candidates.append((False, 'taught path out of reach', variant))
            continue
        for shape in shapes:
            for u in us:
                for f in fs:
                    point = _part_point(sim, points, u, part, f)
                    for lift in ((0.0,) if shape == 'pipe' else (0.07, 0.06, 0.08)):
                        obstacles = [_obstacle(shape, point, ref.obstacles[-1].name, lift)]
                        if name == 'pattern09':
                            obstacles = [box] + obstacles
                        ok, why, data = _check(dict(variant, obstacles=obstacles), kind)
                        candidates.append((ok, why, dict(data, shape=shape)))
                        if ok:
                            return candidates
    return candidates


def _description(name: str, ref, data: dict) -> str:
    """The reference pattern's description, or what the obstacle chosen for this arm does."""
    shape = data.get('shape')
    if name == 'pattern09':
        arm_obstacle = 'a block in front of' if shape == 'block_front' else 'a pipe for'
        if data['expect']['part'] == 'arm':
            return f'Two obstacles: {arm_obstacle} the upper arm first, then a box for the hand.'
        return f'Two obstacles: a box for the hand, then {arm_obstacle} the upper arm.'
    if shape == 'block_front':
        return ('The upper arm leans into a block in front of it while the hand sweeps '
                'sideways far out.')
    if shape == 'block_below':
        return 'The forearm comes down on a block while the hand reaches out and down.'
    if data.get('from') == 'pattern06':
        return ('The forearm meets a hanging block while the held object is carried out and '
                'down.')
    return ref.description


def design(arm: str, only: list[str] | None = None) -> list[Path]:
    spec = load_arm(arm)
    out = REPO / 'config' / 'scenarios' / spec.name
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for i in range(1, 11):
        name = f'pattern{i:02d}'
        if only and name not in only:
            continue
        ref = load_scenario(REPO / 'config' / 'scenarios' / f'{name}.yaml')
        base = {'name': name, 'arm': spec.name, 'holds_object': ref.holds_object,
                'waypoints': ref.waypoints.tolist()}
        kind = ref.expect['part'] if ref.expect['part'] != 'arm' else None
        if name in HAND_PATTERNS:
            candidates = []
            # the reference geometry first; then the path moved, and obstacles on the table
            # lowered (another arm's forearm may hang lower over them)
            # or toward the start (where the arm is not yet reaching over them)
            towards = ref.waypoints[0] - ref.waypoints[-1]
            towards[2] = 0.0
            towards /= np.linalg.norm(towards)
            # or lowered together with the via points (the held object dips before the goal)
            for (scale, dz), low, shift in [(v, 0.0, 0.0) for v in VARIANTS] + \
                    [(v, low, 0.0) for low in (0.04, 0.08) for v in VARIANTS] + \
                    [(v, low, sh) for sh in (0.04, 0.08) for low in (0.0, 0.04)
                     for v in VARIANTS] + \
                    [((1.0, 0.0), low, -low) for low in (0.04, 0.08, 0.12)]:
                obstacles = [_moved_obstacle(o.to_dict(), scale, dz, low) for o in ref.obstacles]
                for o in obstacles:
                    o['position'] = (np.array(o['position']) + max(shift, 0.0) * towards
                                     ).tolist()
                points = _moved(ref.waypoints, scale, dz)
                if shift < 0:                  # the via points lowered as the obstacles are
                    points[1:-1, 2] += shift
                data = dict(base, waypoints=points.round(4).tolist(), obstacles=obstacles)
                candidates.append(_check(data, kind))
                if candidates[-1][0]:
                    break
        else:
            candidates = _arm_pattern(name, ref, base, out)
        ok, why, data = candidates[-1]
        if not ok:
            reasons = sorted({w for _, w, _ in candidates})
            raise SystemExit(f'{spec.name} {name}: no candidate passed ({reasons})')
        data['description'] = f'{_description(name, ref, data)} (designed for the ' \
                              f'{spec.name} by tools/design_arm_patterns.py)'
        path = out / f'{name}.yaml'
        order = ['name', 'description', 'arm', 'holds_object', 'waypoints', 'obstacles',
                 'expect', 'witness']
        with open(path, 'w') as fh:
            fh.write(f'# {data["description"]}\n')
            yaml.safe_dump({k: data[k] for k in order if k in data}, fh, sort_keys=False,
                           default_flow_style=None)
        print(f'{spec.name} {name}: {why} ({len(candidates)} candidate(s))', flush=True)
        written.append(path)
    return written


if __name__ == '__main__':
    arms = [a for a in sys.argv[1:] if not a.startswith('pattern')] or ['ur5', 'panda']
    patterns = [a for a in sys.argv[1:] if a.startswith('pattern')]
    for arm_name in arms:
        design(arm_name, patterns)
