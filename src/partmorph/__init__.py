"""partmorph: part-based data-driven shape interpolation.

The stages, plain functions over arrays at the package's top level (the
maths), chained by `workflow.pipeline`: `io.database` (ingest) ->
`segmentation` -> `align` -> `graphs` -> `gradient` / `merge` ->
`interpolate` -> `metrics`, and `io.export` / `present` for what comes out.
"""

__version__ = "0.2.0"
