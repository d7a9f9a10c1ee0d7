"""Which files of two workflow runs differ, their version folders aside.

Usage: python benchmarks/compare_results.py RESULTS_A RESULTS_B

A refactor that keeps behaviour gives new stage versions (the code is part
of each version) but the same data. This compares two ``results/`` folders
file by file by sha256, with every path's version folder dropped
(``<db>/<stage>/<version>/...``), skipping logs and the ``latest`` links,
and prints how many are identical and, per file name, which differ.
"""

from __future__ import annotations

import argparse
import hashlib
from collections import defaultdict
from pathlib import Path


def digests(results: Path) -> dict[tuple[str, ...], str]:
    """sha256 of every file under `results`, keyed by its path without the
    version folder."""
    out = {}
    for path in sorted(results.rglob("*")):
        if path.is_symlink() or not path.is_file():
            continue
        parts = path.relative_to(results).parts
        if "logs" in parts or "latest" in parts or len(parts) < 4:
            continue
        key = (parts[0], parts[1], *parts[3:])  # db, stage, (version), rest
        out[key] = hashlib.sha256(path.read_bytes()).hexdigest()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", type=Path)
    parser.add_argument("b", type=Path)
    args = parser.parse_args()
    a, b = digests(args.a), digests(args.b)
    for name, only in (("a", set(a) - set(b)), ("b", set(b) - set(a))):
        for key in sorted(only):
            print(f"only in {name}: {'/'.join(key)}")
    differ = defaultdict(list)
    for key in sorted(set(a) & set(b)):
        if a[key] != b[key]:
            differ[key[-1]].append("/".join(key))
    same = sum(a[key] == b[key] for key in set(a) & set(b))
    print(f"{same} identical of {len(set(a) & set(b))} files in both")
    for name, keys in sorted(differ.items()):
        print(f"differ: {name} x{len(keys)}, e.g. {keys[0]}")


if __name__ == "__main__":
    main()
