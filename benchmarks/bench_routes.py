"""Time of finding the contact routes (`query.Query.contact_routes`) of a query.

Usage: [PYTHONPATH=<tree>/src] python benchmarks/bench_routes.py DB_DIR
       [--parts K] [--queries Q] [--routes N] [--prune-factor F]

For Q seeded random pairs of the database (segmented into K parts on shape
0, aligned, its graphs complete up to 2000 shapes and k-nearest-neighbour
ones beyond), the time of finding every part's routes (its N shortest
through one other shape; the dominant part's too, which the method has
tried since it lets that part reroute) at the prune factor F (default the
paper's 1.5; a small one cuts the graphs into many components, whose
shapes take the fallback), without the tries
themselves and without avoiding self-intersecting shapes (which would test
the whole database first). Prints one JSON object: the database's size and
graphs, the routes found per query, and the median and largest milliseconds
per query.

Run it with the source tree of another commit on PYTHONPATH to compare: trees
before commit 6b8b260 searched two paths per database shape for the legs
(`Interpolator.route_legs`); this script calls whichever the tree has.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

from partmorph.augment import random_pairs
from partmorph.io.database import ingest
from partmorph.query import PRUNE_FACTOR
from partmorph.workflow.pipeline import build_pipeline


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("db_dir", type=Path)
    parser.add_argument("--parts", type=int, default=10)
    parser.add_argument("--queries", type=int, default=5)
    parser.add_argument("--routes", type=int, default=3)
    parser.add_argument("--prune-factor", type=float, default=PRUNE_FACTOR)
    args = parser.parse_args()

    db = ingest(args.db_dir)
    interp = build_pipeline(db, 0, args.parts).interpolator
    K = interp.segmentation.part_count
    factor = args.prune_factor
    blocked = interp._blocked(None)
    times, counts = [], []
    for s, t in random_pairs(len(db.X), args.queries, 0):
        paths = interp._paths(s, t, factor, None, False)
        start = time.perf_counter()
        if hasattr(interp, "route_legs"):  # before 6b8b260
            legs = interp.route_legs(s, t, factor, blocked)
            routes = [
                interp.part_routes(k, paths[k], legs, blocked, args.routes)
                for k in range(K)
            ]
        else:
            routes = [
                interp.part_routes(k, paths[k], blocked, args.routes, factor)
                for k in range(K)
            ]
        times.append(1e3 * (time.perf_counter() - start))
        counts.append(sum(len(r) for r in routes))
    graphs = "knn" if type(interp.W).__name__ == "KnnGraphs" else "complete"
    print(
        json.dumps(
            {
                "database": str(args.db_dir),
                "shapes": len(db.X),
                "parts": K,
                "graphs": graphs,
                "prune_factor": factor,
                "queries": len(times),
                "routes_found": counts,
                "routes_ms": {"median": statistics.median(times), "max": max(times)},
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
