import numpy as np
import pytest
from conftest import random_rotations
from scipy.spatial.transform import Rotation

from partmorph.geometry import polar
from partmorph.rotations import (
    bezier_quaternions,
    continuous_quaternions,
    inverse_matrices,
    matrix_to_quaternion,
    polar_rotations,
    quaternion_to_matrix,
)


def _maps(rng, count, stretch=0.3):
    S = np.eye(3) + stretch * rng.normal(size=(count, 3, 3))
    S = S @ np.swapaxes(S, 1, 2)  # symmetric positive definite
    return random_rotations(rng, count) @ S


def test_polar_rotations_match_the_svd():
    rng = np.random.default_rng(1)
    J = _maps(rng, 500)
    R = polar_rotations(J)
    np.testing.assert_allclose(R, polar(J)[0], atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)


def test_flipped_and_degenerate_maps_get_the_guarded_svd_factor():
    rng = np.random.default_rng(2)
    J = _maps(rng, 30)
    J[:10] *= -1.0  # det < 0
    J[10:15] = 0.0  # no map at all
    J[15:20, :, 2] = 0.0  # rank 2
    R = polar_rotations(J)
    np.testing.assert_allclose(R, polar(J)[0], atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)


def test_polar_rotations_keep_the_batch_shape():
    J = _maps(np.random.default_rng(3), 12).reshape(3, 4, 3, 3)
    assert polar_rotations(J).shape == (3, 4, 3, 3)


def test_inverse_matrices():
    M = _maps(np.random.default_rng(4), 50)
    inverse, det = inverse_matrices(M)
    np.testing.assert_allclose(inverse @ M, np.broadcast_to(np.eye(3), M.shape),
                               atol=1e-10)  # fmt: skip
    np.testing.assert_allclose(det, np.linalg.det(M), rtol=1e-12)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 0.7, np.pi / 2, np.pi - 1e-7, np.pi])
def test_quaternions_round_trip_at_every_angle(angle):
    rng = np.random.default_rng(5)
    axes = rng.normal(size=(40, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    R = Rotation.from_rotvec(angle * axes).as_matrix()
    q = matrix_to_quaternion(R)
    expected = Rotation.from_matrix(R).as_quat()
    expected *= np.where(expected[:, 3:] < 0, -1.0, 1.0)
    # At pi, q and -q are both w = 0: compare up to sign.
    np.testing.assert_allclose(np.abs(q), np.abs(expected), atol=1e-12)
    np.testing.assert_allclose(quaternion_to_matrix(q), R, atol=1e-12)


def test_continuous_quaternions_turn_one_way_beyond_pi():
    # A quarter turn at a time about z: 0, 90, 180, 270 degrees.
    angles = np.radians([0, 90, 180, 270])
    q = matrix_to_quaternion(
        Rotation.from_rotvec(angles[:, None] * [0, 0, 1]).as_matrix()
    )
    chain = continuous_quaternions(q[:, None])[:, 0]
    assert np.all(np.sum(chain[1:] * chain[:-1], axis=1) > 0)
    # The Bezier curve of the chain is symmetric: half-way is 135 degrees,
    # the long way round, where the endpoints alone would say -45.
    middle = bezier_quaternions(chain[:, None], np.array([0.5]))[0, 0]
    turned = Rotation.from_quat(middle).as_rotvec()
    np.testing.assert_allclose(turned, [0, 0, np.radians(135)], atol=1e-12)


def test_bezier_quaternions_hit_the_ends_and_follow_the_geodesic_of_two():
    rng = np.random.default_rng(6)
    R = random_rotations(rng, 2)
    q = continuous_quaternions(matrix_to_quaternion(R)[:, None])
    alphas = np.array([0.0, 0.5, 1.0])
    curve = quaternion_to_matrix(bezier_quaternions(q, alphas))[:, 0]
    np.testing.assert_allclose(curve[0], R[0], atol=1e-12)
    np.testing.assert_allclose(curve[2], R[1], atol=1e-12)
    # With two controls the midpoint is the geodesic midpoint (slerp at 1/2).
    half = Rotation.from_matrix(R[0]) * Rotation.from_rotvec(
        0.5
        * (Rotation.from_matrix(R[0]).inv() * Rotation.from_matrix(R[1])).as_rotvec()
    )
    np.testing.assert_allclose(curve[1], half.as_matrix(), atol=1e-12)
