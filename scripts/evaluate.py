"""Rule evaluate: V and P of every method's sequence for one pair."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

from pathlib import Path

from partmorph.errors import PartmorphError
from partmorph.io.artifacts import DiskCache, load_npz, write_json
from partmorph.io.database import Database
from partmorph.metrics import score_sequence
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk) as log:
    db = Database.load(smk.input.aligned)
    source = db.X[db.index(smk.wildcards.source)]
    target = db.X[db.index(smk.wildcards.target)]
    scores, memo = {}, {}  # memo: the ends are measured once for all methods
    for method in smk.params.methods:
        sequence = load_npz(smk.input[method], "frames")
        frames, alphas = sequence["frames"], sequence["alphas"]
        try:
            result = score_sequence(
                source, target, frames[1:-1], db.F, smk.params.backend,
                DiskCache(Path(smk.params.cache)),
                alphas=alphas[1:-1], memo=memo,
            )  # fmt: skip
        except PartmorphError as error:  # which of the job's sequences
            raise PartmorphError(f"{method} ({smk.input[method]}): {error}") from None
        result["frame_count"] = len(frames)
        scores[method] = result
        for warning in result["warnings"]:
            log.warning("%s: %s", method, warning)
        log.info(
            "%s: V %.3f V_lerp %.3f P %.3f",
            method, result["V"], result["V_lerp"], result["P"],
        )  # fmt: skip
    write_json(smk.output.scores, scores)
