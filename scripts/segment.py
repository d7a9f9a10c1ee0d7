"""Rule segment: part labels (user file or automatic), adjacency, dominant part."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

import numpy as np

from partmorph.artifacts import write_json
from partmorph.database import Database
from partmorph.errors import PartmorphError
from partmorph.segmentation import (
    Segmentation,
    label_agreement,
    read_label_file,
    rigid_segmentation,
    segmentation_from_labels,
)
from partmorph.workflow import stage

smk = snakemake
params = smk.params.segment
with stage(smk) as log:
    db = Database.load(smk.input.database)
    dominant = params.get("dominant")
    if smk.input.inherit:  # an augmented database keeps its origin's parts
        origin = Segmentation.load(smk.input.inherit[0])
        if len(origin.labels) != db.vertex_count:
            raise PartmorphError(
                f"{smk.input.inherit[0]}: {len(origin.labels)} labels for "
                f"{db.vertex_count} vertices"
            )
        labels, names = origin.labels, origin.part_names
        dominant = origin.part_names[origin.dominant]
    elif params.get("labels"):
        labels, names = read_label_file(params["labels"], db.vertex_count)
    else:
        labels = rigid_segmentation(db.X, db.F, params["parts"], params["max_shapes"])
        names = None
    seg = segmentation_from_labels(labels, db.X[0], db.F, names, dominant)
    seg.save(smk.output.segmentation)
    report = {
        "parts": [
            {"name": name, "vertices": int((seg.labels == k).sum())}
            for k, name in enumerate(seg.part_names)
        ],
        "dominant": seg.part_names[seg.dominant],
        "adjacency": [[seg.part_names[a], seg.part_names[b]] for a, b in seg.adjacency],
    }
    if smk.input.truth:
        truth, _ = read_label_file(smk.input.truth[0], db.vertex_count)
        report["agreement_with_truth"] = {
            "found_in_true": label_agreement(seg.labels, truth),
            "true_in_found": label_agreement(truth, seg.labels),
        }
    write_json(smk.output.parts, report)
    log.info("%d parts, dominant %s", seg.part_count, report["dominant"])
    log.info("part sizes %s", np.bincount(seg.labels).tolist())
