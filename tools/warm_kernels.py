"""Compile every numba kernel into the disk cache (``make build`` runs it).

So that the first classification of a fresh install takes about as long
as any later one: compiling them all takes 10 to 15 s on this project's
2-core machine, loading them from the cache well under a second.
"""
import time

import numpy as np

from lfd_actions.classify.classifier import KNeighborsDTW, warm_up
from lfd_actions.classify.synthetic import make_dataset, make_demonstration
from lfd_actions.live.recogniser import warm_up as warm_up_live
from lfd_actions.segment.chaining import chain
from lfd_actions.segment.segmentation import segment_and_classify


def main() -> None:
    started = time.perf_counter()
    warm_up()  # the classifier's search and its bounds, with and without a band
    rng = np.random.default_rng(0)
    classifier = KNeighborsDTW().fit(make_dataset(2, seed=0))
    recording = chain([make_demonstration(label, rng) for label in ('lift', 'push')]).demo
    segment_and_classify(classifier, recording)  # the open-ended kernels of segmentation
    warm_up_live()  # the live recogniser's streaming kernel
    print(f'numba kernels compiled or loaded in {time.perf_counter() - started:.1f} s')


if __name__ == '__main__':
    main()
