"""How long Snakemake takes to build the augmentation's DAG at scale (issue #14).

Writes a config for a database directory (default: a generated humanoid of
10,000 shapes, made with `partmorph generate` when missing) with
`augment.pairs` pairs, then times `snakemake -n -- augmentation` (the DAG
of every job, nothing run) in a fresh results folder, and prints the wall
time and the job counts per rule.

Usage: python benchmarks/bench_dag.py --work DIR [--db DIR | --shapes 10000]
       [--pairs 1000]
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, required=True)
    parser.add_argument("--db", type=Path, help="a directory of meshes")
    parser.add_argument("--shapes", type=int, default=10000)
    parser.add_argument("--pairs", type=int, default=1000)
    args = parser.parse_args()
    db = args.db or args.work / f"humanoid_{args.shapes}"
    if not db.exists():
        subprocess.run(
            [sys.executable, "-m", "partmorph.cli", "generate", "humanoid",
             "--shapes", str(args.shapes), "--out", str(db), "--quiet"],
            check=True,
        )  # fmt: skip
    names = sorted(p.stem for p in db.iterdir() if p.suffix == ".ply")
    if len(names) < 2:
        raise SystemExit(f"{db}: fewer than two .ply meshes")
    results = args.work / "dag_results"
    if results.exists():
        raise SystemExit(f"{results} exists: give a fresh --work")
    config = {
        "results": str(results),
        "database": {"name": "big", "path": str(db.resolve())},
        "segment": {"parts": 10},
        "interpolate": {"pairs": [[names[1], names[-1]]], "random_pairs": 0},
        # The paper's 71 -> 200 ratio would admit more samples than exist.
        "augment": {"pairs": args.pairs, "samples": 10, "admit_fraction": 0.5},
    }
    configfile = args.work / "dag.yaml"
    configfile.write_text(yaml.safe_dump(config))
    command = [sys.executable, "-m", "snakemake", "-n", "--cores", "2"]
    command += ["--configfile", str(configfile), "--quiet", "rules"]
    command += ["--", "augmentation"]
    start = time.perf_counter()
    run = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if run.returncode != 0:
        raise SystemExit(run.stdout[-2000:] + run.stderr[-2000:])
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", run.stdout, re.MULTILINE))
    row = {"shapes": len(names), "pairs": args.pairs, "dry_run_seconds": seconds}
    print(json.dumps({**row, "jobs": counts}, indent=2))


if __name__ == "__main__":
    main()
