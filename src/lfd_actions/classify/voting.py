"""The k nearest neighbours' vote, with the 2016 study's tie rule."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Sequence


@dataclass(frozen=True)
class Neighbour:
    """One stored demonstration near a query."""

    index: int
    label: str
    distance: float
    source: str = ''
    mirrored: bool = False  # the query was compared reflected left for right


@dataclass(frozen=True)
class Classification:
    """The label voted for, its vote share, and the neighbours that voted."""

    label: str
    confidence: float
    neighbours: List[Neighbour] = field(default_factory=list)


def vote(neighbours: Sequence[Neighbour]) -> Classification:
    """Majority vote of neighbours sorted nearest first, with the study's tie rule."""
    if not neighbours:
        raise ValueError('no neighbours to vote')
    voters = list(neighbours)
    while True:
        counts: dict = {}
        for neighbour in voters:
            counts[neighbour.label] = counts.get(neighbour.label, 0) + 1
        top = max(counts.values())
        leaders = [label for label, count in counts.items() if count == top]
        if len(leaders) == 1:
            return Classification(leaders[0], top / len(voters), voters)
        voters = voters[:-1]
