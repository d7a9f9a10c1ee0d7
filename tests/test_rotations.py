import numpy as np
import pytest
from conftest import random_rotations
from scipy.spatial.transform import Rotation

from partmorph.geometry import polar
from partmorph.rotations import (
    NEWTON_BLOCK,
    bezier_entries,
    continuous_quaternions,
    entries,
    inverse_entries,
    matrices,
    multiply_entries,
    polar_rotation_entries,
    quaternion_entries,
    rotation_entries,
    transpose_entries,
)


def _maps(rng, count, stretch=0.3):
    S = np.eye(3) + stretch * rng.normal(size=(count, 3, 3))
    S = S @ np.swapaxes(S, 1, 2)  # symmetric positive definite
    return random_rotations(rng, count) @ S


def _polar(J):
    return matrices(polar_rotation_entries(entries(J)))


def test_entries_round_trip_and_the_algebra_matches_numpy():
    rng = np.random.default_rng(0)
    A, B = rng.normal(size=(2, 4, 5, 3, 3))
    assert np.array_equal(matrices(entries(A)), A)
    np.testing.assert_allclose(
        matrices(multiply_entries(entries(A), entries(B))), A @ B, atol=1e-14
    )
    np.testing.assert_array_equal(
        matrices(transpose_entries(entries(A))), np.swapaxes(A, -1, -2)
    )
    # A strided output view receives entry (i, j) in out[i, j].
    out = np.empty((5, 4, 3, 3)).transpose(2, 3, 1, 0)  # (3, 3, 4, 5), strided
    multiply_entries(entries(A), entries(B), out=out)
    np.testing.assert_allclose(out.transpose(2, 3, 0, 1), A @ B, atol=1e-14)
    inverse, det = inverse_entries(entries(A))
    np.testing.assert_allclose(matrices(inverse), np.linalg.inv(A), rtol=1e-9)
    np.testing.assert_allclose(det, np.linalg.det(A), rtol=1e-12)


def test_polar_rotations_match_the_svd():
    rng = np.random.default_rng(1)
    # More than two blocks, the last one partial.
    J = _maps(rng, 2 * NEWTON_BLOCK + 500)
    R = _polar(J)
    np.testing.assert_allclose(R, polar(J)[0], atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)


def test_flipped_and_degenerate_maps_get_the_guarded_svd_factor():
    rng = np.random.default_rng(2)
    J = _maps(rng, NEWTON_BLOCK + 30)
    J[:10] *= -1.0  # det < 0
    J[10:15] = 0.0  # no map at all
    J[15:20, :, 2] = 0.0  # rank 2
    J[-5:] *= -1.0  # in the second block too
    R = _polar(J)
    np.testing.assert_allclose(R, polar(J)[0], atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)


def test_polar_rotations_keep_the_batch_shape():
    J = _maps(np.random.default_rng(3), 12).reshape(3, 4, 3, 3)
    assert _polar(J).shape == (3, 4, 3, 3)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 0.7, np.pi / 2, np.pi - 1e-7, np.pi])
def test_quaternions_round_trip_at_every_angle(angle):
    rng = np.random.default_rng(5)
    axes = rng.normal(size=(40, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    R = Rotation.from_rotvec(angle * axes).as_matrix()
    q = quaternion_entries(entries(R))
    expected = Rotation.from_matrix(R).as_quat()
    expected *= np.where(expected[:, 3:] < 0, -1.0, 1.0)
    # At pi, q and -q are both w = 0: compare up to sign.
    np.testing.assert_allclose(np.abs(q.T), np.abs(expected), atol=1e-12)
    np.testing.assert_allclose(matrices(rotation_entries(q)), R, atol=1e-12)
    # Unnormalised quaternions give the same rotations.
    np.testing.assert_allclose(matrices(rotation_entries(3.0 * q)), R, atol=1e-12)


def test_continuous_quaternions_turn_one_way_beyond_pi():
    # A quarter turn at a time about z: 0, 90, 180, 270 degrees.
    angles = np.radians([0, 90, 180, 270])
    R = Rotation.from_rotvec(angles[:, None] * [0, 0, 1]).as_matrix()
    chain = continuous_quaternions(quaternion_entries(entries(R))[:, :, None])
    assert np.all(np.sum(chain[:, 1:] * chain[:, :-1], axis=0) > 0)
    # The Bezier curve of the chain is symmetric: half-way is 135 degrees,
    # the long way round, where the endpoints alone would say -45.
    middle = bezier_entries(chain.transpose(0, 2, 1), np.array([0.5]))[:, 0, 0]
    turned = Rotation.from_quat(middle / np.linalg.norm(middle)).as_rotvec()
    np.testing.assert_allclose(turned, [0, 0, np.radians(135)], atol=1e-12)


def test_bezier_quaternions_hit_the_ends_and_follow_the_geodesic_of_two():
    rng = np.random.default_rng(6)
    R = random_rotations(rng, 2)
    q = continuous_quaternions(quaternion_entries(entries(R))[:, :, None])
    curve = matrices(
        rotation_entries(bezier_entries(q.transpose(0, 2, 1), [0.0, 0.5, 1.0]))
    )[0]
    np.testing.assert_allclose(curve[0], R[0], atol=1e-12)
    np.testing.assert_allclose(curve[2], R[1], atol=1e-12)
    # With two controls the midpoint is the geodesic midpoint (slerp at 1/2).
    half = Rotation.from_matrix(R[0]) * Rotation.from_rotvec(
        0.5
        * (Rotation.from_matrix(R[0]).inv() * Rotation.from_matrix(R[1])).as_rotvec()
    )
    np.testing.assert_allclose(curve[1], half.as_matrix(), atol=1e-12)
