"""Chains drawn as a person makes them, and a protocol that keeps a fold unseen.

**Chains as a person makes them** (``person_chains``): the labels of a chain
are drawn independently, each uniformly (so a primitive may be done twice or
more in a row); each primitive's own rest is trimmed, and between two
primitives the arm eases to rest (``chaining``'s transition) and holds still
for a time drawn uniformly from a range: ``HOLDS`` names the two the
benchmarks use, none and 0 to 0.5 s.

**Folds.** The labelled demonstrations are split into folds that share no
demonstration (``Fold``). A ``Case`` is one chain of a fold's primitives and
what the classifier may store for it: the demonstrations allowed, less the
chain's own primitives (and any copy of them).

**The protocol** (``unseen``): every choice among candidate settings (rules,
weights, thresholds) is made by ``choose`` on one fold's cases, built from
that fold alone, and the chosen setting is then reported on another fold,
whose cases may store the chosen-on fold as well: the reported fold is
never seen while choosing. ``evaluate(setting, cases)`` scores a setting
(higher is better); ties go to the candidate listed first (the default).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Dict, List, Mapping, Sequence, Tuple

import numpy as np

from ..classify.classifier import content_key
from ..dataset import Demonstration
from .chaining import Chain, random_chains

HOLDS: Dict[str, Tuple[float, float]] = {
    'no hold': (0.0, 0.0),
    'hold': (0.0, 0.5),
}


def person_chains(pool: Sequence[Demonstration], count: int, primitives: int,
                  rng: np.random.Generator, hold: Tuple[float, float]) -> List[Chain]:
    """``count`` chains as a person makes them (see the module docstring)."""
    return random_chains(pool, count, primitives, rng, pause=hold, trim=True, repeats=True)


@dataclass(frozen=True)
class Fold:
    """Labelled demonstrations that no other fold holds."""

    name: str
    demos: Tuple[Demonstration, ...]


@dataclass
class Case:
    """One chain and the demonstrations a classifier may store for it."""

    chain: Chain
    stored: List[Demonstration] = field(default_factory=list)
    fold: str = ''


def cases(fold: Fold, count: int, primitives: int, hold: Tuple[float, float], seed: int,
          also_stored: Sequence[Demonstration] = ()) -> List[Case]:
    """Chains of ``fold``'s primitives; each may store the fold's others and ``also_stored``.

    A chain's own primitives, and copies of them (the same recording,
    ``content_key``), are never stored for it.
    """
    pool = list(fold.demos)
    by_source = {d.source: d for d in pool}
    made = person_chains(pool, count, primitives, np.random.default_rng(seed), hold)
    out = []
    for item in made:
        own = {content_key(by_source[s]) for s in item.sources}
        stored = [d for d in list(pool) + list(also_stored) if content_key(d) not in own]
        out.append(Case(item, stored, fold.name))
    return out


Evaluate = Callable[[object, Sequence[Case]], float]


def choose(candidates: Mapping[str, object], chosen_on: Sequence[Case],
           evaluate: Evaluate) -> Tuple[str, Dict[str, float]]:
    """The best-scoring candidate on ``chosen_on`` (ties: the first listed), and every score."""
    scores = {name: float(evaluate(setting, chosen_on)) for name, setting in candidates.items()}
    best = max(scores.values())
    return next(name for name, score in scores.items() if score == best), scores


@dataclass
class Unseen:
    """A setting chosen on one fold and the fold it is reported on, never seen while choosing."""

    reported: str
    chosen_on: str
    chosen: str
    scores: Dict[str, float]


def unseen(folds: Sequence[Fold], candidates: Mapping[str, object], evaluate: Evaluate,
           count: int, primitives: int, seed: int,
           holds: Mapping[str, Tuple[float, float]] = HOLDS) -> List[Unseen]:
    """For each fold, the candidate ``choose`` picks on the others (each alone), reported on it.

    With two folds: chosen on A, reported on B, and the other way round.
    The choosing fold's cases are built from its own demonstrations only.
    """
    out = []
    for reported in folds:
        for other in folds:
            if other is reported:
                continue
            chosen_on = [case for number, hold in enumerate(holds.values())
                         for case in cases(other, count, primitives, hold, seed + number)]
            name, scores = choose(candidates, chosen_on, evaluate)
            out.append(Unseen(reported.name, other.name, name, scores))
    return out
