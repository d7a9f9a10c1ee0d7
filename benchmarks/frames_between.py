"""How far the frames of two versions of the code are apart.

Usage:
    PYTHONPATH=<tree>/src python benchmarks/frames_between.py dump OUT.npz
        [--databases scape:9 horse:7] [--pairs 3] [--methods parts arap]
    python benchmarks/frames_between.py compare A.npz B.npz

A change meant to keep the frames (a faster solve, say) is checked by
dumping the frames of the same seeded random pairs with each tree and
comparing: "compare" prints the largest coordinate difference per query and
over all, and the largest coordinate, for scale. Each tree runs its own
default queries: across a change of a default (the progress of `parts` at
commit 9d78e7f), the comparison measures that change too.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from partmorph.augment import random_pairs
from partmorph.io.database import ingest
from partmorph.query import Query
from partmorph.workflow.pipeline import build_pipeline

DATA = Path(__file__).resolve().parents[2] / "shared/data"


def dump(out: Path, databases: list[str], pairs: int, methods: list[str]) -> None:
    frames = {}
    alphas = np.linspace(0.0, 1.0, 7)
    for spec in databases:
        name, parts = spec.split(":")
        interp = build_pipeline(ingest(DATA / name), 0, int(parts)).interpolator
        for s, t in random_pairs(len(interp.X), pairs, 1):
            for method in methods:
                query = interp.interpolate(s, t, alphas, Query(method))
                frames[f"{name} {s}->{t} {method}"] = query.frames
    np.savez(out, **frames)


def compare(a: Path, b: Path) -> None:
    A, B = np.load(a), np.load(b)
    if sorted(A.files) != sorted(B.files):
        raise SystemExit("the two dumps hold different queries")
    worst = 0.0
    for key in A.files:
        difference = float(np.abs(A[key] - B[key]).max())
        worst = max(worst, difference)
        print(f"{key}: {difference:.3g}")
    scale = max(float(np.abs(A[key]).max()) for key in A.files)
    print(f"largest difference {worst:.3g} (largest coordinate {scale:.3g})")


def main() -> None:
    parser = argparse.ArgumentParser()
    commands = parser.add_subparsers(dest="command", required=True)
    dumping = commands.add_parser("dump")
    dumping.add_argument("out", type=Path)
    dumping.add_argument("--databases", nargs="+", default=["scape:9", "horse:7"])
    dumping.add_argument("--pairs", type=int, default=3)
    dumping.add_argument("--methods", nargs="+", default=["parts", "arap"])
    comparing = commands.add_parser("compare")
    comparing.add_argument("a", type=Path)
    comparing.add_argument("b", type=Path)
    args = parser.parse_args()
    if args.command == "dump":
        dump(args.out, args.databases, args.pairs, args.methods)
    else:
        compare(args.a, args.b)


if __name__ == "__main__":
    main()
