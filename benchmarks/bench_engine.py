"""Speed of the engine's stages on a real database (default: SCAPE, 9 parts).

Usage: python benchmarks/bench_engine.py [DB_DIR] [--parts K] [--repeats R]
       [--frames N]

Prints one JSON object. Every figure is a median over R random queries (or
repetitions) measured in this one run, so the ratios are comparable even on a
noisy machine:

- the per-database set-up (ingest, segmentation, alignment, edge weights,
  the self-intersection test of every shape that `parts` avoids);
- per method and query: "per_pair_setup_ms", everything before the first
  frame (the paths; for parts and arap also the decomposition of every face's
  maps and the factorisation), and "per_frame_ms", the time of one more
  in-between frame (N frames, the two ends excluded);
- "parts_frame_to_arap_frame", the ratio of their per-frame times.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np
from experiments import experiment_parts

from partmorph.augment import random_pairs
from partmorph.io.database import ingest
from partmorph.query import METHODS, Query
from partmorph.workflow.pipeline import (
    aligned_database,
    database_segmentation,
    graphs_interpolator,
    segmentation_graphs,
)

ROOT = Path(__file__).resolve().parents[1]


def median_ms(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(1e3 * (time.perf_counter() - start))
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("db_dir", nargs="?", default=ROOT.parent / "shared/data/scape")
    parser.add_argument("--parts", type=int, default=experiment_parts("scape"))
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--frames", type=int, default=7)
    args = parser.parse_args()

    start = time.perf_counter()
    db = ingest(args.db_dir)
    ingest_ms = 1e3 * (time.perf_counter() - start)
    # The workflow's stages, one by one (shape 0 the reference).
    start = time.perf_counter()
    seg = database_segmentation(db, 0, args.parts)
    segment_ms = 1e3 * (time.perf_counter() - start)
    start = time.perf_counter()
    aligned, _, _ = aligned_database(db, seg, 0)
    align_ms = 1e3 * (time.perf_counter() - start)
    X = aligned.X

    weights_ms = median_ms(lambda: segmentation_graphs(aligned, seg), 10)
    graphs, _ = segmentation_graphs(aligned, seg)
    start = time.perf_counter()
    interp = graphs_interpolator(aligned, seg, graphs)
    seams = Query()
    interp.seam_operators(seams.seam_width, seams.blend_width)
    prepare_ms = 1e3 * (time.perf_counter() - start)
    start = time.perf_counter()
    interp.intersecting_parts  # noqa: B018 (once per database, as the workflow)
    intersections_ms = 1e3 * (time.perf_counter() - start)
    interp.single_part  # noqa: B018 (prepare the single-part baselines outside the timing)

    pairs = random_pairs(len(X), args.repeats, 0)
    alphas = np.linspace(0, 1, args.frames)
    inner = args.frames - 2

    def per_query(method: str) -> dict:
        setup, frame, total, steps = [], [], [], []
        for s, t in pairs:
            start = time.perf_counter()
            seq = interp.interpolate(s, t, alphas, Query(method))
            total.append(1e3 * (time.perf_counter() - start))
            steps.append(seq.timings_ms)
            # The frames' own step: "frames" (parts, arap) or Bezier + merge.
            own = seq.timings_ms.get(
                "frames",
                seq.timings_ms.get("bezier", 0) + seq.timings_ms.get("merge", 0),
            )
            setup.append(sum(seq.timings_ms.values()) - own)
            frame.append(own / inner)
        return {
            "per_pair_setup_ms": statistics.median(setup),
            "per_frame_ms": statistics.median(frame),
            "query_ms": statistics.median(total),
            "steps_ms": {k: statistics.median(x[k] for x in steps) for k in steps[0]},
        }

    result = {"database": str(args.db_dir), "shapes": len(X), "vertices": X.shape[1]}
    result["part_count"] = seg.part_count
    result["frames"] = args.frames
    result["queries"] = len(pairs)
    result["database_setup_ms"] = {
        "ingest": ingest_ms,
        "segment": segment_ms,
        "align": align_ms,
        "edge_weights": weights_ms,
        "prepare_seams": prepare_ms,
        "self_intersections": intersections_ms,
    }
    for method in METHODS:
        result[method] = per_query(method)
    result["parts_frame_to_arap_frame"] = (
        result["parts"]["per_frame_ms"] / result["arap"]["per_frame_ms"]
    )
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
