"""Unit tests of the pure core: they need neither ROS nor a build.

Inside ./env.sh the package comes from the catkin workspace (which also
holds its generated messages); without it, straight from src/.
"""
import os
import sys

try:
    import lfd_actions  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..', 'src')))
