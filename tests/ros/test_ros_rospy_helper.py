"""The ROS 1 entry point without rospy, and a core that never imports ROS."""

from __future__ import annotations

import subprocess
import sys

NO_ROSPY = (
    "import sys, clearwater.ros._rospy as r\n"
    "r.DEBIAN_DIST_PACKAGES = '/nonexistent/dist-packages'\n"
    "from clearwater.ros import ros1_node\n"
    "sys.exit(ros1_node.main(['clearwater-ros1']))\n"
)


def test_ros1_entry_point_without_rospy_exits_2_with_install_hint():
    run = subprocess.run([sys.executable, "-c", NO_ROSPY], capture_output=True, text=True, timeout=60)
    assert run.returncode == 2, run.stderr
    assert "rospy (ROS 1) cannot be imported" in run.stderr
    assert "apt-get install python3-rospy" in run.stderr


def test_core_bag_and_node_logic_import_no_ros():
    code = (
        "import sys, clearwater, clearwater.io.bag, clearwater.ros.node_logic, clearwater.ros.ros1_node\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in {'rospy', 'rclpy', 'genpy', 'rosgraph', "
        "'sensor_msgs'})\n"
        "print(bad)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[]"
