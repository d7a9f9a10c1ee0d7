"""Rule augment_pairs: the seeded augmentation pairs, recorded."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

from partmorph.io.artifacts import write_json
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk) as log:
    pairs = [{"source": s, "target": t} for s, t in smk.params.pairs]
    write_json(smk.output.pairs, {"seed": smk.params.seed, "pairs": pairs})
    log.info("%d pairs", len(pairs))
