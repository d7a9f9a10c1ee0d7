"""Time the parse-time check of finished artifacts against their manifests.

    python benchmarks/bench_verify.py results/scape

Every version folder under the given stage folders is checked, first with an
empty cache (every file is hashed, as on the first parse after a copy), then
with the cache that run left (only stat calls), as on every later parse.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from partmorph.workflow.provenance import verify_outputs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("databases", nargs="+", type=Path, help="results/<database>")
    args = parser.parse_args()
    folders = [
        version
        for database in args.databases
        for stage in sorted(database.iterdir())
        if stage.is_dir() and stage.name != "logs"
        for version in sorted(stage.iterdir())
        if version.is_dir() and not version.is_symlink()
    ]
    manifests = sum(1 for f in folders for _ in f.rglob("manifest.json"))
    size = sum(p.stat().st_size for f in folders for p in f.rglob("*") if p.is_file())
    print(
        f"{len(folders)} version folders, {manifests} manifests, {size / 2**30:.2f} GiB"
    )
    with tempfile.TemporaryDirectory() as scratch:
        cache = Path(scratch) / "verified.json"
        for label in ("cold (hashes every file)", "warm (cached by size, mtime)"):
            start = time.perf_counter()
            problems = verify_outputs(folders, cache)
            seconds = time.perf_counter() - start
            print(f"{label}: {seconds:.3f} s, {len(problems)} problems")


if __name__ == "__main__":
    main()
