"""A teaching session on a full ROS 2 Jazzy install: the nodes of contact_path_teach with their
config/<node>.yaml, and the values contact_path_teach.launch_table derives from the arguments
(`contact-path-teach session` starts the same nodes with the same parameters).

    ros2 launch contact_path_teach teaching.launch.py \
        scenario:=<share>/config/scenarios/pattern01.yaml bag_path:=session_bag
    # a real arm: its driver runs; no simulator; the follower drives its controller
    ros2 launch contact_path_teach teaching.launch.py use_sim:=false \
        controller:=scaled_joint_trajectory_controller

Then publish the waypoints on teach_pendant/waypoints (docs/nodes.md).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from contact_path_teach.launch_table import LAUNCH_ARGUMENTS, teaching_nodes

PACKAGE = 'contact_path_teach'


def _nodes(context, *args, **kwargs):
    values = {name: LaunchConfiguration(name).perform(context) for name in LAUNCH_ARGUMENTS}
    share = get_package_share_directory(PACKAGE)
    actions = []
    for spec in teaching_nodes(**values):
        config = os.path.join(share, 'config', f'{spec.name}.yaml')
        actions.append(Node(package=PACKAGE, executable=spec.name, name=spec.name,
                            output='screen',
                            parameters=[config, spec.parameters, *spec.files],
                            respawn=spec.name == 'planner'))
    return actions


def generate_launch_description():
    arguments = [DeclareLaunchArgument(name, default_value=default, description=text)
                 for name, (default, text) in LAUNCH_ARGUMENTS.items()]
    return LaunchDescription([*arguments, OpaqueFunction(function=_nodes)])
