"""Chains drawn as a person makes them, and the protocol that keeps a fold unseen."""
import numpy as np
import pytest

from lfd_actions.classify.synthetic import make_demonstration
from lfd_actions.dataset import Demonstration
from lfd_actions.segment.chaining import TRANSITION
from lfd_actions.segment.folds import HOLDS, Fold, cases, choose, person_chains, unseen
from lfd_actions.segment.motion import analyse_motion

LABELS = ('lift', 'push', 'sweep', 'grasp')


def fold(name, seed, per_label=3):
    rng = np.random.default_rng(seed)
    demos = []
    for number, label in enumerate(LABELS * per_label):
        demo = make_demonstration(label, rng)
        demos.append(Demonstration(demo.samples[::4].copy(), label, f'{name}:{number}'))
    return Fold(name, tuple(demos))


@pytest.fixture(scope='module')
def folds():
    return [fold('A', 1), fold('B', 2)]


def holds_of(made):
    """Seconds the arm held still between each two primitives (the join less the transition)."""
    interval = float(np.median(np.diff(made.demo.times)))
    return [hi - lo - TRANSITION - interval for lo, hi in made.boundaries]


def test_chains_repeat_labels_and_hold_from_none_to_half_a_second(folds):
    pool = folds[0].demos
    made = person_chains(pool, 60, 3, np.random.default_rng(3), HOLDS['hold'])
    repeated = [any(a == b for a, b in zip(c.labels[:-1], c.labels[1:])) for c in made]
    # Labels drawn independently from four: 1 - (3/4)^2 = 44% of chains repeat one.
    assert 0.25 <= np.mean(repeated) <= 0.65
    holds = [h for c in made for h in holds_of(c)]
    interval = 0.1
    assert min(holds) >= -interval and max(holds) <= 0.5 + interval
    assert min(holds) < 0.1 and max(holds) > 0.4
    length = {d.source: len(d) for d in pool}
    for c in made:
        assert len(set(c.sources)) == 3        # each primitive at most once in a chain
        for (a, b), source, label in zip(c.parts, c.sources, c.labels):
            assert b - a < length[source] - 2  # its own rest trimmed
            if label != 'grasp':               # (a grasp holds still in its middle)
                assert analyse_motion(c.demo.sliced(a, b)).moving[1:].mean() > 0.8
    none = person_chains(pool, 10, 3, np.random.default_rng(4), HOLDS['no hold'])
    assert max(abs(h) for c in none for h in holds_of(c)) <= interval


def test_a_case_never_stores_its_chains_own_primitives(folds):
    a, b = folds
    for case in cases(a, 10, 3, HOLDS['hold'], seed=5, also_stored=b.demos):
        stored = {d.source for d in case.stored}
        assert not stored & set(case.chain.sources)
        assert {d.source for d in b.demos} <= stored
        assert len(stored) == len(a.demos) + len(b.demos) - len(set(case.chain.sources))


def test_ties_go_to_the_candidate_listed_first():
    name, scores = choose({'default': 0.5, 'other': 0.5, 'worse': 0.1}, [], lambda s, c: s)
    assert name == 'default' and scores == {'default': 0.5, 'other': 0.5, 'worse': 0.1}
    assert choose({'default': 0.5, 'better': 0.6}, [], lambda s, c: s)[0] == 'better'


def test_a_choice_is_made_without_the_reported_folds_data(folds):
    seen = []

    def evaluate(setting, chosen_on):
        sources = set()
        for case in chosen_on:
            sources |= set(case.chain.sources) | {d.source for d in case.stored}
        seen.append(sources)
        # A setting's score depends on the chains it sees: the choice is real.
        return setting * len(chosen_on)

    candidates = {'one': 1.0, 'two': 2.0}
    choices = unseen(folds, candidates, evaluate, count=4, primitives=3, seed=6)
    assert [(c.reported, c.chosen_on) for c in choices] == [('A', 'B'), ('B', 'A')]
    by_name = {f.name: {d.source for d in f.demos} for f in folds}
    for number, choice in enumerate(choices):
        looked_at = set().union(*seen[number * len(candidates):(number + 1) * len(candidates)])
        assert looked_at and not looked_at & by_name[choice.reported]
        assert looked_at <= by_name[choice.chosen_on]
        assert choice.chosen == 'two'
