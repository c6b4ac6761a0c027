"""Rotations: quaternions, matrices and rotation vectors agree with each other, in the conventions stated once."""
import math

import numpy as np
import pytest

from lfd_actions import rotations as rot

RNG = np.random.default_rng(11)


def random_quaternions(n):
    return rot.normalise_quaternions(RNG.normal(size=(n, 4)))


def test_the_product_of_quaternions_is_the_product_of_their_matrices():
    a, b = random_quaternions(2)
    product = rot.quaternion_multiply(a, b)
    np.testing.assert_allclose(rot.quaternion_to_matrix(product),
                               rot.quaternion_to_matrix(a) @ rot.quaternion_to_matrix(b), atol=1e-12)


def test_products_broadcast_over_rows():
    rows, one = random_quaternions(5), random_quaternions(1)[0]
    products = rot.quaternion_multiply(one, rows)
    assert products.shape == (5, 4)
    for row, product in zip(rows, products):
        np.testing.assert_allclose(product, rot.quaternion_multiply(one, row), atol=1e-15)


def test_the_conjugate_undoes_a_rotation():
    q = random_quaternions(3)
    np.testing.assert_allclose(rot.quaternion_multiply(q, rot.quaternion_conjugate(q)),
                               np.tile([0.0, 0.0, 0.0, 1.0], (3, 1)), atol=1e-12)


def test_normalising_leaves_a_zero_quaternion_zero():
    q = np.array([[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 3.0, 4.0]])
    np.testing.assert_allclose(rot.normalise_quaternions(q), [[0, 0, 0, 0], [0, 0, 0.6, 0.8]])


@pytest.mark.parametrize('angle', [0.0, 0.4, -2.5, math.pi])
def test_turns_about_the_vertical_agree(angle):
    """z_turn, rot_z and the exp maps name the same rotation."""
    np.testing.assert_allclose(rot.quaternion_to_matrix(rot.z_turn(angle)), rot.rot_z(angle), atol=1e-12)
    np.testing.assert_allclose(rot.rotation_matrix(np.array([0.0, 0.0, angle])), rot.rot_z(angle), atol=1e-12)


@pytest.mark.parametrize('turn, axis', [(rot.rot_x, 0), (rot.rot_y, 1), (rot.rot_z, 2)])
def test_turns_about_each_axis_are_active_and_right_handed(turn, axis):
    """A quarter turn about x takes y to z, about y takes z to x, about z takes x to y."""
    unit = np.eye(3)
    np.testing.assert_allclose(turn(math.pi / 2) @ unit[(axis + 1) % 3], unit[(axis + 2) % 3], atol=1e-12)
    vector = np.zeros(3)
    vector[axis] = 0.7
    np.testing.assert_allclose(turn(0.7), rot.rotation_matrix(vector), atol=1e-12)


def test_matrix_and_quaternion_convert_both_ways_in_every_branch():
    """Shepperd's method picks a branch by the largest diagonal term: turns of pi about x, y, z and a mix."""
    for q in [np.array([1.0, 0, 0, 0]), np.array([0, 1.0, 0, 0]), np.array([0, 0, 1.0, 0]),
              *random_quaternions(20)]:
        back = rot.matrix_to_quaternion(rot.quaternion_to_matrix(q))
        assert back[3] >= 0
        assert abs(abs(back @ q) - 1.0) < 1e-12  # q or -q


def test_quaternion_log_takes_the_shorter_way_and_exp_undoes_it():
    q = random_quaternions(6)
    np.testing.assert_allclose(rot.quaternion_log(q), rot.quaternion_log(-q), atol=1e-12)
    assert np.all(np.linalg.norm(rot.quaternion_log(q), axis=1) <= math.pi + 1e-12)
    back = rot.quaternion_exp(rot.quaternion_log(q))
    np.testing.assert_allclose(np.abs(np.sum(back * q, axis=1)), 1.0, atol=1e-12)


def test_the_quaternion_and_matrix_log_maps_agree():
    for q in random_quaternions(6):
        np.testing.assert_allclose(rot.quaternion_log(q), rot.rotation_vector(rot.quaternion_to_matrix(q)),
                                   atol=1e-6)


def test_rotation_angle_is_the_angle_between_two_matrices():
    a = rot.quaternion_to_matrix(random_quaternions(1)[0])
    assert rot.rotation_angle(a, a) == pytest.approx(0.0, abs=1e-6)
    assert rot.rotation_angle(a, rot.rotation_matrix(np.array([0.0, 0.3, 0.0])) @ a) == pytest.approx(0.3)


def test_axis_angle_matrix_turns_about_its_axis():
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    rotation = rot.axis_angle_matrix(axis, 1.1)
    np.testing.assert_allclose(rotation @ axis, axis, atol=1e-12)
    np.testing.assert_allclose(rot.rotation_vector(rotation), 1.1 * axis, atol=1e-9)


@pytest.mark.parametrize('direction', [np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.6, 0.8])])
def test_half_turn_takes_a_direction_to_its_opposite(direction):
    rotation = rot.half_turn(direction)
    np.testing.assert_allclose(rotation @ direction, -direction, atol=1e-12)
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)


def test_unwrapping_puts_neighbours_on_one_side():
    q = random_quaternions(10)
    flipped = q * np.where(np.arange(10) % 2 == 0, 1.0, -1.0)[:, None]
    unwrapped = rot.unwrap_quaternions(flipped)
    assert np.all(np.sum(unwrapped[1:] * unwrapped[:-1], axis=1) >= 0)
    np.testing.assert_allclose(np.abs(np.sum(unwrapped * q, axis=1)), 1.0, atol=1e-12)
