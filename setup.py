# Installs the ROS-free Python package src/rl2 through catkin_python_setup(); do not run directly.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["rl2"], package_dir={"": "src"}))
