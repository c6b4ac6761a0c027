"""Assisted teleoperation: what the operator seems to want, and their commands bent towards it.

``policy`` holds a candidate goal and the way the assistance would take the
hand to it, ``intent`` the belief over goals (never certain), ``blending`` the
arbitration of the operator's twist with the assistance's (a pure
function), and ``assistant`` the state that sits after the teleop core on
the command chain (the pad's toggle, stale inputs, markers).

The names below are imported from their modules when first used.
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'assistant': ('MODES', 'AssistSettings', 'AssistStep', 'Assistant', 'goal_markers'),
    'blending': ('BlendSettings', 'Blended', 'agreement', 'arbitration', 'blend'),
    'intent': ('FREE', 'Intent', 'IntentSettings'),
    'policy': ('Goal', 'position_error', 'turn_error'),
})
