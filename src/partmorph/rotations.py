"""Small-matrix algebra in bulk: products, inverses, polar decomposition, quaternions.

The interpolation decomposes and rebuilds tens of thousands of per-face 3 x 3
maps per query; a per-matrix LAPACK call (``numpy.linalg.svd``) costs more
than the whole rest of a frame, and so do the temporaries of stacked
``(N, 3, 3)`` products. The work is therefore done on *entry-major* arrays:
``E`` of shape (9, ...) holds the entries of many row-major 3 x 3 matrices,
``E[3 * i + j]`` being entry (i, j) of all of them, so that every operation
is a few contiguous vector operations. `entries` and `matrices` convert from
and to stacked (..., 3, 3) matrices.

Quaternions are stored scalar last, ``(x, y, z, w)``, as in
``scipy.spatial.transform.Rotation``; entry-major quaternions are (4, ...).
"""

from __future__ import annotations

import numpy as np

from .bezier import bernstein_basis
from .geometry import nearest_rotations


def entries(M: np.ndarray) -> np.ndarray:
    """(9, ...) entry-major copy of (..., 3, 3) matrices."""
    M = np.asarray(M, dtype=np.float64)
    return np.ascontiguousarray(np.moveaxis(M.reshape(*M.shape[:-2], 9), -1, 0))


def matrices(E: np.ndarray) -> np.ndarray:
    """(..., 3, 3) matrices of (9, ...) entries."""
    return np.moveaxis(E, 0, -1).reshape(*E.shape[1:], 3, 3)


def multiply_entries(
    A: np.ndarray, B: np.ndarray, out: np.ndarray | None = None
) -> np.ndarray:
    """Products A B of entry-major matrices (shapes broadcast after the 9).

    Parameters
    ----------
    A : (9, ...) entries.
    B : (9, ...) entries, or a sequence of nine arrays (...) (views of a
        symmetric matrix's six entries, say).
    out : optional (3, 3, ...) array (a view is fine) that receives entry
        (i, j) in ``out[i, j]``; by default a new (9, ...) array.

    Returns
    -------
    `out`, or the (9, ...) product.
    """
    shape = np.broadcast_shapes(A.shape, (9, *np.shape(B[0])))
    result = np.empty(shape) if out is None else out
    rows = result.reshape(3, 3, *shape[1:]) if out is None else out
    scratch = np.empty(shape[1:])
    for i in range(3):
        for j in range(3):
            row = rows[i, j]
            np.multiply(A[3 * i], B[j], out=row)
            for k in (1, 2):
                np.multiply(A[3 * i + k], B[3 * k + j], out=scratch)
                row += scratch
    return result


def transpose_entries(E: np.ndarray) -> np.ndarray:
    """Transposes of entry-major matrices (a view)."""
    return E[[0, 3, 6, 1, 4, 7, 2, 5, 8]]


def _cofactors(m: np.ndarray, out: np.ndarray) -> None:
    """Cofactors of entry-major matrices, written into `out`:
    ``cof(M) = det(M) M^-T``."""
    pairs = (
        (4, 8, 5, 7), (5, 6, 3, 8), (3, 7, 4, 6),
        (2, 7, 1, 8), (0, 8, 2, 6), (1, 6, 0, 7),
        (1, 5, 2, 4), (2, 3, 0, 5), (0, 4, 1, 3),
    )  # fmt: skip
    scratch = np.empty_like(out[0])
    for row, (a, b, c, d) in enumerate(pairs):
        np.multiply(m[a], m[b], out=out[row])
        np.multiply(m[c], m[d], out=scratch)
        out[row] -= scratch


def inverse_entries(E: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverses and determinants of entry-major matrices (cofactor formula).

    Returns
    -------
    inverse : (9, ...); inf or nan where the determinant is 0.
    det : (...) determinants.
    """
    C = np.empty(E.shape)
    _cofactors(E, C)
    det = E[0] * C[0] + E[1] * C[1] + E[2] * C[2]
    with np.errstate(divide="ignore", invalid="ignore"):
        inverse = transpose_entries(C) / det  # M^-1 = cof(M)^T / det
    return inverse, det


def _newton(
    Y: np.ndarray, C: np.ndarray, d: np.ndarray, iterations: int, tol: float
) -> np.ndarray:
    """Scaled Newton steps on (9, N) matrices Y with cofactors C and
    determinants d, each matrix until its error is about `tol`; the result is
    written into Y (C and d are scratch).

    The convergence is quadratic: a step that moves no entry by more than
    sqrt(tol) leaves an error of about tol (half its square), so that matrix
    is done without a further step to confirm it."""
    out = Y
    active = np.arange(Y.shape[1])  # the columns of `out` still iterating
    Z, scratch = np.empty_like(Y), np.empty_like(Y)
    step = np.sqrt(tol)
    for _ in range(iterations):
        g = np.cbrt(d)  # d > 0 throughout: the iteration keeps det X > 0
        np.multiply(Y, 0.5 / g, out=Z)
        np.multiply(C, 0.5 * g / d, out=scratch)
        Z += scratch
        np.subtract(Z, Y, out=scratch)
        np.abs(scratch, out=scratch)
        moving = scratch.max(axis=0) >= step
        Y, Z = Z, Y
        if not moving.all():  # the converged ones are done: set them aside
            out[:, active[~moving]] = Y[:, ~moving]
            active = active[moving]
            Y, C, d = Y[:, moving], C[:, moving], d[moving]
            Z, scratch = np.empty_like(Y), np.empty_like(Y)
        if not len(active):
            return out
        _cofactors(Y, C)
        np.multiply(Y[0], C[0], out=d)
        d += Y[1] * C[1]
        d += Y[2] * C[2]
    out[:, active] = Y
    return out


NEWTON_BLOCK = 8192
"""`polar_rotation_entries` iterates on this many matrices at a time, so
that a block's buffers (a few of 9 x 8192 floats) stay in the cache."""


def polar_rotation_entries(
    E: np.ndarray, iterations: int = 20, tol: float = 1e-14
) -> np.ndarray:
    """Rotation factors R of the polar decompositions J = R S, entry-major.

    Parameters
    ----------
    E : (9, ...) entries of the maps J.
    iterations : at most this many Newton steps.
    tol : the accuracy of a matrix's entries when it is done (`_newton`).

    Returns
    -------
    (9, ...) entries of proper rotations (det +1). For det J > 0 this is the
    unique orthogonal polar factor; maps with det J <= 0 (flipped or
    degenerate) get the nearest proper rotation, ``U diag(1, 1, det(U V^T))
    V^T`` from the SVD, as `geometry.polar` gives.

    Notes
    -----
    Newton's iteration ``X <- (g X + X^-T / g) / 2`` with Higham's
    determinant scaling ``g = |det X|^(-1/3)`` converges quadratically to the
    orthogonal factor of every non-singular X, in a few steps for the near
    rotations the interpolation decomposes; ``X^-T = cof(X) / det X`` is
    written with products of entries.
    """
    shape = E.shape
    M = np.array(E, dtype=np.float64).reshape(9, -1)
    C = np.empty_like(M)
    _cofactors(M, C)
    det = M[0] * C[0] + M[1] * C[1] + M[2] * C[2]
    size = np.einsum("kn,kn->n", M, M) ** 1.5
    good = det > 1e-12 * np.maximum(size, 1e-300)
    everything = bool(good.all())
    # Work in place on preallocated buffers: fresh temporaries of this size
    # cost more (page faults) than the arithmetic.
    Y = M if everything else M[:, good]
    C = C if everything else C[:, good]
    d = det if everything else det[good]
    for start in range(0, Y.shape[1], NEWTON_BLOCK):
        block = slice(start, start + NEWTON_BLOCK)
        _newton(Y[:, block], C[:, block], d[block], iterations, tol)
    if everything:
        return Y.reshape(shape)
    out = np.empty_like(M)
    out[:, good] = Y
    # Flipped or degenerate maps: the SVD's guarded factor.
    U, _, Vt = np.linalg.svd(matrices(M[:, ~good]))
    out[:, ~good] = entries(nearest_rotations(U, Vt))
    return out.reshape(shape)


def quaternion_entries(E: np.ndarray) -> np.ndarray:
    """(4, ...) unit quaternions (x, y, z, w), w >= 0, of entry-major rotations.

    Notes
    -----
    Shepperd's method: of the four candidate formulas, each matrix uses the
    one whose denominator is largest, which keeps it accurate for every
    angle.
    """
    shape = E.shape[1:]
    m = np.asarray(E, dtype=np.float64).reshape(9, -1)
    diagonal = np.stack([m[0], m[4], m[8], m[0] + m[4] + m[8]])
    pick = np.argmax(diagonal, axis=0)
    q = np.empty((4, m.shape[1]))
    # Per case: the component it computes first from the diagonal (with the
    # signs of m00, m11, m22), then the others as (component, entry, entry):
    # sums of the symmetric pair for x, y, z, differences for w.
    formulas = (
        (0, (1, -1, -1), ((1, 1, 3), (2, 2, 6), (3, 7, 5))),  # x largest
        (1, (-1, 1, -1), ((0, 1, 3), (2, 5, 7), (3, 2, 6))),  # y largest
        (2, (-1, -1, 1), ((0, 2, 6), (1, 5, 7), (3, 3, 1))),  # z largest
        (3, (1, 1, 1), ((0, 7, 5), (1, 2, 6), (2, 3, 1))),  # w largest
    )
    for case, (first, signs, others) in enumerate(formulas):
        sel = np.flatnonzero(pick == case)
        if len(sel) == 0:
            continue
        k = m[:, sel]
        s = 2.0 * np.sqrt(np.maximum(1.0 + np.array(signs) @ k[[0, 4, 8]], 1e-300))
        q[first, sel] = 0.25 * s
        for index, plus, minus in others:
            combine = k[plus] - k[minus] if 3 in (first, index) else k[plus] + k[minus]
            q[index, sel] = combine / s
    q *= np.where(q[3] < 0, -1.0, 1.0)
    q /= np.sqrt(np.einsum("kn,kn->n", q, q))
    return q.reshape(4, *shape)


def rotation_entries(q: np.ndarray) -> np.ndarray:
    """(9, ...) entry-major rotations of (4, ...) non-zero quaternions
    (x, y, z, w), normalised first."""
    q = np.asarray(q, dtype=np.float64)
    x, y, z, w = q.reshape(4, -1)
    s = 2.0 / (x * x + y * y + z * z + w * w)
    R = np.empty((9, len(x)))
    xs, ys, zs = x * s, y * s, z * s
    # Into R and two reused buffers: a fresh temporary per product costs
    # more (page faults) than the arithmetic.
    a, b = np.empty_like(x), np.empty_like(x)
    np.multiply(z, zs, out=a)  # zz
    np.multiply(y, ys, out=R[0])
    R[0] += a  # yy + zz
    np.multiply(x, xs, out=R[4])
    R[4] += a  # xx + zz
    np.multiply(y, ys, out=a)  # yy
    np.multiply(x, xs, out=R[8])
    R[8] += a  # xx + yy
    for d in (0, 4, 8):
        np.subtract(1.0, R[d], out=R[d])
    # Off the diagonal: (i, j) and (j, i) are the symmetric product plus and
    # minus w times the third axis.
    for i, j, u, v, left, right in ((1, 3, x, ys, w, zs), (2, 6, x, zs, w, ys),
                                    (5, 7, y, zs, w, xs)):  # fmt: skip
        np.multiply(u, v, out=a)
        np.multiply(left, right, out=b)
        if i == 2:  # xz + wy, xz - wy
            np.add(a, b, out=R[i])
            np.subtract(a, b, out=R[j])
        else:  # xy - wz, xy + wz; yz - wx, yz + wx
            np.subtract(a, b, out=R[i])
            np.add(a, b, out=R[j])
    return R.reshape(9, *q.shape[1:])


def continuous_quaternions(q: np.ndarray) -> np.ndarray:
    """Signs chosen along a chain so that consecutive quaternions agree.

    Parameters
    ----------
    q : (4, c, ...) entry-major quaternions, the chain (a path's c shapes)
        on the second axis.

    Returns
    -------
    The same rotations, each with the sign nearer its predecessor's
    (non-negative dot product). Every step of the chain is then its shorter
    turn, however far the chain turns in all: a part that turns by 270
    degrees in three steps keeps turning one way.
    """
    q = np.array(q, dtype=np.float64, copy=True)
    for i in range(1, q.shape[1]):
        dot = np.sum(q[:, i] * q[:, i - 1], axis=0)
        q[:, i] *= np.where(dot < 0, -1.0, 1.0)
    return q


def bezier_entries(
    E: np.ndarray, alphas: np.ndarray, out: np.ndarray | None = None
) -> np.ndarray:
    """Bezier curves (Eq. 3) of entry-major controls, the controls last.

    Parameters
    ----------
    E : (k, ..., c) k entries (4 of a quaternion, 9 of a matrix, or both
        side by side) of c
        control points each, e.g. a path's c shapes; quaternions
        sign-continuous along the controls (`continuous_quaternions`).
    alphas : (T,) times in [0, 1].
    out : optional (k, ..., T) array (a view is fine) that receives them.

    Returns
    -------
    (k, ..., T) the Bernstein combinations; alpha = 0 and 1 give the first
    and last controls exactly.

    Notes
    -----
    Of quaternions, this is a Bezier curve on the rotation group once
    normalised (`rotation_entries` normalises): it follows De Casteljau's
    slerp construction closely when consecutive controls are near, as they
    are along a shortest path through the database, at a fraction of its
    cost, and a chain that turns beyond pi in short steps keeps turning one
    way.
    """
    return np.matmul(E, bernstein_basis(E.shape[-1] - 1, alphas).T, out=out)
