"""Where a workflow run's time went, from the manifests its jobs wrote.

Usage: python benchmarks/stage_times.py RESULTS_DIR [RESULTS_DIR ...]

Every job's manifest.json records when its stage started and finished. For
each stage (rule) found below the given directories (for example
`results/scape/augment/latest` and `results/scape-A`), prints the number of
jobs, their summed run time and the wall-clock span from the first start to
the last finish, as JSON; `all` spans every job. Job run time excludes
Snakemake's own scheduling and the interpreter start-up of each job.
"""

from __future__ import annotations

import argparse
import json
from datetime import datetime
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("dirs", nargs="+", type=Path)
    args = parser.parse_args()
    jobs = []
    for directory in args.dirs:
        for path in sorted(directory.resolve().rglob("manifest.json")):
            manifest = json.loads(path.read_text())
            jobs.append(
                (
                    manifest["stage"],
                    datetime.fromisoformat(manifest["started"]),
                    datetime.fromisoformat(manifest["finished"]),
                )
            )
    if not jobs:
        raise SystemExit(f"no manifest.json below {', '.join(map(str, args.dirs))}")
    out = {}
    for stage in sorted({j[0] for j in jobs}) + ["all"]:
        mine = [j for j in jobs if stage in ("all", j[0])]
        out[stage] = {
            "jobs": len(mine),
            "job_seconds": round(sum((f - s).total_seconds() for _, s, f in mine), 1),
            "wall_seconds": round(
                (max(f for *_, f in mine) - min(s for _, s, _ in mine)).total_seconds(),
                1,
            ),
        }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
