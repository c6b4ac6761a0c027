"""One table of private parameters per node: defaults, units, checks.

A node lists its parameters once, as ``Parameter`` rows; ``resolve`` reads
them through any lookup (``rospy.get_param`` in a node, a dict in a test),
checks each value and returns them all. One page of ``docs/`` documents the
same table between ``<!-- parameters: NODE -->`` markers (the README holds
none), and a test checks that the two agree, so the documented defaults are
the code's.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, Optional, Sequence, Tuple


@dataclass(frozen=True)
class Parameter:
    """A private parameter ``~name`` of a node.

    ``default`` fixes the type (bool, int, float, str, list); ``unit`` is an
    SI unit (REP 103) or '' when there is none; ``choices`` limits a string;
    ``minimum``/``maximum`` bound a number.
    """

    name: str
    default: Any
    unit: str
    description: str
    choices: Tuple[str, ...] = ()
    minimum: Optional[float] = None
    maximum: Optional[float] = None

    @property
    def type_name(self) -> str:
        return type(self.default).__name__

    def check(self, value: Any) -> Any:
        """The value converted to the parameter's type; ValueError naming it if wrong."""
        expected = type(self.default)
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if expected is list and isinstance(value, tuple):
            value = list(value)
        if not isinstance(value, expected) or (expected is not bool and isinstance(value, bool)):
            raise ValueError(f'parameter ~{self.name} must be a {expected.__name__}, got {value!r}')
        if self.choices and value not in self.choices:
            raise ValueError(f'parameter ~{self.name} must be one of {", ".join(self.choices)}, '
                             f'got {value!r}')
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f'parameter ~{self.name} must be finite, got {value!r}')
        if self.minimum is not None and value < self.minimum:
            raise ValueError(f'parameter ~{self.name} must be >= {self.minimum}, got {value!r}')
        if self.maximum is not None and value > self.maximum:
            raise ValueError(f'parameter ~{self.name} must be <= {self.maximum}, got {value!r}')
        return value


def resolve(table: Sequence[Parameter], lookup: Callable[[str, Any], Any]) -> Dict[str, Any]:
    """Every parameter of ``table`` read through ``lookup(name, default)`` and checked."""
    return {p.name: p.check(lookup(p.name, p.default)) for p in table}


def resolve_overrides(name: str, table: Sequence[Parameter], overrides: Dict[str, Any]) -> Dict[str, Any]:
    """``table`` resolved from a dict parameter ``~name`` of overrides; ValueError naming a bad entry."""
    known = {p.name for p in table}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ValueError(f'parameter ~{name}: unknown entries {", ".join(unknown)} '
                         f'(known: {", ".join(sorted(known))})')
    return resolve(table, lambda key, default: overrides.get(key, default))


def describe(table: Sequence[Parameter], values: Dict[str, Any]) -> str:
    """The values a node ended up with, one ``~name: value unit`` per line, for its log."""
    lines = []
    for p in table:
        unit = f' {p.unit}' if p.unit else ''
        lines.append(f'  ~{p.name}: {values[p.name]!r}{unit}')
    return '\n'.join(lines)


def format_default(value: Any) -> str:
    """A default as the README writes it."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, str):
        return f'"{value}"'
    return repr(value)


def readme_table(table: Sequence[Parameter]) -> str:
    """The README's markdown table of a node's parameters."""
    rows = ['| parameter | type | default | unit | meaning |', '| --- | --- | --- | --- | --- |']
    for p in table:
        rows.append(f'| `~{p.name}` | {p.type_name} | `{format_default(p.default)}` | '
                    f'{p.unit or "-"} | {p.description} |')
    return '\n'.join(rows)
