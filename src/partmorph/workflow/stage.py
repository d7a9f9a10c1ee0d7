"""Glue between Snakemake rule scripts and the library: one stage's bookkeeping."""

from __future__ import annotations

import contextlib
import logging
import sys
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import PartmorphError
from ..graphs import PartGraphs, SelfIntersections, avoided_shapes
from ..interpolate import InterpolatedSequence
from ..io.artifacts import load_artifact, sigterm_raises
from ..io.database import Database
from ..query import config_query
from ..segmentation import Segmentation
from .pipeline import graphs_interpolator
from .provenance import now, point_latest, write_manifest


def _files(paths: Any) -> list[Path]:
    """The files named by a Snakemake input/output list, directories expanded."""
    files = []
    for p in map(Path, paths):
        files += sorted(q for q in p.rglob("*") if q.is_file()) if p.is_dir() else [p]
    return files


@contextlib.contextmanager
def stage(snakemake: Any) -> Iterator[logging.Logger]:
    """Run one rule's body, then write its manifest and move `latest`.

    The rule must have ``output.manifest`` and ``params.version``; the script
    has already sent its stderr to the rule's log, where messages go.
    """
    logging.basicConfig(
        stream=sys.stderr,
        level=logging.INFO,
        format="%(asctime)s %(levelname)s %(message)s",
        force=True,
    )
    log = logging.getLogger(snakemake.rule)
    started = now()
    log.info("%s %s started", snakemake.rule, snakemake.params.version)
    # A cancelled job (SIGTERM) removes what it was writing, as a failed one does.
    with sigterm_raises():
        try:
            yield log
        except PartmorphError as error:
            # What the input or config got wrong, said once; a traceback is
            # for an unexpected error.
            log.error(
                "%s %s failed: %s", snakemake.rule, snakemake.params.version, error
            )
            raise SystemExit(1) from None
        manifest = Path(snakemake.output.manifest)
        outputs = [p for p in snakemake.output if Path(p) != manifest]
        params = {k: v for k, v in snakemake.params.items() if k != "version"}
        write_manifest(
            manifest,
            snakemake.rule,
            snakemake.params.version,
            _files(snakemake.input),
            _files(outputs),
            params,
            started,
            Path(snakemake.scriptdir),
        )
        version_dir = next(
            p for p in manifest.parents if p.name == snakemake.params.version
        )
        point_latest(version_dir)
    log.info("%s %s finished", snakemake.rule, snakemake.params.version)


def run_query(
    snakemake: Any, alphas: Any, methods: list[str]
) -> tuple[Database, Segmentation, dict[str, InterpolatedSequence]]:
    """The pair of the rule's wildcards interpolated with the rule's query,
    by each of `methods` (the database and graphs loaded once for all).

    The rule has ``input.aligned``, ``input.segmentation``, ``input.graphs``,
    ``input.intersections`` and ``params.query`` (the `query.Query` fields
    but the method, the shapes to avoid, and the frames, which are unused).
    """
    db = Database.load(snakemake.input.aligned)
    seg = load_artifact(snakemake.input.segmentation, Segmentation)
    graphs = load_artifact(snakemake.input.graphs, PartGraphs)
    hit = load_artifact(snakemake.input.intersections, SelfIntersections).hit
    interpolator = graphs_interpolator(db, seg, graphs, hit)
    params = snakemake.params.query
    query = config_query(params)
    avoid = avoided_shapes(
        seg.part_count, db.shape_count,
        [db.index(name) for name in params.get("avoid", [])],
    )  # fmt: skip
    sequences = {
        method: interpolator.interpolate(
            db.index(snakemake.wildcards.source),
            db.index(snakemake.wildcards.target),
            np.asarray(alphas, dtype=np.float64),
            replace(query, method=method),
            avoid,
        )
        for method in methods
    }
    return db, seg, sequences
