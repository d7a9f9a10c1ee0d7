"""Axis names and view directions: what a picture's orientation is given by,
light enough for the workflow's parse to check (`rules/common.smk`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import PartmorphError

AXES = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
AXES.update({f"-{k}": tuple(-c for c in v) for k, v in list(AXES.items())})


def axis_vector(name: str | Sequence[float]) -> np.ndarray:
    """(3,) unit vector of an axis name ("x", "-y", ...) or of a 3-vector."""
    if isinstance(name, str):
        if name not in AXES:
            raise PartmorphError(
                f"unknown axis {name!r}; choose one of {', '.join(AXES)}"
            )
        return np.array(AXES[name], dtype=np.float64)
    v = np.asarray(name, dtype=np.float64)
    if v.shape != (3,) or not np.linalg.norm(v) > 0:
        raise PartmorphError(f"an axis must be a non-zero 3-vector, got {name!r}")
    return v / np.linalg.norm(v)


def view_direction(up: np.ndarray, view: np.ndarray) -> np.ndarray:
    """(3,) unit `view` made perpendicular to the unit vector `up`."""
    w = view - (view @ up) * up
    if not np.linalg.norm(w) > 1e-9:
        raise PartmorphError("the view direction must not be parallel to up")
    return w / np.linalg.norm(w)
