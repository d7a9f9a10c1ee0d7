"""What the workflow's parse costs: `snakemake -n` and its partmorph imports.

Every Snakemake invocation (and every cluster job) parses the Snakefile and
`rules/*.smk` before it does anything, so what `rules/common.smk` imports is
paid on every run. For a checkout (default: this one) this times `--runs`
dry runs of a config (default: the checkout's `config/config.yaml`) in fresh
empty results folders (the wall time, and the parse's alone: Snakemake's own
start-up, its plugins', can outweigh it), then the import of the partmorph
modules the rule files import (`python -X importtime`, one fresh interpreter
per run), and lists the third-party packages those imports load, heaviest
first.

Usage: python benchmarks/bench_parse.py [--checkout DIR] [--runs 5]
       [--configfile FILE ...]
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
IMPORT = re.compile(r"^from (partmorph(?:\.\w+)*) import", re.MULTILINE)


def parse_imports(checkout: Path) -> list[str]:
    """The partmorph modules that the checkout's rule files import at parse
    (at top level: an import inside a function runs only when it is called)."""
    found = IMPORT.findall(
        "".join(p.read_text() for p in sorted((checkout / "rules").glob("*.smk")))
    )
    return list(dict.fromkeys(found))


# Runs Snakemake's command line with the top-level include (the Snakefile
# and every rule file it includes) timed.
TIMED_PARSE = """
import runpy, sys, time
import snakemake.api
from snakemake.workflow import Workflow
include, depth = Workflow.include, [0]
def timed(self, *args, **kwargs):
    depth[0] += 1
    start = time.perf_counter()
    try:
        return include(self, *args, **kwargs)
    finally:
        depth[0] -= 1
        if depth[0] == 0:
            print(f"parse-seconds {time.perf_counter() - start}", file=sys.stderr)
Workflow.include = timed
sys.argv = ["snakemake", *sys.argv[1:]]
runpy.run_module("snakemake", run_name="__main__")
"""


def dry_runs(
    checkout: Path, configfiles: list[Path], runs: int
) -> list[tuple[float, float]]:
    """Wall time and parse time (Snakefile and rule files) of `runs` dry runs
    of the checkout's Snakefile, each in a fresh working directory (no
    results: the whole DAG is built)."""
    command = [sys.executable, "-c", TIMED_PARSE, "-n", "--quiet", "--cores", "1"]
    command += ["--snakefile", str(checkout / "Snakefile")]
    if configfiles:
        command += ["--configfile", *map(str, configfiles)]
    times = []
    for _ in range(runs):
        with tempfile.TemporaryDirectory() as work:
            start = time.perf_counter()
            result = subprocess.run(
                [*command, "--directory", work],
                check=True,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.PIPE,
                text=True,
            )
            wall = time.perf_counter() - start
        parse = re.search(r"^parse-seconds (\S+)$", result.stderr, re.MULTILINE)
        times.append((wall, float(parse[1])))
    return times


def import_profile(
    checkout: Path, modules: list[str]
) -> tuple[dict[str, float], dict[str, float]]:
    """Seconds to import each of `modules` from the checkout's library in a
    fresh interpreter, in turn (what an earlier one imported is not counted
    again), and the seconds spent in importing each third-party package on
    the way (what it imports of other packages included: the figures
    overlap)."""
    code = "; ".join(f"import {m}" for m in modules)
    env = {**os.environ, "PYTHONPATH": str(checkout / "src")}
    result = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", code],
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    lines = []
    for line in result.stderr.splitlines():
        match = re.match(r"import time:\s+\d+ \|\s+(\d+) \|( *)(\S+)$", line)
        if match is not None:
            lines.append((int(match[1]) / 1e6, len(match[2]), match[3]))
    # A module is listed after what it imports, one level deeper: walking
    # back, the stack holds a line's importers. A package's time is that of
    # its modules imported from outside it.
    own, packages, stack = {}, {}, []
    for cumulative, depth, name in reversed(lines):
        top = name.split(".")[0]
        while stack and stack[-1][0] >= depth:
            stack.pop()
        importer = stack[-1][1] if stack else None
        stack.append((depth, top))
        if importer is None and top == "partmorph":  # what the code imports
            own[name] = cumulative
        elif (
            importer != top
            and top != "partmorph"
            and top not in sys.stdlib_module_names
            and not top.startswith("_")
        ):
            packages[top] = packages.get(top, 0.0) + cumulative
    return dict(reversed(own.items())), dict(
        sorted(packages.items(), key=lambda kv: -kv[1])
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checkout", type=Path, default=ROOT)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--configfile", type=Path, nargs="*", default=[])
    args = parser.parse_args()
    checkout = args.checkout.resolve()
    modules = parse_imports(checkout)
    imports = [import_profile(checkout, modules) for _ in range(args.runs)]
    seconds = [sum(own.values()) for own, _ in imports]
    print(f"{checkout}: the rule files import {', '.join(modules)}")
    print(
        f"  their import: median {statistics.median(seconds):.3f} s, "
        f"min {min(seconds):.3f} s over {args.runs} fresh interpreters"
    )
    own = [f"{name} {s:.3f} s" for name, s in imports[-1][0].items() if s >= 0.01]
    print("  each in turn (last run, >= 10 ms):", ", ".join(own) or "none")
    heavy = [f"{name} {s:.3f} s" for name, s in imports[-1][1].items() if s >= 0.01]
    print(
        "  packages loaded (with what they import, >= 10 ms):",
        ", ".join(heavy) or "none",
    )
    runs = dry_runs(checkout, args.configfile, args.runs)
    for label, seconds in (
        ("snakemake -n", [wall for wall, _ in runs]),
        ("  of which the parse (Snakefile and rules/)", [p for _, p in runs]),
    ):
        print(
            f"  {label}: median {statistics.median(seconds):.2f} s, "
            f"min {min(seconds):.2f} s over {args.runs} runs"
        )


if __name__ == "__main__":
    main()
