"""Mirror-symmetric comparison: a sweep to the left is a sweep to the right.

People sweep towards whichever side the object is on; the recordings hold
sweeps both ways, and one taught to the left looked farther from one to the
right than from a grasp (which hardly moves). So the classifier compares a
query both as it is and reflected left for right (``features.mirror_features``,
travel features only) and takes, for each stored demonstration, the nearer
of the two: two searches of the unchanged kernels, merged. A reflection
keeps every per-sample distance, so this is the same as comparing with the
stored demonstrations and their mirror images.

Unless the user taught the two sides as two labels: labels A and B are a
*mirror pair* when mirroring A's demonstrations brings them much nearer to
B's than they are unmirrored (the nearest of a reflected demonstration of A
is one of B, at less than ``MIRROR_RATIO`` (0.6) of the distance between
the two unreflected), for most of the first ``MIRROR_CHECKS`` demonstrations
of A (or of B). A stored demonstration of a label in a mirror pair is only ever
compared unreflected. On the real recordings, sweeps split by their side
into two labels give ratios of 0.12 to 0.52 (median 0.28), every other pair
of labels 0.66 or more (docs/benchmarks.md).

``mirror='on'`` reflects always, ``'off'`` never.
"""
from __future__ import annotations

from typing import Callable, Dict, FrozenSet, List, Optional, Sequence, Tuple

MIRRORS = ('auto', 'on', 'off')
MIRROR_CHECKS = 3
# Reflecting brings a demonstration of a mirror pair's label this much nearer
# to the other label's: on the real recordings (sweeps split by side into two
# labels, 1000 seeded draws of one per label), 0.5 missed the pair in 10
# draws and 0.7 found a pair where there was none in 4; 0.6 did neither.
MIRROR_RATIO = 0.6

Found = Tuple[int, float, bool]  # stored index, distance, whether the query was reflected


def merge(direct: Sequence[Tuple[int, float]], mirrored: Sequence[Tuple[int, float]],
          k: int) -> List[Found]:
    """The k nearest of both searches, each stored demonstration once at its nearer.

    Both lists hold their search's k nearest, so the k nearest of the two
    together are among them. Ties go to the lower stored index, then to the
    unreflected comparison.
    """
    best: Dict[int, Found] = {}
    for found in [(i, d, False) for i, d in direct] + [(i, d, True) for i, d in mirrored]:
        held = best.get(found[0])
        if held is None or (found[1], found[2]) < (held[1], held[2]):
            best[found[0]] = found
    return sorted(best.values(), key=lambda f: (f[1], f[0], f[2]))[:k]


def mirror_pairs(labels: Sequence[str], nearest_mirrored: Callable[[int], Optional[Tuple[int, float]]],
                 distance: Callable[[int, int], float]) -> FrozenSet[FrozenSet[str]]:
    """The pairs of labels whose demonstrations are mirror images of each other.

    ``labels[i]`` is stored demonstration i's label; ``nearest_mirrored(i)``
    the index and distance of the stored demonstration nearest to i
    reflected (its own copies left out), or None; ``distance(i, j)`` the
    distance between i and j unreflected.
    """
    checked: Dict[str, List[int]] = {}
    for index, label in enumerate(labels):
        if len(checked.setdefault(label, [])) < MIRROR_CHECKS:
            checked[label].append(index)
    votes: Dict[Tuple[str, str], int] = {}
    for label, indices in checked.items():
        for index in indices:
            nearest = nearest_mirrored(index)
            if nearest is None:
                continue
            other, reflected = nearest
            if labels[other] == label:
                continue
            if reflected < MIRROR_RATIO * distance(index, other):
                key = (label, labels[other])
                votes[key] = votes.get(key, 0) + 1
    return frozenset(frozenset(key) for key, count in votes.items()
                     if 2 * count > len(checked[key[0]]))


def never_reflected(classifier, snapshot) -> List[int]:
    """The stored indices a query is only compared with unreflected (mirror 'auto').

    Those of labels in a mirror pair; none with mirror 'on'. Found once per
    snapshot (a few searches) and kept with its facts.
    """
    if classifier.mirror == 'on':
        return []
    facts = classifier._facts_of(snapshot)
    if facts.mirror_excluded is None:
        items = snapshot.items

        def nearest_mirrored(index):
            excluded = sorted(set(snapshot.indices_of([items[index].key])) | {index})
            if len(excluded) >= snapshot.count:
                return None
            found = classifier._nearest(snapshot, items[index], True, 1, excluded)
            return found[0] if found else None

        pairs = mirror_pairs([items[i].demo.label for i in range(snapshot.count)],
                             nearest_mirrored, lambda i, j: classifier.distance(items[i], items[j]))
        paired = {label for pair in pairs for label in pair}
        facts.mirror_pairs = pairs
        facts.mirror_excluded = [i for i in range(snapshot.count) if items[i].demo.label in paired]
    return facts.mirror_excluded
