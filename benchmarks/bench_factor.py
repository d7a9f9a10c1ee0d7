"""The Poisson systems' factorisation, shape by shape of a database.

Usage: python benchmarks/bench_factor.py [DB_DIR ...] (default: SCAPE)

For every shape of each database as a rest shape, times the factorisation of
its Laplacian three ways, in one run: SuperLU's LU in a minimum-degree order
made once per connectivity (what `poisson` did before commit 0bdec14), a
fresh qdldl LDL^T (its own AMD order and elimination tree), and the numeric
update of a qdldl factorisation made for the database's first shape (what
`poisson.LaplacianFactor` does for every later source). Then prepares every
shape as a source on the database's shared ordering, as `parts` and `arap`
do, and counts the ones it refuses. Prints medians in ms and the ratios of
medians, as one JSON object per database.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np
import qdldl
from scipy.sparse.linalg import splu

from partmorph.errors import PartmorphError
from partmorph.geometry import face_areas, face_frame_entries
from partmorph.io.database import ingest
from partmorph.poisson import PoissonSolver, assembled_system, mesh_ordering
from partmorph.rotations import inverse_entries

ROOT = Path(__file__).resolve().parents[1]


def ms(fn) -> float:
    start = time.perf_counter()
    fn()
    return 1e3 * (time.perf_counter() - start)


def database_factorisations(db_dir: Path) -> dict:
    db = ingest(db_dir)
    F = db.F
    ordering = mesh_ordering(F, db.X.shape[1])
    systems = []
    for V in db.X:
        inverse, _ = inverse_entries(face_frame_entries(V, F))
        L, _ = assembled_system(inverse, face_areas(V, F), ordering.assembly)
        systems.append((L, ordering.assembly.upper_triangle(L)))
    # SuperLU as before: a minimum-degree order of the first shape's pattern
    # (every shape's is the same), each shape factorised in it.
    order = np.argsort(
        splu(
            systems[0][0],
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        ).perm_c
    )
    shared = qdldl.Solver(systems[0][1], upper=True)
    superlu, fresh, update = [], [], []
    for L, U in systems:
        ordered = L[order][:, order].tocsc()
        superlu.append(
            ms(
                lambda ordered=ordered: splu(
                    ordered,
                    permc_spec="NATURAL",
                    diag_pivot_thresh=0.0,
                    options={"SymmetricMode": True},
                )
            )
        )
        fresh.append(ms(lambda U=U: qdldl.Solver(U, upper=True)))
        update.append(ms(lambda U=U: shared.update(U, upper=True)))
    refused = 0
    for V in db.X:
        try:
            PoissonSolver.prepare(V, F, ordering)
        except PartmorphError:
            refused += 1
    medians = {
        "superlu_ms": statistics.median(superlu),
        "qdldl_fresh_ms": statistics.median(fresh),
        "qdldl_update_ms": statistics.median(update),
    }
    return {
        "database": str(db_dir),
        "shapes": len(db.X),
        "unknowns": len(ordering.unknowns),
        **medians,
        "update_to_superlu": medians["qdldl_update_ms"] / medians["superlu_ms"],
        "update_to_fresh": medians["qdldl_update_ms"] / medians["qdldl_fresh_ms"],
        "sources_refused": refused,
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument(
        "db_dirs", nargs="*", type=Path, default=[ROOT.parent / "shared/data/scape"]
    )
    args = parser.parse_args()
    for db_dir in args.db_dirs:
        print(json.dumps(database_factorisations(db_dir), indent=2))


if __name__ == "__main__":
    main()
