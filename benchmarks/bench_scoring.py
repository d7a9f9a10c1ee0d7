"""V and P of a frame: the fast backend against the CGAL self-union it replaces.

Usage: python benchmarks/bench_scoring.py [--results results] [--databases
scape horse dancer] [--evaluations all|latest] [--limit N] [--augment scape]

For every in-between frame of the finished evaluations of each database
(the frames their `evaluate` manifests name), in one run:

- `metrics.measure_frame` (volume and P, as every evaluation now scores a
  frame) and the backend it replaces, CGAL's global self-union plus the
  exact intersection search for P, each timed per frame;
- the relative difference of the two volumes, and whether P is unchanged.

Prints one JSON object per database: the distribution of the per-frame
times (median, quartiles, p90, max) of both, the ratio of the medians, the
count of frames per `volume_method`, the largest relative volume difference
(per method) and the number of frames whose P differs.

With `--augment DB`, also the augmentation's scoring: for every pair of the
newest `augment_score` run, what the job computes (`metrics.score_sequence`
of its samples in the template's unit, the fTetWild cache as it is) per
sample, against the replaced backend's volume and P of the same meshes.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from partmorph.geometry import close_boundaries
from partmorph.io.artifacts import DiskCache, load_npz, tetwild_folder  # noqa: E402
from partmorph.io.database import Database
from partmorph.metrics import (
    cgal_union_volume,
    measure_frame,
    score_sequence,
    self_intersection_percent,
)


def evaluation_frames(results: Path, db: str, which: str) -> tuple[Path, list[Path]]:
    """The aligned database and the frame files the evaluations scored."""
    versions = sorted(p for p in (results / db / "evaluate").iterdir() if p.is_dir())
    if which == "latest":
        versions = [results / db / "evaluate" / "latest"]
    versions = (
        [v for v in versions if v.name != "latest"] if which == "all" else versions
    )
    aligned, frames = set(), set()
    for manifest in sorted(p for v in versions for p in v.glob("*/*/manifest.json")):
        for name in json.loads(manifest.read_text())["inputs"]:
            (aligned if name.endswith("aligned.npz") else frames).add(name)
    if len(aligned) != 1:
        raise SystemExit(f"{db}: the evaluations read {len(aligned)} aligned databases")
    return Path(aligned.pop()), sorted(Path(f) for f in frames)


def quantiles(x: list[float]) -> dict:
    q = np.quantile(np.array(x), [0.25, 0.5, 0.75, 0.9, 1.0])
    return dict(
        zip(("q25", "median", "q75", "p90", "max"), q.round(2).tolist(), strict=True)
    )


def bench(results: Path, db: str, which: str, limit: int | None) -> dict:
    aligned, files = evaluation_frames(results, db, which)
    F = Database.load(aligned).F
    fast_ms, cgal_ms, methods = [], [], {}
    worst, p_changed, frames = {}, 0, 0
    for path in files:
        for V in load_npz(path, "frames")["frames"][1:-1]:
            if limit is not None and frames >= limit:
                break
            frames += 1
            start = time.perf_counter()
            new = measure_frame(V, F)
            fast_ms.append(1e3 * (time.perf_counter() - start))
            start = time.perf_counter()
            old_volume = cgal_union_volume(*close_boundaries(V, F))
            old_P = self_intersection_percent(V, F)
            cgal_ms.append(1e3 * (time.perf_counter() - start))
            method = new["volume_method"]
            methods[method] = methods.get(method, 0) + 1
            if old_volume is not None:
                rel = abs(new["volume"] - old_volume) / old_volume
                worst[method] = max(worst.get(method, 0.0), rel)
            p_changed += new["P"] != old_P
    return {
        "frames": frames,
        "files": len(files),
        "fast_ms": quantiles(fast_ms),
        "cgal_ms": quantiles(cgal_ms),
        "median_ratio": round(float(np.median(cgal_ms) / np.median(fast_ms)), 2),
        "total_ratio": round(float(np.sum(cgal_ms) / np.sum(fast_ms)), 2),
        "volume_methods": methods,
        "largest_relative_difference": {m: float(f"{w:.3g}") for m, w in worst.items()},
        "frames_with_P_changed": int(p_changed),
    }


def bench_augment(results: Path, db: str) -> dict:
    scores = sorted(
        (results / db / "augment" / "latest" / "scores").glob("*/*/manifest.json")
    )
    new_s, old_s, samples = 0.0, 0.0, 0
    for manifest in scores:
        inputs = json.loads(manifest.read_text())["inputs"]
        aligned = Database.load(
            next(Path(n) for n in inputs if n.endswith("aligned.npz"))
        )
        frames = load_npz(
            next(Path(n) for n in inputs if n.endswith("samples.npz")), "samples"
        )
        s, t = (aligned.index(n) for n in manifest.parent.parts[-2:])
        start = time.perf_counter()
        score_sequence(
            aligned.X[s], aligned.X[t], frames["frames"], aligned.F,
            cache=DiskCache(tetwild_folder()), unit_mesh=aligned.X[0],
        )  # fmt: skip
        new_s += time.perf_counter() - start
        start = time.perf_counter()
        for V in [aligned.X[s], aligned.X[t], *frames["frames"]]:
            cgal_union_volume(*close_boundaries(V, aligned.F))
            self_intersection_percent(V, aligned.F)
        old_s += time.perf_counter() - start
        samples += len(frames["frames"])
    return {
        "jobs": len(scores),
        "samples": samples,
        "seconds_per_sample": round(new_s / samples, 4),
        "replaced_seconds_per_sample": round(old_s / samples, 4),
        "ratio": round(old_s / new_s, 2),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=Path("results"))
    parser.add_argument("--databases", nargs="*", default=["scape", "horse", "dancer"])
    parser.add_argument("--evaluations", choices=("all", "latest"), default="latest")
    parser.add_argument("--limit", type=int, default=None, help="frames per database")
    parser.add_argument("--augment", nargs="*", default=[], metavar="DB")
    args = parser.parse_args()
    out = {
        db: bench(args.results, db, args.evaluations, args.limit)
        for db in args.databases
    }
    out |= {
        f"{db} augment_score": bench_augment(args.results, db) for db in args.augment
    }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
