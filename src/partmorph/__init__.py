"""partmorph: part-based data-driven shape interpolation.

The stages, each a module of plain functions over arrays:
`database` (ingest) -> `segmentation` -> `align` -> `graphs` -> `bezier` /
`merge` -> `interpolate` -> `export`.
"""

__version__ = "0.2.0"
