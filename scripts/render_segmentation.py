"""Rule render_segmentation: the template with its parts in distinct colours."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

from partmorph.io.artifacts import load_artifact
from partmorph.io.database import Database
from partmorph.present.render import (
    fit_camera,
    grid,
    part_colors,
    render_frames,
    save_png,
)
from partmorph.segmentation import Segmentation
from partmorph.workflow.stage import stage

smk = snakemake
params = smk.params.render
with stage(smk) as log:
    db = Database.load(smk.input.aligned)
    seg = load_artifact(smk.input.segmentation, Segmentation)
    camera = fit_camera(db.X, params["up"], params["view"])
    picture = render_frames(
        db.X[0], db.F, camera, params["height"], part_colors(seg.labels)
    )
    label = f"{seg.part_count} parts (dominant: {seg.part_names[seg.dominant]})"
    save_png(smk.output.picture, grid([[picture[0]]], column_labels=[label]))
    log.info("%s", label)
