"""Segmentation of group recordings: a recording of several primitives split into its parts, each named.

``options`` holds the thresholds and limits (and their parameter table),
``motion`` proposes boundaries from the motion itself, ``segmentation``
searches the partition that the classifier's stored primitives explain best
(with ``open_dtw``'s open-ended alignments) and names each part.
``chaining`` joins demonstrations into recordings with known boundaries,
``group_evaluation`` scores segmentations against them.

The names below are imported from their modules when first used.
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'chaining': ('Chain', 'chain', 'random_chains', 'trim_rest'),
    'group_evaluation': ('BoundaryScore', 'GroupEvaluation', 'GroupOutcome', 'edit_distance',
                         'match_boundaries', 'read_boundaries', 'write_boundaries'),
    'motion': ('Motion', 'analyse_motion'),
    'open_dtw': ('open_end_distances',),
    'options': ('SEGMENTATION_PARAMETERS', 'SegmentationOptions'),
    'segmentation': ('Segment', 'Segmentation', 'segment_and_classify'),
})
