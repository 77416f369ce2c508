# Parameters of a teaching session (contact-path-teach run / experiment / session).
# costs: paper Table 1 (method.md section 4). Lengths m, angles rad.
costs:
  alpha: [1.0, 15.0, 10.0, 5.0, 1.0]   # weights of G1..G5
  a_x: 100.0                # steepness of the hand-space window [1/m]
  gamma_x: 0.15             # depth of the hand-space window [m]
  sigma_x: 0.05             # width of the hand-space Gaussians [m]
  a_theta: 100.0            # steepness of the joint-space window [1/rad]
  gamma_theta: 0.5235987756 # pi/6, depth of the joint-space window [rad]
  sigma_theta: 0.1745329252 # pi/18, width of the joint-space Gaussians [rad]
  a_m: 100.0                # steepness of the reach penalty G5 [1/m]
  n_q: 101                  # evaluation points on the spline
  max_corrections: 10       # cap on corrections
  # Extensions (not in the paper; contact_path_teach/profiles.py lists them, config/paper.yaml
  # switches them all off). G6 keeps the path's IK inside the joint limits; 0 = paper
  alpha_limits: 5.0         # weight of G6
  a_limits: 50.0            # steepness [1/rad]
  limit_margin: 0.1         # G6 is 0.5 this far inside a limit [rad]
  inner_radius: 0.15        # ... and this close to the base axis [m]
  feasibility_retries: 2    # an optimum out of reach is solved again with G5, G6 x10, x100; 0 = paper
  repeat_gain: 1.0          # a repeated contact counts 1 + repeat_gain x repeats (G1, G7); 0 = paper
  # G7, the body cost: every part of the arm keeps off where contacts put obstacles; 0 = paper
  alpha_body: 30.0          # weight of G7 (the chance of meeting a known obstacle)
  a_body: 100.0             # steepness in the clearance [1/m]
  body_radius: 0.03         # radius of the obstacle balls a contact puts against the part [m]
  body_lookahead: 0.03      # the part's motion over this much hand path gives its leading side [m]
  body_neighbour: 0.35      # share of an arm contact's obstacle on the next link class out
  push_direction: true      # obstacle on the side the torque-estimated force pushed (false: motion)
  free_space: true          # executed passes, start and goal are free: obstacles there go
  plane_radius: 0.3         # a downward push puts a horizontal surface this wide into G7 [m]; 0 = off
  plane_angle: 0.5235987756 # pi/6, "downward": within this of gravity [rad]
  below_weight: 0.5         # soft surface under the lowest known free point; 0 = off
  below_margin: 0.02        # ... this far under it [m]
  # G8: a path that touched is not taken again
  alpha_tabu: 20.0          # weight; 0 = paper
  tabu_width: 0.02          # RMS via point distance it falls off over [m]
# sim: follower, sensors and detector (contact_path_teach/sim/arm_sim.py SimParams).
sim:
  hand_speed: 0.05          # [m/s]
  return_speed: 0.10        # back to the start along the executed path [m/s]
  ramp_s: 0.5               # speed ramps [s]
  # per arm (config/arms/<arm>.yaml sim:): kp, kd [joint PD], thresholds, impact_force_per_speed;
  # set here they apply to every arm (one value per joint of the arm)
  torque_source: joint_sensor   # joint_sensor (torque sensor in each joint) | motor
  estimator: inverse_dynamics   # tau_c = tau_s - RNEA(q, dq, ddq) | gravity (paper Eq. 1)
  angle_noise_rad: 0.0      # std of joint angle noise [rad]; realistic 5e-5 (docs/benchmarks.md)
  torque_noise_nm: 0.0      # std of joint torque noise [N m]; realistic 0.03 (docs/benchmarks.md)
  noise_seed: 0
  debounce: 5               # contact when |tau_c| exceeds its threshold this many 1 ms samples
  debounce_window: 5        # opt-in (safe.yaml: 100): ... or within a window of that many
  fast_factor: 0.0          # opt-in: one sample over this x a threshold confirms (0 = off)
  filter_samples: 3         # opt-in: ... or |tau_c| low-passed over 3 samples
  filter_factor: 0.0        #   over this x a threshold for debounce samples in a row (0 = off; safe.yaml: 0.7)
  settle_s: 0.3             # hold after a stop [s]
  goal_tolerance: 0.01      # [m]
  log_every: 10             # executed path logged every 10 steps = 100 Hz
  force_limit_n: 65.0       # contact force limit [N]: ISO/TS 15066 Table A.2, lowest quasi-static
  backoff_m: 0.005          # retract along the path after a stop [m]
  # how the force limit is kept. hand: the hand speed capped at force_limit_n /
  # impact_force_per_speed; points (opt-in, config/safe.yaml, --profile safe): every point of
  # the arm that can touch under its own permissible speed (ISO/TS 15066 Annex A,
  # core/speed_limit.py); off
  speed_limit: hand
  contact_stiffness: 0.0    # spring k of the contact [N/m]: MuJoCo 0; real cell: measured
  contact_damping_rate: 160.0   # damping per effective mass [1/s]: MuJoCo measured; real 0
  touch_point_stations: 4   # spheres along each link's capsule, from 1/4 of it to its end
