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
"""`length_times` first brackets each time in a cell of a grid of this many
times, then refines it (Newton's method, bisection where that fails)."""
LENGTH_STEPS = 64
"""At most this many refinements (bisection alone halves a grid cell of
1/1024 to below 1e-16 in 44)."""
LENGTH_TOLERANCE = 1e-15
"""A time is done when its curve is this near its alpha."""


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
    # polynomial is positive inside (0, 1)): a grid's cell brackets each
    # time, then Newton steps with its derivative (the curve of the scaled
    # differences) where they stay inside the bracket, else bisection (where
    # a zero-length first or last step flattens the curve).
    grid = np.linspace(0.0, 1.0, LENGTH_GRID)
    curve = bernstein_basis(degree, grid) @ s
    cell = np.searchsorted(curve, alphas, side="right") - 1
    cell = np.clip(cell, 0, LENGTH_GRID - 2)
    low, high = grid[cell], grid[cell + 1]
    t = np.clip(np.interp(alphas, curve, grid), low, high)
    slopes = degree * np.diff(s)
    for _ in range(LENGTH_STEPS):
        residual = bernstein_basis(degree, t) @ s - alphas
        done = (np.abs(residual) <= LENGTH_TOLERANCE) | (high - low <= 1e-16)
        if done.all():
            break
        np.copyto(high, t, where=residual > 0)
        np.copyto(low, t, where=residual < 0)
        slope = bernstein_basis(degree - 1, t) @ slopes
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = t - residual / slope
        inside = (slope > 0) & (newton > low) & (newton < high)
        t = np.where(done, t, np.where(inside, newton, 0.5 * (low + high)))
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
