"""The two volume backends of V side by side, and fTetWild's run-to-run spread.

Usage: python benchmarks/bench_volume.py [--data ../shared/data] [--pairs 5]

1. Per real database, one mesh: the fast backend's exact self-union volume
   against fTetWild's (relative difference), and fTetWild run three times
   without cache (spread of the volume, the tet count and `a`).
2. On Hand (11 parts), `--pairs` random pairs x four methods: V by both
   backends, and whether they order the methods the same way.
Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from experiments import experiment_parts

from partmorph.augment import random_pairs
from partmorph.io.database import ingest
from partmorph.metrics import enclosed_volume, score_sequence, tetwild_volume
from partmorph.query import METHODS, Query
from partmorph.workflow.pipeline import build_pipeline

ROOT = Path(__file__).resolve().parents[1]
DATABASES = ("hand", "cat", "horse", "dancer", "faust", "scape")


def backends_on_meshes(data: Path) -> dict:
    out = {}
    for name in DATABASES:
        db = ingest(data / name)
        V, F = db.X[0], db.F
        start = time.perf_counter()
        fast = enclosed_volume(V, F)
        fast_s = time.perf_counter() - start
        runs = []
        for _ in range(3):
            start = time.perf_counter()
            total, mean, count = tetwild_volume(V, F, cache=None)
            runs.append((total, mean, count, time.perf_counter() - start))
        totals, means, counts, seconds = (np.array(c) for c in zip(*runs, strict=True))
        out[name] = {
            "mesh": db.names[0],
            "fast_volume": fast,
            "fast_s": fast_s,
            "tetwild_volume_mean": float(totals.mean()),
            "relative_difference": float(abs(fast - totals.mean()) / totals.mean()),
            "tetwild_volume_spread": float(
                (totals.max() - totals.min()) / totals.mean()
            ),
            "tetwild_unit_spread": float((means.max() - means.min()) / means.mean()),
            "tetwild_tets": counts.tolist(),
            "tetwild_s": seconds.tolist(),
        }
    return out


def backends_on_sequences(data: Path, pairs: int) -> dict:
    db = ingest(data / "hand")
    pipeline = build_pipeline(db, 0, experiment_parts("hand"))
    X, interp = pipeline.aligned.X, pipeline.interpolator
    alphas = np.linspace(0, 1, 7)
    methods = METHODS
    V = {b: {m: [] for m in methods} for b in ("fast", "tetwild")}
    for s, t in random_pairs(len(X), pairs, seed=0):
        for method in methods:
            frames = interp.interpolate(s, t, alphas, Query(method)).frames[1:-1]
            for backend in V:
                scores = score_sequence(X[s], X[t], frames, db.F, backend, cache=None)
                V[backend][method].append(scores["V"])
    means = {b: {m: float(np.mean(v)) for m, v in per.items()} for b, per in V.items()}
    order = {b: sorted(methods, key=means[b].get) for b in means}
    per_pair_agree = [
        [np.argsort([V["fast"][m][i] for m in methods]).tolist()
         == np.argsort([V["tetwild"][m][i] for m in methods]).tolist()]
        for i in range(pairs)
    ]  # fmt: skip
    return {
        "pairs": pairs,
        "mean_V": means,
        "order": order,
        "same_order": order["fast"] == order["tetwild"],
        "pairs_with_same_order": int(np.sum(per_pair_agree)),
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data")
    parser.add_argument("--pairs", type=int, default=5)
    args = parser.parse_args()
    result = {
        "meshes": backends_on_meshes(args.data),
        "hand_sequences": backends_on_sequences(args.data, args.pairs),
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
