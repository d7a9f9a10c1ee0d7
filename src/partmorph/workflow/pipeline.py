"""The pipeline: database -> segmentation -> aligned database -> graphs ->
interpolator, one function per stage and one that runs them all.

The command line and the benchmarks call `build_pipeline`; the workflow's
rule scripts call its stages one by one (each writes its own artifact).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

import numpy as np

from ..align import rigid_alignment
from ..errors import PartmorphError
from ..graphs import DEFAULT_NEIGHBOURS, DENSE_MAX_SHAPES, PartGraphs, part_graphs
from ..interpolate import Interpolator
from ..io.artifacts import load_artifact
from ..io.database import Database
from ..io.labels import read_label_file
from ..segmentation import (
    SEGMENTATION_SHAPES,
    Segmentation,
    rigid_segmentation,
    segmentation_from_labels,
)

DEFAULT_PARTS = 6
"""Automatic parts when no count is given (`--parts`, `segment.parts`)."""


def database_segmentation(
    db: Database,
    reference: int,
    parts: int | None = DEFAULT_PARTS,
    labels: np.ndarray | str | os.PathLike | None = None,
    dominant: str | None = None,
    max_shapes: int | None = SEGMENTATION_SHAPES,
    inherit: str | os.PathLike | None = None,
) -> Segmentation:
    """The parts of a database: inherited, from labels, or found automatically.

    Parameters
    ----------
    db : the database, X (m, n, 3) and F (f, 3).
    reference : index of the shape whose areas choose the dominant part
        (`segmentation.segmentation_from_labels`).
    parts : K, the number of automatic near-rigid parts
        (`segmentation.rigid_segmentation`); read (as `max_shapes`) only
        when neither `labels` nor `inherit` is given.
    labels : (n,) part index per vertex, or a label file
        (`io.labels.read_label_file`), instead of automatic parts.
    dominant : name of the dominant part (default: the largest part).
    max_shapes : at most this many shapes feed the automatic segmentation.
    inherit : a segmentation artifact whose labels, part names and dominant
        part are taken as they are (an augmented database keeps its
        origin's parts); it wins over the rest.

    Returns
    -------
    The `Segmentation`; it may have fewer than `parts` automatic parts
    (pieces too small to stay connected join a neighbour).
    """
    names = None
    if inherit is not None:
        origin = load_artifact(inherit, Segmentation)
        if len(origin.labels) != db.vertex_count:
            raise PartmorphError(
                f"{inherit}: {len(origin.labels)} labels for {db.vertex_count} vertices"
            )
        labels, names = origin.labels, origin.part_names
        dominant = origin.part_names[origin.dominant]
    elif isinstance(labels, (str, os.PathLike)):
        labels, names = read_label_file(labels, db.vertex_count)
    elif labels is None:
        labels = rigid_segmentation(db.X, db.F, parts, max_shapes)
    return segmentation_from_labels(labels, db.X[reference], db.F, names, dominant)


def aligned_database(
    db: Database, segmentation: Segmentation, reference: int
) -> tuple[Database, np.ndarray, np.ndarray]:
    """Every shape rigidly aligned on the reference's dominant part.

    Parameters
    ----------
    db : the database, X (m, n, 3).
    segmentation : its parts.
    reference : index of the shape the others are aligned to (unchanged).

    Returns
    -------
    aligned : the database with X (m, n, 3) aligned.
    R : (m, 3, 3) rotations. t : (m, 3) translations
        (`align.rigid_alignment`).
    """
    dominant = np.flatnonzero(segmentation.labels == segmentation.dominant)
    Y, R, t = rigid_alignment(db.X, dominant, reference)
    return Database(Y, db.F, db.names, db.synthesized), R, t


def segmentation_graphs(
    aligned: Database,
    segmentation: Segmentation,
    neighbours: int = DEFAULT_NEIGHBOURS,
    dense_max_shapes: int = DENSE_MAX_SHAPES,
) -> tuple[PartGraphs, float]:
    """The Eq. 2 graphs of every part, and how long they took.

    Parameters
    ----------
    aligned : the aligned database, X (m, n, 3).
    segmentation : its K parts.
    neighbours, dense_max_shapes : `graphs.part_graphs`'s.

    Returns
    -------
    graphs : `graphs.PartGraphs`, (K, m, m) weights or their k-nearest-
        neighbour graphs.
    milliseconds : the time they took.
    """
    start = time.perf_counter()
    graphs = part_graphs(
        aligned.X, segmentation.labels, segmentation.part_count, neighbours,
        dense_max_shapes,
    )  # fmt: skip
    return graphs, 1e3 * (time.perf_counter() - start)


def graphs_interpolator(
    aligned: Database,
    segmentation: Segmentation,
    graphs: PartGraphs | None,
    self_intersecting: np.ndarray | None = None,
) -> Interpolator:
    """The `interpolate.Interpolator` of an aligned database and its graphs.

    Parameters
    ----------
    aligned : the aligned database, X (m, n, 3) and F (f, 3).
    segmentation : its K parts.
    graphs : their `graphs.PartGraphs`; None: none, for the methods that take
        no path.
    self_intersecting : (K, m) bool, where part k of shape i self-intersects
        (the workflow's artifact), if known.
    """
    W, whole = (None, None) if graphs is None else (graphs.W, graphs.whole)
    return Interpolator.prepare(
        aligned.X, aligned.F, segmentation, W, self_intersecting, whole,
        aligned.synthesized_mask,
    )  # fmt: skip


@dataclass(frozen=True, eq=False)
class Pipeline:
    """A database made ready for queries (`build_pipeline`).

    Attributes
    ----------
    aligned : the database aligned on `reference`, X (m, n, 3).
    segmentation : its K parts.
    reference : the shape the others are aligned to.
    R : (m, 3, 3) rotations. t : (m, 3) translations of the alignment.
    graphs : the `graphs.PartGraphs`; None when built without
        (`build_pipeline`'s `graphs`).
    weights_ms : the time the graphs took; None without graphs.
    interpolator : the `interpolate.Interpolator`.
    """

    aligned: Database
    segmentation: Segmentation
    reference: int
    R: np.ndarray
    t: np.ndarray
    graphs: PartGraphs | None
    weights_ms: float | None
    interpolator: Interpolator


def build_pipeline(
    db: Database,
    reference: int,
    parts: int = DEFAULT_PARTS,
    labels: np.ndarray | str | os.PathLike | None = None,
    dominant: str | None = None,
    max_shapes: int = SEGMENTATION_SHAPES,
    neighbours: int = DEFAULT_NEIGHBOURS,
    dense_max_shapes: int = DENSE_MAX_SHAPES,
    graphs: bool = True,
) -> Pipeline:
    """Segment, align and weigh a database: everything a query needs.

    Parameters
    ----------
    db : the database, X (m, n, 3) and F (f, 3).
    reference : index of the shape the others are aligned to, whose areas
        also choose the dominant part (the command line's is the source,
        the default workflow's shape 0).
    parts, labels, dominant, max_shapes : the parts
        (`database_segmentation`).
    neighbours, dense_max_shapes : the graphs (`graphs.part_graphs`).
    graphs : False: no graphs, for queries of the methods that take no path
        (linear, arap), which on a large database saves most of the set-up.

    Returns
    -------
    The `Pipeline`.
    """
    segmentation = database_segmentation(
        db, reference, parts, labels, dominant, max_shapes
    )
    aligned, R, t = aligned_database(db, segmentation, reference)
    weighed, weights_ms = (
        segmentation_graphs(aligned, segmentation, neighbours, dense_max_shapes)
        if graphs
        else (None, None)
    )
    interpolator = graphs_interpolator(aligned, segmentation, weighed)
    return Pipeline(
        aligned, segmentation, reference, R, t, weighed, weights_ms, interpolator
    )
