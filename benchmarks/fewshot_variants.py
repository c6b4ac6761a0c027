"""What bench_fewshot.py compares the defaults with: feature variants and transformed copies.

``VARIANTS``: the travel features with one choice undone each (and two
alternatives tried and dropped), as functions of clean samples, with the
reflection that goes with each. ``TRANSFORMS``: a demonstration made
slower, faster, elsewhere about the base, with the hand turned, mirrored, or
with the hand open, from its samples: what a person expects not to change
its name.
"""
from __future__ import annotations

import os
import sys

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
sys.path.insert(0, os.path.join(ROOT, 'src'))

from lfd_actions.classify.features import (FINGER_OPENING, LATERAL, ORIENTATION,  # noqa: E402
                                           TOOL_VELOCITY, mirror_features, travel_features)
from lfd_actions.classify.features import FeatureOptions, features_from_samples  # noqa: E402
from lfd_actions.dataset import Demonstration  # noqa: E402
from lfd_actions.rotations import (normalise_quaternions, quaternion_conjugate,  # noqa: E402
                                   quaternion_multiply, quaternion_to_matrix, z_turn)

ARM = slice(1, 19, 3)
FINGERS = slice(19, 25, 3)
JOINT_VELOCITIES = slice(2, 26, 3)


def _in_frame(samples, angle):
    """Travel features seen from a frame at azimuth ``angle`` instead of the start's."""
    features = travel_features(samples)
    start = samples[0, 25:27]
    turn = np.arctan2(start[1], start[0]) - angle
    c, s = np.cos(turn), np.sin(turn)
    rotation = np.array([[c, -s], [s, c]])
    for columns in (slice(16, 18), slice(TOOL_VELOCITY.start, TOOL_VELOCITY.start + 2)):
        features[:, columns] = features[:, columns] @ rotation.T
    quarter = z_turn(turn)
    features[:, ORIENTATION] = quaternion_multiply(quaternion_multiply(quarter, features[:, ORIENTATION]),
                                                   quaternion_conjugate(quarter))
    return features


def base_frame(samples):
    return _in_frame(samples, 0.0)


def hand_frame(samples):
    axis = quaternion_to_matrix(normalise_quaternions(samples[:1, 28:32])[0])[:, 2]
    return _in_frame(samples, float(np.arctan2(axis[1], axis[0])))


def absolute_fingers(samples):
    features = travel_features(samples)
    features[:, 6:8] = samples[:, FINGERS]
    features[:, FINGER_OPENING] = 0.0
    return features


def joint_velocities(samples):
    features = travel_features(samples)
    features[:, 8:16] = samples[:, JOINT_VELOCITIES]
    return features


def with_joint_angles(samples):
    features = travel_features(samples)
    arm = np.unwrap(samples[:, ARM], axis=0)
    features[:, 0:6] = arm - arm[0]
    return features


def velocity_one_second(samples):
    features = travel_features(samples)
    features[:, TOOL_VELOCITY] /= 10.0
    return features


def amplitude_normalised(samples, extent=0.25, floor=0.05):
    features = travel_features(samples)
    reach = float(np.max(np.linalg.norm(features[:, 16:19], axis=1)))
    scale = extent / reach if reach > floor else 1.0
    features[:, 16:19] *= scale
    features[:, TOOL_VELOCITY] *= scale
    return features


def _mirror_joints(features):
    mirrored = features.copy()
    mirrored[:, [LATERAL[0], ORIENTATION.start, ORIENTATION.start + 2, 0, 8]] *= -1.0
    return mirrored


def joints(samples):
    return features_from_samples(samples, FeatureOptions(representation='joints', drop_stale_first=False))


# name: (features of clean samples, their reflection or None, k (None: automatic))
VARIANTS = {
    'previous defaults (joints features, k = 3)': (joints, None, 3),
    'joints features, automatic k': (joints, None, None),
    'defaults (travel, mirror, automatic k)': (travel_features, mirror_features, None),
    'k = 3 always': (travel_features, mirror_features, 3),
    'no mirror': (travel_features, None, None),
    'base frame (no start frame), no mirror': (base_frame, None, None),
    'absolute fingers (no closing/opening)': (absolute_fingers, mirror_features, None),
    'recorded joint velocities (no tool velocity)': (joint_velocities, _mirror_joints, None),
    'joint angles too (weight 0.3)': (with_joint_angles, _mirror_joints, None),
    'tool velocity counted over 1 s, not 10 s': (velocity_one_second, mirror_features, None),
    'tried: hand frame (the tool axis heading)': (hand_frame, mirror_features, None),
    'tried: travel scaled to 0.25 m': (amplitude_normalised, mirror_features, None),
}


def _with(demo, samples):
    return Demonstration(samples, demo.label, demo.source)


def _retimed(demo, factor):
    samples = demo.samples.copy()
    samples[:, 0] = samples[0, 0] + factor * (samples[:, 0] - samples[0, 0])
    samples[:, JOINT_VELOCITIES] /= factor
    return _with(demo, samples)


def _about_base(demo, angle=np.radians(40.0)):
    samples = demo.samples.copy()
    c, s = np.cos(angle), np.sin(angle)
    samples[:, 25:28] = demo.samples[:, 25:28] @ np.array([[c, s, 0], [-s, c, 0], [0, 0, 1.0]])
    samples[:, 28:32] = quaternion_multiply(z_turn(angle), normalise_quaternions(demo.samples[:, 28:32]))
    samples[:, 1] += angle
    return _with(demo, samples)


def _hand_turned(demo, angle=np.radians(90.0)):
    samples = demo.samples.copy()
    samples[:, 28:32] = quaternion_multiply(normalise_quaternions(demo.samples[:, 28:32]),
                                            z_turn(angle))
    samples[:, 16] += angle  # the last joint turns the hand about its axis
    return _with(demo, samples)


def _mirrored(demo):
    """Reflected in the base's x-z plane (joint 1 and its velocity negated: the
    rest of the arm's joints have no exact mirror image)."""
    samples = demo.samples.copy()
    samples[:, 26] *= -1.0
    q = normalise_quaternions(demo.samples[:, 28:32])
    samples[:, 28:32] = np.column_stack([-q[:, 0], q[:, 1], -q[:, 2], q[:, 3]])
    samples[:, 1] *= -1.0
    samples[:, 2] *= -1.0
    return _with(demo, samples)


def _hand_open(demo):
    if demo.label == 'grasp':
        return demo
    samples = demo.samples.copy()
    samples[:, FINGERS] = 0.0
    return _with(demo, samples)


TRANSFORMS = {
    'as recorded': lambda demo: demo,
    'twice as slow': lambda demo: _retimed(demo, 2.0),
    'twice as fast': lambda demo: _retimed(demo, 0.5),
    'turned 40 deg about the base': _about_base,
    'hand turned 90 deg': _hand_turned,
    'mirrored left for right': _mirrored,
    'hand open (but grasps)': _hand_open,
}
