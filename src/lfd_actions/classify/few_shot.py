"""Few-shot evaluation: train on N demonstrations per label, drawn at random, many times.

A lab member teaching a new primitive gives one or two demonstrations, not
twenty. ``few_shot`` measures that: each draw trains a fresh classifier on N
distinct recordings of every label, drawn from a pool (seeded), and tests on
the rest of the pool, or on given test demonstrations. Copies of a recording
(same time stamps and joint positions, ``classifier.content_key``) count as
one: never two of them in a training draw, never one in training and one in
the test, and none of the pool's copies of a test demonstration is drawn.

The draws depend only on the pool, N, the number of draws and the seed, so
other classifiers can be scored on the same draws (``draw_training``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np

from ..dataset import Demonstration
from .classifier import KNeighborsDTW, content_key
from .evaluation import Evaluation, Outcome

DRAWS = 20


def distinct_by_label(pool: Sequence[Demonstration]) -> Dict[str, List[int]]:
    """label -> indices into ``pool`` of its distinct recordings (the first of any copies)."""
    seen = set()
    groups: Dict[str, List[int]] = {}
    for index, demo in enumerate(pool):
        key = content_key(demo)
        if key in seen:
            continue
        seen.add(key)
        groups.setdefault(demo.label, []).append(index)
    return groups


def draw_training(pool: Sequence[Demonstration], n: int, draws: int = DRAWS,
                  seed: int = 0) -> List[List[int]]:
    """For each draw, the indices into ``pool`` of N distinct recordings per label.

    Raises ValueError when a label has fewer than N distinct recordings.
    """
    if n < 1:
        raise ValueError(f'the few-shot N must be at least 1, got {n}')
    if draws < 1:
        raise ValueError(f'the number of draws must be at least 1, got {draws}')
    groups = distinct_by_label(pool)
    short = sorted(label for label, indices in groups.items() if len(indices) < n)
    if short:
        raise ValueError(f'{n} demonstrations per label are drawn, but '
                         + ', '.join(f'{label} has {len(groups[label])}' for label in short))
    rng = np.random.default_rng(seed)
    return [sorted(int(i) for label in sorted(groups)
                   for i in rng.choice(groups[label], size=n, replace=False))
            for _ in range(draws)]


@dataclass
class FewShotResult:
    """Each draw's evaluation, and what they add up to."""

    n: int
    seed: int
    evaluations: List[Evaluation] = field(default_factory=list)
    training: List[List[str]] = field(default_factory=list)  # sources, per draw
    left_out: int = 0  # pool demonstrations left out as copies of test demonstrations

    @property
    def accuracies(self) -> List[float]:
        return [e.accuracy for e in self.evaluations]

    @property
    def mean_accuracy(self) -> float:
        return float(np.mean(self.accuracies)) if self.evaluations else 0.0

    @property
    def worst_accuracy(self) -> float:
        return min(self.accuracies, default=0.0)

    @property
    def best_accuracy(self) -> float:
        return max(self.accuracies, default=0.0)

    def labels(self) -> List[str]:
        return sorted({label for e in self.evaluations for label in e.labels()})

    def confusion(self) -> Dict[str, Dict[str, int]]:
        """true label -> predicted label -> count, summed over the draws."""
        labels = self.labels()
        table = {t: {p: 0 for p in labels} for t in labels}
        for evaluation in self.evaluations:
            for outcome in evaluation.outcomes:
                table[outcome.truth][outcome.result.label] += 1
        return table

    def summed(self) -> Evaluation:
        """Every draw's outcomes as one evaluation (the summed confusion's counts)."""
        first = self.evaluations[0] if self.evaluations else Evaluation()
        return Evaluation([o for e in self.evaluations for o in e.outcomes], first.k,
                          first.method, first.automatic_k)

    def as_json(self) -> dict:
        summed = self.summed()
        return {
            'few_shot': self.n,
            'seed': self.seed,
            'draws': len(self.evaluations),
            'mean_accuracy': self.mean_accuracy,
            'worst_accuracy': self.worst_accuracy,
            'best_accuracy': self.best_accuracy,
            'accuracy': summed.accuracy,
            'correct': summed.correct,
            'total': summed.total,
            'confusion': self.confusion(),
            'k': summed.k,
            'automatic_k': summed.automatic_k,
            'method': summed.method,
            'left_out_copies': self.left_out,
            'per_draw': [{'accuracy': e.accuracy, 'correct': e.correct, 'total': e.total,
                          'training': sources}
                         for e, sources in zip(self.evaluations, self.training)],
        }


def few_shot(make_classifier: Callable[[], KNeighborsDTW], pool: Sequence[Demonstration], n: int,
             draws: int = DRAWS, seed: int = 0, tests: Optional[Sequence[Demonstration]] = None,
             on_draw: Optional[Callable[[int, KNeighborsDTW, Evaluation], None]] = None,
             jobs: int = 1) -> FewShotResult:
    """Score fresh classifiers trained on N demonstrations per label, ``draws`` times.

    ``make_classifier()`` returns an unfitted classifier; ``tests`` None:
    each draw tests on the pool's demonstrations not drawn (nor copies of
    them). ``on_draw(index, classifier, evaluation)`` is called after each
    draw. Raises ValueError on a pool that cannot be drawn from, or a test
    demonstration that cannot be classified.
    """
    pool = list(pool)
    result = FewShotResult(n, seed)
    if tests is not None:
        test_keys = {content_key(demo) for demo in tests}
        kept = [demo for demo in pool if content_key(demo) not in test_keys]
        result.left_out = len(pool) - len(kept)
        pool = kept
    keys = [content_key(demo) for demo in pool]
    template = make_classifier()
    prepared_pool = [template.prepare(demo) for demo in pool]
    prepared_tests = None if tests is None else [template.prepare(demo) for demo in tests]
    for index, training in enumerate(draw_training(pool, n, draws, seed)):
        classifier = make_classifier()
        classifier.stored_ = [prepared_pool[i] for i in training]
        if prepared_tests is None:
            drawn = {keys[i] for i in training}
            chosen = [i for i in range(len(pool)) if keys[i] not in drawn]
            queries = [prepared_pool[i] for i in chosen]
        else:
            queries = prepared_tests
        evaluation = Evaluation(k=classifier.k_, method=classifier.method,
                                automatic_k=classifier.k is None)
        for query, answer in zip(queries, classifier.classify_many(queries, jobs=jobs)):
            evaluation.outcomes.append(Outcome(query.demo, query.demo.label, answer))
        result.evaluations.append(evaluation)
        result.training.append([pool[i].source for i in training])
        if on_draw is not None:
            on_draw(index, classifier, evaluation)
    return result


def explain_miss(classifier: KNeighborsDTW, outcome: Outcome) -> str:
    """Why a test demonstration was named wrong: its nearest stored demonstration,
    and the nearest of its true label (with its rank), for ``-v``."""
    ranked = classifier.kneighbors(outcome.demo, k=len(classifier))

    def named(rank: int) -> str:
        neighbour = ranked[rank]
        mirrored = ', mirrored' if neighbour.mirrored else ''
        return (f'{neighbour.label} {neighbour.source or "#" + str(neighbour.index)} '
                f'at {neighbour.distance:.4f}{mirrored}')

    text = (f'{outcome.demo.source}: true {outcome.truth}, predicted {outcome.result.label}; '
            f'nearest {named(0)}')
    right = [rank for rank, neighbour in enumerate(ranked) if neighbour.label == outcome.truth]
    if right:
        text += f'; nearest {outcome.truth}: {named(right[0]).split(" ", 1)[1]} (rank {right[0] + 1})'
    else:
        text += f'; no {outcome.truth} stored'
    return text
