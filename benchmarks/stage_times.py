"""Where a workflow run's time went, from the manifests its jobs wrote.

Usage: python benchmarks/stage_times.py RESULTS_DIR [RESULTS_DIR ...]
       python benchmarks/stage_times.py --read-by MANIFEST [MANIFEST ...]
       python benchmarks/stage_times.py --benchmarks LOG_DIR [LOG_DIR ...]

Every job's manifest.json records when its stage started and finished. For
each stage (rule) found below the given directories (for example
`results/scape/augment/latest` and `results/scape-A`), prints the number of
jobs, their summed run time and the wall-clock span from the first start to
the last finish, as JSON; `all` spans every job. Job run time excludes
Snakemake's own scheduling and the interpreter start-up of each job.

With `--read-by`, only the jobs whose outputs the given manifests read are
counted: `--read-by results/*/tables/latest/manifest.json` times exactly the
evaluation behind the newest tables (a directory can also hold versions made
for other pairs). Manifests name their inputs relative to the directory the
workflow ran in: run it from there.

With `--benchmarks`, the jobs' own measurements instead: the
`*.benchmark.tsv` files Snakemake's `benchmark:` directive writes below the
given log directories (`results/<db>/logs`; every rule has one), which time
each job whole, interpreter start-up included. Prints, per stage,
the number of jobs, their summed seconds and their peak resident memory.
"""

from __future__ import annotations

import argparse
import json
from datetime import datetime
from pathlib import Path


def benchmark_times(dirs: list[Path]) -> dict:
    """Per stage: jobs, summed seconds and peak RSS (MB) of the benchmark files."""
    out: dict[str, dict] = {}
    for path in sorted(p for d in dirs for p in d.rglob("*.benchmark.tsv")):
        parts = path.relative_to(next(d for d in dirs if path.is_relative_to(d))).parts
        stage = parts[0]
        if stage == "augment":  # augment/<version>/{pairs,samples,scores,...}
            stage += "_" + parts[2].split(".")[0]
        header, row = path.read_text().splitlines()[:2]
        values = dict(zip(header.split("\t"), row.split("\t"), strict=True))
        entry = out.setdefault(
            stage, {"jobs": 0, "job_seconds": 0.0, "max_rss_mb": 0.0}
        )
        entry["jobs"] += 1
        entry["job_seconds"] += float(values["s"])
        if values.get("max_rss", "NA") != "NA":
            entry["max_rss_mb"] = max(entry["max_rss_mb"], float(values["max_rss"]))
    for entry in out.values():
        entry["job_seconds"] = round(entry["job_seconds"], 1)
    return out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("dirs", nargs="*", type=Path)
    parser.add_argument("--read-by", nargs="+", type=Path, default=[])
    parser.add_argument("--benchmarks", nargs="+", type=Path, default=[])
    args = parser.parse_args()
    if args.benchmarks:
        print(
            json.dumps(
                benchmark_times([d.resolve() for d in args.benchmarks]), indent=2
            )
        )
        return
    paths = {p for d in args.dirs for p in d.resolve().rglob("manifest.json")}
    for reader in args.read_by:
        for name in json.loads(reader.read_text())["inputs"]:
            file = Path(name).resolve()
            beside = file.parent / "manifest.json"
            # One interpolate job writes every method of its pair, and its
            # manifest stands in pairs/<source>/<target>/ of the version.
            pair = (
                file.parents[3] / "pairs" / file.parent.parent.name / file.parent.name
            )
            for manifest in (beside, pair / "manifest.json"):
                if manifest.exists():
                    paths.add(manifest)
                    break
    jobs = []
    for path in sorted(paths):
        manifest = json.loads(path.read_text())
        jobs.append(
            (
                manifest["stage"],
                datetime.fromisoformat(manifest["started"]),
                datetime.fromisoformat(manifest["finished"]),
            )
        )
    if not jobs:
        raise SystemExit("no manifest.json found")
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
