"""Generated test scenarios beyond the ten patterns (`contact-path-teach generate`).

Each scenario: a taught path (start, one via point, goal) and an obstacle placed on the spot
that the hand, the held object, the upper arm or the forearm passes at 40-60 % of the path. It
is accepted only when

- start and goal are reachable and at least ``CLEARANCE`` from the obstacle,
- the taught path touches the obstacle, first with the part the scenario is about,
- a witness path (the via point moved 0.12-0.25 m sideways, up, or radially out or in) is
  reachable and keeps ``CLEARANCE`` from the obstacle all along: proof that it is solvable.

Candidates are drawn from a generator seeded by (seed, index), so any seed gives the same files
on every machine; a rejected candidate is redrawn (bounded tries). Any arm (``arm``): the
workspace the paths are drawn in and the parts the obstacles are aimed at come from its arm file
(config/arms/<arm>.yaml ``workspace``, ``parts``).

Kind sets (``kinds``, ``--kinds``): ``mixed`` (the default: hand, held object, upper arm, forearm
in turn) and ``drawn-in`` (arm contacts while the hand moves slowly: the hand is drawn in toward
the base, from the outer edge of the workspace to inside its inner radius, which folds the
elbow and swings the upper arm and forearm; the obstacle is on the spot the upper arm or the
forearm passes).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from contact_path_teach.arms import DEFAULT_ARM, ArmSpec, load_arm
from contact_path_teach.core.errors import ContactPathTeachError
from contact_path_teach.core.path import sample_spline
from contact_path_teach.description import HELD_OBJECT
from contact_path_teach.scenarios import Scenario, parse_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator
from contact_path_teach.sim.sweep import sweep_path

__all__ = ['CLEARANCE', 'DRAWN_IN_KINDS', 'KINDS', 'KIND_SETS', 'generate_scenario',
           'write_scenarios']

KINDS = ('hand', 'object', 'upper_arm', 'forearm')
DRAWN_IN_KINDS = ('upper_arm_drawn_in', 'forearm_drawn_in')
KIND_SETS = {'mixed': KINDS, 'drawn-in': DRAWN_IN_KINDS}
BASE_KIND = {'upper_arm_drawn_in': 'upper_arm', 'forearm_drawn_in': 'forearm'}
CLEARANCE = 0.015      # witness path and start/goal keep this far from the obstacle [m]
MAX_TRIES = 2000       # candidates per scenario (a valid one ends the search: the count of
                       # tries changes no scenario that is found sooner)


def first_parts(sim: ArmSimulator, kind: str) -> set[str]:
    """The bodies a scenario of ``kind`` must touch first: the links of the arm file's part,
    the held object, or (hand) the bodies the last joint moves."""
    if kind == 'object':
        return {HELD_OBJECT}
    if kind == 'hand':
        return {info[0] for info in sim._geom_info if info is not None and
                info[1] == sim.n and info[0] != HELD_OBJECT}
    return set(sim.spec.part(kind).links)


def expectation(spec: ArmSpec, kind: str, link_names: list[str]) -> dict:
    """The scenario's ``expect``: the part (and for arm parts the link) decided first."""
    if kind in ('hand', 'object'):
        return {'part': kind}
    return {'part': 'arm', 'link': link_names[spec.part(kind).joints - 1]}


def _cyl(rng: np.random.Generator, azimuth: float, spec: ArmSpec) -> np.ndarray:
    r = rng.uniform(*spec.workspace['radius'])
    return np.array([r * np.cos(azimuth), r * np.sin(azimuth),
                     rng.uniform(*spec.workspace['height'])])


def _candidate(rng: np.random.Generator, kind: str, name: str, spec: ArmSpec) -> dict:
    a0 = rng.uniform(*spec.workspace['azimuth'])
    # the upper arm sweeps a small circle: start and goal need a wider arc to be clear of it
    span = rng.uniform(1.3, 2.0) if kind == 'upper_arm' else rng.uniform(0.5, 1.0)
    a1 = a0 + rng.choice([-1, 1]) * span
    start, goal = _cyl(rng, a0, spec), _cyl(rng, a1, spec)
    via = 0.5 * (start + goal) + rng.normal(0.0, 0.02, 3)
    r_mid = np.hypot(via[0], via[1])
    if r_mid < 0.3:                                    # keep the chord away from the base
        via[:2] *= 0.3 / r_mid
    holds = kind == 'object' or (kind in ('upper_arm', 'forearm') and rng.random() < 0.3)
    out = {'name': name, 'holds_object': bool(holds),
           'waypoints': [start.tolist(), via.tolist(), goal.tolist()]}
    if spec.name != DEFAULT_ARM:
        out = {'name': name, 'arm': spec.name, **{k: v for k, v in out.items() if k != 'name'}}
    return out


def _drawn_in_candidate(rng: np.random.Generator, kind: str, name: str,
                        spec: ArmSpec) -> dict:
    """The hand drawn in toward the base: from the workspace's outer radius (+-0.1 m) to
    0.7-1.0 of its inner radius, turning 0.1-0.6 rad about the base (reference arm: from
    0.5-0.7 m out to 0.25-0.35 m)."""
    r_in, r_out = spec.workspace['radius']
    a0 = rng.uniform(*spec.workspace['azimuth'])
    a1 = a0 + rng.choice([-1, 1]) * rng.uniform(0.1, 0.6)
    r0, r1 = rng.uniform(r_out - 0.1, r_out + 0.1), rng.uniform(0.7 * r_in, r_in)
    start = np.array([r0 * np.cos(a0), r0 * np.sin(a0), rng.uniform(*spec.workspace['height'])])
    goal = np.array([r1 * np.cos(a1), r1 * np.sin(a1), rng.uniform(*spec.workspace['height'])])
    via = 0.5 * (start + goal) + rng.normal(0.0, 0.02, 3)
    out = {'name': name, 'holds_object': bool(rng.random() < 0.3),
           'waypoints': [start.tolist(), via.tolist(), goal.tolist()]}
    if spec.name != DEFAULT_ARM:
        out = {'name': name, 'arm': spec.name, **{k: v for k, v in out.items() if k != 'name'}}
    return out


def _obstacle_at(sim: ArmSimulator, points: np.ndarray, kind: str,
                 rng: np.random.Generator) -> dict:
    x = sample_spline(points, 101)[int(rng.uniform(40, 60))]
    q, _ = sim.arm.ik_tool_down(x)
    joints = sim.arm.joint_origins(q)                   # joints 1..n and the hand point
    tool = sim.arm.tool_axis(q)
    hand = joints[sim.n]
    if kind == 'hand':
        target = hand - 0.025 * tool                        # the flange
    elif kind == 'object':
        target = hand + sim.spec.held_center * tool         # the held box's centre
    else:
        a, b = sim.spec.part(kind).target
        span = (0.6, 0.95) if kind == 'upper_arm' else (0.2, 0.8)
        target = joints[a - 1] + rng.uniform(*span) * (joints[b - 1] - joints[a - 1])
    size = rng.uniform(0.04, 0.08, 3) * (0.7 if kind == 'upper_arm' else 1.0)
    if rng.random() < 0.5:
        return {'name': 'obstacle', 'type': 'box', 'position': target.tolist(),
                'size': size.tolist(), 'yaw': float(rng.uniform(-np.pi, np.pi))}
    return {'name': 'obstacle', 'type': 'cylinder', 'position': target.tolist(),
            'size': [float(size[0] / 2), float(size[2])]}


def detour_axes(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors a witness detour of a taught path moves its via points along: sideways
    (horizontal, normal to start -> goal) and radially (from the base axis through the first
    via point)."""
    tangent = points[-1] - points[0]
    tangent /= np.linalg.norm(tangent)
    side = np.cross(tangent, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    radial = np.array([points[1][0], points[1][1], 0.0])
    radial /= np.linalg.norm(radial)
    return side, radial


def _witnesses(points: np.ndarray, rng: np.random.Generator) -> list[np.ndarray]:
    """Detours of the via point, in a random order: sideways, up, radially out or in."""
    side, radial = detour_axes(points)
    directions = [side, -side, np.array([0.0, 0.0, 1.0]), radial, -radial]
    order = rng.permutation(len(directions))
    return [points[1:-1] + rng.uniform(0.12, 0.25) * directions[i] for i in order]


def generate_scenario(seed: int, index: int, arm: str = DEFAULT_ARM,
                      kinds: tuple[str, ...] = KINDS) -> Scenario:
    """Scenario ``index`` of ``seed`` for ``arm``: valid and solvable (see the module
    docstring). ``kinds``: the kind set (``KIND_SETS``) the indices take in turn."""
    rng = np.random.default_rng([int(seed), int(index)])
    spec = load_arm(arm)
    kind = kinds[index % len(kinds)]
    if kind not in KINDS and kind not in BASE_KIND:
        raise ValueError(f'unknown scenario kind {kind!r}')
    part_kind = BASE_KIND.get(kind, kind)                # the part the obstacle is aimed at
    prefix = '' if spec.name == DEFAULT_ARM else f'{spec.name}_'
    name = f'{prefix}gen_s{seed}_{index:03d}_{kind}'
    parts: set[str] | None = None
    for _ in range(MAX_TRIES):
        data = _candidate(rng, kind, name, spec) if kind in KINDS else \
            _drawn_in_candidate(rng, kind, name, spec)
        bare = parse_scenario(data, name)
        pts = bare.waypoints
        q, excess = ArmSimulator(bare).arm.ik_tool_down(pts)
        if np.any(excess > -0.02):
            continue
        sim = ArmSimulator(bare)
        taught_free = sweep_path(sim, pts, samples=101)
        if not taught_free.free:                     # unreachable, or the table is in the way
            continue
        data['obstacles'] = [_obstacle_at(sim, pts, part_kind, rng)]
        if data['obstacles'][0]['position'][2] - 0.05 < 0.0:
            continue
        if parts is None:
            parts = first_parts(sim, part_kind)
        data['expect'] = expectation(spec, part_kind, sim.arm.link_names)
        if kind == part_kind:
            data['description'] = (f'generated (seed {seed}, #{index}): the '
                                   f'{kind.replace("_", " ")} meets an obstacle on the taught '
                                   'path')
        else:
            data['description'] = (f'generated (seed {seed}, #{index}): the hand drawn in toward'
                                   f' the base, the {part_kind.replace("_", " ")} meets an '
                                   'obstacle on the taught path')
        scenario = parse_scenario(data, name)
        sim = ArmSimulator(scenario)
        ends = [sweep_path(sim, np.array([p, p + 1e-3]), samples=2, margin=CLEARANCE).free
                for p in (pts[0], pts[-1])]
        if not all(ends):
            continue
        taught = sweep_path(sim, pts)
        if taught.first_hit is None or taught.first_hit < 20 or \
                {p[0] for p in taught.first_parts} - parts:
            continue
        for witness in _witnesses(pts, rng):
            if sweep_path(sim, np.vstack([pts[:1], witness, pts[-1:]]), margin=CLEARANCE).free:
                scenario.witness = witness
                return scenario
    raise ContactPathTeachError(f'no valid scenario for seed {seed} index {index} in '
                                f'{MAX_TRIES} tries')


def write_scenarios(seed: int, count: int, out: str | Path, progress=None,
                    arm: str = DEFAULT_ARM, kinds: str = 'mixed',
                    resume: bool = False) -> list[Path]:
    """Writes ``count`` scenarios of ``seed`` for ``arm`` and kind set ``kinds`` as YAML
    files into ``out``; ``resume``: keep the files of a previous run (a scenario depends only
    on seed, index, arm and kinds) and write the missing ones."""
    if kinds not in KIND_SETS:
        raise ValueError(f'kinds must be one of {sorted(KIND_SETS)}, got {kinds!r}')
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    spec = load_arm(arm)
    prefix = '' if spec.name == DEFAULT_ARM else f'{spec.name}_'
    for i in range(count):
        if resume:
            done = sorted(out.glob(f'{prefix}gen_s{seed}_{i:03d}_*.yaml'))
            if done:
                paths.append(done[0])
                if progress:
                    progress(i + 1, count, done[0].stem)
                continue
        scenario = generate_scenario(seed, i, arm, KIND_SETS[kinds])
        path = out / f'{scenario.name}.yaml'
        with open(path, 'w') as f:
            f.write(f'# {scenario.description}\n')
            yaml.safe_dump(scenario.to_dict(), f, sort_keys=False, default_flow_style=None)
        paths.append(path)
        if progress:
            progress(i + 1, count, scenario.name)
    return paths
