"""The intersections stage's test, in one process against worker processes.

Usage: python benchmarks/bench_intersections.py DB_DIR [--parts K]
       [--shapes M] [--workers 1 2] [--rounds 3]

Reads DB_DIR, segments it into K parts (default 10) and aligns it as the
command line does (on its first shape), then times
`graphs.self_intersecting_parts` of its first M shapes (default all) once per
worker count and round, the counts taking turns within each round so that
the machine's load falls on all alike. Checks that every count gives the
same result. Prints one JSON object: each count's seconds per round and
their median, each median over the first count's, and the median of the
cores used (CPU seconds, of the process and its finished workers, over
wall seconds: libigl's test runs threads of its own).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

import numpy as np

from partmorph.graphs import self_intersecting_parts
from partmorph.io.database import ingest
from partmorph.workflow.pipeline import aligned_database, database_segmentation


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("db_dir", type=Path)
    parser.add_argument("--parts", type=int, default=10)
    parser.add_argument("--shapes", type=int)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()

    db = ingest(args.db_dir)
    seg = database_segmentation(db, 0, args.parts)
    aligned, _, _ = aligned_database(db, seg, 0)
    X = aligned.X[: args.shapes]
    seconds: dict[int, list[float]] = {w: [] for w in args.workers}
    cores: dict[int, list[float]] = {w: [] for w in args.workers}
    first = None
    for _ in range(args.rounds):
        for workers in args.workers:
            start, cpu = time.perf_counter(), _cpu_seconds()
            hit = self_intersecting_parts(X, db.F, seg.labels, seg.part_count, workers)
            seconds[workers].append(time.perf_counter() - start)
            cores[workers].append((_cpu_seconds() - cpu) / seconds[workers][-1])
            if first is None:
                first = hit
            elif not np.array_equal(hit, first):
                raise SystemExit(f"{workers} workers gave a different result")
    medians = {w: statistics.median(s) for w, s in seconds.items()}
    base = medians[args.workers[0]]
    print(
        json.dumps(
            {
                "database": str(args.db_dir),
                "shapes": len(X),
                "faces": len(db.F),
                "self_intersecting_shapes": int(first.any(axis=0).sum()),
                "seconds": {w: [round(x, 2) for x in s] for w, s in seconds.items()},
                "median_seconds": {w: round(m, 2) for w, m in medians.items()},
                "median_over_first": {
                    w: round(m / base, 3) for w, m in medians.items()
                },
                "median_cores": {
                    w: round(statistics.median(c), 2) for w, c in cores.items()
                },
            },
            indent=1,
        )
    )


def _cpu_seconds() -> float:
    """CPU seconds of this process and of its children that have ended."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


if __name__ == "__main__":
    main()
