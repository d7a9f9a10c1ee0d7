"""Time of a large database's k-nearest-neighbour graphs (`graphs.part_graphs`).

Usage: python benchmarks/bench_knn.py DB_DIR --work DIR [--parts K]
       [--neighbours k]
       python benchmarks/bench_knn.py --noise M [--neighbours k]

The first run ingests DB_DIR (for example `partmorph generate humanoid
--shapes 10000`'s folder), segments it into K parts (default 10, as
`bench_scale.py`) and aligns it on its first shape, and keeps the aligned
shapes and the labels in DIR/aligned.npz; every run loads them and times the
graphs of the K parts and of the whole shape, as the command line and the
workflow build them beyond `graphs.DENSE_MAX_SHAPES` shapes, and prints, as
one JSON object, the seconds, the shapes, the parts and a digest of the
neighbour lists (equal digests: equal neighbours, in the same order).

With --noise M, the shapes are M of 200 vertices of seeded Gaussian noise,
one part: coordinates of no low dimension, the search's worst case.

With --check, also (after the timing) each graph's comparison with the
search before commit b32c779, faiss ``IndexFlatL2`` on the full centred
coordinates in float32: the shapes whose neighbour sets differ, and how many
of those a float64 brute force (from the differences) agrees with, the new
lists' and the old.

It imports `partmorph` from wherever Python finds it, so that two trees can
be timed against each other, e.g. ``farm-bench --vs "sh -c 'PYTHONPATH=OLD/src
exec python benchmarks/bench_knn.py DB --work DIR'" -- python
benchmarks/bench_knn.py DB --work DIR``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import time
from pathlib import Path

import faiss
import numpy as np

from partmorph.graphs import DEFAULT_NEIGHBOURS, part_graphs
from partmorph.io.database import ingest
from partmorph.workflow.pipeline import aligned_database, database_segmentation


def aligned(directory: Path, work: Path, parts: int) -> tuple[np.ndarray, np.ndarray]:
    """The aligned shapes (m, n, 3) and labels (n,) of `directory`, from
    WORK/aligned.npz once made."""
    cache = work / "aligned.npz"
    if not cache.exists():
        db = ingest(directory)
        seg = database_segmentation(db, 0, parts)
        X = aligned_database(db, seg, 0)[0].X
        work.mkdir(parents=True, exist_ok=True)
        np.savez(cache, X=X, labels=seg.labels)
    data = np.load(cache)
    return data["X"], data["labels"]


def check(X: np.ndarray, labels: np.ndarray, graphs) -> list[dict]:
    """`--check`: per graph (the parts', then the whole shape's), the shapes
    whose neighbour sets differ from faiss's float32 search on the full
    coordinates, and of those, how many a float64 brute force agrees with."""
    m, k = len(X), graphs.W.neighbours.shape[2]
    rows = []
    vertex_sets = [labels == part for part in range(int(labels.max()) + 1)]
    found = [*graphs.W.neighbours, graphs.whole.neighbours[0]]
    for inside, new in zip([*vertex_sets, slice(None)], found, strict=True):
        Y = X[:, inside].reshape(m, -1)
        Y = Y - Y.mean(axis=0)
        index = faiss.IndexFlatL2(Y.shape[1])
        index.add(Y.astype(np.float32))
        _, old = index.search(Y.astype(np.float32), k + 1)
        differ, new_right, old_right = 0, 0, 0
        for i in range(m):
            old_i = set(old[i][old[i] != i][:k].tolist())
            if old_i == set(new[i].tolist()):
                continue
            differ += 1
            distances = ((Y - Y[i]) ** 2).sum(axis=1)
            distances[i] = np.inf
            truth = set(np.argsort(distances, kind="stable")[:k].tolist())
            new_right += truth == set(new[i].tolist())
            old_right += truth == old_i
        rows.append({"differ": differ, "new_right": new_right, "old_right": old_right})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("db_dir", type=Path, nargs="?")
    parser.add_argument("--work", type=Path)
    parser.add_argument("--noise", type=int, metavar="M")
    parser.add_argument("--check", action="store_true")
    parser.add_argument("--parts", type=int, default=10)
    parser.add_argument("--neighbours", type=int, default=DEFAULT_NEIGHBOURS)
    args = parser.parse_args()
    if args.noise:
        X = np.random.default_rng(0).normal(size=(args.noise, 200, 3))
        labels = np.zeros(200, dtype=np.int64)
    elif args.db_dir and args.work:
        X, labels = aligned(args.db_dir, args.work, args.parts)
    else:
        parser.error("give DB_DIR and --work, or --noise")
    start = time.perf_counter()
    graphs = part_graphs(X, labels, neighbours=args.neighbours, dense_max_shapes=0)
    seconds = time.perf_counter() - start
    digest = hashlib.sha256()
    for W in (graphs.W, graphs.whole):
        digest.update(np.ascontiguousarray(W.neighbours).tobytes())
    result = {
        "seconds": seconds,
        "shapes": len(X),
        "parts": int(labels.max()) + 1,
        "neighbours_sha256": digest.hexdigest()[:16],
    }
    if args.check:
        result["check"] = check(X, labels, graphs)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
