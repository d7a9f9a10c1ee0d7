"""Rule intersections: the parts of every shape that self-intersect."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

from partmorph.graphs import SelfIntersections, self_intersecting_parts
from partmorph.io.artifacts import load_artifact, save_artifact, write_json
from partmorph.io.database import Database
from partmorph.segmentation import Segmentation
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk) as log:
    db = Database.load(smk.input.aligned)
    seg = load_artifact(smk.input.segmentation, Segmentation)
    hit = self_intersecting_parts(
        db.X, db.F, seg.labels, seg.part_count, workers=smk.threads
    )
    save_artifact(smk.output.intersections, SelfIntersections(hit))
    write_json(
        smk.output.summary,
        {
            "shapes": db.shape_count,
            "self_intersecting_shapes": int(hit.any(axis=0).sum()),
            "per_part": {
                name: [db.names[i] for i in hit[k].nonzero()[0]]
                for k, name in enumerate(seg.part_names)
            },
        },
    )
    log.info("%d of %d shapes self-intersect", hit.any(axis=0).sum(), db.shape_count)
