"""One pair's volume change and self-intersection, method by method.

Usage: python benchmarks/pair_figures.py [DB_DIR] [--source NAME] [--target NAME]
       [--parts K] [--frames N] [--stretch ends|path|auto] [--by-part]

Default: SCAPE mesh016 -> mesh007, 9 parts, 7 frames (alpha = 1/6 .. 5/6 for
the in-betweens), the database aligned and segmented as the experiment
config does (shape 0 the alignment reference). For every method, prints the
mean relative volume change of the in-betweens, mean |vol_i - vol*| / vol* in
% with vol* the mean of the two ends' volumes, each volume the signed volume
of the surface with its holes closed (`geometry.close_boundaries`), and the
mean P (% of self-intersecting triangles), with each in-between's P and the
number of shapes on each part's path; and the source's and target's own P;
as one JSON object. With --by-part, also where the triangles intersect: for
the source, the target and each in-between, the number of intersecting
triangle pairs by the parts of the two triangles ("part0/part0" for a fold
within part0, "part2/part3" for two parts in contact).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from experiments import experiment_parts

from partmorph.geometry import close_boundaries, self_intersecting_pairs, signed_volume
from partmorph.io.database import ingest
from partmorph.metrics import self_intersection_percent
from partmorph.query import METHODS, STRETCHES, Query
from partmorph.segmentation import face_parts
from partmorph.workflow.pipeline import build_pipeline

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("db_dir", nargs="?", default=ROOT.parent / "shared/data/scape")
    parser.add_argument("--source", default="mesh016")
    parser.add_argument("--target", default="mesh007")
    parser.add_argument("--parts", type=int, default=experiment_parts("scape"))
    parser.add_argument("--frames", type=int, default=7)
    parser.add_argument("--stretch", choices=STRETCHES, default=Query().stretch)
    parser.add_argument("--by-part", action="store_true")
    args = parser.parse_args()

    db = ingest(args.db_dir)
    pipeline = build_pipeline(db, 0, args.parts)
    X, seg, interp = pipeline.aligned.X, pipeline.segmentation, pipeline.interpolator
    s, t = db.index(args.source), db.index(args.target)

    def volume(V):
        return signed_volume(*close_boundaries(V, db.F))

    names = np.array(seg.part_names)
    triangle_parts = face_parts(db.F, seg.labels)

    def by_part(V) -> dict[str, int]:
        """Intersecting triangle pairs of V, counted by their two parts."""
        pairs, _ = self_intersecting_pairs(V, db.F)
        parts = np.sort(triangle_parts[pairs], axis=1)
        keys, counts = np.unique(parts, axis=0, return_counts=True)
        return {
            f"{names[a]}/{names[b]}": int(n)
            for (a, b), n in zip(keys, counts, strict=True)
        }

    reference = 0.5 * (volume(X[s]) + volume(X[t]))
    result = {"database": str(args.db_dir), "source": args.source,
              "target": args.target, "part_count": seg.part_count,
              "source_P_percent": self_intersection_percent(X[s], db.F),
              "target_P_percent": self_intersection_percent(X[t], db.F)}  # fmt: skip
    if args.by_part:
        result["source_by_part"], result["target_by_part"] = (
            by_part(X[s]),
            by_part(X[t]),
        )
    for method in METHODS:
        sequence = interp.interpolate(
            s, t, np.linspace(0, 1, args.frames), Query(method, stretch=args.stretch)
        )
        frames = sequence.frames[1:-1]
        change = [abs(volume(V) - reference) / reference for V in frames]
        P = [self_intersection_percent(V, db.F) for V in frames]
        result[method] = {
            "volume_change_percent": 100 * float(np.mean(change)),
            "P_percent": float(np.mean(P)),
            "P_percent_per_frame": [round(float(x), 4) for x in P],
            "path_shapes": [len(path.shapes) for path in sequence.paths],
        }
        if args.by_part:
            result[method]["by_part_per_frame"] = [by_part(V) for V in frames]
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
