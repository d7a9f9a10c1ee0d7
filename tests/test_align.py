import numpy as np
import pytest
from conftest import random_rotations

from partmorph.align import _candidate_residuals, kabsch, rigid_alignment
from partmorph.errors import PartmorphError


def test_kabsch_recovers_a_known_rigid_motion():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(5, 50, 3))
    R_true = random_rotations(rng, 5)
    t_true = rng.normal(size=(5, 3)) * 10
    B = np.einsum("kij,knj->kni", R_true, A) + t_true[:, None]
    for k in range(5):
        R, t = kabsch(A[k], B[k])
        np.testing.assert_allclose(R, R_true[k], atol=1e-10)
        np.testing.assert_allclose(t, t_true[k], atol=1e-9)


def test_kabsch_never_returns_a_reflection():
    rng = np.random.default_rng(4)
    A = rng.normal(size=(30, 3))
    R, _ = kabsch(A, A * np.array([1, 1, -1]))  # a mirror image
    assert np.isclose(np.linalg.det(R), 1.0)


def test_alignment_leaves_the_reference_untouched_and_aligns_the_torso():
    rng = np.random.default_rng(5)
    base = rng.normal(size=(60, 3))
    R = random_rotations(rng, 4)
    X = np.einsum("kij,nj->kni", R, base) + rng.normal(size=(4, 1, 3))
    X[:, 40:] += rng.normal(scale=0.3, size=(4, 20, 3))  # non-rigid "limbs"
    torso = np.arange(40)
    Y, _, _ = rigid_alignment(X, torso, reference=2)
    assert np.array_equal(Y[2], X[2])
    np.testing.assert_allclose(
        Y[:, torso], np.broadcast_to(X[2, torso], (4, 40, 3)), atol=1e-9
    )


def test_back_to_front_flip_is_fixed_automatically():
    # A torso symmetric under a half turn about z, with its correspondence
    # swapped front to back in shape 1: Kabsch on the torso alone turns the
    # heavy limb to the wrong side; the whole-shape check must undo that.
    rng = np.random.default_rng(6)
    half = rng.normal(size=(20, 3)) * [2.0, 1.0, 3.0]
    turn = np.diag([-1.0, -1.0, 1.0])
    torso = np.concatenate([half, half @ turn.T])
    limb = rng.normal(size=(200, 3)) * 0.2 + [6.0, 0.0, 0.0]
    A = np.concatenate([torso, limb])
    B = A.copy()
    B[:40] = np.concatenate([half @ turn.T, half])  # same points, swapped labels
    Y, _, _ = rigid_alignment(np.stack([A, B]), np.arange(40), reference=0)
    assert np.abs(Y[1, 40:] - A[40:]).max() < 1e-9


def test_aligning_an_aligned_database_changes_nothing():
    rng = np.random.default_rng(7)
    X = rng.normal(size=(5, 40, 3))
    dominant = np.arange(20)
    Y, _, _ = rigid_alignment(X, dominant)
    Z, R, t = rigid_alignment(Y, dominant)
    assert np.array_equal(Z, Y)  # bit for bit: caches keyed by content still hit
    assert np.array_equal(R, np.broadcast_to(np.eye(3), R.shape))


def test_candidates_are_ranked_by_their_whole_shape_residuals():
    # The residuals up to a constant per shape: their differences are exact.
    rng = np.random.default_rng(7)
    X = rng.normal(size=(5, 40, 3)) + rng.normal(scale=20.0, size=(5, 1, 3))
    target = rng.normal(size=(40, 3))
    R, _ = np.linalg.qr(rng.normal(size=(5, 4, 3, 3)))
    t = rng.normal(size=(5, 4, 3))
    moved = np.einsum("mkij,mnj->mkni", R, X) + t[:, :, None]
    explicit = ((moved - target) ** 2).sum(axis=(2, 3))
    scored = _candidate_residuals(X, target, R, t)
    np.testing.assert_allclose(
        scored - scored[:, :1], explicit - explicit[:, :1], rtol=1e-9, atol=1e-9
    )


def test_point_sets_that_do_not_correspond_are_refused():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(6, 3))
    for P, Q in ((A, A[:5]), (A[:, :2], A[:, :2]), (A[:0], A[:0])):
        with pytest.raises(PartmorphError, match="corresponding"):
            kabsch(P, Q)
    with pytest.raises(PartmorphError, match="no vertices to align on"):
        rigid_alignment(A[None].repeat(2, axis=0), np.array([], dtype=int))
