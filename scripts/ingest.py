"""Rule ingest: read and validate a mesh directory into one database artifact."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

from pathlib import Path

from partmorph.io.database import ingest
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk) as log:
    # The generated directory itself, or the files of a database directory.
    meshes = [Path(p) for p in smk.input.meshes]
    database = ingest(meshes[0] if meshes[0].is_dir() else meshes[0].parent)
    database.save(smk.output.database)
    log.info("%d shapes of %d vertices", database.shape_count, database.vertex_count)
