"""The method parts' variants against ARAP and linear blending, database by database.

Usage: python benchmarks/compare_variants.py [NAME ...] [--data DIR]
       [--variants LABEL ...]

For each real database (default all six) as its experiment config sets it up
(`config/experiments/<name>.yaml`: its main part count, its evaluation pairs,
alpha = 1/6 .. 5/6), prints per method the mean over the pairs of

- ``volume``: mean |vol_i - vol*| / vol* in %, vol* the mean of the ends'
  volumes (the relative form of the paper's V);
- ``volume_lerp``: the same against (1 - alpha) vol_source + alpha vol_target
  (the relative form of V_lerp);
- ``P``: % of self-intersecting triangles,

with every volume the signed volume of the surface with its holes closed:
exact where no triangle intersects, and a quick stand-in for the tables' V
(which takes the self-union's volume and the unit of a tetrahedron) where
some do. The variants: parts (the default, ``stretch="auto"``,
``progress="length"``), parts with ``progress="index"`` (the paper's
Bezier time), with ``stretch="ends"`` and ``stretch="path"``, without avoiding
self-intersecting shapes, arap (M5), linear (M2).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from experiments import DATABASES, experiment

from partmorph.augment import augmentation_pairs, evaluation_pairs
from partmorph.geometry import close_boundaries, signed_volume
from partmorph.io.database import ingest
from partmorph.metrics import self_intersection_percent
from partmorph.query import Query
from partmorph.workflow.pipeline import build_pipeline

ROOT = Path(__file__).resolve().parents[1]
VARIANTS = {
    "parts": Query("parts"),
    "parts, progress index": Query("parts", progress="index"),
    "parts, stretch ends": Query("parts", stretch="ends"),
    "parts, stretch path": Query("parts", stretch="path"),
    "parts, not avoiding": Query("parts", avoid_self_intersecting=False),
    "arap": Query("arap"),
    "linear": Query("linear"),
}
ALPHAS = np.linspace(0.0, 1.0, 7)


def measure(name: str, data: Path, variants: list[str]) -> dict:
    config = experiment(name)
    db = ingest(data / name)
    pipeline = build_pipeline(db, 0, config["segment"]["parts"])
    X, seg, interp = pipeline.aligned.X, pipeline.segmentation, pipeline.interpolator
    augment = config.get("augment", {})
    excluded = (
        augmentation_pairs(len(X), augment["pairs"], augment["seed"])
        if augment.get("pairs")
        else []
    )
    evaluate = config["evaluate"]
    pairs = evaluation_pairs(len(X), evaluate["pairs"], evaluate["seed"], excluded)

    def volume(V):
        return signed_volume(*close_boundaries(V, db.F))

    inner = ALPHAS[1:-1]
    out = {"part_count": seg.part_count, "pairs": len(pairs)}
    for label in variants:
        query = VARIANTS[label]
        rows = []
        for s, t in pairs:
            frames = interp.interpolate(s, t, ALPHAS, query).frames[1:-1]
            vs, vt = volume(X[s]), volume(X[t])
            v = np.array([volume(V) for V in frames])
            lerp = (1 - inner) * vs + inner * vt
            mean = 0.5 * (vs + vt)
            rows.append(
                (
                    100 * np.mean(np.abs(v - mean)) / mean,
                    100 * np.mean(np.abs(v - lerp) / lerp),
                    np.mean([self_intersection_percent(V, db.F) for V in frames]),
                )
            )
        volume_, lerp_, P = np.mean(rows, axis=0)
        out[label] = {"volume": volume_, "volume_lerp": lerp_, "P": P}
    return out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("names", nargs="*", default=DATABASES)
    parser.add_argument("--data", type=Path, default=ROOT.parent / "shared/data")
    parser.add_argument(
        "--variants", nargs="+", choices=list(VARIANTS), default=list(VARIANTS)
    )
    args = parser.parse_args()
    results = {name: measure(name, args.data, args.variants) for name in args.names}
    print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
