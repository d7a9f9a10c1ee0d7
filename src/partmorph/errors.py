"""The one exception type users see, and the index checks that raise it."""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np


class PartmorphError(Exception):
    """A problem with the user's input: the message names the file, shape or key."""


def indices_outside(indices: np.ndarray | Sequence[int] | int, count: int) -> bool:
    """Whether any of the indices lies outside 0..count-1.

    Parameters
    ----------
    indices : an index, or a non-empty array or list of them (any shape).
    count : how many things they index.
    """
    return bool(np.min(indices) < 0 or np.max(indices) >= count)


def check_index(what: str, index: int, count: int) -> None:
    """Refuse an index outside 0..count-1.

    Parameters
    ----------
    what : what it indexes, for the message ("source", "target").
    index : the index.
    count : how many things it indexes.

    Raises
    ------
    PartmorphError : "<what> index <index> outside 0..<count - 1>", or
        naming what is not an integer (a name, a float).
    """
    if isinstance(index, bool) or not isinstance(index, numbers.Integral):
        raise PartmorphError(f"{what} index must be an integer, got {index!r}")
    if indices_outside(index, count):
        raise PartmorphError(f"{what} index {index} outside 0..{count - 1}")


def real_dtype(dtype: np.dtype) -> bool:
    """Whether an array of `dtype` holds real numbers (floats or integers;
    not bools, complex numbers or text)."""
    return np.issubdtype(dtype, np.floating) or np.issubdtype(dtype, np.integer)


def check_vertices(V: np.ndarray, name: str = "the mesh") -> np.ndarray:
    """V as (n, 3) float64, refused unless it is a non-empty (n, 3) array of
    finite real coordinates.

    Parameters
    ----------
    V : (n, 3) vertex positions (any real dtype, or a nested list).
    name : what V is, for the message ("source", "frame 3").

    Raises
    ------
    PartmorphError : naming `name` and what is wrong (the shape or type, or
        the first vertex that is NaN or infinite).
    """
    V = np.asarray(V)
    if V.ndim != 2 or V.shape[1] != 3 or len(V) == 0 or not real_dtype(V.dtype):
        raise PartmorphError(
            f"{name}: vertices must be a non-empty (n, 3) array of real "
            f"coordinates, got {V.dtype} of shape {V.shape}"
        )
    finite = np.isfinite(V).all(axis=1)
    if not finite.all():
        raise PartmorphError(
            f"{name}: non-finite coordinates (NaN or inf) at vertex "
            f"{int(np.argmin(finite))}"
        )
    return V.astype(np.float64, copy=False)


def check_faces(F: np.ndarray, n: int, name: str = "the mesh") -> np.ndarray:
    """F as (f, 3) int64, refused unless it is a non-empty (f, 3) array of
    integer indices of n vertices.

    Parameters
    ----------
    F : (f, 3) triangles. n : the vertex count they index.
    name : what they are the faces of, for the message.

    Raises
    ------
    PartmorphError : naming `name` and what is wrong.
    """
    F = np.asarray(F)
    if F.ndim != 2 or F.shape[1] != 3 or len(F) == 0:
        raise PartmorphError(
            f"{name}: faces must be (f, 3) indices, got shape {F.shape}"
        )
    if not np.issubdtype(F.dtype, np.integer):
        raise PartmorphError(f"{name}: face indices must be integers, got {F.dtype}")
    if indices_outside(F, n):
        raise PartmorphError(
            f"{name}: face indices outside the {n} vertices 0..{n - 1}"
        )
    return F.astype(np.int64, copy=False)


def check_mesh(
    V: np.ndarray, F: np.ndarray, name: str = "the mesh"
) -> tuple[np.ndarray, np.ndarray]:
    """`check_vertices` and `check_faces` of one mesh: V (n, 3) float64 and
    F (f, 3) int64, or a `PartmorphError` naming `name` and what is wrong."""
    V = check_vertices(V, name)
    return V, check_faces(F, len(V), name)
