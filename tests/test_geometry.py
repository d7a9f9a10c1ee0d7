import numpy as np
from conftest import random_rotations

from partmorph.geometry import face_areas, face_normals, nearest_rotations


def test_nearest_rotations_of_a_rotation_and_of_a_reflection():
    rng = np.random.default_rng(7)
    Q = random_rotations(rng, 20)
    stretch = np.diag([3.0, 2.0, 1.0])
    mirror = np.diag([1.0, 1.0, -1.0])
    # Q S is its own polar decomposition; the reflection Q M S is nearest Q
    # (the guard flips the direction of the smallest singular value back).
    for M in (Q @ stretch, Q @ mirror @ stretch):
        U, _, Vt = np.linalg.svd(M)
        R = nearest_rotations(U, Vt)
        np.testing.assert_allclose(R, Q, atol=1e-12)
        np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)


def test_face_normals_are_twice_the_area_along_the_normal():
    V = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 5.0]])
    F = np.array([[0, 1, 2], [0, 3, 1]])
    expected = np.array([[0.0, 0.0, 6.0], [0.0, 10.0, 0.0]])
    np.testing.assert_array_equal(face_normals(V, F), expected)
    batch = np.stack([V, 2 * V])
    np.testing.assert_array_equal(face_normals(batch, F), [expected, 4 * expected])
    np.testing.assert_array_equal(face_areas(batch, F), [[3.0, 5.0], [12.0, 20.0]])
