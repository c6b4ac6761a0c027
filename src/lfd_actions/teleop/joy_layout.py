"""Controller layouts as data: which Joy axis or button drives what.

A layout is a list of entries, each naming one axis or button of a
``sensor_msgs/Joy`` message, the target it drives, a ``scale`` and an
``offset``. The entry's value is ``scale * reading + offset``:

* motion targets (``linear_x`` .. ``angular_z`` for the arm, ``base_linear_x``
  and ``base_angular_z`` for the base) add up the values of their entries, a
  fraction of full speed (the deadzone applies to each axis entry's value);
* action targets (``fingers_open``, ``fingers_close``, ``fingers_step_open``,
  ``fingers_step_close``, ``home``, ``mode_switch``, ``deadman``,
  ``next_mode``, ``assist_toggle``) are pressed when the value of every one of their entries
  is at least 0.5, so a target with two entries is a chord (Back + Start).

A layout may also have control ``modes`` (Kinova's own joystick has
translation, wrist and fingers): an entry with a ``mode`` then works only in
that mode, one without in all of them, and ``next_mode`` steps to the next
mode (after the last, the first). Layouts without modes work as before.

``trigger_axes`` lists the axes that rest at +1 but read 0 until first
touched (the joy driver does not report an axis before it moves).

This module imports no ROS: layouts load from YAML files (``config/``) or
from the dictionaries ``rospy.get_param`` returns.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Sequence, Tuple

import yaml

ARM_TARGETS = ('linear_x', 'linear_y', 'linear_z', 'angular_x', 'angular_y', 'angular_z')
BASE_TARGETS = ('base_linear_x', 'base_angular_z')
MOTION_TARGETS = ARM_TARGETS + BASE_TARGETS
ACTION_TARGETS = ('fingers_open', 'fingers_close', 'fingers_step_open', 'fingers_step_close',
                  'home', 'mode_switch', 'deadman', 'next_mode', 'assist_toggle')
TARGETS = MOTION_TARGETS + ACTION_TARGETS
PRESS_THRESHOLD = 0.5
TRIGGER_REST = 1.0

_PLURAL = {'axis': 'axes', 'button': 'buttons'}
_ENTRY_KEYS = {'axis', 'button', 'target', 'scale', 'offset', 'mode'}
_LAYOUT_KEYS = ('mapping', 'trigger_axes', 'modes')


@dataclass(frozen=True)
class Entry:
    """One line of a layout: ``kind`` ('axis' or 'button') ``index`` drives ``target``."""

    kind: str
    index: int
    target: str
    scale: float = 1.0
    offset: float = 0.0
    mode: str = ''  # the control mode it works in; '' = every mode

    def describe(self) -> str:
        offset = f' {self.offset:+g}' if self.offset else ''
        mode = f' (in {self.mode} mode)' if self.mode else ''
        return f'{self.kind} {self.index} x {self.scale:g}{offset} -> {self.target}{mode}'


@dataclass(frozen=True)
class Layout:
    """A whole controller layout; build it with ``layout_from_dict`` or ``load_layout``."""

    entries: Tuple[Entry, ...]
    trigger_axes: Tuple[int, ...] = ()
    source: str = 'layout'
    modes: Tuple[str, ...] = ()  # control modes, the first at start; () = none

    def entries_for(self, target: str, mode: str = '') -> Tuple[Entry, ...]:
        """The entries of ``target``; with ``mode``, only those that work in it."""
        return tuple(e for e in self.entries if e.target == target and (not e.mode or e.mode == mode
                                                                         or not mode))

    def next_mode(self, mode: str) -> str:
        """The control mode ``next_mode`` steps to from ``mode``."""
        return self.modes[(self.modes.index(mode) + 1) % len(self.modes)]

    @property
    def motion_axes(self) -> Tuple[int, ...]:
        """Axes of motion entries: the ones that must be centred for a mode switch."""
        return tuple(sorted({e.index for e in self.entries
                             if e.kind == 'axis' and e.target in MOTION_TARGETS}))

    def describe(self) -> str:
        """The mapping, one entry a line, for a node's start-up log."""
        lines = [f'  {e.describe()}' for e in self.entries]
        if self.modes:
            lines.append(f'  control modes: {", ".join(self.modes)} (next_mode steps through them)')
        if self.trigger_axes:
            lines.append('  trigger axes (rest at +1, read 0 until first touched): '
                         + ', '.join(str(a) for a in self.trigger_axes))
        unmapped = [t for t in TARGETS if not self.entries_for(t)]
        if unmapped:
            lines.append('  not mapped: ' + ', '.join(unmapped))
        return '\n'.join(lines)

    def problems_for(self, n_axes: int, n_buttons: int) -> List[Tuple[Tuple[Entry, ...], str]]:
        """Entries a pad with ``n_axes`` axes and ``n_buttons`` buttons cannot serve.

        One problem per missing index, naming it and every entry that uses it.
        """
        have = {'axis': n_axes, 'button': n_buttons}
        missing: Dict[Tuple[str, int], List[Tuple[int, Entry]]] = {}
        for number, entry in enumerate(self.entries):
            if entry.index >= have[entry.kind]:
                missing.setdefault((entry.kind, entry.index), []).append((number, entry))
        problems = []
        for (kind, index), users in missing.items():
            names = ', '.join(f'{number} ({entry.target})' for number, entry in users)
            plural = 'entries' if len(users) > 1 else 'entry'
            problems.append((tuple(entry for _, entry in users),
                             f'joystick has only {have[kind]} {_PLURAL[kind]}, but {kind} '
                             f'{index} was referenced ({self.source} {plural} {names}): ignored'))
        return problems

    def trigger_problems_for(self, n_axes: int) -> List[Tuple[int, str]]:
        return [(axis, f'joystick has only {n_axes} axes, but axis {axis} was referenced '
                       f'({self.source} trigger_axes): ignored')
                for axis in self.trigger_axes if axis >= n_axes]


def _number(value: Any, field: str, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f'{where}: {field} must be a finite number, got {value!r}')
    return float(value)


def _index(value: Any, field: str, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ValueError(f'{where}: {field} must be a non-negative integer, got {value!r}')
    return value


def entry_from_dict(item: Any, where: str) -> Entry:
    """An Entry from ``{axis|button: N, target: T, scale: S, offset: O[, mode: M]}``; ValueError if not one."""
    if not isinstance(item, Mapping):
        raise ValueError(f'{where}: expected a mapping with axis or button, target, scale, '
                         f'offset; got {item!r}')
    unknown = set(item) - _ENTRY_KEYS
    if unknown:
        raise ValueError(f'{where}: unknown key {sorted(unknown)[0]!r} '
                         f'(expected {", ".join(sorted(_ENTRY_KEYS))})')
    kinds = [k for k in ('axis', 'button') if k in item]
    if len(kinds) != 1:
        raise ValueError(f'{where}: give exactly one of axis or button, got {item!r}')
    kind = kinds[0]
    target = item.get('target')
    if target not in TARGETS:
        raise ValueError(f'{where}: unknown target {target!r} (expected one of {", ".join(TARGETS)})')
    mode = item.get('mode', '')
    if not isinstance(mode, str):
        raise ValueError(f'{where}: mode must be the name of a control mode, got {mode!r}')
    return Entry(kind=kind, index=_index(item[kind], kind, where), target=target,
                 scale=_number(item.get('scale', 1.0), 'scale', where),
                 offset=_number(item.get('offset', 0.0), 'offset', where), mode=mode)


def _modes(data: Mapping, entries: Tuple[Entry, ...], source: str) -> Tuple[str, ...]:
    modes = data.get('modes', [])
    if (not isinstance(modes, Sequence) or isinstance(modes, (str, bytes))
            or not all(isinstance(m, str) and m for m in modes) or len(set(modes)) != len(modes)):
        raise ValueError(f'{source}: "modes" must be a list of distinct mode names, got {modes!r}')
    for number, entry in enumerate(entries):
        if entry.mode and entry.mode not in modes:
            raise ValueError(f'{source} entry {number}: unknown mode {entry.mode!r} '
                             f'(the layout\'s modes: {", ".join(modes) or "none"})')
    if modes and not any(e.target == 'next_mode' for e in entries):
        raise ValueError(f'{source}: control modes need a next_mode entry to step through them')
    return tuple(modes)


def layout_from_dict(data: Any, source: str = 'layout') -> Layout:
    """A Layout from ``{mapping: [entry, ...], trigger_axes: [N, ...], modes: [name, ...]}``."""
    if not isinstance(data, Mapping):
        raise ValueError(f'{source}: expected a mapping with "mapping" and "trigger_axes", '
                         f'got {type(data).__name__}')
    unknown = set(data) - set(_LAYOUT_KEYS)
    if unknown:
        raise ValueError(f'{source}: unknown key {sorted(unknown)[0]!r} '
                         f'(expected {", ".join(_LAYOUT_KEYS)})')
    items = data.get('mapping')
    if not isinstance(items, Sequence) or isinstance(items, (str, bytes)) or not items:
        raise ValueError(f'{source}: "mapping" must be a non-empty list of entries, got {items!r}')
    entries = tuple(entry_from_dict(item, f'{source} entry {n}') for n, item in enumerate(items))
    triggers = data.get('trigger_axes', [])
    if not isinstance(triggers, Sequence) or isinstance(triggers, (str, bytes)):
        raise ValueError(f'{source}: "trigger_axes" must be a list of axis indices, got {triggers!r}')
    trigger_axes = tuple(_index(a, 'trigger axis', f'{source} trigger_axes') for a in triggers)
    return Layout(entries=entries, trigger_axes=trigger_axes, source=source,
                  modes=_modes(data, entries, source))


LAYOUT_SUFFIX = '.config.yaml'


def layout_names(config_dir: str) -> List[str]:
    """The layouts in ``config_dir`` by name (``NAME.config.yaml``), sorted."""
    try:
        files = os.listdir(config_dir)
    except OSError:
        return []
    return sorted(f[:-len(LAYOUT_SUFFIX)] for f in files if f.endswith(LAYOUT_SUFFIX))


def layout_path(config_dir: str, name: str) -> str:
    """The file of the layout called ``name``; ValueError naming the choices if there is none."""
    names = layout_names(config_dir)
    if name not in names:
        raise ValueError(f'unknown layout {name!r} (choices: {", ".join(names) or "none"}, '
                         f'from {config_dir}/*{LAYOUT_SUFFIX})')
    return os.path.join(config_dir, name + LAYOUT_SUFFIX)


def load_layout(path: str) -> Layout:
    """The layout in the YAML file at ``path``; ValueError naming the file if it is not one."""
    try:
        with open(path) as handle:
            data = yaml.safe_load(handle)
    except OSError as error:
        raise ValueError(f'{path}: cannot read the layout ({error.strerror})') from None
    except yaml.YAMLError as error:
        raise ValueError(f'{path}: not YAML ({error})') from None
    return layout_from_dict(data, source=path)
