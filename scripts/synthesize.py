"""Rule synthesize: generate an articulated family as a directory of meshes."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # noqa: F821 (the checkout's library)

from partmorph.artifacts import write_json  # noqa: E402
from partmorph.database import Database, write_database  # noqa: E402
from partmorph.synthetic import articulated_family, truth_labels  # noqa: E402
from partmorph.workflow import stage  # noqa: E402

smk = snakemake  # noqa: F821
with stage(smk) as log:
    family = articulated_family(**smk.params.generate)
    write_database(Database(family.X, family.F, family.names), smk.output.meshes)
    write_json(smk.output.truth, truth_labels(family))
    log.info("%d shapes of %d vertices", *family.X.shape[:2])
