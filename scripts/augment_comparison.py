"""Rule augment_comparison: V and P before and after augmentation, same pairs."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

import json
from pathlib import Path

from partmorph.present.paper import METHOD_NAMES
from partmorph.present.tables import (
    TABLE2_COLUMNS,
    csv_text,
    table2_markdown,
    table2_rows,
)
from partmorph.workflow.stage import stage

smk = snakemake
with stage(smk) as log:
    original, augmented = smk.params.databases
    parts, methods = smk.params.parts, smk.params.methods
    scores = {
        db: [json.loads(Path(p).read_text()) for p in paths]
        for db, paths in (
            (original, smk.input.original),
            (augmented, smk.input.augmented),
        )
    }
    rows = [
        row for db in (original, augmented)
        for row in table2_rows(db, {parts: scores[db]}, methods)
    ]  # fmt: skip
    shapes = json.loads(Path(smk.input.shapes).read_text())
    ours = METHOD_NAMES["parts"]
    before, after = (r["V"] for r in rows if r["method"] == ours)
    Path(smk.output.csv).write_text(csv_text(rows, TABLE2_COLUMNS))
    Path(smk.output.md).write_text(
        table2_markdown(rows)
        + f"\n{original}: {len(shapes['original_shapes'])} shapes; {augmented}: "
        f"{len(shapes['original_shapes']) + len(shapes['added'])} shapes. "
        f"V(Ours) {before:.3g} -> {after:.3g} "
        f"({100 * (after / before - 1) if before else float('nan'):+.0f} %) "
        f"on the same {len(scores[original])} evaluation pairs.\n"
    )
    log.info("V(Ours) %s %.4g -> %s %.4g", original, before, augmented, after)
