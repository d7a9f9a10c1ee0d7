"""Rule augment_score: V, V_lerp and P of one pair's samples, in one unit."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

from pathlib import Path

from partmorph.io.artifacts import DiskCache, load_npz, write_json
from partmorph.io.database import Database
from partmorph.metrics import score_sequence, volume_changes
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk) as log:
    db = Database.load(smk.input.aligned)
    samples = load_npz(smk.input.samples, "augmentation samples")
    s, t = db.index(smk.wildcards.source), db.index(smk.wildcards.target)
    # `a` of the template (shape 0) for every pair: one unit for the ranking.
    scores = score_sequence(
        db.X[s], db.X[t], samples["frames"], db.F,
        smk.params.backend, DiskCache(Path(smk.params.cache)), unit_mesh=db.X[0],
    )  # fmt: skip
    volumes = [f["volume"] for f in scores["frames"]]
    ends = scores["source_volume"], scores["target_volume"], scores["unit"]
    V = volume_changes(volumes, *ends)
    V_lerp = volume_changes(volumes, *ends, samples["alphas"])
    write_json(
        smk.output.scores,
        {
            "source": smk.wildcards.source,
            "target": smk.wildcards.target,
            "unit": scores["unit"],
            "unit_shape": db.names[0],
            "source_volume": scores["source_volume"],
            "target_volume": scores["target_volume"],
            "V": scores["V"],
            "P": scores["P"],
            "samples": [
                {
                    "alpha": float(a),
                    "V": float(v),
                    "V_lerp": float(v_lerp),
                    "P": f["P"],
                    "volume": f["volume"],
                }
                for a, v, v_lerp, f in zip(
                    samples["alphas"], V, V_lerp, scores["frames"], strict=True
                )
            ],
        },
    )
    log.info("V %.4g, P %.4g", scores["V"], scores["P"])
