"""Scaling of the pipeline with the database size (issue #14).

For each size M: generate a humanoid family of M shapes (10 parts) with
`partmorph generate`, time each stage in a fresh process (ingest,
segmentation, alignment, graphs, self-intersections, paths, frames) with
that process's peak RSS, and the part paths of 20 random queries on the graphs
artifact once saved and loaded again (as a workflow job reads it), then run
`partmorph interpolate` end to end and report its wall time and peak RSS.

Usage: python benchmarks/bench_scale.py --sizes 1000 3000 10000 --work DIR
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from partmorph.augment import random_pairs  # noqa: E402
from partmorph.graphs import (  # noqa: E402
    PartGraphs,
    part_neighbours,
    self_intersecting_parts,
    shortest_part_paths,
)
from partmorph.io.artifacts import load_artifact, save_artifact  # noqa: E402
from partmorph.io.database import ingest  # noqa: E402
from partmorph.synthetic import shape_names  # noqa: E402
from partmorph.workflow.pipeline import (  # noqa: E402
    aligned_database,
    database_segmentation,
    graphs_interpolator,
    segmentation_graphs,
)

PARTS, FRAMES = 10, 7
QUERIES = 20


def _peak_gb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20  # kB on Linux


def stages(directory: Path, source: str, target: str) -> dict:
    """Seconds per stage of one query on `directory`, and the peak RSS."""
    seconds = {}

    def timed(name, f, *args):
        start = time.perf_counter()
        out = f(*args)
        seconds[name] = time.perf_counter() - start
        return out

    db = timed("ingest", ingest, directory)
    s, t = db.index(source), db.index(target)
    # The command line's stages: aligned on the source.
    seg = timed("segmentation", database_segmentation, db, s, PARTS)
    aligned, _, _ = timed("alignment", aligned_database, db, seg, s)
    X = aligned.X
    graphs, _ = timed("graphs", segmentation_graphs, aligned, seg)
    hit = timed("intersections", self_intersecting_parts, X, db.F, seg.labels)
    # Once the graphs artifact exists: load it, then the part paths of random
    # queries that avoid the self-intersecting shapes (widening where the
    # k-NN graph cannot connect a pair), as a workflow job finds them.
    widen = functools.partial(part_neighbours, X, seg.labels)
    with tempfile.TemporaryDirectory() as folder:
        save_artifact(Path(folder) / "graphs.npz", graphs)
        loaded = timed(
            "graphs_load", load_artifact, Path(folder) / "graphs.npz", PartGraphs
        )
    queries = []
    for s_, t_ in random_pairs(len(X), QUERIES, 0):
        start = time.perf_counter()
        shortest_part_paths(loaded.W, s_, t_, avoid=hit, widen=widen)
        queries.append(1e3 * (time.perf_counter() - start))
    interp = graphs_interpolator(aligned, seg, graphs, hit)
    alphas = np.linspace(0.0, 1.0, FRAMES)
    seq = timed("query", interp.interpolate, s, t, alphas)
    return {
        "seconds": seconds,
        "paths_ms": seq.timings_ms["paths"],
        "loaded_paths_ms": {"median": statistics.median(queries), "max": max(queries)},
        "graphs": graphs.summary()["kind"],
        "path_lengths": [len(p.shapes) for p in seq.paths],
        "peak_rss_gb": _peak_gb(),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 3000, 10000])
    parser.add_argument("--work", type=Path, required=True)
    parser.add_argument("--stages", nargs=3, metavar=("DIR", "SOURCE", "TARGET"))
    args = parser.parse_args()
    if args.stages:  # the child process of one size
        print(json.dumps(stages(Path(args.stages[0]), *args.stages[1:])))
        return
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    cli = [sys.executable, "-m", "partmorph.cli"]
    rows = []
    for M in args.sizes:
        names = shape_names(M)
        source, target = names[1], names[-1]
        directory = args.work / f"humanoid_{M}"
        if not directory.exists():
            generate = [*cli, "generate", "humanoid", "--shapes", str(M)]
            subprocess.run([*generate, "--out", str(directory), "--quiet"],
                           env=env, check=True)  # fmt: skip
        child = subprocess.run(
            [sys.executable, __file__, "--work", str(args.work), "--stages",
             str(directory), source, target],
            env=env, check=True, capture_output=True, text=True,
        )  # fmt: skip
        row = {"shapes": M, **json.loads(child.stdout)}
        out = args.work / f"out_{M}"
        start = time.perf_counter()
        query = subprocess.Popen(
            [*cli, "interpolate", str(directory), "--source", source,
             "--target", target, "--parts", str(PARTS), "--frames", str(FRAMES),
             "--out", str(out), "--quiet"],
            env=env,
        )  # fmt: skip
        _, status, usage = os.wait4(query.pid, 0)
        if status != 0:
            raise SystemExit(f"partmorph interpolate failed on {directory}")
        row["cli_seconds"] = time.perf_counter() - start
        row["cli_peak_rss_gb"] = usage.ru_maxrss / 2**20
        rows.append(row)
        print(json.dumps(row), flush=True)
    print(
        "| shapes | graphs | ingest | segm. | align | graphs | self-int. | query "
        "| paths ms | loaded paths ms (median, max) | peak GB | CLI s | CLI peak GB |"
    )
    print("|---" * 13 + "|")
    for r in rows:
        s, loaded = r["seconds"], r["loaded_paths_ms"]
        print(f"| {r['shapes']} | {r['graphs']} | {s['ingest']:.1f} | "
              f"{s['segmentation']:.1f} | {s['alignment']:.1f} | {s['graphs']:.1f} | "
              f"{s['intersections']:.1f} | {s['query']:.1f} | {r['paths_ms']:.0f} | "
              f"{loaded['median']:.0f}, {loaded['max']:.0f} | "
              f"{r['peak_rss_gb']:.2f} | {r['cli_seconds']:.0f} | "
              f"{r['cli_peak_rss_gb']:.2f} |")  # fmt: skip


if __name__ == "__main__":
    main()
