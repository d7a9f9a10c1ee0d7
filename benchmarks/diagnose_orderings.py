"""Why three rows of Table 2 miss the paper's orderings with the paper's method.

Usage: python benchmarks/diagnose_orderings.py [--data DIR] [--pairs 20]

Each database is segmented, aligned and queried as its experiment config does
(the experiments' part counts, evaluation pairs ``random_pairs(m, pairs,
seed=0)``, alpha = 1/6 .. 5/6, fast volume backend, the workflow's
tetrahedralization cache, so that V is in the tables' units). Prints JSON:

- ``census``: for all six databases, the share of shapes with a
  self-intersecting triangle, their mean P (%), how many shapes each part
  (the experiment's segmentation) would avoid with
  `graphs.self_intersecting_parts`, and the spread of the shapes' enclosed
  volumes, (max - min) / mean in % (one person's poses, except FAUST's ten
  people): the scale of what a walk through the database can inherit.
- ``P``: Dancer and Horse. Mean P and V of the paper's method (Paper), M1
  and M2 over the pairs, then of Paper and M1 when every part avoids the
  shapes in which it self-intersects (`graphs.self_intersecting_parts`, what
  the method parts does by default); and the paired difference P(Paper) -
  P(M2) with a 95 % bootstrap interval over the pairs (taken as independent,
  although a pair and its reverse can both be drawn); and, for Paper, M1 and
  M2, the mean number of intersecting triangles per
  in-between split by origin: inherited from a path shape (of the
  triangle's own part), new where the merge moves vertices (seams), new
  elsewhere.
- ``faust``: V of M1 and M2; the share of M1's intermediate shapes that
  belong to neither the source's nor the target's person (subject = index //
  10); V of M1 and M2 when the database holds only those two people's shapes
  (re-aligned, so in a unit of their own, the same for both); and V of M1 and
  M2 with every shape aligned on the whole body instead of the dominant
  part.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from experiments import DATABASES, experiment_parts

from partmorph.augment import random_pairs
from partmorph.geometry import self_intersecting_faces
from partmorph.graphs import self_intersecting_parts
from partmorph.io.artifacts import DiskCache, tetwild_folder
from partmorph.io.database import Database, ingest
from partmorph.metrics import (
    enclosed_volume,
    score_sequence,
    self_intersection_percent,
)
from partmorph.query import Query
from partmorph.segmentation import face_parts, rigid_segmentation
from partmorph.workflow.pipeline import build_pipeline

ROOT = Path(__file__).resolve().parents[1]
ALPHAS = np.linspace(0.0, 1.0, 7)


def prepared(X, F, labels):
    """The interpolator of a database aligned on its dominant part."""
    names = tuple(str(i) for i in range(len(X)))
    return build_pipeline(Database(X, F, names), 0, labels=labels).interpolator


def scores(interpolator, pairs, method, cache, avoid=None):
    """(pairs, 2): V and P of each pair's in-betweens."""
    X, F = interpolator.X, interpolator.F
    out = []
    for s, t in pairs:
        sequence = interpolator.interpolate(s, t, ALPHAS, Query(method), avoid)
        result = score_sequence(X[s], X[t], sequence.frames[1:-1], F, "fast", cache)
        out.append((result["V"], result["P"]))
    return np.array(out)


def intersection_sources(interpolator, pairs, method):
    """Mean intersecting triangles per in-between, by where they come from.

    inherited: the triangle also intersects in one of the path shapes of its
    own part (`segmentation.face_parts`; for M1 and M2, of the whole path,
    which for M2 is the two ends); at seams: not inherited, and
    a corner lies where the merge moves vertices (the seam smoothing region or
    the blended rings); elsewhere: the rest.
    """
    X, F = interpolator.X, interpolator.F
    face_part = face_parts(F, interpolator.segmentation.labels)
    query = Query(method)
    smoother, blend = interpolator.seam_operators(query.seam_width, query.blend_width)
    merged = np.zeros(len(X[0]), dtype=bool)
    merged[smoother.region] = True
    if blend is not None:
        merged[blend.vertices] = True
    at_seam = merged[F].any(axis=1)

    def intersecting(V):
        mask = np.zeros(len(F), dtype=bool)
        mask[self_intersecting_faces(V, F)] = True
        return mask

    shape_faces = {}
    counts = []
    for s, t in pairs:
        sequence = interpolator.interpolate(s, t, ALPHAS, query)
        inherited = np.zeros(len(F), dtype=bool)
        for k, path in enumerate(sequence.paths):
            own = face_part == k if len(sequence.paths) > 1 else np.ones(len(F), bool)
            for i in path.shapes:
                if i not in shape_faces:
                    shape_faces[i] = intersecting(X[i])
                inherited |= shape_faces[i] & own
        for V in sequence.frames[1:-1]:
            found = intersecting(V)
            new = found & ~inherited
            counts.append([found.sum(), (found & inherited).sum(),
                           (new & at_seam).sum(), (new & ~at_seam).sum()])  # fmt: skip
    names = ("total", "inherited", "new at seams", "new elsewhere")
    return dict(zip(names, map(float, np.mean(counts, axis=0)), strict=True))


def paired_interval(a, b, seed=0, draws=10000):
    """Mean of a - b and its 95 % bootstrap interval over the pairs."""
    d = np.asarray(a) - np.asarray(b)
    rng = np.random.default_rng(seed)
    means = d[rng.integers(0, len(d), size=(draws, len(d)))].mean(axis=1)
    return [float(d.mean()), *map(float, np.percentile(means, [2.5, 97.5]))]


def census(data):
    out = {}
    for name in DATABASES:
        db = ingest(data / name)
        labels = rigid_segmentation(db.X, db.F, experiment_parts(name))
        P = np.array([self_intersection_percent(V, db.F) for V in db.X])
        volume = np.array([enclosed_volume(V, db.F) for V in db.X])
        out[name] = {
            "shapes": len(P),
            "self_intersecting_share": float(np.mean(P > 0)),
            "mean_P": float(P.mean()),
            "avoided shapes per part": self_intersecting_parts(db.X, db.F, labels)
            .sum(axis=1)
            .tolist(),
            "volume_spread_percent": float(100 * np.ptp(volume) / volume.mean()),
        }
    return out


def p_rows(data, name, count):
    db = ingest(data / name)
    labels = rigid_segmentation(db.X, db.F, experiment_parts(name))
    interp = prepared(db.X, db.F, labels)
    pairs = random_pairs(len(db.X), count, seed=0)
    cache = DiskCache(tetwild_folder())
    avoid = self_intersecting_parts(interp.X, db.F, interp.segmentation.labels)
    runs = {
        "Paper": scores(interp, pairs, "paper", cache),
        "M1": scores(interp, pairs, "whole", cache),
        "M2": scores(interp, pairs, "linear", cache),
        "Paper avoiding": scores(interp, pairs, "paper", cache, avoid),
        "M1 avoiding": scores(interp, pairs, "whole", cache, avoid),
    }
    out = {
        k: {"V": float(r[:, 0].mean()), "P": float(r[:, 1].mean())}
        for k, r in runs.items()
    }
    out["P(Paper) - P(M2)"] = paired_interval(runs["Paper"][:, 1], runs["M2"][:, 1])
    out["intersecting triangles per in-between"] = {
        label: intersection_sources(interp, pairs, method)
        for label, method in (("Paper", "paper"), ("M1", "whole"), ("M2", "linear"))
    }
    return out


def faust_rows(data, count):
    db = ingest(data / "faust")
    labels = rigid_segmentation(db.X, db.F, experiment_parts("faust"))
    interp = prepared(db.X, db.F, labels)
    pairs = random_pairs(len(db.X), count, seed=0)
    cache = DiskCache(tetwild_folder())
    out = {
        "M1": float(scores(interp, pairs, "whole", cache)[:, 0].mean()),
        "M2": float(scores(interp, pairs, "linear", cache)[:, 0].mean()),
    }
    foreign, inner, own = 0, 0, {"whole": [], "linear": []}
    for s, t in pairs:
        whole = interp.interpolate(s, t, ALPHAS[:1], Query("whole"))
        path = whole.paths[0].shapes[1:-1]
        people = {s // 10, t // 10}
        foreign += sum(i // 10 not in people for i in path)
        inner += len(path)
        # The same query in a database of the two people's shapes only.
        keep = np.flatnonzero(np.isin(np.arange(len(db.X)) // 10, list(people)))
        small = prepared(db.X[keep], db.F, labels)
        where = {int(i): j for j, i in enumerate(keep)}
        for method, values in own.items():
            pair = [(where[s], where[t])]
            values.append(scores(small, pair, method, cache)[0, 0])
    out["M1 intermediates of other people"] = foreign / max(inner, 1)
    out["M1, two people's shapes only"] = float(np.mean(own["whole"]))
    out["M2, two people's shapes only"] = float(np.mean(own["linear"]))
    whole = np.zeros(len(labels), dtype=np.int64)
    body = prepared(db.X, db.F, whole)
    out["M1, aligned on the whole body"] = float(
        scores(body, pairs, "whole", cache)[:, 0].mean()
    )
    out["M2, aligned on the whole body"] = float(
        scores(body, pairs, "linear", cache)[:, 0].mean()
    )
    return out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data")
    parser.add_argument("--pairs", type=int, default=20)
    args = parser.parse_args()
    out = {"census": census(args.data)}
    out["P"] = {
        name: p_rows(args.data, name, args.pairs) for name in ("dancer", "horse")
    }
    out["faust"] = faust_rows(args.data, args.pairs)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
