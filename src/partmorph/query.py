"""A query's parameters: which method, and how it walks and merges the parts."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from .errors import PartmorphError
from .graphs import PRUNE_FACTOR
from .merge import MAX_BLEND_WIDTH, MAX_SEAM_WIDTH, MAX_TAUBIN_PASSES

METHODS = ("parts", "paper", "whole", "linear", "arap")
"""parts: gradient-domain part-based interpolation (`gradient`, the default);
paper: the paper's method exactly (position Bezier, merge, seam Taubin);
whole: M1 (the paper's machinery on one part); linear: M2 (Eq. 1);
arap: M5 (as-rigid-as-possible morphing)."""
PATH_METHODS = ("parts", "paper", "whole")
"""The methods that walk a shortest path through the database (the others
go straight from source to target)."""
PART_METHODS = ("parts", "paper")
"""The methods with one path per part (the others treat the shape as one)."""
STRETCHES = ("ends", "path")
"""Where the method "parts" takes each face's stretch from (`gradient`)."""

_RANGES = {
    "seam_width": MAX_SEAM_WIDTH,
    "blend_width": MAX_BLEND_WIDTH,
    "taubin_passes": MAX_TAUBIN_PASSES,
}
"""The integer parameters, each 0..its cap."""
_CHOICES = {"method": METHODS, "stretch": STRETCHES}
_LIBRARY_NAMES = {"prune_factor": "the prune factor"}
"""How the library's own messages name a parameter (default: its words)."""


class QueryError(PartmorphError):
    """A query parameter out of its range.

    Attributes
    ----------
    field : the `Query` field.
    template : the message, with ``{name}`` where the parameter is named:
        `named` puts a command-line option or a config key there.
    """

    def __init__(self, field: str, template: str) -> None:
        self.field = field
        self.template = template
        default = _LIBRARY_NAMES.get(field, field.replace("_", " "))
        super().__init__(self.named(default))

    def named(self, name: str) -> str:
        """The message with the parameter called `name`."""
        return self.template.format(name=name)


@dataclass(frozen=True)
class Query:
    """How one query interpolates, checked when made.

    Attributes
    ----------
    method : one of `METHODS`.
    prune_factor : a part's graph edges heavier than this x its mean edge
        weight are pruned (the paper: 1.5; `graphs.shortest_part_paths`).
    seam_width : vertex rings smoothed on each side of a seam ("paper"),
        0..`merge.MAX_SEAM_WIDTH`.
    blend_width : rings on each side of a seam that blend the two parts'
        motions ("paper", `merge.seam_blend`); 0 is the paper's merge.
    taubin_passes : at most this many seam smoothing passes ("paper").
    avoid_self_intersecting : every part's path avoids the shapes in which
        that part self-intersects; None: the method's own choice, True for
        "parts" (whose parts are aware of each other this way), False for
        the paper's methods.
    stretch : "ends" or "path", the method "parts"'s source of each face's
        stretch (`gradient.GradientParts.frames`).

    Raises
    ------
    QueryError : a `errors.PartmorphError` naming the parameter out of
        range; the command line and the config name it their way
        (`QueryError.named`).
    """

    method: str = "parts"
    prune_factor: float = PRUNE_FACTOR
    seam_width: int = 2
    blend_width: int = 0
    taubin_passes: int = 20
    avoid_self_intersecting: bool | None = None
    stretch: str = "ends"

    def __post_init__(self) -> None:
        for field, choices in _CHOICES.items():
            value = getattr(self, field)
            if value not in choices:
                raise QueryError(
                    field, f"unknown {{name}} {value!r}; choose one of "
                    f"{', '.join(choices)}",
                )  # fmt: skip
        if not (math.isfinite(self.prune_factor) and self.prune_factor > 0):
            raise QueryError(
                "prune_factor",
                f"{{name}} must be a positive finite number, got {self.prune_factor}",
            )
        for field, high in _RANGES.items():
            value = getattr(self, field)
            if not 0 <= value <= high:
                raise QueryError(
                    field, f"{{name}} must be between 0 and {high}, got {value}"
                )

    @property
    def avoids_self_intersecting(self) -> bool:
        """Whether the paths avoid self-intersecting parts: `avoid_self_intersecting`
        resolved for the method (never for the methods that take no path)."""
        avoid = self.avoid_self_intersecting
        if avoid is None:
            avoid = self.method == "parts"
        return avoid and self.method in PATH_METHODS


def config_query(section: Mapping[str, Any]) -> Query:
    """The `Query` of a workflow config's ``interpolate`` section.

    Parameters
    ----------
    section : the section, or a rule's query parameters: its keys that are
        `Query` fields are read (the others, such as ``frames``, are not),
        the rest of the query defaults.

    Raises
    ------
    PartmorphError : naming the key, ``interpolate.<field>``.
    """
    try:
        given = {f.name: section[f.name] for f in fields(Query) if f.name in section}
        return Query(**given)
    except QueryError as error:
        raise PartmorphError(error.named(f"interpolate.{error.field}")) from None
