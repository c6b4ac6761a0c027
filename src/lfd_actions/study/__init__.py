"""The study's controller experiment: tasks with their detectors, a scripted operator, trials, plan, report.

``tasks`` holds the three tasks (a scene and a rule saying when each is
done), ``grasp_trials`` the simulator's pick-and-carry check, ``pad`` and
``operator`` a scripted operator that plays the pad, ``session`` one trial
run in-process (operator, teleop, simulation, detector), ``trial`` the
timing of a trial, ``trials_file`` the trials' CSV rows, ``plan`` the
counterbalanced order of a session and ``report`` the figures of the study.

The names below are imported from their modules when first used.
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'tasks': ('TASKS', 'TASK_NAMES', 'Detector', 'Task', 'task'),
})
