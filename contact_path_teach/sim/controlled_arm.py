"""The MuJoCo arm behind the interfaces of ros2_control: a joint_trajectory_controller takes
timed joint trajectories, a joint_state_broadcaster reports joint samples.

``ControlledArm`` steps the scene of an ArmSimulator at its 1 ms timestep: the controller's
reference (core.controller.TrajectoryController, as the Jazzy JTC samples it) is tracked by
joint PD with gravity feed-forward (the same law as ArmSimulator.track), and every step gives
one sample (stamp, angles, velocities, measured joint torque) as ``joint_states`` carries it.
The sample stamped ``t`` holds the state read at the start of the step that ends at ``t``,
with the configured sensor noise, as ArmSimulator.track reports it.

A simulator can do what a real arm cannot: it steps only while its controller has a
trajectory ahead (``run`` returns when the last point has been commanded) and waits for the
next command with time standing still, so nothing of the arm's behaviour depends on how long
the planner or the DDS transport took. MuJoCo's contact list is logged at every step with a
contact (``truth``): ground truth for reports, never seen by the nodes that decide; the same
contacts go to the simulator's touch log (``sim.touches``, sim/touches.py: the touch
accounting), in the phase ``phase_of(stamp_ns)`` names (the follower's ``touch_phase``).
"""

from __future__ import annotations

from dataclasses import dataclass
import time
from typing import Callable, Sequence

import mujoco
import numpy as np

from contact_path_teach.core.controller import (
    CommandRejected,
    TrajectoryCommand,
    TrajectoryController,
)
from contact_path_teach.sim.arm_sim import ArmSimulator, GroundTruthContact

__all__ = ['CommandRecord', 'ControlledArm', 'Sample', 'truth_at']

# (stamp [ns], angles [rad], velocities [rad/s], measured joint torque [N m])
Sample = tuple[int, np.ndarray, np.ndarray, np.ndarray]
SampleHook = Callable[[int, np.ndarray, np.ndarray, np.ndarray], None]


@dataclass
class CommandRecord:
    """A trajectory that reached the controller: when (sim and wall time) and its fate."""

    applied_ns: int                  # newest sample when the controller took it: every later
    #                                  step runs under it
    received_wall_ns: int            # monotonic clock, when it arrived
    applied_wall_ns: int
    points: int
    duration_ns: int
    start_ns: int                    # its header.stamp
    accepted: bool
    reason: str = ''


class ControlledArm:
    """An ArmSimulator behind a joint_trajectory_controller; see the module docstring."""

    def __init__(self, sim: ArmSimulator, joint_names: Sequence[str] | None = None,
                 allow_nonzero_velocity_at_trajectory_end: bool = False,
                 empty_trajectory_holds: bool = False, chunk: int = 500) -> None:
        self.sim = sim
        model_names = list(sim.arm.joint_names)
        self.joint_names = tuple(joint_names or model_names)
        if sorted(self.joint_names) != sorted(model_names):
            raise ValueError(f'joint_names {list(self.joint_names)} are not the model joints '
                             f'{model_names}')
        # column j of the controller's reference drives model joint order[j]
        self._order = np.array([self.joint_names.index(n) for n in model_names])
        self.controller = TrajectoryController(self.joint_names,
                                               allow_nonzero_velocity_at_trajectory_end,
                                               empty_trajectory_holds)
        self.dt = sim.dt
        self.dt_ns = int(round(sim.dt * 1e9))
        self.time_ns = 0
        self.chunk = int(chunk)
        self.truth: list[tuple[int, list[GroundTruthContact]]] = []
        self.commands: list[CommandRecord] = []
        self.last_sample: Sample | None = None
        self.steps = 0
        self._grid: tuple[int, np.ndarray, np.ndarray] | None = None   # (t0, q, qd) ahead
        # stamp -> phase of the session for the touch log (None: 'follow' once commanded)
        self.phase_of: Callable[[int], str] | None = None

    # --- state ---------------------------------------------------------------------------
    def reset(self, q: np.ndarray, settle_s: float = 0.2) -> None:
        """Puts the arm at rest at ``q`` (model joint order) and lets it settle; the controller
        then holds the measured position, as a JTC does when it is activated."""
        sim = self.sim
        sim.reset(np.asarray(q, float), settle_s)
        self.time_ns = int(round(sim.time * 1e9))
        d = sim.data
        tau_s = sim.tau_sign * d.sensordata[sim.tau_adr]
        self.last_sample = (self.time_ns, d.qpos[sim.qadr].copy(), d.qvel[sim.vadr].copy(),
                            np.array(tau_s, float))
        self.controller.hold(self.last_sample[1][self._order_inverse()], self.time_ns)
        self._grid = None

    def _order_inverse(self) -> np.ndarray:
        """Model-order vector -> controller-order vector."""
        model_names = list(self.sim.arm.joint_names)
        return np.array([model_names.index(n) for n in self.joint_names])

    @property
    def active(self) -> bool:
        """The controller has a trajectory point still to command (else it only holds)."""
        return self.time_ns <= self.controller.end_ns

    # --- the controller's topic -----------------------------------------------------------
    def command(self, cmd: TrajectoryCommand, received_wall_ns: int | None = None) -> bool:
        """A trajectory arrives: the controller takes it now (or rejects it, recorded with
        its reason). Returns whether it was accepted."""
        now = self.time_ns
        _, q, qd, _ = self.last_sample
        inv = self._order_inverse()
        wall = time.monotonic_ns()
        rec = CommandRecord(now, received_wall_ns or wall, wall, len(cmd.times_ns),
                            cmd.duration_ns, cmd.start_ns, True)
        try:
            self.controller.command(cmd, now, q[inv], qd[inv])
        except CommandRejected as exc:
            rec.accepted, rec.reason = False, str(exc)
        self.commands.append(rec)
        self._grid = None
        return rec.accepted

    # --- stepping -------------------------------------------------------------------------
    def _regrid(self) -> None:
        """The controller's reference for the next ``chunk`` steps, in model joint order."""
        q, qd = self.controller.reference_grid(self.time_ns, self.dt_ns, self.chunk)
        self._grid = (self.time_ns, q[:, self._order], qd[:, self._order])

    def run(self, on_sample: SampleHook | None = None, hold: bool = False,
            max_steps: int | None = None) -> int:
        """Steps while the controller is ``active`` (``hold``: until ``max_steps``); calls
        ``on_sample(stamp_ns, q, qd, tau_s)`` after each step (it may send commands, which the
        next step obeys). Returns the steps taken."""
        sim = self.sim
        m, d, p, arm = sim.model, sim.data, sim.params, sim.arm
        qadr, vadr, tau_adr, sign = sim.qadr, sim.vadr, sim.tau_adr, sim.tau_sign
        kp, kd, lo, hi = sim.kp, sim.kd, sim.ctrl_low, sim.ctrl_high
        noisy = p.angle_noise_rad > 0 or p.torque_noise_nm > 0
        nq = len(qadr)
        done = 0
        while (hold or self.time_ns <= self.controller.end_ns) and \
                (max_steps is None or done < max_steps):
            grid = self._grid
            if grid is None or self.time_ns >= grid[0] + len(grid[1]) * self.dt_ns:
                self._regrid()
                grid = self._grid
            row = (self.time_ns - grid[0]) // self.dt_ns
            q_ref, qd_ref = grid[1][row], grid[2][row]
            q = d.qpos[qadr]
            qd = d.qvel[vadr]
            if noisy:
                q = q + sim.rng.normal(0.0, p.angle_noise_rad, nq)
            tau = kp * (q_ref - q) + kd * (qd_ref - qd) + arm.gravity(q)
            d.ctrl[:] = np.minimum(np.maximum(tau, lo), hi)
            qvel_before = d.qvel.copy()          # the touching point's speed, for the log
            mujoco.mj_step(m, d)
            self.time_ns += self.dt_ns
            sim.time = self.time_ns * 1e-9
            self.steps += 1
            done += 1
            if sim.after_step is not None:
                sim.after_step()
            if d.ncon:
                gt = sim.ground_truth()
                if gt:
                    self.truth.append((self.time_ns, gt))
                    phase = self.phase_of(self.time_ns) if self.phase_of is not None \
                        else ('follow' if self.commands else 'reset')
                    sim.touches.record(sim.time, phase, gt, m, d, qvel_before)
            if noisy:     # drawn on every sample, as ArmSimulator.track: one noise stream
                torque_noise = sim.rng.normal(0.0, p.torque_noise_nm, nq)
            tau_s = sign * d.sensordata[tau_adr]
            if noisy:
                tau_s = tau_s + torque_noise
            sample = (self.time_ns, q.copy(), qd.copy(), tau_s.copy())
            self.last_sample = sample
            if on_sample is not None:
                on_sample(*sample)
        return done


def truth_at(truth: Sequence[tuple[int, list[GroundTruthContact]]], stamp_ns: int,
             window_ns: int = 100_000_000) -> list[GroundTruthContact]:
    """The arm-scene contacts at sample ``stamp_ns``, else the latest of the ``window_ns``
    before it (a bounce may end the touch before the debounce confirms it)."""
    for ns, contacts in reversed(truth):
        if ns <= stamp_ns:
            return contacts if stamp_ns - ns <= window_ns else []
    return []
