"""The result of teaching, ready for production: the final path as the controller takes it.

``contact-path-teach export SESSION_DIR`` writes the path of the attempt that reached the goal
without contact:

- ``final_path.yaml``: a trajectory_msgs/JointTrajectory in the YAML form ``ros2 topic pub``
  reads (``ros2 topic pub --once /<controller>/joint_trajectory
  trajectory_msgs/msg/JointTrajectory "$(cat final_path.yaml)"``); header.stamp 0, so the
  controller starts it on receipt; it starts at rest at the taught start, where the arm must
  be;
- ``final_path.csv``: time [s] and the joint angles [rad], one row per trajectory point.

The source is the session's bag (the follower's latched ``follower/final_trajectory``: exactly
what was sent), else its ``report.json`` (an in-process ``run --report``: the same trajectory
computed again from the final control points by the follower's own code).
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from contact_path_teach.core.controller import TrajectoryCommand
from contact_path_teach.core.errors import ContactPathTeachError

__all__ = ['command_from_yaml', 'command_to_csv', 'command_to_yaml', 'export_session',
           'final_command_of_session']


def _duration(ns: int) -> str:
    return f'{{sec: {int(ns) // 1_000_000_000}, nanosec: {int(ns) % 1_000_000_000}}}'


def _floats(values: np.ndarray) -> str:
    return '[' + ', '.join(repr(float(v)) for v in values) + ']'


def command_to_yaml(cmd: TrajectoryCommand, frame_id: str = '') -> str:
    """The JointTrajectory message as YAML (one flow-style line per point; floats exact)."""
    lines = ['header:', f'  stamp: {_duration(cmd.start_ns)}', f"  frame_id: '{frame_id}'",
             'joint_names: [' + ', '.join(cmd.joint_names) + ']', 'points:']
    for k, t in enumerate(cmd.times_ns):
        parts = [f'positions: {_floats(cmd.positions[k])}']
        if cmd.velocities is not None:
            parts.append(f'velocities: {_floats(cmd.velocities[k])}')
        if cmd.accelerations is not None:
            parts.append(f'accelerations: {_floats(cmd.accelerations[k])}')
        parts.append(f'time_from_start: {_duration(t)}')
        lines.append('- {' + ', '.join(parts) + '}')
    return '\n'.join(lines) + '\n'


def command_from_yaml(text: str) -> TrajectoryCommand:
    """Reads :func:`command_to_yaml`'s output (or any JointTrajectory YAML) back."""
    data = yaml.safe_load(text) or {}
    points = data.get('points') or []
    names = tuple(data.get('joint_names') or ())

    def arr(key: str) -> np.ndarray | None:
        rows = [p.get(key) or [] for p in points]
        if not rows or all(len(r) == 0 for r in rows):
            return None
        return np.array(rows, float)

    times = [int(p['time_from_start']['sec']) * 1_000_000_000 +
             int(p['time_from_start']['nanosec']) for p in points]
    stamp = (data.get('header') or {}).get('stamp') or {'sec': 0, 'nanosec': 0}
    positions = arr('positions')
    return TrajectoryCommand(names, np.array(times, np.int64),
                             positions if positions is not None else np.zeros((0, len(names))),
                             arr('velocities'), arr('accelerations'),
                             int(stamp['sec']) * 1_000_000_000 + int(stamp['nanosec']))


def command_to_csv(cmd: TrajectoryCommand) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator='\n')
    writer.writerow(['time_s', *cmd.joint_names])
    for k, t in enumerate(cmd.times_ns):
        writer.writerow([repr(int(t) * 1e-9), *(repr(float(v)) for v in cmd.positions[k])])
    return out.getvalue()


def _from_bag(bag: Path) -> TrajectoryCommand | None:
    from contact_path_teach.bag import read_bag
    last = None
    for topic, _, _, msg in read_bag(bag):
        if topic == '/follower/final_trajectory':
            last = msg
    if last is None:
        return None
    times = [int(p.time_from_start.sec) * 1_000_000_000 + int(p.time_from_start.nanosec)
             for p in last.points]
    vel = [list(p.velocities) for p in last.points]
    return TrajectoryCommand(tuple(last.joint_names), np.array(times, np.int64),
                             np.array([list(p.positions) for p in last.points], float),
                             np.array(vel, float) if all(vel) else None, None,
                             int(last.header.stamp.sec) * 1_000_000_000 +
                             int(last.header.stamp.nanosec))


def _from_report(report: dict[str, Any]) -> TrajectoryCommand:
    from contact_path_teach import share_path
    from contact_path_teach.core.follower import FollowerParams, PathFollower
    from contact_path_teach.core.robot import ArmModel
    from contact_path_teach.runner import sim_params_from_mapping
    if not report.get('success'):
        raise ContactPathTeachError(f'the session did not reach the goal ({report.get("reason")}):'
                                    ' there is no final path to export')
    from contact_path_teach.arms import load_arm
    spec = load_arm(report.get('arm') or None)
    model = report.get('scene_file')
    if model and Path(model).is_file():
        arm = ArmModel(model, spec=spec)
    elif spec.urdf is not None:
        from contact_path_teach.description import robot_description_urdf
        arm = ArmModel.from_urdf(robot_description_urdf(spec, bool(report.get('holds_object'))),
                                 spec)
    else:
        arm = ArmModel(share_path('models', 'arm6.xml'), spec=spec)
    sim = sim_params_from_mapping(report.get('sim_parameters'), 'report sim_parameters')
    sim = sim.for_arm(spec, arm.nq)
    if 'speed_limit' not in (report.get('sim_parameters') or {}):
        from dataclasses import replace
        sim = replace(sim, speed_limit='hand')     # a report without speed_limit: hand cap
    from contact_path_teach.sim.arm_sim import free_space_speed_limit
    limiter = free_space_speed_limit(spec.name, bool(report.get('holds_object')), sim)
    follower = PathFollower(arm, 0.001, FollowerParams.from_sim(sim),
                            joint_names=tuple(report.get('joint_names') or arm.joint_names),
                            speed_limit=limiter.path_speed_limits if limiter else None)
    _, cmd = follower.path_command(np.asarray(report['final_control_points'], float))
    return cmd


def final_command_of_session(session: str | Path) -> tuple[TrajectoryCommand, str]:
    """(the final path, where it came from) of a session folder (or its bag, or a report)."""
    path = Path(session)
    bag = path if (path / 'metadata.yaml').is_file() else path / 'bag'
    if (bag / 'metadata.yaml').is_file():
        cmd = _from_bag(bag)
        if cmd is not None:
            return cmd, f'{bag}: follower/final_trajectory'
    report_file = path if path.suffix == '.json' else path / 'report.json'
    if not report_file.is_file():
        raise ContactPathTeachError(f'{path}: no bag with follower/final_trajectory and no '
                                    'report.json: not a session folder')
    report = json.loads(report_file.read_text())
    return _from_report(report), f'{report_file}: final_control_points'


def export_session(session: str | Path, out_dir: str | Path | None = None
                   ) -> dict[str, Any]:
    """Writes final_path.yaml and final_path.csv; returns their paths and a summary."""
    cmd, source = final_command_of_session(session)
    path = Path(session)
    out = Path(out_dir) if out_dir else (path.parent if path.suffix == '.json' else path)
    out.mkdir(parents=True, exist_ok=True)
    cmd = TrajectoryCommand(cmd.joint_names, cmd.times_ns, cmd.positions, cmd.velocities,
                            cmd.accelerations, 0)
    yaml_file, csv_file = out / 'final_path.yaml', out / 'final_path.csv'
    yaml_file.write_text(command_to_yaml(cmd))
    csv_file.write_text(command_to_csv(cmd))
    return {'yaml': str(yaml_file), 'csv': str(csv_file), 'source': source,
            'points': len(cmd.times_ns), 'duration_s': cmd.duration_ns * 1e-9,
            'joint_names': list(cmd.joint_names)}
