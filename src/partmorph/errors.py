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
