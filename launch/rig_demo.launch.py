"""Rig, controller and recorder for a ROS install (``launch`` is not on PyPI).

    ros2 launch drill_sim_ros rig_demo.launch.py mode:=ztorque real_time_factor:=1.0
    ros2 param set /controller mode ztorque      # switch the law while it runs

The rig runs the paper case (config/paper_table1.yaml) and publishes /clock; the controller
runs on that sim time at the paper's 50 rad/s; the recorder writes the rig's topics and
cmd_speed to ``bag``. launch_ros finds the executables as ``ros2 run`` does, by their short
names in lib/drill_sim_ros (a pip install names them drill-sim-rig, ... instead).
``python -m drill_sim_ros.demo`` does the same without ``launch`` and switches by itself.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription

TOPICS = ["/bit_speed", "/top_drive_speed", "/string_torque", "/friction_torque",
          "/bit_torque", "/motor_torque", "/joint_states", "/cmd_speed"]


def generate_launch_description():
    share = get_package_share_directory("drill_sim_ros")
    params = os.path.join(share, "config", "paper_table1.yaml")
    mode = LaunchConfiguration("mode")
    rtf = LaunchConfiguration("real_time_factor")
    bag = LaunchConfiguration("bag")
    return LaunchDescription([
        DeclareLaunchArgument("mode", default_value="constant",
                              description="controller law: constant, profile, ztorque, "
                                          "softtorque"),
        DeclareLaunchArgument("real_time_factor", default_value="1.0",
                              description="rig sim time per wall time"),
        DeclareLaunchArgument("bag", default_value="rig_demo_bag",
                              description="recorder output bag directory"),
        Node(package="drill_sim_ros", executable="rig", name="rig", output="screen",
             parameters=[params, {"real_time_factor": rtf}]),
        Node(package="drill_sim_ros", executable="controller", name="controller",
             output="screen",
             parameters=[{"use_sim_time": True, "mode": mode, "setpoint": 50.0,
                          "impedance": 409.4}]),
        Node(package="drill_sim_ros", executable="recorder", name="recorder", output="screen",
             parameters=[{"use_sim_time": True, "output": bag, "topics": TOPICS}]),
    ])
