import numpy as np
from conftest import random_rotations

from partmorph.geometry import nearest_rotations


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
