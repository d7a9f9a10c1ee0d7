"""Bezier curves through the control shapes of a path (Eq. 3)."""

from __future__ import annotations

import numpy as np
from scipy.special import comb


def bernstein_basis(degree: int, alphas: np.ndarray) -> np.ndarray:
    """Bernstein polynomials of one degree at many times.

    Parameters
    ----------
    degree : curve degree d (d + 1 control points).
    alphas : (T,) times in [0, 1].

    Returns
    -------
    B : (T, d + 1), ``B[t, i] = C(d, i) alpha_t**i (1 - alpha_t)**(d - i)``;
        rows sum to 1, and alpha = 0 / 1 give exactly the first / last unit row.
    """
    alphas = np.asarray(alphas, dtype=np.float64)[:, None]
    i = np.arange(degree + 1)[None, :]
    return comb(degree, i) * alphas**i * (1.0 - alphas) ** (degree - i)


def bezier_frames(P: np.ndarray, alphas: np.ndarray) -> np.ndarray:
    """Evaluate per-vertex Bezier curves for all vertices and times at once.

    Parameters
    ----------
    P : (c, k, 3) control points: the k vertices in each of the c path shapes.
    alphas : (T,) times in [0, 1].

    Returns
    -------
    (T, k, 3) positions.
    """
    B = bernstein_basis(len(P) - 1, alphas)
    return np.tensordot(B, P, axes=1)


LENGTH_GRID = 1025
"""`length_times` first inverts on a grid of this many times, then polishes
by Newton's method."""


def length_times(lengths: np.ndarray, alphas: np.ndarray) -> np.ndarray:
    """The times at which a Bezier curve has covered each fraction of its
    control polygon's length.

    At time t, a Bezier curve weighs its c controls by their index, however
    unevenly they are spaced: a part whose path takes several short steps
    and then a long one is, at t = 0.5, nearer its source than its target.
    At the time returned for alpha, the Bezier curve of the controls'
    cumulative length fractions s (s_0 = 0, ..., s_{c-1} = 1) is alpha: the
    curve has covered the fraction alpha of the path's length.

    Parameters
    ----------
    lengths : (c - 1,) non-negative lengths of a path's steps.
    alphas : (T,) fractions in [0, 1].

    Returns
    -------
    (T,) times in [0, 1], increasing with alpha; alpha itself where every
    step has the same length (up to rounding), or where the path has one
    step or no length; exactly 0 and 1 at alpha = 0 and 1.
    """
    lengths = np.asarray(lengths, dtype=np.float64)
    alphas = np.asarray(alphas, dtype=np.float64)
    total = lengths.sum()
    if len(lengths) < 2 or not total > 0:
        return alphas.copy()
    s = np.concatenate([[0.0], np.cumsum(lengths) / total])
    s[-1] = 1.0
    degree = len(lengths)
    # The curve of s rises from 0 to 1 (its controls do, and every Bernstein
    # polynomial is positive inside (0, 1)): its inverse on a grid, then
    # Newton steps with its derivative, the curve of the scaled differences.
    grid = np.linspace(0.0, 1.0, LENGTH_GRID)
    t = np.interp(alphas, bernstein_basis(degree, grid) @ s, grid)
    slopes = degree * np.diff(s)
    for _ in range(2):
        residual = bernstein_basis(degree, t) @ s - alphas
        slope = bernstein_basis(degree - 1, t) @ slopes
        moving = slope > 0
        t[moving] -= residual[moving] / slope[moving]
        np.clip(t, 0.0, 1.0, out=t)
    t[alphas == 0.0], t[alphas == 1.0] = 0.0, 1.0
    return t


def de_casteljau(P: np.ndarray, alpha: float) -> np.ndarray:
    """Reference evaluation of one Bezier curve by repeated interpolation.

    Parameters
    ----------
    P : (c, ...) control points.
    alpha : time in [0, 1].

    Returns
    -------
    (...) the point at `alpha`.
    """
    points = np.asarray(P, dtype=np.float64)
    while len(points) > 1:
        points = (1.0 - alpha) * points[:-1] + alpha * points[1:]
    return points[0]
