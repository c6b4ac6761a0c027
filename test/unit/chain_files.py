"""Files for the command line's tests of group recordings: a training set of synthetic
primitives, and two chains of them with their true boundaries in a sidecar."""
import numpy as np

from lfd_actions.classify.synthetic import make_demonstration
from lfd_actions.dataset import Demonstration, write_dataset
from lfd_actions.segment.chaining import chain
from lfd_actions.segment.group_evaluation import sidecar_path, write_boundaries

LABELS = ('lift', 'push', 'sweep', 'grasp')
SEQUENCES = (('lift', 'grasp'), ('push', 'lift', 'grasp'))


def primitive(label, rng):
    """A synthetic primitive at a quarter of its rate (short, so the tests stay fast)."""
    demo = make_demonstration(label, rng)
    return Demonstration(demo.samples[::4].copy(), label, 'synthetic')


def write_chain_files(folder, per_label: int, seed: int = 21):
    """``train.csv`` (``per_label`` of each label) and ``groups.csv`` (the chains, with
    their boundaries' sidecar) in ``folder``; their paths and the chains."""
    rng = np.random.default_rng(seed)
    train = str(folder / 'train.csv')
    write_dataset(train, [primitive(label, rng) for label in LABELS * per_label])
    chains = [chain([primitive(label, rng) for label in sequence], pauses=[1.0] * (len(sequence) - 1))
              for sequence in SEQUENCES]
    groups = str(folder / 'groups.csv')
    write_dataset(groups, [c.demo for c in chains])
    write_boundaries(sidecar_path(groups), [c.boundaries for c in chains])
    return {'train': train, 'groups': groups, 'folder': folder, 'chains': chains}
