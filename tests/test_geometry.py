import numpy as np
import pytest
from conftest import bent_tubes, random_rotations, tube

from partmorph.errors import PartmorphError
from partmorph.geometry import (
    deformation_gradients,
    face_areas,
    face_frames,
    face_normals,
    nearest_rotations,
    self_intersecting_faces,
    self_intersecting_pairs,
)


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


@pytest.mark.parametrize("scale", [1e-12, 1e8])
def test_deformation_gradients_do_not_depend_on_the_mesh_scale(scale):
    # The degenerate-face test was absolute: at 1e-12 every face was
    # degenerate, and the automatic parts changed with the unit.
    rng = np.random.default_rng(3)
    V0, F = tube(rings=4, sections=6)
    V0[F[0, 1]] = V0[F[0, 0]]  # face 0 has no area
    V = V0 + 0.05 * rng.normal(size=V0.shape)
    J = deformation_gradients(V0, V, F)
    scaled = deformation_gradients(scale * V0, scale * V, F)
    np.testing.assert_allclose(scaled[1:], J[1:], rtol=1e-9, atol=1e-9)
    # The degenerate face maps by its frame alone, at every scale; the
    # others are affine maps.
    np.testing.assert_array_equal(J[0], face_frames(V, F)[0])
    np.testing.assert_array_equal(scaled[0], face_frames(scale * V, F)[0])
    assert not np.allclose(J[1:], face_frames(V, F)[1:])


def test_self_intersecting_pairs_do_not_depend_on_the_mesh_scale():
    # libigl's search alone found false pairs at 1e-12 and at 1e6.
    V, F = tube(rings=24, sections=12)
    X, G, _ = bent_tubes(m=3)

    def pairs(W, H):  # in any order
        return np.unique(np.sort(self_intersecting_pairs(W, H)[0], axis=1), axis=0)

    for W, H in ((V, F), (X[1], G)):
        for scale in (2.0**-40, 1e-12, 1e-15, 3.7, 1e6):
            np.testing.assert_array_equal(pairs(scale * W, H), pairs(W, H))
    assert len(pairs(X[1], G)) > 0


def test_what_is_no_mesh_is_refused_before_libigl_reads_it():
    # libigl crashed the interpreter (out-of-bounds reads) or counted wrong.
    V, F = tube(rings=5, sections=6)
    n = len(V)
    nan = V.copy()
    nan[4, 2] = np.nan
    cases = [
        ((V[:, :2], F), r"vertices must be a non-empty \(n, 3\) array"),
        ((V.T, F), r"vertices must be a non-empty \(n, 3\) array"),
        ((V[:0], F), r"vertices must be a non-empty \(n, 3\) array"),
        ((V.astype(complex), F), r"real coordinates, got complex128"),
        ((nan, F), r"non-finite coordinates \(NaN or inf\) at vertex 4"),
        ((V, np.vstack([F, [0, 1, n]])), rf"face indices outside the {n} vertices"),
        ((V, np.vstack([F, [0, 1, -1]])), rf"face indices outside the {n} vertices"),
        ((V, np.hstack([F, F[:, :1]])), r"faces must be \(f, 3\) indices"),
        ((V, F.astype(float)), r"face indices must be integers, got float64"),
    ]
    for args, message in cases:
        with pytest.raises(PartmorphError, match=message):
            self_intersecting_faces(*args)
