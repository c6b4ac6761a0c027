"""The real demonstrations in two folds that share nothing, for bench_segmentation and bench_live.

Fold A is ``test_set_3`` (50 demonstrations); fold B is ``test_set_1``,
``test_set_2`` and ``demo_set`` (48). ``extra_set`` repeats five grasps of
``test_set_1`` and is left out. Chains are drawn as a person makes them
(``lfd_actions.segment.folds``); each chain's classifier stores what its
``Case`` allows: while choosing, the choosing fold's other demonstrations
only; while reporting, the reported fold's others and the whole choosing
fold.
"""
from __future__ import annotations

import os
import sys
from typing import Dict, List, Sequence

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
sys.path.insert(0, os.path.join(ROOT, 'src'))

from lfd_actions.classify.classifier import KNeighborsDTW  # noqa: E402
from lfd_actions.dataset import Demonstration, read_dataset  # noqa: E402
from lfd_actions.segment.folds import HOLDS, Case, Fold, cases  # noqa: E402

REAL = os.path.normpath(os.environ.get('LFD_REAL_DATA', os.path.join(ROOT, '..', 'shared', 'data', 'real')))
FOLD_FILES = {'A': ('test_set_3',), 'B': ('test_set_1', 'test_set_2', 'demo_set')}
SELECT_SEED = 777      # the chains a choice is made on
REPORT_SEED = 2016     # the chains a choice is reported on (other chains, another fold)

_classifiers: Dict[int, KNeighborsDTW] = {}


def available() -> bool:
    return os.path.isfile(os.path.join(REAL, 'test_set_3.csv'))


def load(names: Sequence[str]) -> List[Demonstration]:
    demos = []
    for name in names:
        demos.extend(d for d in read_dataset(os.path.join(REAL, name + '.csv')) if d.label)
    return demos


def real_folds() -> List[Fold]:
    return [Fold(name, tuple(load(files))) for name, files in FOLD_FILES.items()]


def classifier_for(case: Case) -> KNeighborsDTW:
    """The classifier of a case (what it may store), fitted once per case."""
    found = _classifiers.get(id(case))
    if found is None:
        found = _classifiers[id(case)] = KNeighborsDTW().fit(case.stored)
    return found


def report_cases(reported: Fold, chosen_on: Fold, count: int, primitives: int, hold_name: str,
                 seed: int = REPORT_SEED) -> List[Case]:
    """Chains of the reported fold; each may store its fold's others and all of the choosing fold."""
    number = list(HOLDS).index(hold_name)
    return cases(reported, count, primitives, HOLDS[hold_name], seed + 10 * primitives + number,
                 also_stored=chosen_on.demos)
