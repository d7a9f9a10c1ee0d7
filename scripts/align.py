"""Rule align: every shape rigidly onto the reference's dominant part."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

import numpy as np

from partmorph.io.artifacts import load_artifact, save_npz
from partmorph.io.database import Database
from partmorph.segmentation import Segmentation
from partmorph.workflow.pipeline import aligned_database
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk) as log:
    db = Database.load(smk.input.database)
    seg = load_artifact(smk.input.segmentation, Segmentation)
    reference = db.reference(smk.params.align.get("reference"))
    aligned, R, t = aligned_database(db, seg, reference)
    aligned.save(smk.output.aligned)
    save_npz(smk.output.transforms, {"R": R, "t": t, "reference": np.int64(reference)})
    log.info("aligned %d shapes on %s", db.shape_count, db.names[reference])
