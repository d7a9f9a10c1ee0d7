"""Rule augment_sample: one pair's part-based sequence at the sample times."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # noqa: F821 (the checkout's library)

from partmorph.artifacts import save_npz  # noqa: E402
from partmorph.workflow import run_query, stage  # noqa: E402

smk = snakemake  # noqa: F821
with stage(smk) as log:
    _, _, sequences = run_query(smk, smk.params.alphas, ["parts"])
    sequence = sequences["parts"]
    save_npz(smk.output.samples, {"frames": sequence.frames, "alphas": sequence.alphas})
    log.info("%d samples; timings (ms): %s", len(sequence.alphas), sequence.timings_ms)
