"""Rule augment_pairs: the seeded augmentation pairs, recorded."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # noqa: F821 (the checkout's library)

from partmorph.artifacts import write_json  # noqa: E402
from partmorph.workflow import stage  # noqa: E402

smk = snakemake  # noqa: F821
with stage(smk) as log:
    pairs = [{"source": s, "target": t} for s, t in smk.params.pairs]
    write_json(smk.output.pairs, {"seed": smk.params.seed, "pairs": pairs})
    log.info("%d pairs", len(pairs))
