"""Detection thresholds from a free-motion run (`contact-path-teach calibrate`).

What a new arm (or a real cell) needs before teaching: the contact detector's thresholds sit
above what free motion leaves in tau_c. This follows every pattern's taught path of the arm,
forward and back, in its scene with the obstacles removed, with the given sensor noise, runs
the session's estimator on every sample and records the largest |tau_c| per joint; the
suggested threshold of joint j is ``margin`` times that, rounded up to 0.1 N m (at least
``floor``). The same free motion is then run again with the suggested thresholds and the
session's debounce, at 1x and at ``check_noise_factor`` times the noise, and every
confirmation there is reported as a false contact. On a real arm the same recipe applies to a
recorded free-motion run of its taught paths (joint_states with efforts):
``free_motion_of_bag`` (``contact-path-teach thresholds BAG``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from contact_path_teach.arms import load_arm
from contact_path_teach.core.contact import ContactDetector, ContactTorque
from contact_path_teach.core.errors import ContactPathTeachError
from contact_path_teach.core.trajectory import path_trajectory, retime
from contact_path_teach.scenarios import Scenario, builtin_scenarios, load_scenario
from contact_path_teach.sim.arm_sim import ArmSimulator, SimParams

__all__ = ['FreeMotion', 'calibrate_thresholds', 'free_motion', 'free_motion_of_bag']

# joint angle [rad], joint torque [N m] noise std: realistic (docs/benchmarks.md, sim/arm_sim.py)
REALISTIC_NOISE = (5e-5, 0.03)


@dataclass
class FreeMotion:
    sim_s: float                    # free motion simulated [s]
    samples: int
    max_abs_tau_c: np.ndarray       # per joint [N m]
    false_contacts: int             # debounced confirmations with the given thresholds
    touches: int                    # samples with a real arm-scene contact (voids the run)


def free_motion(scenario: Scenario, params: SimParams, seconds: float,
                thresholds: np.ndarray | None = None) -> FreeMotion:
    """The scenario's taught path forward and back without obstacles for ``seconds``."""
    free = replace(scenario, obstacles=[], name=f'{scenario.name}_free')
    sim = ArmSimulator(free, params)
    p = sim.params
    q0, _ = sim.arm.ik_tool_down(free.waypoints[0])
    forward = path_trajectory(sim.arm, free.waypoints, p.hand_speed, sim.dt, q0)
    backward = retime(forward.q[::-1], forward.x[::-1], p.hand_speed, sim.dt, p.ramp_s)
    sim.reset(q0)
    residual = ContactTorque(sim.arm, p.estimator, p.torque_source)
    detector = ContactDetector(p.thresholds if thresholds is None else thresholds, p.debounce)
    out = FreeMotion(0.0, 0, np.zeros(sim.n), 0, 0)

    def watch(i, t, q, qd, tau_s):
        tau_c = residual.update(t, q, qd, tau_s)
        out.samples += 1
        np.maximum(out.max_abs_tau_c, np.abs(tau_c), out=out.max_abs_tau_c)
        if sim.data.ncon and sim.ground_truth():
            out.touches += 1
        if detector.update(tau_c):
            out.false_contacts += 1
            detector.reset()
        return False

    start, leg = sim.time, 0
    while sim.time - start < seconds:
        residual.reset()
        sim.follow(forward if leg % 2 == 0 else backward, None, on_step=watch)
        leg += 1
    out.sim_s = sim.time - start
    return out


def calibrate_thresholds(arm: str, params: SimParams, seconds_per_pattern: float = 60.0,
                         noise: tuple[float, float] = REALISTIC_NOISE, margin: float = 2.0,
                         floor: float = 0.2, check_noise_factor: float = 2.0,
                         progress: Callable[[str], None] | None = None) -> dict:
    """Suggested thresholds for ``arm`` and the free-motion figures behind them."""
    spec = load_arm(arm)
    scenarios = [load_scenario(p) for p in builtin_scenarios(spec.name)]
    noisy = replace(params, angle_noise_rad=noise[0], torque_noise_nm=noise[1])
    peak = np.zeros(spec.n_joints)
    sim_s = 0.0
    for k, sc in enumerate(scenarios):
        if progress:
            progress(f'{spec.name}: free motion {sc.name} ({k + 1}/{len(scenarios)})')
        run = free_motion(sc, replace(noisy, noise_seed=k), seconds_per_pattern)
        peak = np.maximum(peak, run.max_abs_tau_c)
        sim_s += run.sim_s
    suggested = np.array([max(floor, math.ceil(10 * margin * v - 1e-9) / 10) for v in peak])
    checks = []
    for factor in (1.0, check_noise_factor):
        check = replace(noisy, angle_noise_rad=noise[0] * factor,
                        torque_noise_nm=noise[1] * factor)
        false, check_s, worst = 0, 0.0, np.zeros(spec.n_joints)
        for k, sc in enumerate(scenarios):
            if progress:
                progress(f'{spec.name}: check at {factor:g}x noise {sc.name} '
                         f'({k + 1}/{len(scenarios)})')
            # other noise draws than those the thresholds were taken from
            run = free_motion(sc, replace(check, noise_seed=100 + k), seconds_per_pattern,
                              suggested)
            false += run.false_contacts
            check_s += run.sim_s
            worst = np.maximum(worst, run.max_abs_tau_c)
        checks.append({'noise_factor': factor, 'sim_s': check_s,
                       'max_ratio': float(np.max(worst / suggested)),
                       'false_contacts': false})
    return {'arm': spec.name, 'noise': {'angle_rad': noise[0], 'torque_nm': noise[1]},
            'free_motion_s': sim_s, 'max_abs_tau_c': peak.round(4).tolist(),
            'thresholds': suggested.tolist(), 'margin': margin, 'checks': checks}


def free_motion_of_bag(bag: str | Path, estimator: str = 'inverse_dynamics',
                       effort_gain: Sequence[float] = (1.0,),
                       attempts: Sequence[int] | None = None,
                       torque_source: str = 'joint_sensor', arm: str = '') -> dict[str, Any]:
    """A recorded run instead of a simulated one (a real cell's): the largest |tau_c| per
    joint [N m] over the bag's joint_states while follow_state was FOLLOWING (``attempts``:
    only those attempts), with the contact detector's estimate; also the sample count."""
    from contact_path_teach.bag import read_bag
    from contact_path_teach.nodes.common import (
        JointStateReader,
        MessageError,
        arm_from_description,
        stamp_to_ns,
    )
    messages = read_bag(bag)
    description = next((m.data for t, _, _, m in messages if t == '/robot_description'), None)
    if description is None:
        raise ContactPathTeachError(f'{bag}: no robot_description recorded')
    model = arm_from_description(description, arm)
    reader = JointStateReader(model.joint_names)
    gain = np.asarray(effort_gain, float)
    # the following windows, by stamp: from a FOLLOWING state to the next state that is not
    states = sorted(((stamp_to_ns(m.header.stamp), m.state_name, m.attempt)
                     for t, _, _, m in messages if t == '/follow_state'), key=lambda s: s[0])
    windows = []
    for stamp, name, attempt in states:
        if name == 'FOLLOWING' and (not windows or windows[-1][2] is not None):
            if attempts is None or attempt in attempts:
                windows.append([stamp, attempt, None])
        elif name != 'FOLLOWING' and windows and windows[-1][2] is None:
            windows[-1][2] = stamp
    joint_states = sorted(((stamp_to_ns(m.header.stamp), m) for t, _, _, m in messages
                           if t == '/joint_states'), key=lambda s: s[0])
    peak = np.zeros(len(model.joint_names))
    samples = 0
    for start_ns, _, end_ns in windows:
        residual = ContactTorque(model, estimator, torque_source)
        last = start_ns
        for stamp, msg in joint_states:
            if stamp <= last or (end_ns is not None and stamp > end_ns):
                continue
            last = stamp
            try:
                q, qd, tau = reader.read(msg)
            except MessageError:
                continue
            qd = np.zeros_like(q) if qd is None else qd
            tau_c = residual.update(stamp * 1e-9, q, qd, tau * gain)
            peak = np.maximum(peak, np.abs(tau_c))
            samples += 1
    if samples == 0:
        raise ContactPathTeachError(f'{bag}: no joint_states while following')
    return {'joint_names': list(model.joint_names), 'max_abs_tau_c': peak.tolist(),
            'samples': samples, 'estimator': estimator}
