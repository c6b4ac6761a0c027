"""Unit tests of the pure core: they need neither ROS nor a build.

Inside ./env.sh the package comes from the catkin workspace (which also
holds its generated messages); without it, straight from src/.

The tests sit in one folder per subpackage (``classify/test_classifier.py``
tests ``lfd_actions.classify.classifier``); the helpers they share
(``helpers``, ``pads``, ``sim_driver``, ``watched_arm``) stay here and are importable from
every folder. The folders are not packages, so pytest imports each test
file by its base name: two test files may not share one
(``test_layout.py`` checks).
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)

try:
    import lfd_actions  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.abspath(os.path.join(HERE, '..', '..', 'src')))
