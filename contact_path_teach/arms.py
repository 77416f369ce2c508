"""Arms as data: ``config/arms/<name>.yaml`` says what the code needs to know of an arm.

The robot is data, the code is generic (as in mujoco_menagerie and ros2_control): the
kinematics, inertias and collision shapes come from the arm's own description (an MJCF file,
or a URDF such as those of the ``example-robot-data`` package), and this file adds only what a
description does not say: which frame is the hand point, the teaching posture, how contacts are
grouped into parts, and the follower's gains and detection thresholds measured for that arm.

Built in: ``arm6`` (the reference arm, shared/robot.md; the default), ``ur5`` and ``panda``.
Another arm: put ``<name>.yaml`` beside them (or pass a path) and name it in a scenario's
``arm:`` field or with ``--arm``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
import importlib.metadata
import math
from pathlib import Path
from typing import Any

import yaml

from contact_path_teach import share_path
from contact_path_teach.core.errors import ModelError, ScenarioError

__all__ = ['DEFAULT_ARM', 'ArmPart', 'ArmSpec', 'arm_names', 'find_arm_for_robot', 'load_arm']

DEFAULT_ARM = 'arm6'
IK_KINDS = ('closed_form', 'numeric')
FIELDS = {'name', 'robot_name', 'description', 'locked_joints', 'hand_frame', 'held_object',
          'ik', 'home', 'parts', 'hand_links', 'residual_floor', 'workspace',
          'armature', 'sim'}
# per-joint simulator parameters an arm file may (and a URDF arm must) give
PER_JOINT_SIM = ('kp', 'kd', 'thresholds')


@dataclass(frozen=True)
class ArmPart:
    """An arm contact class: its joint-space cost lives on joints 1..``joints``."""

    name: str
    joints: int                     # k: its joint-space cost uses joints 1..k (Eq. 11-17)
    links: tuple[str, ...]          # bodies of the description this class stands for
    segment: tuple[int, int]        # 1-based joints whose origins bound the class's links
    target: tuple[int, int]         # the stretch of it scenario generation aims obstacles at
    loads: int                      # a touch of it loads joints 1..loads only (<= joints)


@dataclass(frozen=True)
class ArmSpec:
    """One arm file, validated. Lengths in m, angles in rad, masses in kg."""

    name: str
    robot_name: str
    source: str                     # file the values were read from
    mjcf: Path | None               # MuJoCo + Pinocchio description (MJCF arms)
    urdf: Path | None               # URDF: the description (URDF arms) or robot_description
    urdf_root: Path | None          # folder that package:// and relative mesh paths resolve to
    locked_joints: dict[str, float]
    hand_frame: str
    held_size: tuple[float, float, float]
    held_mass: float
    held_center: float
    ik: str
    home: tuple[float, ...]
    parts: tuple[ArmPart, ...]
    hand_links: tuple[str, ...]
    residual_floor: tuple[float, ...]
    workspace: dict[str, tuple[float, float]]
    armature: float
    sim: dict[str, Any] = field(default_factory=dict)

    @property
    def n_joints(self) -> int:
        return len(self.home)

    @property
    def is_urdf(self) -> bool:
        return self.mjcf is None

    def part(self, name: str) -> ArmPart:
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(f'arm {self.name} has no part {name!r}; parts: '
                       f'{[p.name for p in self.parts]}')

    def part_of_link(self, link: str) -> ArmPart | None:
        for p in self.parts:
            if link in p.links:
                return p
        return None


def _numbers(value: Any, where: str, length: int | None = None) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or (length is not None and len(value) != length):
        want = f'a list of {length} numbers' if length else 'a list of numbers'
        raise ScenarioError(f'{where}: expected {want}, got {value!r}')
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ScenarioError(f'{where}: {v!r} is not a finite number')
        out.append(float(v))
    return tuple(out)


def _number(value: Any, where: str, low: float = 0.0) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value) or value < low:
        raise ScenarioError(f'{where}: expected a number >= {low}, got {value!r}')
    return float(value)


def _package_root(package: str, where: str) -> Path:
    """Data root of a cmeel package such as example-robot-data (its share/<package> folder)."""
    try:
        dist = importlib.metadata.distribution(package)
    except importlib.metadata.PackageNotFoundError:
        raise ModelError(f"{where}: the Python package {package!r} that holds this arm's URDF "
                         f'is not installed (pip install {package})') from None
    root = Path(dist.locate_file(f'cmeel.prefix/share/{package}'))
    if not root.is_dir():
        raise ModelError(f'{where}: package {package!r} has no folder {root}')
    return root


def parse_arm(data: Any, source: str) -> ArmSpec:
    """Validated ArmSpec from a parsed arm file; errors name the file and the field."""
    if not isinstance(data, dict):
        raise ScenarioError(f'{source}: expected a mapping')
    unknown = sorted(set(data) - FIELDS)
    if unknown:
        raise ScenarioError(f'{source}: unknown field(s) {unknown}; known: {sorted(FIELDS)}')
    for key in ('name', 'description', 'hand_frame', 'home', 'parts'):
        if key not in data:
            raise ScenarioError(f'{source}.{key}: missing')
    name = data['name']
    if not isinstance(name, str) or not name:
        raise ScenarioError(f'{source}.name: must be a non-empty string')
    desc = data['description']
    if not isinstance(desc, dict):
        raise ScenarioError(f'{source}.description: expected a mapping with mjcf: or urdf:')
    mjcf = urdf = root = None
    if 'mjcf' in desc:
        mjcf = share_path(*str(desc['mjcf']).split('/'))
    if 'urdf' in desc:
        if 'urdf_package' in desc:
            root = _package_root(str(desc['urdf_package']), f'{source}.description')
            urdf = root / str(desc['urdf'])
        else:
            urdf = share_path(*str(desc['urdf']).split('/'))
            root = urdf.parent
    if mjcf is None and urdf is None:
        raise ScenarioError(f'{source}.description: give mjcf: or urdf:')
    for path in (mjcf, urdf):
        if path is not None and not path.is_file():
            raise ModelError(f'{source}.description: robot model file not found: {path}')
    home = _numbers(data['home'], f'{source}.home')
    n = len(home)
    ik = data.get('ik', 'numeric')
    if ik not in IK_KINDS:
        raise ScenarioError(f'{source}.ik: must be one of {IK_KINDS}, got {ik!r}')
    if ik == 'closed_form' and mjcf is None:
        raise ScenarioError(f'{source}.ik: closed_form is for the reference geometry (MJCF)')
    parts = []
    raw_parts = data['parts']
    if not isinstance(raw_parts, list):
        raise ScenarioError(f'{source}.parts: expected a list')
    for i, p in enumerate(raw_parts):
        where = f'{source}.parts[{i}]'
        if not isinstance(p, dict) or not {'name', 'joints', 'links', 'segment'} <= set(p) or \
                set(p) - {'name', 'joints', 'links', 'segment', 'target', 'loads'}:
            raise ScenarioError(f'{where}: expected name, joints, links, segment (and '
                                'optionally target, loads)')
        k = p['joints']
        if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k < n:
            raise ScenarioError(f'{where}.joints: an integer in 1..{n - 1}, got {k!r}')
        ends = []
        for key in ('segment', 'target'):
            seg = p.get(key, p['segment'])
            if not (isinstance(seg, list) and len(seg) == 2 and
                    all(isinstance(s, int) and 1 <= s <= n + 1 for s in seg)):
                raise ScenarioError(f'{where}.{key}: two joint numbers in 1..{n + 1} ({n + 1}: '
                                    f'the hand point), got {seg!r}')
            ends.append((seg[0], seg[1]))
        loads = p.get('loads', k)
        if isinstance(loads, bool) or not isinstance(loads, int) or not 1 <= loads <= k:
            raise ScenarioError(f'{where}.loads: an integer in 1..{k} (joints), got {loads!r}')
        parts.append(ArmPart(str(p['name']), k, tuple(str(x) for x in p['links']), *ends,
                             loads))
    if [p.loads for p in parts] != sorted({p.loads for p in parts}):
        raise ScenarioError(f'{source}.parts: list them proximal first, each with more joints')
    held = data.get('held_object', {}) or {}
    size = _numbers(held.get('size', [0.06, 0.06, 0.12]), f'{source}.held_object.size', 3)
    floor = _numbers(data.get('residual_floor', [0.15] * n), f'{source}.residual_floor', n)
    locked = data.get('locked_joints', {}) or {}
    if not isinstance(locked, dict):
        raise ScenarioError(f'{source}.locked_joints: expected a mapping joint: value')
    locked = {str(k): _numbers([v], f'{source}.locked_joints.{k}')[0] for k, v in locked.items()}
    workspace = {}
    for key, default in (('radius', (0.35, 0.6)), ('height', (0.15, 0.4)),
                         ('azimuth', (-0.9, 0.9))):
        value = (data.get('workspace') or {}).get(key, default)
        workspace[key] = _numbers(value, f'{source}.workspace.{key}', 2)
    sim = data.get('sim', {}) or {}
    if not isinstance(sim, dict):
        raise ScenarioError(f'{source}.sim: expected a mapping of simulator parameters')
    for key in PER_JOINT_SIM:
        if key in sim:
            _numbers(sim[key], f'{source}.sim.{key}', n)
        elif mjcf is None:
            raise ScenarioError(f'{source}.sim.{key}: missing ({n} values: an arm of its own '
                                'needs its own gains and thresholds)')
    return ArmSpec(
        name=name, robot_name=str(data.get('robot_name', name)), source=source, mjcf=mjcf,
        urdf=urdf, urdf_root=root, locked_joints=locked, hand_frame=str(data['hand_frame']),
        held_size=size, held_mass=_number(held.get('mass', 0.5), f'{source}.held_object.mass'),
        held_center=_number(held.get('center', 0.06), f'{source}.held_object.center', -1.0),
        ik=ik, home=home, parts=tuple(parts),
        hand_links=tuple(str(x) for x in data.get('hand_links', [])),
        residual_floor=floor,
        workspace=workspace,
        armature=_number(data.get('armature', 0.05), f'{source}.armature'), sim=dict(sim))


def arm_names() -> list[str]:
    """The built-in arms, config/arms/*.yaml."""
    return sorted(p.stem for p in share_path('config', 'arms').glob('*.yaml'))


@lru_cache(maxsize=32)
def _load(path: str) -> ArmSpec:
    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text())
    except FileNotFoundError:
        raise ScenarioError(f'arm file not found: {p}') from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f'{p}: not valid YAML: {exc}') from exc
    return parse_arm(data, str(p))


def load_arm(name_or_path: str | Path | None = None) -> ArmSpec:
    """A built-in arm by name (``arm6``, ``ur5``, ``panda``) or an arm file by path."""
    key = str(name_or_path or DEFAULT_ARM)
    if key.endswith(('.yaml', '.yml')) or '/' in key:
        return _load(str(Path(key).resolve()))
    path = share_path('config', 'arms', f'{key}.yaml')
    if not path.is_file():
        raise ScenarioError(f'unknown arm {key!r}; built in: {arm_names()} (or give the path '
                            'of an arm file)')
    return _load(str(path))


def find_arm_for_robot(robot_name: str) -> ArmSpec:
    """The built-in arm whose description has this robot (URDF) or model (MJCF) name.

    Scene MJCFs are named ``<model>_<scenario>``, so a name that starts with the arm's model
    name and an underscore matches too.
    """
    specs = [load_arm(n) for n in arm_names()]
    for spec in specs:
        if robot_name == spec.robot_name:
            return spec
    for spec in specs:
        if robot_name.startswith(spec.robot_name + '_'):
            return spec
    raise ModelError(f'no arm file for robot {robot_name!r}; known robots: '
                     f'{[s.robot_name for s in specs]} (set the node parameter arm)')
