"""Launch the clearwater node in a camera's namespace.

ros2 launch clearwater_ros2 clearwater.launch.py namespace:=/camera method:=gray-world

``clearwater warmup`` runs first and the node starts when it has finished: it compiles
the method's kernels on a first launch (and after an upgrade), or loads them from the
cache in a second or two, so that the node's first frame is enhanced at full speed.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    params = os.path.join(get_package_share_directory("clearwater_ros2"), "config", "params.yaml")
    warmup = ExecuteProcess(
        cmd=["clearwater", "warmup", "--method", LaunchConfiguration("method")],
        name="clearwater_warmup",
        output="screen",
    )
    node = Node(
        package="clearwater_ros2",
        executable="clearwater_node",
        name="clearwater",
        namespace=LaunchConfiguration("namespace"),
        parameters=[params, {"method": LaunchConfiguration("method")}],
        output="screen",
    )
    return LaunchDescription(
        [
            DeclareLaunchArgument("namespace", default_value="camera", description="the camera's namespace"),
            DeclareLaunchArgument("method", default_value="clearwater", description="enhancement method"),
            warmup,
            RegisterEventHandler(OnProcessExit(target_action=warmup, on_exit=[node])),
        ]
    )
