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
