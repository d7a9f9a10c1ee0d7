import numpy as np
import trimesh
from conftest import random_rotations

from partmorph.arap import ArapMorph
from partmorph.geometry import signed_volume


def _sphere():
    mesh = trimesh.creation.icosphere(subdivisions=3)
    return np.asarray(mesh.vertices), np.asarray(mesh.faces, dtype=np.int64)


def test_endpoints_are_the_source_and_target():
    V, F = _sphere()
    rng = np.random.default_rng(11)
    W = V * [1.0, 1.5, 0.7] + 0.05 * rng.normal(size=V.shape)
    morph = ArapMorph.prepare(V, W, F)
    frames = morph.frames(np.array([0.0, 1.0]))
    assert np.array_equal(frames[0], V) and np.array_equal(frames[1], W)
    # The solve itself reproduces the ends (the exact ends are not a patch).
    near = morph.frames(np.array([1e-12, 1.0 - 1e-12]))
    np.testing.assert_allclose(near[0], V, atol=1e-9)
    np.testing.assert_allclose(near[1], W, atol=1e-9)


def test_a_rigid_rotation_stays_rigid_and_keeps_its_volume():
    V, F = _sphere()
    V = V * [2.0, 1.0, 0.5]  # an ellipsoid, so a rotation is visible
    R = random_rotations(np.random.default_rng(12), 1)[0]
    angle = np.arccos((np.trace(R) - 1) / 2)
    morph = ArapMorph.prepare(V, V @ R.T + [1.0, 2.0, 3.0], F)
    alphas = np.linspace(0, 1, 6)
    frames = morph.frames(alphas)
    volume = signed_volume(V, F)
    from scipy.spatial.transform import Rotation

    axis = Rotation.from_matrix(R).as_rotvec()
    for alpha, frame in zip(alphas, frames, strict=True):
        assert abs(signed_volume(frame, F) - volume) < 1e-8 * volume
        expected = V @ Rotation.from_rotvec(alpha * axis).as_matrix().T
        expected += frame.mean(axis=0) - expected.mean(axis=0)
        np.testing.assert_allclose(frame, expected, atol=1e-8)
    assert angle > 0.3  # the test rotates for real


def test_linear_blending_shrinks_where_arap_does_not():
    V, F = _sphere()
    V = V * [2.0, 0.6, 0.6]
    c, s = np.cos(np.pi * 0.9), np.sin(np.pi * 0.9)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    W = V @ R.T
    volume = signed_volume(V, F)
    middle = ArapMorph.prepare(V, W, F).frames(np.array([0.5]))[0]
    linear = 0.5 * (V + W)
    assert abs(signed_volume(middle, F) - volume) < 1e-6 * volume
    assert signed_volume(linear, F) < 0.5 * volume


def test_an_unreferenced_vertex_and_a_zero_area_face_do_not_break_the_solve():
    V, F = _sphere()
    rng = np.random.default_rng(13)
    W = V * [1.0, 1.3, 0.8] + 0.02 * rng.normal(size=V.shape)
    # One vertex no face uses (it moves between its own two positions) and a
    # zero-area face, as in a mesh file with an unused point and a sliver.
    V2, W2 = np.vstack([V, [[5.0, 0, 0]]]), np.vstack([W, [[6.0, 2.0, 0]]])
    F2 = np.vstack([F, [[0, 0, 1]]])
    alphas = np.array([0.25, 0.5])
    frames = ArapMorph.prepare(V2, W2, F2).frames(alphas)
    assert np.isfinite(frames).all()
    plain = ArapMorph.prepare(V, W, F).frames(alphas)
    np.testing.assert_allclose(frames[:, : len(V)], plain, atol=1e-9)
    # The unused vertex goes straight from its source to its target position.
    np.testing.assert_allclose(frames[:, -1], [[5.25, 0.5, 0], [5.5, 1.0, 0]])
