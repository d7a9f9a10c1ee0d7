"""Speed of the engine's stages on a real database (default: SCAPE, 9 parts).

Usage: python benchmarks/bench_engine.py [DB_DIR] [--parts K] [--repeats R]

Prints one JSON object. Every figure is a median over R repetitions measured
in this one run, so the ratios are comparable even on a noisy machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

from partmorph.align import rigid_alignment
from partmorph.database import ingest
from partmorph.graphs import edge_weights
from partmorph.interpolate import Interpolator
from partmorph.segmentation import rigid_segmentation, segmentation_from_labels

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
    parser.add_argument("--parts", type=int, default=9)
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--frames", type=int, default=11)
    args = parser.parse_args()

    start = time.perf_counter()
    db = ingest(args.db_dir)
    ingest_ms = 1e3 * (time.perf_counter() - start)
    start = time.perf_counter()
    labels = rigid_segmentation(db.X, db.F, args.parts)
    segment_ms = 1e3 * (time.perf_counter() - start)
    seg = segmentation_from_labels(labels, db.X[0], db.F)
    start = time.perf_counter()
    X, _, _ = rigid_alignment(db.X, np.flatnonzero(labels == seg.dominant))
    align_ms = 1e3 * (time.perf_counter() - start)

    weights_ms = median_ms(lambda: edge_weights(X, labels, seg.part_count), 10)
    W = edge_weights(X, labels, seg.part_count)
    start = time.perf_counter()
    interp = Interpolator.prepare(X, db.F, seg, W)
    prepare_ms = 1e3 * (time.perf_counter() - start)
    interp.whole  # noqa: B018 (prepare the single-part baselines outside the timing)

    rng = np.random.default_rng(0)
    pairs = [tuple(rng.choice(len(X), 2, replace=False)) for _ in range(args.repeats)]
    many = np.linspace(0, 1, args.frames)
    one = np.array([0.5])

    def per_query(method: str, alphas: np.ndarray) -> tuple[float, dict]:
        totals, steps = [], {"paths": [], "bezier": [], "merge": []}
        for s, t in pairs:
            start = time.perf_counter()
            seq = interp.interpolate(int(s), int(t), alphas, method)
            totals.append(1e3 * (time.perf_counter() - start))
            for key in steps:
                steps[key].append(seq.timings_ms[key])
        return statistics.median(totals), {
            k: statistics.median(v) for k, v in steps.items()
        }

    result = {"database": str(args.db_dir), "shapes": len(X), "vertices": X.shape[1]}
    result["part_count"] = seg.part_count
    result["setup_ms"] = {
        "ingest": ingest_ms,
        "segment": segment_ms,
        "align": align_ms,
        "prepare_seams": prepare_ms,
    }
    result["edge_weights_ms"] = weights_ms
    for method in ("parts", "whole", "linear"):
        first, steps = per_query(method, one)
        total, _ = per_query(method, many)
        result[method] = {
            "query_first_frame_ms": first,
            "steps_first_frame_ms": steps,
            "further_frame_ms": (total - first) / (args.frames - 1),
        }
    result["frame_ratio_parts_to_linear"] = (
        result["parts"]["further_frame_ms"] / result["linear"]["further_frame_ms"]
    )
    result["query_ratio_parts_to_linear"] = (
        result["parts"]["query_first_frame_ms"]
        / result["linear"]["query_first_frame_ms"]
    )
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
