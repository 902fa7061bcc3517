"""The C++ core and the ROS-free Python package must not depend on ROS (DESIGN.md §2)."""

import glob
import os
import re

from conftest import REPO

ROS_INCLUDE = re.compile(r'#\s*include\s*[<"](ros|nodelet|pluginlib|tf2_ros|sensor_msgs|nav_msgs|geometry_msgs)/')
ROS_IMPORT = re.compile(r"^\s*(import|from)\s+(rospy|roslib|rosgraph|actionlib|tf2_ros|sensor_msgs|nav_msgs|geometry_msgs)\b", re.M)


def test_core_cpp_has_no_ros_includes():
    files = glob.glob(os.path.join(REPO, "src", "core", "*.cpp")) + \
        [f for f in glob.glob(os.path.join(REPO, "include", "rl2", "*.h"))]
    assert files
    offenders = [f for f in files if ROS_INCLUDE.search(open(f).read())]
    assert not offenders, offenders


def test_python_package_has_no_ros_imports():
    files = glob.glob(os.path.join(REPO, "src", "rl2", "**", "*.py"), recursive=True)
    assert files
    offenders = [f for f in files if ROS_IMPORT.search(open(f).read())]
    assert not offenders, offenders
