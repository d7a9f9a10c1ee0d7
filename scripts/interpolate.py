"""Rule interpolate: one pair's sequence by every method the run asks for."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

import numpy as np

from partmorph.io.artifacts import save_npz, write_json
from partmorph.workflow.stage import run_query, stage

smk = snakemake
with stage(smk) as log:
    alphas = np.linspace(0.0, 1.0, smk.params.query["frames"])
    db, seg, sequences = run_query(smk, alphas, smk.params.methods)
    for method, sequence in sequences.items():
        save_npz(
            smk.output[f"{method}_frames"],
            {"frames": sequence.frames, "F": db.F, "alphas": alphas},
        )
        summary = sequence.summary(db.names, seg.part_names)
        write_json(smk.output[f"{method}_summary"], summary)
        write_json(smk.output[f"{method}_timings"], {"timings_ms": sequence.timings_ms})
        log.info("%s timings (ms): %s", method, sequence.timings_ms)
