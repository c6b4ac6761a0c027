"""The offline evaluator behind ``rosrun lfd_actions classify_action -t ...`` (no ROS).

``offline`` parses the command line, classifies and scores test files (or
cross-validates); with ``-g`` it hands over to ``offline_group``, which
segments group recordings; with ``-s`` to ``supervision``, which asks about
each guess. ``common`` holds what they share (errors, exit codes, loading),
so that neither imports the other back.

The names below are imported from their modules when first used.
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'common': ('UsageError', 'load'),
    'offline': ('build_parser',),
    'supervision': ('Supervisor',),
})
