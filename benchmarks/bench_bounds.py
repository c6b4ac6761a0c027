#!/usr/bin/env python3
"""How tight the k-NN search's lower bounds are, and which alignments they let through.

For a few queries against N = 1000 warped copies of real demonstrations
(the scale set of ``bench_classifier.py``, same seed), it runs the pruned
search (direct orientation), then for every candidate computes its bounds
(envelope, reverse envelope, coarse at blocks of 32, 8 and 2 samples) and
its DTW cost. It prints how many alignments the search tried, how many
candidates have every bound at or under the final k-th distance (those it
must align, whatever the order), and the median ratio bound / cost among
them: the room left for tighter bounds and better ordering.

Usage: ./env.sh python benchmarks/bench_bounds.py [--queries 3] [--n 1000]
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_classifier import LABELLED, load, warped_copy  # noqa: E402

from lfd_actions.classify.bounds import lower_bounds  # noqa: E402
from lfd_actions.classify.classifier import KNeighborsDTW  # noqa: E402
from lfd_actions.classify.distance import DistanceWeights  # noqa: E402
from lfd_actions.classify.dtw import dtw_distance  # noqa: E402
from lfd_actions.classify.search import search  # noqa: E402

BLOCKS = (32, 8, 2)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--queries', type=int, default=3)
    parser.add_argument('--n', type=int, default=1000)
    arguments = parser.parse_args(argv)
    rng = np.random.default_rng(2016)  # as bench_classifier's scale worker
    base = load(LABELLED)
    order = rng.permutation(len(base))
    query_base = [base[i] for i in order[:50]]
    store_base = [base[i] for i in order[50:]]
    stored = [warped_copy(store_base[i % len(store_base)], rng, int(rng.integers(150, 251)))
              for i in range(arguments.n)]
    tests = [warped_copy(demo, rng, int(rng.integers(150, 251))) for demo in query_base]
    classifier = KNeighborsDTW(k=3).fit(stored)
    snapshot = classifier._snapshot
    k = classifier._k_for(snapshot)
    weights = DistanceWeights()
    print(f'N = {arguments.n}, k = {k}, band {classifier.band}, store blocks of {snapshot.block}')
    print(f"{'query':>5}{'tried':>7}{'must align':>12}"
          + ''.join(f'{"coarse " + str(b) + " lets":>17}' for b in BLOCKS[1:])
          + ''.join(f'{"coarse " + str(b) + "/cost":>16}' for b in BLOCKS)
          + f"{'cost/k-th':>11}")
    for number, demo in enumerate(tests[:arguments.queries]):
        query = classifier.prepare(demo).features
        _, distances, counters = search(snapshot, query, k, classifier._weights_array,
                                        classifier.band)
        kth = distances[-1]
        n = len(query)
        rows = []
        for item in snapshot.items:
            length = n + len(item.features)
            bounds = {block: lower_bounds(query, item.features, weights, classifier.band, block)
                      for block in BLOCKS}
            first = bounds[BLOCKS[0]]
            if max(first['envelope'], first['reverse_envelope'], first['coarse']) / length > kth:
                continue
            cost = dtw_distance(query, item.features, weights, classifier.band) / length
            rows.append([bounds[b]['coarse'] / length for b in BLOCKS] + [cost])
        table = np.array(rows)
        lets = [int((table[:, j] <= kth).sum()) for j in range(1, len(BLOCKS))]
        ratios = [float(np.median(table[:, j] / table[:, -1])) for j in range(len(BLOCKS))]
        print(f"{number:>5}{counters['alignments_tried']:>7}{len(table):>12}"
              + ''.join(f'{v:>17}' for v in lets) + ''.join(f'{r:>16.2f}' for r in ratios)
              + f'{float(np.median(table[:, -1] / kth)):>11.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
