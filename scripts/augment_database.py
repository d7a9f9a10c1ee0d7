"""Rule augment_database: the original shapes plus the admitted samples, as meshes."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

import json
from dataclasses import asdict
from pathlib import Path

from partmorph.augment import Sample, augmented_shapes
from partmorph.io.artifacts import load_npz, write_json
from partmorph.io.database import Database, write_database
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk) as log:
    db = Database.load(smk.input.aligned)
    admitted = json.loads(Path(smk.input.admitted).read_text())["admitted"]
    admitted = [Sample(**{k: v for k, v in s.items() if k != "name"}) for s in admitted]
    frames = {}  # the admitted samples' pairs: (source, target) -> alphas, frames
    for source, target in dict.fromkeys((s.source, s.target) for s in admitted):
        data = load_npz(smk.input[f"samples/{source}/{target}"], "augmentation samples")
        frames[(source, target)] = (data["alphas"], data["frames"])
    X, names, synthesized = augmented_shapes(
        db.X, db.names, admitted, frames, db.synthesized
    )
    augmented = Database(X, db.F, names, synthesized)
    write_database(augmented, smk.output.meshes)
    write_json(
        smk.output.shapes,
        {
            "name": smk.params.name,
            "original_shapes": list(db.names),
            "added": [{"name": s.name, **asdict(s)} for s in admitted],
        },
    )
    log.info(
        "%s: %d shapes (%d original + %d admitted)",
        smk.params.name, augmented.shape_count, db.shape_count, len(admitted),
    )  # fmt: skip
