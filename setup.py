"""Installs the lfd_actions Python library (src/lfd_actions) through catkin.

The subpackages are found, not listed: a list by hand left lfd_actions.live,
.perform and .study out of the install space (issue 27), and only the devel
space, which catkin points at src/, worked. test/integration/test_install_space.py
builds and uses the install space.
"""
from setuptools import find_packages, setup

from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(
    packages=find_packages(where='src', include=['lfd_actions', 'lfd_actions.*']),
    package_dir={'': 'src'},
))
