# Installs the ROS-free Python package src/rl2 through catkin_python_setup(); do not run directly.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

# rl2: the package (rl2.provenance; rl2._core comes from the build); its subpackages by job:
# nav (run time), sim (simulation), learn (learning), eval (evaluation).
setup(**generate_distutils_setup(packages=["rl2", "rl2.nav", "rl2.sim", "rl2.learn", "rl2.eval"],
                                 package_dir={"": "src"}))
