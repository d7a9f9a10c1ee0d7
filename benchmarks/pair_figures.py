"""One pair's volume change and self-intersection, method by method.

Usage: python benchmarks/pair_figures.py [DB_DIR] [--source NAME] [--target NAME]
       [--parts K] [--frames N] [--stretch ends|path|auto] [--by-part]
       [--contact-routes N] [--via PART]

Default: SCAPE mesh016 -> mesh007, 9 parts, 7 frames (alpha = 1/6 .. 5/6 for
the in-betweens), the database aligned and segmented as the experiment config
does (shape 0 the alignment reference). For every method, prints the mean
relative volume change of the in-betweens, mean |vol_i - vol*| / vol* in %
with vol* the mean of the two ends' volumes, each volume the signed volume of
the surface with its holes closed (`geometry.close_boundaries`), and the mean
P (% of self-intersecting triangles), with each in-between's P and the number
of shapes on each part's path and the query's timings (`parts` runs first: its
"paths" or "contacts" include the self-intersection tests of the database's
shapes); and the source's and target's own P; as one JSON object. --contact-
routes N is the query's (`query.Query.contact_routes`, for the method
`parts`). With --by-part, also where the triangles intersect: for the source,
the target and each in-between, the number of intersecting triangle pairs by
the parts of the two triangles ("part0/part0" for a fold within part0,
"part2/part3" for two parts in contact). With --via PART (a part's index),
also how much another path of that part would change the method `parts`: for
every other shape m, the part walks the shortest path to m and on from m to
the target in its own pruned graph, with the query's avoidance (the routes
--contact-routes chooses from; the other parts keep their paths), and "via"
lists, best P first, each route's mean P and volume change and its length
over the part's own path's (`GradientParts.path_lengths`).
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
    parser.add_argument("--contact-routes", type=int, default=0, metavar="N")
    parser.add_argument("--via", type=int, metavar="PART")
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

    def figures(frames) -> dict:
        """Mean volume change and P of the in-betweens, and each one's P."""
        change = [abs(volume(V) - reference) / reference for V in frames]
        P = [self_intersection_percent(V, db.F) for V in frames]
        return {
            "volume_change_percent": 100 * float(np.mean(change)),
            "P_percent": float(np.mean(P)),
            "P_percent_per_frame": [round(float(x), 4) for x in P],
        }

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
            s,
            t,
            np.linspace(0, 1, args.frames),
            Query(method, stretch=args.stretch, contact_routes=args.contact_routes),
        )
        frames = sequence.frames[1:-1]
        result[method] = {
            **figures(frames),
            "path_shapes": [len(path.shapes) for path in sequence.paths],
            "timings_ms": sequence.timings_ms,
        }
        if args.by_part:
            result[method]["by_part_per_frame"] = [by_part(V) for V in frames]
    if args.via is not None:
        query = Query(stretch=args.stretch)
        result["via"] = routes_via(interp, s, t, args.via, args.frames, query, figures)
    print(json.dumps(result, indent=2))


def routes_via(interp, s, t, k, frames, query, figures) -> list[dict]:
    """Part k's routes through every other shape, best P first (`--via`):
    those `query.Query.contact_routes` chooses from
    (`Interpolator.part_routes`), all of them."""
    alphas = np.linspace(0, 1, frames)
    sequence = interp.interpolate(s, t, alphas, query)
    paths = sequence.paths
    blocked = np.zeros((len(paths), len(interp.X)), dtype=bool)
    if sequence.avoided_self_intersecting:
        blocked |= interp.intersecting_parts
    gradient = interp.gradient
    own = gradient.path_lengths(paths[k].shapes, k).sum()
    routes = []
    every = len(interp.X)
    for route in interp.part_routes(k, paths[k], blocked, every, query.prune_factor):
        trial = [p.shapes for p in paths]
        trial[k] = route.shapes
        frames = gradient.frames(
            trial, alphas, sequence.stretch, progress=query.progress
        )
        length = gradient.path_lengths(route.shapes, k).sum()
        routes.append(
            {
                "shapes": [int(x) for x in route.shapes],
                "length_ratio": float(length / own),
            }
            | figures(frames[1:-1])
        )
    return sorted(routes, key=lambda r: r["P_percent"])


if __name__ == "__main__":
    main()
