"""Installs the lfd_actions Python library (src/lfd_actions) through catkin."""
from setuptools import setup

from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(
    packages=['lfd_actions', 'lfd_actions.nodes'],
    package_dir={'': 'src'},
))
