"""Rule augment_sample: one pair's part-based sequence at the sample times."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

from partmorph.io.artifacts import save_npz
from partmorph.workflow.stage import run_query, stage

smk = snakemake
with stage(smk) as log:
    _, _, sequences = run_query(smk, smk.params.alphas, ["parts"])
    sequence = sequences["parts"]
    save_npz(smk.output.samples, {"frames": sequence.frames, "alphas": sequence.alphas})
    log.info("%d samples; timings (ms): %s", len(sequence.alphas), sequence.timings_ms)
