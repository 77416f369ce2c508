"""Scenario files (config/scenarios/*.yaml): taught waypoints, obstacles, held object.

Format (metres, radians)::

    name: pattern01
    description: free text
    arm: arm6                     # optional: config/arms/<arm>.yaml (default arm6, the reference)
    holds_object: true            # the gripper holds the 0.06 x 0.06 x 0.12 m box
    waypoints:                    # hand positions, tool pointing down: start, via..., goal
      - [0.45, -0.35, 0.30]
      - [0.55, 0.00, 0.30]
      - [0.45, 0.35, 0.30]
    obstacles:
      - name: post                # optional, default obstacle<i>
        type: box                 # box (size: [x, y, z] full lengths) | cylinder (size:
        position: [0.55, 0.0, 0.2]  # [radius, height]) | sphere (size: [radius])
        size: [0.10, 0.10, 0.40]
        yaw: 0.0                  # optional rotation about z [rad], or
        quaternion: [1, 0, 0, 0]  # optional w, x, y, z (not both)
    expect: {part: arm, link: link2}   # optional: what the taught path is made to touch
    witness: [[0.55, 0.2, 0.3]]   # optional: via points of a path known to be free

Every error names the file and the field.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from contact_path_teach import share_path
from contact_path_teach.core.errors import ScenarioError, WaypointError
from contact_path_teach.core.path import validate_waypoints

__all__ = ['Obstacle', 'Scenario', 'builtin_scenarios', 'load_scenario', 'load_scenario_for',
           'parse_scenario']

OBSTACLE_SIZES = {'box': 3, 'cylinder': 2, 'sphere': 1}
TOP_FIELDS = {'name', 'description', 'arm', 'holds_object', 'waypoints', 'obstacles', 'expect',
              'witness'}
DEFAULT_ARM = 'arm6'
OBSTACLE_FIELDS = {'name', 'type', 'position', 'size', 'yaw', 'quaternion'}


@dataclass
class Obstacle:
    name: str
    type: str
    position: np.ndarray
    size: np.ndarray                # box: full lengths; cylinder: radius, height; sphere: r
    quaternion: np.ndarray = field(default_factory=lambda: np.array([1.0, 0, 0, 0]))

    def to_dict(self) -> dict[str, Any]:
        return {'name': self.name, 'type': self.type, 'position': self.position.tolist(),
                'size': self.size.tolist(), 'quaternion': self.quaternion.tolist()}


@dataclass
class Scenario:
    name: str
    waypoints: np.ndarray           # (N, 3) [m]
    obstacles: list[Obstacle]
    holds_object: bool = False
    description: str = ''
    expect: dict[str, Any] = field(default_factory=dict)
    source: str = ''
    witness: np.ndarray | None = None     # via points of a path known to be free (proof)
    arm: str = DEFAULT_ARM                # config/arms/<arm>.yaml

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {'name': self.name, 'description': self.description}
        if self.arm != DEFAULT_ARM:
            out['arm'] = self.arm
        out.update({'holds_object': self.holds_object,
                    'waypoints': self.waypoints.tolist(),
                    'obstacles': [o.to_dict() for o in self.obstacles]})
        if self.expect:
            out['expect'] = dict(self.expect)
        if self.witness is not None:
            out['witness'] = self.witness.tolist()
        return out


def _vector(value: Any, length: int, where: str, positive: bool = False) -> np.ndarray:
    if not isinstance(value, (list, tuple)) or len(value) != length:
        raise ScenarioError(f'{where}: expected a list of {length} numbers, got {value!r}')
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ScenarioError(f'{where}: {v!r} is not a finite number')
        if positive and v <= 0:
            raise ScenarioError(f'{where}: sizes must be > 0, got {v!r}')
        out.append(float(v))
    return np.array(out)


def _obstacle(item: Any, index: int, src: str) -> Obstacle:
    where = f'{src}: obstacles[{index}]'
    if not isinstance(item, dict):
        raise ScenarioError(f'{where}: expected a mapping, got {item!r}')
    unknown = sorted(set(item) - OBSTACLE_FIELDS)
    if unknown:
        raise ScenarioError(f'{where}: unknown field(s) {unknown}; known: '
                            f'{sorted(OBSTACLE_FIELDS)}')
    kind = item.get('type')
    if kind not in OBSTACLE_SIZES:
        raise ScenarioError(f'{where}.type: must be one of {sorted(OBSTACLE_SIZES)}, '
                            f'got {kind!r}')
    for key in ('position', 'size'):
        if key not in item:
            raise ScenarioError(f'{where}.{key}: missing')
    position = _vector(item['position'], 3, f'{where}.position')
    size = _vector(item['size'], OBSTACLE_SIZES[kind], f'{where}.size', positive=True)
    if 'yaw' in item and 'quaternion' in item:
        raise ScenarioError(f'{where}: give yaw or quaternion, not both')
    quat = np.array([1.0, 0, 0, 0])
    if 'yaw' in item:
        yaw = _vector([item['yaw']], 1, f'{where}.yaw')[0]
        quat = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    if 'quaternion' in item:
        quat = _vector(item['quaternion'], 4, f'{where}.quaternion')
        norm = np.linalg.norm(quat)
        if norm < 1e-9:
            raise ScenarioError(f'{where}.quaternion: zero quaternion')
        quat = quat / norm
    name = item.get('name', f'obstacle{index}')
    if not isinstance(name, str) or not name:
        raise ScenarioError(f'{where}.name: must be a non-empty string, got {name!r}')
    return Obstacle(name, kind, position, size, quat)


def parse_scenario(data: Any, source: str = '<scenario>') -> Scenario:
    """Validated Scenario from a parsed YAML mapping."""
    if not isinstance(data, dict):
        raise ScenarioError(f'{source}: expected a mapping with waypoints and obstacles, '
                            f'got {type(data).__name__}')
    unknown = sorted(set(data) - TOP_FIELDS)
    if unknown:
        raise ScenarioError(f'{source}: unknown field(s) {unknown}; known: {sorted(TOP_FIELDS)}')
    if 'waypoints' not in data:
        raise ScenarioError(f'{source}.waypoints: missing')
    raw = data['waypoints']
    if not isinstance(raw, list):
        raise ScenarioError(f'{source}.waypoints: expected a list of [x, y, z]')
    pts = [_vector(p, 3, f'{source}.waypoints[{i}]') for i, p in enumerate(raw)]
    try:
        waypoints = validate_waypoints(np.array(pts).reshape(-1, 3))
    except WaypointError as exc:
        raise ScenarioError(f'{source}.waypoints: {exc}') from exc
    obstacles_raw = data.get('obstacles', [])
    if obstacles_raw is None:
        obstacles_raw = []
    if not isinstance(obstacles_raw, list):
        raise ScenarioError(f'{source}.obstacles: expected a list')
    obstacles = [_obstacle(o, i, source) for i, o in enumerate(obstacles_raw)]
    names = [o.name for o in obstacles]
    if len(set(names)) != len(names):
        raise ScenarioError(f'{source}.obstacles: names must be unique, got {names}')
    holds = data.get('holds_object', False)
    if not isinstance(holds, bool):
        raise ScenarioError(f'{source}.holds_object: must be true or false, got {holds!r}')
    name = data.get('name', Path(source).stem)
    if not isinstance(name, str) or not name:
        raise ScenarioError(f'{source}.name: must be a non-empty string')
    expect = data.get('expect', {}) or {}
    if not isinstance(expect, dict):
        raise ScenarioError(f'{source}.expect: expected a mapping')
    witness = None
    if data.get('witness') is not None:
        raw_w = data['witness']
        if not isinstance(raw_w, list) or not raw_w:
            raise ScenarioError(f'{source}.witness: expected a list of via points [x, y, z]')
        witness = np.array([_vector(p, 3, f'{source}.witness[{i}]') for i, p in enumerate(raw_w)])
    arm = data.get('arm', DEFAULT_ARM)
    if not isinstance(arm, str) or not arm:
        raise ScenarioError(f'{source}.arm: must be the name of an arm file, got {arm!r}')
    return Scenario(name, waypoints, obstacles, holds, str(data.get('description', '')),
                    expect, source, witness, arm)


def load_scenario(path: str | Path) -> Scenario:
    """Reads and validates a scenario file; errors name the file and field."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ScenarioError(f'scenario file not found: {path}') from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f'{path}: cannot read: {exc}') from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f'{path}: not valid YAML: {exc}') from exc
    return parse_scenario(data, str(path))


def builtin_scenarios(arm: str | None = None) -> list[Path]:
    """The ten built-in patterns of an arm: config/scenarios/pattern01.yaml .. pattern10.yaml
    for the reference arm, config/scenarios/<arm>/pattern*.yaml for the others."""
    folder = share_path('config', 'scenarios')
    if arm and arm != DEFAULT_ARM:
        folder = folder / arm
    return sorted(folder.glob('pattern*.yaml'))


def load_scenario_for(path: str | Path, arm: str | None = None) -> Scenario:
    """``load_scenario``, on ``arm`` instead of the file's own arm when one is given."""
    scenario = load_scenario(path)
    if arm:
        scenario.arm = arm
    return scenario
