"""Installs the lfd_actions Python library (src/lfd_actions) through catkin."""
from setuptools import setup

from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(
    packages=['lfd_actions', 'lfd_actions.arm', 'lfd_actions.classify', 'lfd_actions.cli',
              'lfd_actions.network', 'lfd_actions.nodes', 'lfd_actions.record', 'lfd_actions.segment',
              'lfd_actions.service', 'lfd_actions.teleop'],
    package_dir={'': 'src'},
))
