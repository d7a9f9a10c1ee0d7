"""Rule graphs: the Eq. 2 weights of every part."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

from partmorph.io.artifacts import load_artifact, save_artifact, write_json
from partmorph.io.database import Database
from partmorph.segmentation import Segmentation
from partmorph.workflow.pipeline import segmentation_graphs
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk) as log:
    db = Database.load(smk.input.aligned)
    seg = load_artifact(smk.input.segmentation, Segmentation)
    graphs, weights_ms = segmentation_graphs(
        db, seg, smk.params.graphs["neighbours"], smk.params.graphs["dense_max_shapes"]
    )
    save_artifact(smk.output.graphs, graphs)
    write_json(smk.output.timings, {"edge_weights_ms": weights_ms})
    write_json(smk.output.summary, graphs.summary())
    log.info("%d %s part graphs over %d shapes", seg.part_count,
             graphs.summary()["kind"], db.shape_count)  # fmt: skip
