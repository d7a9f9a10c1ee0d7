"""Rule augment_filter: admit the samples of smallest volume change over all pairs."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

import json
from dataclasses import asdict
from pathlib import Path

from partmorph.augment import (
    admission_count,
    lowest_volume_change,
    sample_measure,
    scored_samples,
)
from partmorph.gradient import one_subject
from partmorph.io.artifacts import write_json
from partmorph.io.database import Database
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk) as log:
    db = Database.load(smk.input.aligned)
    measure = sample_measure(
        smk.params.rank, one_subject(db.X, db.F, db.synthesized_mask)
    )
    samples = []
    for path in smk.input.scores:
        samples += scored_samples(json.loads(Path(path).read_text()), measure)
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
            "rank": smk.params.rank,
            "measure": measure,
            "candidates": len(samples),
            "admitted": [{"name": s.name, **asdict(s)} for s in admitted],
        },
    )
    log.info(
        "admitted %d of %d samples by %s (volume change up to %.4g)",
        count,
        len(samples),
        measure,
        admitted[-1].change,
    )
