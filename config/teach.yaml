# teach: waypoints from the teach pendant, validated into the taught path.
teach:
  ros__parameters:
    use_sim_time: true
    arm: ''                   # config/arms/<arm>.yaml; '' = robot_description's robot
    min_separation: 0.001     # consecutive waypoints closer than this repeat a point [m]
    check_path: true          # also check the spline through the waypoints is reachable
    frame_id: world
