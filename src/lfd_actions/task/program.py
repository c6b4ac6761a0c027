"""A task's program: the steps that do it, each a primitive ending at a pose in some frame, then the fingers.

A program is what ``learn_task`` writes and ``perform --task`` performs, a
YAML file a person can read and edit (docs/tasks.md has an example)::

    task: place_in_bowl
    learned_from: [demos.csv:1]
    fingers_at_start: open     # none, open or close: before the first step
    steps:
    - label: push              # the primitive whose shape the motion takes
      frame: block_1           # base, or the object the goal is relative to
      goal:
        position: [0.0, 0.0, 0.125]              # m, in the frame
        orientation: [1.0, 0.0, 0.0, 0.0]        # quaternion x, y, z, w, in the frame
      fingers: none            # none, open or close, once the goal is reached
      duration: 3.9            # s, as demonstrated
      tolerance: {position: 0.004, orientation: 0.05}   # m, rad: how near the goal counts as there
      carries: block_1         # optional: the object in the hand during the step, and
      held_at: [0.0, 0.0, -0.06]   # where it sat in the hand (m, the tool's frame)
      from: ['demos.csv:1 [0:156]']
      path:                    # optional: the demonstrated motion, 10 Hz: s, then m and
      - [0.0, 0.215, -0.204, 0.419, 0.0, 1.0, 0.0, 0.0]   # quaternion in the base frame
      - ...

A step with a ``path`` moves as it was demonstrated (its shape and pace
bent to end at the goal); one without (written by hand) takes the shape of
the nearest stored demonstration of its ``label``.

``load_program`` reads one and refuses, with ``FILE:LINE: reason``, a file
that does not parse or holds anything but a program (an unknown key, a
goal that is not a pose, an empty label, ...); ``Program.check_labels``
refuses a label the primitives' library does not know, at its step's line.
``dump_program`` writes the YAML (``save_program`` atomically).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence

import numpy as np

from ..dataset import replace_file, validate_label
from .frames import BASE

FINGERS = ('none', 'open', 'close')
POSITION_TOLERANCE = 0.004  # m: a step whose fingers then close or open must end this near its goal
ORIENTATION_TOLERANCE = 0.05  # rad
# A step the hand only passes through (its fingers stay as they are) may end this far off: the
# next one starts from wherever it ended.
PASSING_TOLERANCE, PASSING_TURN_TOLERANCE = 0.02, 0.2
STEP_KEYS = ('label', 'frame', 'goal', 'fingers', 'duration', 'tolerance', 'carries', 'held_at', 'from', 'path')
TOP_KEYS = ('task', 'learned_from', 'objects', 'fingers_at_start', 'steps')


class ProgramError(ValueError):
    """A program file, or a line of it, that cannot be used: ``path:line: reason``."""

    def __init__(self, reason: str, path: str = '<program>', line: Optional[int] = None):
        self.path, self.line, self.reason = path, line, reason
        super().__init__(f'{path}:{line}: {reason}' if line else f'{path}: {reason}')


@dataclass
class Step:
    """One step: the primitive ``label`` moves the hand to ``position``/``orientation`` in ``frame``."""

    label: str
    frame: str
    position: np.ndarray
    orientation: np.ndarray
    fingers: str = 'none'
    duration: float = 2.0
    tolerance: float = POSITION_TOLERANCE
    turn_tolerance: float = ORIENTATION_TOLERANCE
    carries: str = ''
    held_at: Optional[np.ndarray] = None
    sources: List[str] = field(default_factory=list)
    path: Optional[np.ndarray] = None  # (n, 8): t (s from the step's start), x, y, z, qx, qy, qz, qw (base)
    line: Optional[int] = None  # where it stands in its file


@dataclass
class Program:
    task: str
    steps: List[Step]
    learned_from: List[str] = field(default_factory=list)
    path: str = '<program>'
    fingers_at_start: str = 'none'  # the fingers as the demonstration began: open or close them first

    @property
    def objects(self) -> List[str]:
        """The objects the program needs, in the order it first needs them."""
        names: List[str] = []
        for step in self.steps:
            for name in (step.frame, step.carries):
                if name and name != BASE and name not in names:
                    names.append(name)
        return names

    def check_labels(self, known: Sequence[str]) -> None:
        """ProgramError at the first step whose label is not in ``known``."""
        for number, step in enumerate(self.steps, start=1):
            if step.label not in known:
                raise ProgramError(f'step {number}: no primitive {step.label!r} is known (labels: '
                                   f'{", ".join(sorted(known)) or "none"})', self.path, step.line)


# --- writing -------------------------------------------------------------------------------

def _numbers(values, digits: int = 4) -> str:
    return '[' + ', '.join(_number(v, digits) for v in values) + ']'


def _number(value: float, digits: int = 4) -> str:
    text = f'{float(value):.{digits}f}'.rstrip('0')
    return text + '0' if text.endswith('.') else text


def _quote(text: str) -> str:
    return "'" + text.replace("'", "''") + "'"


def dump_program(program: Program) -> str:
    """The program as YAML, with a header saying what the fields mean."""
    lines = [f'# {program.task}: a program learned by learn_task (docs/tasks.md).',
             '# Each step moves the hand along its demonstrated `path` (without one: the shape of the',
             '# primitive `label`) to `goal`, a pose in `frame` (base: the robot\'s base; an object: its',
             '# centre, z up, x along its heading), m and quaternion x, y, z, w; then does `fingers`.',
             '# `carries`: the object in the hand, `held_at` where it sat (m, the tool\'s frame).',
             f'task: {program.task}',
             'learned_from: [' + ', '.join(_quote(s) for s in program.learned_from) + ']',
             'objects: [' + ', '.join(program.objects) + ']',
             f'fingers_at_start: {program.fingers_at_start}',
             'steps:']
    for step in program.steps:
        lines += [f'- label: {step.label}',
                  f'  frame: {step.frame}',
                  '  goal:',
                  f'    position: {_numbers(step.position)}',
                  f'    orientation: {_numbers(step.orientation)}',
                  f'  fingers: {step.fingers}',
                  f'  duration: {_number(step.duration, 2)}',
                  f'  tolerance: {{position: {_number(step.tolerance)}, orientation: '
                  f'{_number(step.turn_tolerance, 3)}}}']
        if step.carries:
            lines.append(f'  carries: {step.carries}')
            if step.held_at is not None:
                lines.append(f'  held_at: {_numbers(step.held_at)}')
        if step.sources:
            lines.append('  from: [' + ', '.join(_quote(s) for s in step.sources) + ']')
        if step.path is not None:
            lines.append('  path:  # as demonstrated: s, m, quaternion (base frame)')
            lines += [f'  - [{_number(row[0], 2)}, {_numbers(row[1:])[1:]}' for row in step.path]
    return '\n'.join(lines) + '\n'


def save_program(path: str, program: Program) -> None:
    """Write the program to ``path`` atomically: the old file or the new one, never half of one."""
    replace_file(path, dump_program(program))


# --- reading -------------------------------------------------------------------------------

def load_program(path: str) -> Program:
    """The program in ``path``; ProgramError (file, line, reason) when it cannot be one."""
    try:
        with open(path, encoding='utf-8') as handle:
            text = handle.read()
    except FileNotFoundError:
        raise ProgramError('no such file', path) from None
    except IsADirectoryError:
        raise ProgramError('is a directory, not a program', path) from None
    except (OSError, UnicodeDecodeError) as error:
        raise ProgramError(f'cannot be read ({error})', path) from None
    return parse_program(text, path)


def parse_program(text: str, path: str = '<program>') -> Program:
    import yaml
    loader = yaml.SafeLoader(text)
    try:
        root = loader.get_single_node()
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        raise ProgramError(f'not YAML: {error.problem or error}', path, mark.line + 1 if mark else None) from None
    except yaml.YAMLError as error:
        raise ProgramError(f'not YAML: {error}', path) from None
    finally:
        loader.dispose()
    reader = _Reader(path, loader)
    if root is None:
        raise ProgramError('empty: a program is a mapping with task and steps', path)
    top = reader.mapping(root, 'the program', TOP_KEYS)
    for key in ('task', 'steps'):
        if key not in top:
            raise ProgramError(f'the program has no {key!r}', path, _line(root))
    task = reader.text(top['task'], 'task')
    learned = [reader.text(n, 'learned_from') for n in reader.sequence(top['learned_from'], 'learned_from')] \
        if 'learned_from' in top else []
    start = reader.text(top['fingers_at_start'], 'fingers_at_start') if 'fingers_at_start' in top else 'none'
    if start not in FINGERS:
        reader.fail(top['fingers_at_start'], f'fingers_at_start must be none, open or close, got {start!r}')
    step_nodes = reader.sequence(top['steps'], 'steps')
    if not step_nodes:
        raise ProgramError('the program has no steps', path, _line(top['steps']))
    steps = [reader.step(node, number) for number, node in enumerate(step_nodes, start=1)]
    return Program(task, steps, learned, path, start)


def _line(node) -> int:
    return node.start_mark.line + 1


class _Reader:
    """Nodes of a composed YAML document read into values, each error at its node's line."""

    def __init__(self, path: str, loader):
        self.path, self.loader = path, loader

    def fail(self, node, reason: str):
        raise ProgramError(reason, self.path, _line(node))

    def value(self, node):
        import yaml
        try:
            return self.loader.construct_object(node, deep=True)
        except yaml.YAMLError as error:
            self.fail(node, f'cannot be read: {error}')

    def mapping(self, node, what: str, keys: Sequence[str]) -> Dict[str, object]:
        import yaml
        if not isinstance(node, yaml.MappingNode):
            self.fail(node, f'{what} must be a mapping (key: value)')
        found = {}
        for key_node, value_node in node.value:
            key = self.value(key_node)
            if key not in keys:
                self.fail(key_node, f'{what}: unknown key {key!r} (known: {", ".join(keys)})')
            if key in found:
                self.fail(key_node, f'{what}: {key!r} given twice')
            found[key] = value_node
        return found

    def sequence(self, node, what: str) -> list:
        import yaml
        if not isinstance(node, yaml.SequenceNode):
            self.fail(node, f'{what} must be a list')
        return list(node.value)

    def text(self, node, what: str) -> str:
        value = self.value(node)
        if not isinstance(value, str) or not value.strip():
            self.fail(node, f'{what} must be a name, got {value!r}')
        return value.strip()

    def number(self, node, what: str, positive: bool = True) -> float:
        value = self.value(node)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                or (positive and value <= 0):
            self.fail(node, f'{what} must be a {"number > 0" if positive else "finite number"}, got {value!r}')
        return float(value)

    def vector(self, node, what: str, size: int) -> np.ndarray:
        items = self.sequence(node, what)
        if len(items) != size:
            self.fail(node, f'{what} must be {size} numbers, got {len(items)}')
        return np.array([self.number(item, what, positive=False) for item in items])

    def read_path(self, node, what: str) -> np.ndarray:
        rows = [self.vector(row, f'{what} row', 8) for row in self.sequence(node, what)]
        if len(rows) < 4:
            self.fail(node, f'{what} needs 4 rows or more, got {len(rows)}')
        path = np.array(rows)
        if np.any(np.diff(path[:, 0]) <= 0):
            self.fail(node, f'{what}: its times must increase')
        norms = np.linalg.norm(path[:, 4:], axis=1)
        if np.any(np.abs(norms - 1.0) > 0.05):
            self.fail(node, f'{what}: each row\'s orientation must be a unit quaternion')
        path[:, 4:] /= norms[:, None]
        return path

    def step(self, node, number: int) -> Step:
        what = f'step {number}'
        fields = self.mapping(node, what, STEP_KEYS)
        for key in ('label', 'frame', 'goal'):
            if key not in fields:
                self.fail(node, f'{what} has no {key!r}')
        label = self.text(fields['label'], f'{what}: label')
        try:
            validate_label(label)
        except ValueError as error:
            self.fail(fields['label'], f'{what}: {error}')
        goal = self.mapping(fields['goal'], f'{what}: goal', ('position', 'orientation'))
        if set(goal) != {'position', 'orientation'}:
            self.fail(fields['goal'], f'{what}: goal needs position and orientation')
        position = self.vector(goal['position'], f'{what}: goal position', 3)
        orientation = self.vector(goal['orientation'], f'{what}: goal orientation', 4)
        norm = float(np.linalg.norm(orientation))
        if abs(norm - 1.0) > 0.05:
            self.fail(goal['orientation'], f'{what}: goal orientation must be a unit quaternion x, y, z, w '
                                           f'(its norm is {norm:.3f})')
        fingers = self.text(fields['fingers'], f'{what}: fingers') if 'fingers' in fields else 'none'
        if fingers not in FINGERS:
            self.fail(fields['fingers'], f'{what}: fingers must be none, open or close, got {fingers!r}')
        step = Step(label, self.text(fields['frame'], f'{what}: frame'), position, orientation / norm, fingers,
                    line=_line(node))
        if 'duration' in fields:
            step.duration = self.number(fields['duration'], f'{what}: duration')
        if 'tolerance' in fields:
            tolerance = self.mapping(fields['tolerance'], f'{what}: tolerance', ('position', 'orientation'))
            if 'position' in tolerance:
                step.tolerance = self.number(tolerance['position'], f'{what}: tolerance position')
            if 'orientation' in tolerance:
                step.turn_tolerance = self.number(tolerance['orientation'], f'{what}: tolerance orientation')
        if 'carries' in fields:
            step.carries = self.text(fields['carries'], f'{what}: carries')
        if 'held_at' in fields:
            if not step.carries:
                self.fail(fields['held_at'], f'{what}: held_at needs carries (the object it places)')
            step.held_at = self.vector(fields['held_at'], f'{what}: held_at', 3)
        if 'path' in fields:
            step.path = self.read_path(fields['path'], f'{what}: path')
        if 'from' in fields:
            step.sources = [self.text(n, f'{what}: from') for n in self.sequence(fields['from'], f'{what}: from')]
        return step
