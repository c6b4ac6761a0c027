"""Recording demonstrations: the driver's messages turned into samples, sessions of them, bags exported.

``recording`` pairs joint states with tool poses into a ``Demonstration``
(either driver's conventions), ``recording_session`` is the
``record_demonstration`` node's state (start, stop, label, save, the
keyboard and the pad button), ``bag_export`` writes a bag's topics as CSV
files, images and point clouds.

The names below are imported from their modules when first used.
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'bag_export': ('ArrayLengths', 'ElementCsvWriter', 'TopicCsvWriter', 'flatten_message'),
    'recording': ('DemonstrationRecorder', 'append_boundaries', 'boundaries_path', 'joint_order'),
    'recording_session': ('ButtonToggle', 'RecordingSession', 'Statistics'),
})
