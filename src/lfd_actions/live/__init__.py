"""Live recognition: the primitive in progress named while it is demonstrated.

``recogniser`` holds ``LiveRecogniser`` (samples in, ``LiveState`` out, and
the final partition at the end), ``online`` decides where the part in
progress began, ``alignments`` keeps the stored primitives aligned with the
motion since each possible start, ``options`` the live settings,
``evaluation`` replays recordings through it and scores the label timeline.

The names below are imported from their modules when first used.
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'options': ('LIVE_PARAMETERS', 'LiveOptions'),
    'recogniser': ('IDLE', 'LivePart', 'LiveRecogniser', 'LiveState'),
})
