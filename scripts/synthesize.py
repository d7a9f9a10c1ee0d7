"""Rule synthesize: generate an articulated family as a directory of meshes."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

from partmorph.io.artifacts import remesh_cache, write_json
from partmorph.io.database import Database, write_database
from partmorph.synthetic import articulated_family, truth_labels
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk) as log:
    family = articulated_family(**smk.params.generate, cache=remesh_cache())
    write_database(Database(family.X, family.F, family.names), smk.output.meshes)
    write_json(smk.output.truth, truth_labels(family))
    log.info("%d shapes of %d vertices", *family.X.shape[:2])
