"""Small builders of demonstrations and dataset lines for the tests."""
import numpy as np

from lfd_actions.classify.synthetic import make_demonstration
from lfd_actions.dataset import Demonstration, VALUES_PER_SAMPLE


def random_demonstration(rng, n=20, label='lift', start_time=1.4e9):
    """A demonstration with plausible ranges in every column."""
    samples = rng.normal(size=(n, VALUES_PER_SAMPLE))
    samples[:, 0] = start_time + np.arange(n) / 40.0
    # the hand moves a few millimetres per sample, as a real arm does
    samples[:, 25:28] = 0.3 + np.cumsum(rng.normal(scale=0.002, size=(n, 3)), axis=0)
    quaternions = rng.normal(size=(n, 4))
    samples[:, 28:32] = quaternions / np.linalg.norm(quaternions, axis=1, keepdims=True)
    return Demonstration(samples, label)


def line_of(numbers, label):
    """A dataset line as the C++ tool wrote it: numbers, then ',label'."""
    return ','.join(numbers) + ',' + label


def primitive(label, rng):
    """A synthetic primitive at 10 Hz (every 4th sample): the searches stay fast."""
    demo = make_demonstration(label, rng)
    return Demonstration(demo.samples[::4].copy(), label, 'synthetic')
