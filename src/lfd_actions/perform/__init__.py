"""Performing what was demonstrated: primitives learned from a label's demonstrations, played from wherever the arm is.

``dmp`` holds the dynamic movement primitives (position, orientation),
``primitive`` learns a label's primitives and plans one from the current
pose (frame, goal, reach), ``tracking`` follows a plan through a driver in
closed loop, ``performer`` performs a list of labels one after another,
``results`` says what a goal came to (its parts of the recording, the whole).
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'dmp': ('OrientationDMP', 'PositionDMP'),
})
