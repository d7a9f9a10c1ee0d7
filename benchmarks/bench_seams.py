"""Seam blending against the paper's merge: P and V on real databases.

Usage: python benchmarks/bench_seams.py [NAME ...] [--pairs 8] [--width 3]

For each database (default: horse and dancer, 7 parts), the same random
pairs are interpolated with the paper's merge (translation + Taubin), with
seam blending of `--width` rings, and linearly; prints mean P (%) and mean V
(fast backend) of the interior frames as JSON.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from experiments import experiment_parts

from partmorph.augment import random_pairs
from partmorph.io.artifacts import DiskCache, tetwild_folder
from partmorph.io.database import ingest
from partmorph.metrics import score_sequence
from partmorph.query import Query
from partmorph.workflow.pipeline import build_pipeline

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("names", nargs="*", default=["horse", "dancer"])
    parser.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data")
    parser.add_argument("--pairs", type=int, default=8)
    parser.add_argument("--width", type=int, default=3)
    args = parser.parse_args()
    out = {}
    for name in args.names:
        db = ingest(args.data / name)
        pipeline = build_pipeline(db, 0, experiment_parts(name))
        X, interp = pipeline.aligned.X, pipeline.interpolator
        variants = {
            "paper_merge": Query("paper", blend_width=0),
            f"blend_{args.width}": Query("paper", blend_width=args.width),
            "linear": Query("linear"),
        }
        scores = {key: {"P": [], "V": []} for key in variants}
        alphas = np.linspace(0, 1, 7)
        for s, t in random_pairs(len(X), args.pairs, seed=0):
            for key, query in variants.items():
                frames = interp.interpolate(s, t, alphas, query).frames[1:-1]
                result = score_sequence(
                    X[s], X[t], frames, db.F, "fast", DiskCache(tetwild_folder())
                )
                scores[key]["P"].append(result["P"])
                scores[key]["V"].append(result["V"])
        out[name] = {
            key: {m: float(np.mean(v)) for m, v in values.items()}
            for key, values in scores.items()
        }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
