# planner: contact history and corrected control points. Cost parameters: the paper's Table 1
# (same values as config/teaching.yaml costs:). Lengths m, angles rad.
planner:
  ros__parameters:
    use_sim_time: true
    params_file: ''           # teaching.yaml giving defaults of unset cost parameters
    arm: ''                   # config/arms/<arm>.yaml; '' = robot_description's robot
    method: joint             # joint (g1 in joint space for arm contacts) | hand
    # optimizer: default = the core's DEFAULT_OPTIMIZER; or e.g. nelder-mead-paper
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
    # not in Table 1 (extensions: alpha_limits, a_limits, ...): defaults from params_file
    frame_id: world
    session_dir: ''           # folder for planner_state.json; '' = none
