"""Demonstrations exported for the field's learning tools: LeRobot's v3.0 dataset layout.

``episodes`` turns a demonstration into frames at a fixed rate (state,
action, subtask), ``bags`` a capture_all bag's streams into a demonstration
with what the driver received, ``lerobot_format`` and ``lerobot_writer``
write the layout (``video`` the camera videos), ``lerobot_schema`` checks a
directory against what the LeRobot reader expects, ``staging`` makes the
output appear whole or not at all, and ``command`` is ``export_dataset``.

The names below are imported from their modules when first used.
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'bags': ('BagStreams', 'find_topics', 'recording_from_streams'),
    'episodes': ('Commands', 'Episode', 'ImageStream', 'Recording', 'build_episode'),
    'lerobot_schema': ('check_dataset',),
    'lerobot_writer': ('LeRobotWriter',),
    'staging': ('staged_directory',),
})
