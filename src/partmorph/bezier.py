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


LENGTH_STEPS = 64
"""`length_times` refines each time at most this many times (Newton's
method inside a bracket, else bisection, which alone halves [0, 1] to below
1e-16 in 54)."""
LENGTH_TOLERANCE = 1e-15
"""A time is done when its curve is this near its alpha."""


def _value_and_slope(c: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scalar Bezier curves with controls c (G, d + 1) and their derivatives
    at the times t (G, T), by one De Casteljau pass: its last two points give
    both."""
    points = np.repeat(c.T[:, :, None], t.shape[1], axis=2)
    for _ in range(c.shape[1] - 2):
        points = (1.0 - t) * points[:-1] + t * points[1:]
    value = (1.0 - t) * points[0] + t * points[1]
    return value, (c.shape[1] - 1) * (points[1] - points[0])


def length_times(lengths: np.ndarray, alphas: np.ndarray) -> np.ndarray:
    """The times at which Bezier curves have covered each fraction of their
    control polygons' lengths.

    At time t, a Bezier curve weighs its c controls by their index, however
    unevenly they are spaced: a part whose path takes several short steps
    and then a long one is, at t = 0.5, nearer its source than its target.
    At the time returned for alpha, the Bezier curve of the controls'
    cumulative length fractions s (s_0 = 0, ..., s_{c-1} = 1) is alpha: the
    curve has covered the fraction alpha of the path's length.

    Parameters
    ----------
    lengths : (c - 1,) non-negative lengths of a path's steps, or (G, c - 1)
        those of G paths of c shapes each.
    alphas : (T,) fractions in [0, 1].

    Returns
    -------
    (T,), or (G, T), times in [0, 1], increasing with alpha; alpha itself
    where every step has the same length (up to rounding), or where a path
    has one step or no length; exactly 0 and 1 at alpha = 0 and 1.
    """
    lengths = np.asarray(lengths, dtype=np.float64)
    alphas = np.asarray(alphas, dtype=np.float64)
    rows = lengths.reshape(-1, lengths.shape[-1])
    times = np.tile(alphas, (len(rows), 1))
    total = rows.sum(axis=1)
    curved = np.flatnonzero(total > 0) if rows.shape[1] > 1 else []
    if len(curved):
        s = np.zeros((len(curved), rows.shape[1] + 1))
        np.cumsum(rows[curved] / total[curved, None], axis=1, out=s[:, 1:])
        s[:, -1] = 1.0
        times[curved] = _inverse(s, alphas)
    return times.reshape(*lengths.shape[:-1], len(alphas))


def _inverse(s: np.ndarray, alphas: np.ndarray) -> np.ndarray:
    """(G, T) the times at which the Bezier curves of the rising controls s
    (G, c) from 0 to 1 reach each of `alphas` (T,).

    Each curve rises (its controls do, and every Bernstein polynomial is
    positive inside (0, 1)): Newton steps from alpha where they stay inside
    the bracket of the times tried, else bisection (where a zero-length first
    or last step flattens the curve)."""
    target = np.broadcast_to(alphas, (len(s), len(alphas)))
    t = target.copy()
    low, high = np.zeros_like(t), np.ones_like(t)
    for _ in range(LENGTH_STEPS):
        value, slope = _value_and_slope(s, t)
        residual = value - target
        done = (np.abs(residual) <= LENGTH_TOLERANCE) | (high - low <= 1e-16)
        if done.all():
            break
        np.copyto(high, t, where=residual > 0)
        np.copyto(low, t, where=residual < 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = t - residual / slope
        inside = (slope > 0) & (newton > low) & (newton < high)
        t = np.where(done, t, np.where(inside, newton, 0.5 * (low + high)))
    t[target == 0.0], t[target == 1.0] = 0.0, 1.0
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
