"""Rule segment: part labels (user file or automatic), adjacency, dominant part."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

import numpy as np

from partmorph.io.artifacts import save_artifact, write_json
from partmorph.io.database import Database
from partmorph.io.labels import read_label_file
from partmorph.segmentation import label_agreement
from partmorph.workflow.pipeline import database_segmentation
from partmorph.workflow.stage import stage

smk = snakemake
params = smk.params.segment
with stage(smk) as log:
    db = Database.load(smk.input.database)
    seg = database_segmentation(
        db,
        # The dominant part is the reference's largest, as the CLI's.
        reference=db.reference(params.get("reference")),
        parts=params.get("parts"),
        labels=smk.input.labels[0] if smk.input.labels else None,
        dominant=params.get("dominant"),
        max_shapes=params.get("max_shapes"),
        # An augmented database keeps its origin's parts.
        inherit=smk.input.inherit[0] if smk.input.inherit else None,
    )
    save_artifact(smk.output.segmentation, seg)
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
