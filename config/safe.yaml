# The safe profile: config/teaching.yaml with every opt-in extension on: every point
# of the arm that can touch held under its own permissible speed (ISO/TS 15066 Annex A,
# core/speed_limit.py; the retract and the return included) instead of the hand speed cap,
# and gentle-touch detection (5 samples over a threshold within 100, or the low-passed
# contact torque over 0.7 of a threshold for 5 in a row). About 2.2x the default's sim time
# (docs/safety.md). Use it: `contact-path-teach run SCENARIO --profile safe` (or
# --params config/safe.yaml). Written from contact_path_teach/profiles.py
# (test/test_profiles.py checks that the two agree).
costs:
  alpha:
  - 1.0
  - 15.0
  - 10.0
  - 5.0
  - 1.0
  a_x: 100.0
  gamma_x: 0.15
  sigma_x: 0.05
  a_theta: 100.0
  gamma_theta: 0.5235987756
  sigma_theta: 0.1745329252
  a_m: 100.0
  n_q: 101
  max_corrections: 10
  feasibility_retries: 2
  alpha_limits: 5.0
  a_limits: 50.0
  limit_margin: 0.1
  inner_radius: 0.15
  repeat_gain: 1.0
  alpha_body: 30.0
  a_body: 100.0
  body_radius: 0.03
  body_lookahead: 0.03
  body_neighbour: 0.35
  push_direction: true
  free_space: true
  plane_radius: 0.3
  plane_angle: 0.5235987756
  below_weight: 0.5
  below_margin: 0.02
  alpha_tabu: 20.0
  tabu_width: 0.02
sim:
  hand_speed: 0.05
  return_speed: 0.1
  ramp_s: 0.5
  torque_source: joint_sensor
  estimator: inverse_dynamics
  angle_noise_rad: 0.0
  torque_noise_nm: 0.0
  noise_seed: 0
  debounce: 5
  debounce_window: 100
  fast_factor: 0.0
  filter_samples: 3.0
  filter_factor: 0.7
  settle_s: 0.3
  goal_tolerance: 0.01
  log_every: 10
  force_limit_n: 65.0
  backoff_m: 0.005
  speed_limit: points
  contact_stiffness: 0.0
  contact_damping_rate: 160.0
  touch_point_stations: 4
  contact_normal_cone_deg: 0.0
