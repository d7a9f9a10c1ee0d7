"""Rigid alignment of every shape on the dominant part (Kabsch / Horn)."""

from __future__ import annotations

import numpy as np

from .errors import PartmorphError
from .geometry import nearest_rotations


def kabsch(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Optimal rotations and translations mapping point sets A onto B.

    Parameters
    ----------
    A : (..., k, 3) source points (a batch of point sets is allowed).
    B : (k, 3) or (..., k, 3) corresponding target points.

    Returns
    -------
    R : (..., 3, 3) proper rotations (det +1, the reflection guard).
    t : (..., 3) translations, so that ``A @ R.T + t`` best fits B in the
        least-squares sense.

    Raises
    ------
    PartmorphError : A and B are not sets of k >= 1 corresponding 3-D points.
    """
    A, B = np.asarray(A), np.asarray(B)
    if (
        A.ndim < 2
        or A.shape[-2:] != B.shape[-2:]
        or A.shape[-1] != 3
        or not A.shape[-2]
    ):
        raise PartmorphError(
            f"kabsch needs corresponding (k, 3) point sets, got {A.shape} and {B.shape}"
        )
    ca, cb = A.mean(axis=-2), B.mean(axis=-2)
    H = np.swapaxes(A - ca[..., None, :], -1, -2) @ (B - cb[..., None, :])
    U, _, Vt = np.linalg.svd(H)
    # The rotation nearest H^T = V S U^T.
    R = nearest_rotations(np.swapaxes(Vt, -1, -2), np.swapaxes(U, -1, -2))
    t = cb - np.einsum("...ij,...j->...i", R, ca)
    return R, t


def _half_turns(P: np.ndarray) -> np.ndarray:
    """(4, 3, 3) identity and the 180-degree turns about P's principal axes."""
    C = P - P.mean(axis=0)
    _, _, Vt = np.linalg.svd(C, full_matrices=False)
    turns = [np.eye(3)]
    for axis in Vt:
        turns.append(2.0 * np.outer(axis, axis) - np.eye(3))
    return np.stack(turns)


def rigid_alignment(
    X: np.ndarray, dominant_vertices: np.ndarray, reference: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Align every shape rigidly onto the reference shape's dominant part.

    Parameters
    ----------
    X : (m, n, 3) database vertices.
    dominant_vertices : (k,) indices of the dominant part's vertices.
    reference : index of the shape the others are aligned to; it is returned
        unchanged (its transform is exactly the identity), as is every shape
        that is already aligned to within 1e-12.

    Returns
    -------
    Y : (m, n, 3) aligned vertices, ``Y[i] = X[i] @ R[i].T + t[i]``.
    R : (m, 3, 3) rotations.
    t : (m, 3) translations.

    Notes
    -----
    A near-symmetric torso can be matched back to front. Besides the Kabsch
    solution we try it composed with the half turns about the reference
    torso's principal axes and keep, per shape, the candidate with the
    smallest whole-shape residual (the paper fixed such flips by hand).
    """
    if len(dominant_vertices) == 0:
        raise PartmorphError("the dominant part has no vertices to align on")
    m = X.shape[0]
    target = X[reference]
    R, t = kabsch(X[:, dominant_vertices], target[dominant_vertices])
    # Candidate c: x -> T_c (R x + t - c) + c, with T_c a half turn about the
    # reference torso's centroid c.
    c = target[dominant_vertices].mean(axis=0)
    turns = _half_turns(target[dominant_vertices])
    Rc = turns[None] @ R[:, None]  # (m, 4, 3, 3)
    tc = np.einsum("kij,mj->mki", turns, t - c) + c  # (m, 4, 3)
    best = np.argmin(_candidate_residuals(X, target, Rc, tc), axis=1)
    R, t = Rc[np.arange(m), best], tc[np.arange(m), best]
    # Shapes already aligned (the reference; every shape of a database that
    # was aligned before, such as an augmented one) stay bit for bit.
    scale = np.abs(target).max()
    still = (np.abs(R - np.eye(3)).max(axis=(1, 2)) < 1e-12) & (
        np.abs(t).max(axis=1) < 1e-12 * scale
    )
    still[reference] = True
    R[still], t[still] = np.eye(3), np.zeros(3)
    Y = np.einsum("mij,mnj->mni", R, X) + t[:, None, :]
    Y[still] = X[still]
    return Y, R, t


def _candidate_residuals(
    X: np.ndarray, target: np.ndarray, R: np.ndarray, t: np.ndarray
) -> np.ndarray:
    """(m, c) the whole-shape residuals ``sum_v |R[i, k] X[i, v] + t[i, k] -
    target[v]|^2`` of c candidate motions per shape, up to a constant per
    shape, without moving any shape c times.

    About the centroids x0 of X[i] and y0 of the target, with x' = x - x0
    and y' = y - y0, the residual is |x'|^2 + |y'|^2 - 2 tr(R M) + n |R x0
    + t - y0|^2 with M = sum_v x'_v y'_v^T: only the last two terms depend
    on the candidate, and M is one (3, 3) per shape.

    Parameters
    ----------
    X : (m, n, 3) shapes. target : (n, 3) the shape they are fitted to.
    R : (m, c, 3, 3) rotations. t : (m, c, 3) translations.
    """
    x0 = X.mean(axis=1)  # (m, 3)
    y0 = target.mean(axis=0)
    # Centring the target alone centres the sum (and copies no shape).
    M = np.swapaxes(X, 1, 2) @ (target - y0)  # (m, 3, 3)
    trace = np.einsum("mkij,mji->mk", R, M)
    offset = np.einsum("mkij,mj->mki", R, x0) + t - y0
    return len(target) * (offset**2).sum(axis=2) - 2.0 * trace
