"""Rule interpolate: one (method, source, target) sequence."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # noqa: F821 (the checkout's library)

import numpy as np  # noqa: E402

from partmorph.artifacts import save_npz, write_json  # noqa: E402
from partmorph.database import Database  # noqa: E402
from partmorph.graphs import PartGraphs  # noqa: E402
from partmorph.interpolate import Interpolator  # noqa: E402
from partmorph.segmentation import Segmentation  # noqa: E402
from partmorph.workflow import stage  # noqa: E402

smk = snakemake  # noqa: F821
query = smk.params.query
with stage(smk) as log:
    db = Database.load(smk.input.aligned)
    seg = Segmentation.load(smk.input.segmentation)
    W = PartGraphs.load(smk.input.graphs).W
    interpolator = Interpolator.prepare(
        db.X, db.F, seg, W, query["seam_width"], query["blend_width"]
    )
    alphas = np.linspace(0.0, 1.0, query["frames"])
    sequence = interpolator.interpolate(
        db.index(smk.wildcards.source),
        db.index(smk.wildcards.target),
        alphas,
        smk.wildcards.method,
        query["prune_factor"],
        query["taubin_passes"],
    )
    save_npz(
        smk.output.frames, {"frames": sequence.frames, "F": db.F, "alphas": alphas}
    )
    write_json(smk.output.summary, sequence.summary(db.names, seg.part_names))
    write_json(smk.output.timings, {"timings_ms": sequence.timings_ms})
    log.info("timings (ms): %s", sequence.timings_ms)
