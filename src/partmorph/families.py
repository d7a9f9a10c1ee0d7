"""What the workflow's parse knows of a generated family before it is built.

`rules/common.smk` needs a generated family's shape names (its wildcard
values) and a bound on its vertex count (to check a part count) at every
parse, before any job runs; building the family (`synthetic`) needs igl and
pymeshlab, which this module leaves out so that the parse stays light.
"""

from __future__ import annotations


def shape_names(shapes: int) -> tuple[str, ...]:
    """The names of a generated family's shapes, zero-padded so that they sort
    naturally and alphabetically alike: "pose_000" .. "pose_999" below 1000
    shapes, "pose_00000" .. "pose_09999" for 10,000 (as many digits as
    `shapes` has)."""
    width = max(3, len(str(shapes)))
    return tuple(f"pose_{k:0{width}d}" for k in range(shapes))


GENERATED_VERTICES_AT_LEAST = 300
"""No generated mesh has fewer vertices (the humanoid at the lowest
resolution has 310; finer grids have more)."""
