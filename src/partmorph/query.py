"""A query's parameters: which method, and how it walks and merges the parts."""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

from .errors import PartmorphError

PRUNE_FACTOR = 1.5
"""The paper's pruning: a part's edges heavier than 1.5 x its mean edge
weight are pruned (`Query.prune_factor`; `graphs.shortest_part_paths`)."""
MAX_SEAM_WIDTH = 1000
"""Most vertex rings on each side of a seam that `merge.seam_smoother` smooths
(`--seam-width`, `interpolate.seam_width`); the rings stop growing once they
cover the mesh, so the cap bounds the option only."""
MAX_BLEND_WIDTH = 1000
"""Most rings on each side of a seam that `merge.seam_blend` blends
(`--blend-width`, `interpolate.blend_width`)."""
MAX_TAUBIN_PASSES = 1000
"""Most Taubin pass pairs of `merge.taubin_seams` (`--taubin-passes`,
`interpolate.taubin_passes`). A lambda/mu pair amplifies the frequencies
under its pass band by up to 1.0011 per pair (at k = 0.05 of the uniform
Laplacian), so a deviation that never settles under `tol` grows: at most
x2.9 after 1000 pairs, while the hand's paper sequence was 0.016 from its
20-pass one at 1000 and 0.8 (diverging) at 5000."""
MAX_CONTACT_ROUTES = 100
"""Most routes per part that `Query.contact_routes` tries (each try solves
and tests the frames once)."""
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
STRETCHES = ("ends", "path", "auto")
"""Where the method "parts" takes each face's stretch from (`gradient`);
"auto" picks "ends" or "path" from the database (`gradient.database_stretch`)."""
PROGRESSES = ("index", "length")
"""How far along its path each part of the method "parts" is at an alpha
(`gradient.GradientParts.part_times`): by its path shapes' index (Eq. 3) or
by its path's length."""

METHOD_FIELDS = {
    "prune_factor": PATH_METHODS,
    "avoid_self_intersecting": PATH_METHODS,
    "stretch": ("parts",),
    "progress": ("parts",),
    "contact_routes": ("parts",),
    "seam_width": ("paper",),
    "blend_width": ("paper",),
    "taubin_passes": ("paper",),
}
"""The `Query` fields that only some methods use, and those methods."""

_RANGES = {
    "seam_width": MAX_SEAM_WIDTH,
    "blend_width": MAX_BLEND_WIDTH,
    "taubin_passes": MAX_TAUBIN_PASSES,
    "contact_routes": MAX_CONTACT_ROUTES,
}
"""The integer parameters, each 0..its cap."""
_CHOICES = {"method": METHODS, "stretch": STRETCHES, "progress": PROGRESSES}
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


def check_prune_factor(factor: float) -> None:
    """Refuse a prune factor that is not a positive finite number (the
    queries' and `graphs.shortest_part_paths`' one check).

    Raises
    ------
    QueryError : naming it (in the library's words, "the prune factor").
    """
    real = isinstance(factor, numbers.Real) and not isinstance(factor, bool)
    if not (real and math.isfinite(factor) and factor > 0):
        raise QueryError(
            "prune_factor", f"{{name}} must be a positive finite number, got {factor}"
        )


@dataclass(frozen=True)
class Query:
    """How one query interpolates, checked when made.

    Attributes
    ----------
    method : one of `METHODS`.
    prune_factor : a part's graph edges heavier than this x its mean edge
        weight are pruned (the paper: 1.5; `graphs.shortest_part_paths`).
    seam_width : vertex rings smoothed on each side of a seam ("paper"),
        0..`MAX_SEAM_WIDTH`.
    blend_width : rings on each side of a seam that blend the two parts'
        motions ("paper", `merge.seam_blend`); 0 is the paper's merge.
    taubin_passes : at most this many seam smoothing passes ("paper").
    avoid_self_intersecting : every part's path avoids the shapes in which
        that part self-intersects; None: the method's own choice, True for
        "parts" (whose parts are aware of each other this way), False for
        the paper's methods.
    stretch : "ends", "path" or "auto", the method "parts"'s source of each
        face's stretch (`gradient.GradientParts.frames`; "auto":
        `gradient.database_stretch`).
    progress : "index" or "length", how far along its path each part of the
        method "parts" is at an alpha (`gradient.GradientParts.part_times`).
    contact_routes : the method "parts": how many other routes (through one
        other shape) each part tries, the dominant one too, keeping the one
        whose in-betweens have the fewest self-intersecting triangles
        (`interpolate.Interpolator`); 0 (the default) keeps the shortest
        paths. 0..`MAX_CONTACT_ROUTES`; each try solves and tests the frames.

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
    stretch: str = "auto"
    progress: str = "length"
    contact_routes: int = 0

    def __post_init__(self) -> None:
        for field, choices in _CHOICES.items():
            value = getattr(self, field)
            if value not in choices:
                raise QueryError(
                    field, f"unknown {{name}} {value!r}; choose one of "
                    f"{', '.join(choices)}",
                )  # fmt: skip
        check_prune_factor(self.prune_factor)
        for field, high in _RANGES.items():
            value = getattr(self, field)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral):
                raise QueryError(field, f"{{name}} must be an integer, got {value!r}")
            if not 0 <= value <= high:
                raise QueryError(
                    field, f"{{name}} must be between 0 and {high}, got {value}"
                )

        avoid = self.avoid_self_intersecting
        if avoid is not None and not isinstance(avoid, bool):
            raise QueryError(
                "avoid_self_intersecting",
                f"{{name}} must be True, False or None, got {avoid!r}",
            )

    def ignored(self) -> tuple[str, ...]:
        """The fields set away from their defaults that the query's method
        does not use (`METHOD_FIELDS`), in field order."""
        default = Query()
        return tuple(
            f.name
            for f in fields(Query)
            if f.name in METHOD_FIELDS
            and self.method not in METHOD_FIELDS[f.name]
            and getattr(self, f.name) != getattr(default, f.name)
        )

    @property
    def avoids_self_intersecting(self) -> bool:
        """Whether the paths avoid self-intersecting parts: `avoid_self_intersecting`
        resolved for the method (never for the methods that take no path)."""
        avoid = self.avoid_self_intersecting
        if avoid is None:
            avoid = self.method == "parts"
        return avoid and self.method in PATH_METHODS


def unused_settings(
    query: Query, methods: Sequence[str], avoid: bool = False
) -> dict[str, tuple[str, ...]]:
    """The settings of `query` set away from their defaults that none of
    `methods` uses, each with the methods that would (`METHOD_FIELDS`), in
    field order; then "avoid" when shapes to avoid are given (`avoid`) and
    none of `methods` takes a path. What the command line and the workflow
    warn of."""
    ignored = [set(replace(query, method=m).ignored()) for m in methods]
    unused = {
        f.name: METHOD_FIELDS[f.name]
        for f in fields(Query)
        if ignored and all(f.name in names for names in ignored)
    }
    if avoid and not set(PATH_METHODS) & set(methods):
        unused["avoid"] = PATH_METHODS
    return unused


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
