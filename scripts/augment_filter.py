"""Rule augment_filter: admit the samples of smallest V over all pairs."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

import json
from dataclasses import asdict
from pathlib import Path

from partmorph.augment import Sample, admission_count, lowest_volume_change
from partmorph.io.artifacts import write_json
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk) as log:
    samples = []
    for path in smk.input.scores:
        pair = json.loads(Path(path).read_text())
        samples += [
            Sample(
                pair["source"], pair["target"], s["alpha"], s["V"], s["P"],
                change=s["V"] * pair["unit"],
            )
            for s in pair["samples"]
        ]  # fmt: skip
    count = admission_count(
        smk.params.shapes,
        len(samples),
        smk.params.admit_count,
        smk.params.admit_fraction,
    )
    admitted = lowest_volume_change(samples, count)
    write_json(
        smk.output.admitted,
        {
            "candidates": len(samples),
            "admitted": [{"name": s.name, **asdict(s)} for s in admitted],
        },
    )
    log.info(
        "admitted %d of %d samples (volume change up to %.4g)",
        count,
        len(samples),
        admitted[-1].change,
    )
