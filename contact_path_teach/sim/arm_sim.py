"""MuJoCo simulation of the arm: PD following, joint sensors, contact stop, ground truth.

Torque sensing: by default ``tau_s`` is the joint torque sensor (a site ``torque`` sensor on
each child body, projected on the joint axis): the torque carried through the joint, as an arm
with joint torque sensors reads it. ``torque_source='motor'`` uses the motor torque
(``jointactuatorfrc``, what a current-based estimate gives) instead.

MuJoCo's contact list is recorded as ground truth (which link, where, how hard) for reports and
tests; the planner never sees it.

Sensor noise (``angle_noise_rad``, ``torque_noise_nm``): white Gaussian noise on every 1 ms
sample of the joint angles (the controller sees it too) and the joint torques. Realistic figures
(bench/noise_and_force.py): 5e-5 rad, the quantisation noise (step / sqrt(12)) of a
0.01 deg link-side joint position sensor (DLR LWR III, https://www.dlr.de/rm-neu/en/, "Each
of the Lightweight Robot's joint contains three different sensors": "measures the absolute
joint angle at 0,01 deg"); 0.03 N m, the RMS error (0.0266 N m; 3-sigma resolution 0.0224 N m
at 1 kHz unfiltered) of a cobot joint torque sensor, Kim, Ham and Kim, "Compact Optical
Single-axis Joint Torque Sensor ...", arXiv:2603.16040 (2026).

Contact force limit (``force_limit_n``, default 65 N: the lowest maximum permissible
quasi-static contact force of ISO/TS 15066:2016 Table A.2, the face; UR arms for comparison
allow 100 N TCP force in recovery mode). What the arm can be held to: the force of a contact
peaks within the first millisecond of the touch, before any torque-based detector can confirm
it (the 5-sample debounce), and that impact force grows linearly with the approach speed
(measured: 5.3, 10.7, 21.7 N at 0.025, 0.05, 0.1 m/s on pattern01; at most 1162 N per m/s on
the built-in patterns, pattern04's upper arm). With ``speed_limit: hand`` (the default)
``follow`` caps the hand speed at ``force_limit_n / impact_force_per_speed``; with
``speed_limit: points`` (opt-in: config/safe.yaml) every point of the arm that can touch stays
under its own permissible speed (core/speed_limit.py: ISO/TS 15066 Annex A, effective mass
from the mass matrix, calibrated contact model), the retract and the return to the start
included; both retime the path, same geometry. After a stop the reference backs off
``backoff_m`` along the path it came (the retract reflex of arms with joint torque sensing) so
the arm stops pressing while it holds. Every touch is logged from MuJoCo's contact list
(``touches``, sim/touches.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np

from contact_path_teach.arms import PER_JOINT_SIM, ArmSpec, load_arm
from contact_path_teach.core.contact import (
    PART_ARM,
    PART_HAND,
    PART_OBJECT,
    Contact,
    ContactDetector,
    ContactTorque,
    classify_contact,
)
from contact_path_teach.core.follower import SPEED_LIMITS, capped
from contact_path_teach.core.robot import ArmModel
from contact_path_teach.core.speed_limit import ContactModel, PointSpeedLimit
from contact_path_teach.core.trajectory import (
    JointTrajectory,
    limit_speed,
    path_trajectory,
    retime,
)
from contact_path_teach.description import HELD_OBJECT, robot_description_urdf
from contact_path_teach.scenarios import Scenario
from contact_path_teach.sim.scene import OBSTACLE_PREFIX, write_scene
from contact_path_teach.sim.touch_points import touch_points
from contact_path_teach.sim.touches import TouchLog

__all__ = ['ArmSimulator', 'FollowResult', 'GroundTruthContact', 'SimParams', 'StepHook',
           'free_space_speed_limit']

StepHook = Callable[[int, float, np.ndarray, np.ndarray, np.ndarray], bool]


@dataclass
class SimParams:
    """Follower and sensor parameters. SI units: m, m/s, s, rad, N m.

    The per-arm values (gains, thresholds, the measured impact figure) are None here and come
    from the arm file's ``sim:`` section (config/arms/<arm>.yaml) through ``for_arm``; a
    parameter file that sets them wins.
    """

    hand_speed: float = 0.05              # following speed of the hand [m/s]
    return_speed: float = 0.10            # speed back to the start along the executed path [m/s]
    ramp_s: float = 0.5                   # speed ramp at both ends [s]
    kp: tuple[float, ...] | None = None   # joint PD, one per joint [N m/rad]
    kd: tuple[float, ...] | None = None   # [N m s/rad]
    torque_source: str = 'joint_sensor'   # 'joint_sensor' | 'motor'
    estimator: str = 'inverse_dynamics'   # tau_c: 'inverse_dynamics' | 'gravity' (paper Eq. 1)
    angle_noise_rad: float = 0.0          # std of Gaussian noise on joint angles [rad]
    torque_noise_nm: float = 0.0          # std of Gaussian noise on joint torques [N m]
    noise_seed: int = 0
    thresholds: tuple[float, ...] | None = None   # |tau_c| to detect, one per joint [N m]
    debounce: int = 5                     # consecutive samples over threshold
    debounce_window: int = 5              # ... or that many within this many (opt-in: 100)
    fast_factor: float = 0.0              # one sample over this x threshold confirms (0: off)
    filter_samples: float = 3.0           # low-pass of tau_c over this many samples (0: off)
    filter_factor: float = 0.0            # ... over this x threshold for debounce samples
                                          # (0: off; opt-in: 0.7)
    settle_s: float = 0.3                 # hold after a stop [s]
    goal_tolerance: float = 0.01          # hand within this of the goal is 'reached' [m]
    log_every: int = 10                   # executed path logged every n steps (100 Hz at 1 ms)
    force_limit_n: float = 65.0           # contact force the arm is held under [N] (module doc)
    impact_force_per_speed: float | None = None   # worst impact force per approach speed [N s/m]
    backoff_m: float = 0.005              # retract along the path after a stop [m] (0: hold)
    # how the force limit is kept: 'hand' the hand speed capped at force_limit_n /
    # impact_force_per_speed; 'points' (opt-in, the safe profile) every point that can touch
    # under its own permissible speed (core/speed_limit.py); 'off' no limit
    speed_limit: str = 'hand'
    contact_stiffness: float = 0.0        # k of the contact model [N/m] (ISO/TS 15066 A.3)
    contact_damping_rate: float = 160.0   # kappa: contact damping per effective mass [1/s]
    touch_point_stations: int = 4         # spheres along each capsule, from 1/n of it to its end
    contact_normal_cone_deg: float = 0.0  # the limit holds for normals this far off the motion

    def detector(self) -> ContactDetector:
        """The contact detector these parameters describe."""
        return ContactDetector(self.thresholds, self.debounce, self.debounce_window,
                               self.fast_factor, self.filter_samples, self.filter_factor)

    def monitor_options(self) -> dict:
        """The opt-in detector extensions as ContactMonitor keyword arguments."""
        return {'window': self.debounce_window, 'fast_factor': self.fast_factor,
                'filter_samples': self.filter_samples, 'filter_factor': self.filter_factor}

    def for_arm(self, arm: ArmSpec, n_joints: int | None = None) -> 'SimParams':
        """These parameters with the arm's values where they are None; checks the per-joint
        ones have one value per joint. Raises ValueError naming the parameter."""
        n = n_joints or arm.n_joints
        known = {f.name for f in fields(self)}
        unknown = sorted(set(arm.sim) - known)
        if unknown:
            raise ValueError(f'{arm.source}: unknown simulator parameter(s) {unknown}')
        filled = {}
        for name, value in arm.sim.items():
            if getattr(self, name) is None:
                filled[name] = tuple(float(v) for v in value) if name in PER_JOINT_SIM \
                    else value
        out = replace(self, **filled)
        for name in PER_JOINT_SIM:
            value = getattr(out, name)
            if value is None:
                raise ValueError(f'{name}: not set, and arm {arm.name} ({arm.source}) gives '
                                 'none')
            if len(value) != n:
                raise ValueError(f'{name}: {len(value)} values for the {n} joints of arm '
                                 f'{arm.name}')
        if out.impact_force_per_speed is None:
            raise ValueError(f'impact_force_per_speed: not set, and arm {arm.name} '
                             f'({arm.source}) gives none')
        out.validate()
        return out

    def speed_cap(self) -> float:
        """Largest hand speed whose impact force stays under ``force_limit_n`` [m/s]."""
        return self.force_limit_n / self.impact_force_per_speed

    def validate(self) -> None:
        """Raises ValueError naming the first parameter out of its range."""
        for name in ('force_limit_n', 'impact_force_per_speed', 'hand_speed', 'return_speed'):
            value = getattr(self, name)
            if value is None and name == 'impact_force_per_speed':
                continue                  # the arm's (for_arm)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise ValueError(f'{name} must be a positive finite number, got {value!r}')
        for name in ('angle_noise_rad', 'torque_noise_nm', 'backoff_m', 'contact_stiffness',
                     'contact_damping_rate'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value >= 0):
                raise ValueError(f'{name} must be a finite number >= 0, got {value!r}')
        if not (isinstance(self.debounce_window, int) and self.debounce_window >= self.debounce):
            raise ValueError(f'debounce_window must be an integer >= debounce '
                             f'({self.debounce}), got {self.debounce_window!r}')
        if not (isinstance(self.fast_factor, (int, float)) and np.isfinite(self.fast_factor)
                and (self.fast_factor == 0 or self.fast_factor > 1)):
            raise ValueError(f'fast_factor must be 0 (off) or > 1, got {self.fast_factor!r}')
        if not (isinstance(self.filter_samples, (int, float)) and self.filter_samples >= 0 and
                isinstance(self.filter_factor, (int, float)) and 0 <= self.filter_factor <= 1):
            raise ValueError(f'filter_samples must be >= 0 and filter_factor in [0, 1], got '
                             f'{self.filter_samples!r}, {self.filter_factor!r}')
        if not (isinstance(self.touch_point_stations, int) and self.touch_point_stations >= 1):
            raise ValueError(f'touch_point_stations must be an integer >= 1, '
                             f'got {self.touch_point_stations!r}')
        if not (isinstance(self.contact_normal_cone_deg, (int, float))
                and 0 <= self.contact_normal_cone_deg < 90):
            raise ValueError(f'contact_normal_cone_deg must be in [0, 90), '
                             f'got {self.contact_normal_cone_deg!r}')
        if self.speed_limit not in SPEED_LIMITS:
            raise ValueError(f'speed_limit must be one of {SPEED_LIMITS}, '
                             f'got {self.speed_limit!r}')
        if self.speed_limit == 'points' and self.contact_stiffness == 0 and \
                self.contact_damping_rate == 0:
            raise ValueError('speed_limit points needs contact_stiffness or '
                             'contact_damping_rate > 0')


@dataclass
class GroundTruthContact:
    """One MuJoCo contact between an arm geom and the scene."""

    link: str                             # MJCF body of the arm geom
    link_index: int                       # k (held object: the last joint's)
    part: str
    obstacle: str
    position: list[float]
    normal_force_n: float
    sim_time_s: float
    normal: list[float] | None = None    # contact normal, out of the arm into the obstacle
    body_id: int = -1                     # MuJoCo body of the arm geom
    geom_id: int = -1                     # MuJoCo arm geom


@dataclass
class FollowResult:
    reached: bool
    contact: Contact | None
    stop_index: int
    sim_time_s: float
    max_tracking_error: float             # largest hand error from the reference [m]
    peak_contact_force_n: float           # largest total normal force during the attempt [N]
    first_touch_s: float | None           # sim time of the first real contact
    q_log: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    t_log: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    ground_truth: list[GroundTruthContact] = field(default_factory=list)
    # the reference actually followed (the given one, or it retimed to the force limit's
    # speed cap) and, after a retract, the index of it the arm holds at
    trajectory: JointTrajectory | None = field(repr=False, default=None)
    backed_off_to: int | None = None


class ArmSimulator:
    """The scenario's scene in MuJoCo with a PD joint follower and joint sensors."""

    def __init__(self, scenario: Scenario, params: SimParams | None = None,
                 model_path: str | Path | None = None, scene_path: str | Path | None = None,
                 edit_scene: Callable[[str], str] | None = None):
        """``edit_scene``: changes the scene's MJCF text for MuJoCo alone, after the arm's
        model is taken from it (what-if benches: bench/compliant_obstacles.py mounts the
        obstacles on springs); the arm's joints and sensors must stay as they are."""
        self.scenario = scenario
        self.spec = load_arm(scenario.arm)
        self.params = (params or SimParams()).for_arm(self.spec)
        if self.params.torque_source not in ('joint_sensor', 'motor'):
            raise ValueError(f"torque_source must be 'joint_sensor' or 'motor', "
                             f'got {self.params.torque_source!r}')
        self.scene_path = write_scene(scenario, scene_path, model_path)
        mujoco_scene = self.scene_path
        if edit_scene is not None:      # beside the scene: the same relative asset paths
            mujoco_scene = self.scene_path.with_name(f'{self.scene_path.stem}_edited.xml')
            mujoco_scene.write_text(edit_scene(self.scene_path.read_text()))
        self.model = mujoco.MjModel.from_xml_path(str(mujoco_scene))
        self.data = mujoco.MjData(self.model)
        if self.spec.is_urdf and model_path is None:
            # the URDF the scene was imported from: same kinematics and masses
            self.robot_description = robot_description_urdf(self.spec, scenario.holds_object)
            self.arm = ArmModel.from_urdf(self.robot_description, self.spec,
                                          f'{self.spec.urdf} ({scenario.name})')
        else:
            self.arm = ArmModel(self.scene_path, spec=self.spec)   # same file as MuJoCo
            # for ROS consumers the arm's URDF (the same arm), else the scene itself
            self.robot_description = (
                robot_description_urdf(self.spec, scenario.holds_object)
                if self.spec.urdf is not None and model_path is None
                else self.scene_path.read_text())
        self.n = self.arm.nq
        self.dt = float(self.model.opt.timestep)
        self.time = 0.0
        self.rng = np.random.default_rng(self.params.noise_seed)
        self.kp = np.asarray(self.params.kp, float)
        self.kd = np.asarray(self.params.kd, float)
        m = self.model
        self.qadr = np.array([m.jnt_qposadr[m.joint(n).id] for n in self.arm.joint_names])
        self.vadr = np.array([m.jnt_dofadr[m.joint(n).id] for n in self.arm.joint_names])
        if self.params.torque_source == 'joint_sensor':
            # z of each 3-axis site torque sensor is the torque about the joint axis
            self.tau_adr = np.array([m.sensor_adr[m.sensor(f'joint_torque{j}').id] + 2
                                     for j in range(1, self.n + 1)])
            self.tau_sign = 1.0    # checked: at rest it reads +tau_g (test_sim.py)
        else:
            self.tau_adr = np.array([m.sensor_adr[m.sensor(f'motor_torque{j}').id]
                                     for j in range(1, self.n + 1)])
            self.tau_sign = 1.0
        self.ctrl_low = m.actuator_ctrlrange[:, 0].copy()
        self.ctrl_high = m.actuator_ctrlrange[:, 1].copy()
        self.hand_site = m.site(self.arm.hand_site).id
        self._geom_info = self._classify_geoms()
        self._last_truth: list[GroundTruthContact] = []
        self.touches = TouchLog()         # every touch of the session (ground truth)
        self.phase = 'reset'              # what the arm is doing, for the touch log
        self.speed_limiter: PointSpeedLimit | None = None
        if self.params.speed_limit == 'points':
            p = self.params
            self.speed_limiter = PointSpeedLimit(
                self.arm, touch_points(m, self.arm, p.touch_point_stations),
                ContactModel(p.force_limit_n, p.contact_stiffness, p.contact_damping_rate),
                p.contact_normal_cone_deg)
        self.after_step: Callable[[], None] | None = None   # e.g. a viewer's sync

    # --- geometry bookkeeping ------------------------------------------------------------
    def _classify_geoms(self) -> list[tuple[str, int, str] | None]:
        """Per geom: (link body, link index, part) for arm geoms, None for the scene.

        The link index k is that of the joint moving the body (fixed bodies: their nearest
        jointed ancestor); the part is the arm file's: held object, a hand link, else arm.
        """
        m = self.model
        out: list[tuple[str, int, str] | None] = []
        joint_of_body = {int(m.jnt_bodyid[m.joint(name).id]): k + 1
                         for k, name in enumerate(self.arm.joint_names)}
        hand_links = set(self.spec.hand_links)
        for g in range(m.ngeom):
            body = int(m.geom_bodyid[g])
            name = m.body(body).name
            k, b = None, body
            while b > 0 and k is None:
                k = joint_of_body.get(b)
                b = int(m.body_parentid[b])
            if k is None or m.geom(g).name.startswith(OBSTACLE_PREFIX):
                out.append(None)
            elif name == HELD_OBJECT:
                out.append((HELD_OBJECT, self.n, PART_OBJECT))
            else:
                out.append((name, k, PART_HAND if name in hand_links else PART_ARM))
        return out

    def ground_truth(self) -> list[GroundTruthContact]:
        """MuJoCo's current arm-scene contacts."""
        m, d = self.model, self.data
        out = []
        force = np.zeros(6)
        for i in range(d.ncon):
            con = d.contact[i]
            a, b = self._geom_info[con.geom1], self._geom_info[con.geom2]
            if (a is None) == (b is None):
                continue
            arm_side, other = (a, con.geom2) if a is not None else (b, con.geom1)
            mujoco.mj_contactForce(m, d, i, force)
            obstacle = m.geom(other).name
            # MuJoCo's normal points from geom1 to geom2
            normal = con.frame[:3] if a is not None else -con.frame[:3]
            arm_geom = con.geom1 if a is not None else con.geom2
            out.append(GroundTruthContact(arm_side[0], arm_side[1], arm_side[2],
                                          obstacle.removeprefix(OBSTACLE_PREFIX),
                                          con.pos.tolist(), float(force[0]), self.time,
                                          normal.tolist(), int(m.geom_bodyid[arm_geom]),
                                          int(arm_geom)))
        return out

    # --- state ---------------------------------------------------------------------------
    def reset(self, q: np.ndarray, settle_s: float = 0.2,
              on_step: StepHook | None = None) -> None:
        """Puts the arm at rest at ``q`` and lets it settle under PD + gravity control."""
        d = self.data
        mujoco.mj_resetData(self.model, d)
        d.qpos[self.qadr] = q
        d.qvel[:] = 0
        mujoco.mj_forward(self.model, d)
        self.time = 0.0
        self.touches.clear()
        self.phase = 'reset'
        self.hold(q, settle_s, on_step)

    def joint_positions(self) -> np.ndarray:
        return self.data.qpos[self.qadr].copy()

    def hand_position(self) -> np.ndarray:
        return self.data.site_xpos[self.hand_site].copy()

    def hold(self, q: np.ndarray, seconds: float, on_step: StepHook | None = None) -> float:
        """Holds ``q``; returns the peak total contact normal force meanwhile [N]."""
        steps = int(round(seconds / self.dt))
        traj = JointTrajectory(self.dt, np.tile(q, (steps, 1)), np.zeros((steps, self.n)),
                               np.zeros((steps, 3)), np.zeros(steps))
        return self.track(traj, None, on_step).peak_contact_force_n

    # --- following -----------------------------------------------------------------------
    def track(self, traj: JointTrajectory, detector: ContactDetector | None,
              on_step: StepHook | None = None) -> FollowResult:
        """Tracks ``traj`` with joint PD + gravity feed-forward; stops at a detected contact.

        Detection sees only joint angles and torques (with the configured noise).
        ``on_step(i, t, q, qd, tau_s)`` sees every sample (angles, velocities, measured
        torque); returning True stops the arm there (a contact decided outside, e.g. by the
        contact_detector node).
        """
        m, d, p, arm = self.model, self.data, self.params, self.arm
        qadr, vadr, tau_adr, sign = self.qadr, self.vadr, self.tau_adr, self.tau_sign
        kp, kd, lo, hi = self.kp, self.kd, self.ctrl_low, self.ctrl_high
        q_ref, qd_ref, x_ref = traj.q, traj.qd, traj.x
        n = len(q_ref)
        noisy = p.angle_noise_rad > 0 or p.torque_noise_nm > 0
        log_every = max(1, p.log_every)
        q_log = np.empty((n // log_every + 2, self.n))
        t_log = np.empty(n // log_every + 2)
        n_log = 0
        max_err = 0.0
        peak = 0.0
        first_touch = None
        contact: Contact | None = None
        stop = n
        track_hand = detector is not None
        if detector is not None:
            detector.reset()
        residual = ContactTorque(arm, p.estimator, p.torque_source)
        if not (np.isfinite(q_ref[:n]).all() and np.isfinite(qd_ref[:n]).all()):
            # MuJoCo would only warn (MUJOCO_LOG.TXT) and integrate garbage
            raise ValueError('reference trajectory has non-finite joint angles or speeds')
        for i in range(n):
            q = d.qpos[qadr]
            qd = d.qvel[vadr]
            if noisy:
                q = q + self.rng.normal(0.0, p.angle_noise_rad, self.n)
            g = arm.gravity(q)
            tau = kp * (q_ref[i] - q) + kd * (qd_ref[i] - qd) + g
            d.ctrl[:] = np.minimum(np.maximum(tau, lo), hi)
            qvel_before = d.qvel.copy()          # the touching point's speed, for the log
            mujoco.mj_step(m, d)
            self.time += self.dt
            if self.after_step is not None:
                self.after_step()
            if i % log_every == 0:
                q_log[n_log] = q
                t_log[n_log] = self.time
                n_log += 1
            if d.ncon:
                gt = self.ground_truth()
                if gt:
                    self._last_truth = gt
                    self.touches.record(self.time, self.phase, gt, m, d, qvel_before)
                    total = sum(c.normal_force_n for c in gt)
                    peak = max(peak, total)
                    if first_touch is None:
                        first_touch = self.time
            if track_hand:
                err = float(np.linalg.norm(d.site_xpos[self.hand_site] - x_ref[i]))
                max_err = max(max_err, err)
            if noisy:   # drawn on every sample, watched or not: one noise stream per session
                torque_noise = self.rng.normal(0.0, p.torque_noise_nm, self.n)
            if detector is None and on_step is None:
                continue
            tau_s = sign * d.sensordata[tau_adr]   # sensors of the state q was read at
            if noisy:
                tau_s = tau_s + torque_noise
            if on_step is not None and on_step(i, self.time, q, qd, tau_s):
                stop = i + 1
                break
            if detector is None:
                continue
            tau_c = residual.update(self.time, q, qd, tau_s)  # Eq. 1 (or with inertia)
            if detector.update(tau_c):
                self.touches.detected(self.time)
                contact = self._make_contact(q, tau_c, tau_s)
                stop = i + 1
                break
        q_log[n_log] = d.qpos[qadr]
        t_log[n_log] = self.time
        n_log += 1
        reached = contact is None and \
            float(np.linalg.norm(self.hand_position() - x_ref[-1])) <= p.goal_tolerance
        return FollowResult(reached, contact, stop, self.time, max_err, peak, first_touch,
                            q_log[:n_log].copy(), t_log[:n_log].copy())

    def _make_contact(self, q: np.ndarray, tau_c: np.ndarray, tau_s: np.ndarray) -> Contact:
        est = classify_contact(self.arm, q, tau_c, self.scenario.holds_object)
        name = HELD_OBJECT if est.part == PART_OBJECT \
            else self.arm.link_names[est.link_index - 1]
        contact = Contact(q.copy(), tau_c.copy(), tau_s.copy(), est.part, est.link_index, name,
                          est.position, est.force, self.time)
        # the touch may have ended (a bounce) before the debounce confirmed it: take the
        # latest arm-scene contact of the last 100 ms
        truth = self.ground_truth() or [c for c in self._last_truth
                                        if self.time - c.sim_time_s <= 0.1]
        if truth:
            main = max(truth, key=lambda c: c.normal_force_n)
            contact.true_part = main.part
            contact.true_link = main.link
            contact.true_link_index = main.link_index
            contact.true_position = main.position
            contact.true_force_n = float(sum(c.normal_force_n for c in truth))
            contact.true_obstacle = main.obstacle
        return contact

    def capped(self, traj: JointTrajectory) -> JointTrajectory:
        """``traj`` itself, or retimed so that it keeps the force limit (``speed_limit``):
        every touch point under its permissible speed ('points'), or the hand under the
        hand speed cap ('hand')."""
        mode = self.params.speed_limit
        if mode == 'points':
            return self.point_limited(traj)
        if mode == 'off':
            return traj
        return capped(traj, self.params.speed_cap(), self.params.ramp_s)

    def point_limited(self, traj: JointTrajectory) -> JointTrajectory:
        """``traj`` retimed where a touch point would be faster than its permissible speed
        (itself with ``speed_limit`` other than 'points')."""
        if self.speed_limiter is None:
            return traj
        return limit_speed(traj, self.speed_limiter.path_speed_limits, self.params.ramp_s)

    def follow(self, traj: JointTrajectory, detector: ContactDetector | None,
               on_step: StepHook | None = None,
               on_hold_step: StepHook | None = None, timed: bool = False) -> FollowResult:
        """Follows a path (timed to keep the force limit, ``capped``); on a stop before the end
        backs off ``backoff_m`` along it and holds still for ``settle_s``.

        ``on_step`` watches the following (and may stop it), ``on_hold_step`` the retract and
        the hold. ``timed``: ``traj`` is ``capped``'s already (its samples are the ones the
        caller counts).
        """
        if not timed:
            traj = self.capped(traj)
        self.phase = 'follow'
        result = self.track(traj, detector, on_step)
        result.trajectory = traj
        if result.stop_index < len(traj.q):
            q_hold = self.joint_positions()
            if self.params.backoff_m > 0:
                self.phase = 'retract'
                result.backed_off_to = self._back_off(traj, result, on_hold_step)
                q_hold = traj.q[result.backed_off_to]
            self.phase = 'hold'
            held = self.hold(q_hold, self.params.settle_s, on_hold_step)
            result.peak_contact_force_n = max(result.peak_contact_force_n, held)
            result.sim_time_s = self.time
        return result

    def follow_path(self, points: np.ndarray, q0: np.ndarray) -> FollowResult:
        """One attempt of the loop: from rest at ``q0``, follows the spline through the
        control points ``points`` at the configured speed, watched by a fresh detector.
        Raises UnreachableError if the path leaves the tool-down workspace."""
        traj = path_trajectory(self.arm, points, self.params.hand_speed, self.dt, q0)
        self.reset(q0)
        return self.follow(traj, self.params.detector())

    def _back_off(self, traj: JointTrajectory, result: FollowResult,
                  on_step: StepHook | None) -> int:
        """Retraces the reference ``backoff_m`` back along the path; returns where it ends."""
        stop = max(1, result.stop_index)
        to = int(np.searchsorted(traj.s, traj.s[stop - 1] - self.params.backoff_m))
        to = min(max(to, 0), stop - 1)
        # straight from where the arm is (pressed, behind its reference) to the path point
        # backoff_m behind the stop: never towards the obstacle
        q_back = np.vstack([self.joint_positions(), traj.q[to]])
        x_back = np.vstack([self.hand_position(), traj.x[to]])
        # as retime measures it; under 0.1 mm (stopped at the very start) there is no retract
        if max(float(np.linalg.norm(x_back[1] - x_back[0])),
               0.05 * float(np.max(np.abs(q_back[1] - q_back[0])))) < 1e-4:
            return to
        back = retime(q_back, x_back, self.params.hand_speed, self.dt, self.params.ramp_s)
        out = self.track(self.point_limited(back), None, on_step)
        result.peak_contact_force_n = max(result.peak_contact_force_n, out.peak_contact_force_n)
        return to

    def return_to_start(self, traj: JointTrajectory, result: FollowResult,
                        on_step: StepHook | None = None) -> FollowResult:
        """Back to the start along the executed reference, reversed (known to be free).

        ``traj`` is what was given to ``follow``; the reference actually followed (retimed to
        the speed cap, backed off) is taken from ``result`` where it says.
        """
        if result.trajectory is not None:
            traj = result.trajectory
        k = max(1, result.stop_index if result.backed_off_to is None
                else result.backed_off_to + 1)
        q_back = np.vstack([self.joint_positions()[None], traj.q[:k][::-1]])
        x_back = np.vstack([self.hand_position()[None], traj.x[:k][::-1]])
        back = retime(q_back, x_back, self.params.return_speed, self.dt, self.params.ramp_s)
        self.phase = 'return'
        out = self.track(self.point_limited(back), None, on_step)
        self.hold(traj.q[0], 0.1, on_step)
        return out


def free_space_speed_limit(arm: str, holds_object: bool,
                           params: SimParams | None = None) -> PointSpeedLimit | None:
    """The point speed limit (core/speed_limit.py) of ``arm`` from its MuJoCo model alone (no
    obstacles): for a follower that knows the arm only from robot_description (nodes/
    follower.py). None unless ``params.speed_limit`` is 'points'."""
    from contact_path_teach.scenarios import Scenario
    params = params or SimParams()
    if params.speed_limit != 'points':
        return None
    scenario = Scenario('free_space', np.zeros((2, 3)), [], holds_object, arm=arm)
    sim = ArmSimulator(scenario, params)
    try:
        sim.scene_path.unlink()
    except OSError:
        pass
    return sim.speed_limiter
