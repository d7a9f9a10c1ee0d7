"""Rule augment_sample: one pair's part-based sequence at the sample times."""

import sys

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # noqa: F821 (the checkout's library)

import numpy as np  # noqa: E402

from partmorph.artifacts import save_npz  # noqa: E402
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
    alphas = np.array(smk.params.alphas)
    sequence = interpolator.interpolate(
        db.index(smk.wildcards.source),
        db.index(smk.wildcards.target),
        alphas,
        "parts",
        query["prune_factor"],
        query["taubin_passes"],
    )
    save_npz(smk.output.samples, {"frames": sequence.frames, "alphas": alphas})
    log.info("%d samples; timings (ms): %s", len(alphas), sequence.timings_ms)
