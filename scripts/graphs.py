"""Rule graphs: the Eq. 2 weights of every part."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

import time

from partmorph.artifacts import write_json
from partmorph.database import Database
from partmorph.graphs import part_graphs
from partmorph.segmentation import Segmentation
from partmorph.workflow import stage

smk = snakemake
with stage(smk) as log:
    db = Database.load(smk.input.aligned)
    seg = Segmentation.load(smk.input.segmentation)
    start = time.perf_counter()
    graphs = part_graphs(
        db.X, seg.labels, seg.part_count,
        smk.params.graphs["neighbours"], smk.params.graphs["dense_max_shapes"],
    )  # fmt: skip
    weights_ms = 1e3 * (time.perf_counter() - start)
    graphs.save(smk.output.graphs)
    write_json(smk.output.timings, {"edge_weights_ms": weights_ms})
    write_json(smk.output.summary, graphs.summary())
    log.info("%d %s part graphs over %d shapes", seg.part_count,
             graphs.summary()["kind"], db.shape_count)  # fmt: skip
