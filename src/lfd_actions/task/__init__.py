"""Tasks taught by demonstration: a recording of a task becomes a program performed wherever the objects stand.

``recording`` records an in-process simulated session as the recorder
does (joint states, tool pose, the objects' poses), ``frames`` the poses of
the hand in an object's frame, ``program`` the program and its YAML file,
``learning`` what ``learn_task`` does (segment, find the grasps and
releases, choose each step's frame, align several demonstrations),
``execution`` a program's steps mapped into the current scene and
performed with ``perform``'s planning and tracking, ``simulated`` a
program performed in-process on the simulated arm and judged by the
study's detectors, and ``learn_command`` the ``learn_task`` command.

The names below are imported from their modules when first used.
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'program': ('Program', 'ProgramError', 'Step', 'load_program'),
    'learning': ('learn_program',),
})
