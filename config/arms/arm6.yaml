# The reference arm (shared/robot.md): a 6-DOF vertical articulated arm, MJCF for MuJoCo and
# Pinocchio alike. Every value here is read by contact_path_teach/arms.py (ArmSpec).
name: arm6
robot_name: cpt_arm6            # the model name in its description (MJCF model=, URDF robot name=)
description:
  mjcf: models/arm6.xml         # MuJoCo and Pinocchio load this one file
  urdf: models/arm6.urdf        # the same arm as URDF (tools/mjcf_to_urdf.py): robot_description
hand_frame: flange              # the hand point (tool flange): an MJCF site / URDF link
held_object:                    # in models/arm6.xml already; these numbers match it
  size: [0.06, 0.06, 0.12]      # box, full lengths [m], the last along the tool axis
  mass: 0.5                     # [kg]
  center: 0.06                  # box centre beyond the hand point, along the tool axis [m]
ik: closed_form                 # closed_form (this geometry only) | numeric (any serial arm)
home: [0.0, 0.6, 1.3, 0.0, 1.2415926536, 0.0]   # a tool-down posture [rad]
# Arm contact classes, proximal first. A force on link k loads no joint distal to k, so a class
# is decided from which joints carry torque, and its joint-space cost (Eq. 11-17) uses joints
# 1..joints; a touch of it loads joints 1..loads (default: joints). links: the bodies the class
# stands for (ground truth); segment: the joints whose
# origins bound them (1-based, n+1 = the hand point); target: the stretch of the segment that
# scenario generation aims obstacles at (default: all of it).
parts:
  - {name: upper_arm, joints: 2, links: [link2], segment: [2, 3]}
  # links 3 and 4 lie on one line split only by the roll joint 4, which a force through that
  # line does not load: torques cannot tell them apart; the cost uses joints 1-4
  - {name: forearm, joints: 4, loads: 3, links: [link3, link4], segment: [3, 5],
     target: [4, 5]}
hand_links: [link5, link6]      # touches there count as the hand
# classify_contact: torque noise floor per joint, about half the free-motion residual [N m]
residual_floor: [0.15, 0.15, 0.12, 0.03, 0.03, 0.03]
workspace:                      # where taught paths and generated scenarios live [m]
  radius: [0.35, 0.6]
  height: [0.15, 0.4]
  azimuth: [-0.9, 0.9]
sim:                            # this arm's simulator values (config/teaching.yaml sim: the rest)
  kp: [600.0, 600.0, 300.0, 60.0, 60.0, 15.0]   # joint PD [N m/rad]
  kd: [40.0, 40.0, 20.0, 4.0, 4.0, 1.5]         # [N m s/rad]
  thresholds: [1.5, 1.5, 1.0, 0.5, 0.5, 0.3]    # contact when |tau_c| exceeds [N m]
  impact_force_per_speed: 1200.0  # worst impact force per approach speed [N s/m] (measured)
