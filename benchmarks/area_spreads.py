"""The spread of every real database's surface areas, and what the stretch
"auto" of the method parts picks for it (`gradient.database_stretch`), both
of its measured shapes (a mesh directory's `synthesized.txt` lists the
others).

Usage: python benchmarks/area_spreads.py [NAME ...] [--data DIR]

A NAME ending in .npz is a database artifact (an augmented database's
`results/<db>-A/ingest/latest/database.npz`); for one with synthesized
shapes the spread of all its shapes is printed too.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from partmorph.gradient import ONE_SUBJECT_AREA_SPREAD, area_spread, database_stretch
from partmorph.io.database import Database, ingest

ROOT = Path(__file__).resolve().parents[1]
DATABASES = ("scape", "hand", "faust", "cat", "horse", "dancer")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=DATABASES)
    parser.add_argument("--data", type=Path, default=ROOT.parent / "shared/data")
    args = parser.parse_args()
    print(f"one subject below {ONE_SUBJECT_AREA_SPREAD:.1%}")
    for name in args.names:
        db = Database.load(name) if name.endswith(".npz") else ingest(args.data / name)
        synthesized = db.synthesized_mask
        spread = area_spread(db.X[~synthesized], db.F)
        chosen = database_stretch(db.X, db.F, synthesized)
        every = (
            f" (all shapes: {area_spread(db.X, db.F):.2%})" if synthesized.any() else ""
        )
        print(f"{name}: {spread:.2%}{every} -> {chosen}")


if __name__ == "__main__":
    main()
