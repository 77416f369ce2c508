# follower: control points -> timed joint trajectories for the arm's joint_trajectory_controller
#   ros2 run contact_path_teach follower --ros-args --params-file config/follower.yaml
# Speeds, ramps, force limit and back-off default to config/teaching.yaml sim: (params_file);
# set them here only to differ. On a real arm (docs/real_arm.md):
#   controller: scaled_joint_trajectory_controller    # ur_robot_driver
#   dt: 0.002                                          # UR e-Series 500 Hz
#   speed_limit: points  # (config/safe.yaml) every touch point under its permissible
#                        # speed from the arm's MuJoCo model; hand (teaching.yaml's): the hand speed cap; off
follower:
  ros__parameters:
    use_sim_time: true
    params_file: ''             # teaching.yaml giving the defaults; '' = the package's
    arm: ''                     # config/arms/<arm>.yaml; '' = robot_description's robot
    controller: joint_trajectory_controller   # commands on <controller>/joint_trajectory
    joint_names: ['']           # the arm's names of the model joints; [''] = the model's
    dt: 0.001                   # period of the planned reference [s]
    point_period_s: 0.01        # time between the points of a sent trajectory [s]
    max_joint_speed: 2.0        # refuse a trajectory faster than this in some joint [rad/s]
    start_tolerance: 0.002      # the arm must be this close to a new path's start [rad]
    stamp_commands: true        # header.stamp = newest joint_states stamp; false: 0 (on receipt)
    dry_run: false              # print what would be sent, send nothing (also: --dry-run)
    frame_id: world
    session_dir: ''             # folder for follower_state.json; '' = none
