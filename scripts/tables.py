"""Rule tables: Tables 1 and 2 (CSV and Markdown) over all part counts."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

import json
from pathlib import Path

from partmorph.present.plots import frame_metrics_plot, timings_plot
from partmorph.present.tables import (
    TABLE1_COLUMNS,
    TABLE2_COLUMNS,
    csv_text,
    table1_markdown,
    table1_rows,
    table2_markdown,
    table2_rows,
)
from partmorph.workflow.stage import stage

smk = snakemake


def read(name):
    """The JSON input called `name` (rules/common.smk's `table_inputs`)."""
    return json.loads(Path(smk.input[name]).read_text())


with stage(smk):
    parts, pairs, methods = smk.params.parts, smk.params.pairs, smk.params.methods
    scores = {}
    for k in parts:
        scores[k] = []
        for source, target in pairs:
            pair = read(f"scores/{k}/{source}/{target}")
            for method in methods:
                timings = read(f"timings/{k}/{method}/{source}/{target}")
                pair[method]["timings_ms"] = timings["timings_ms"]
            scores[k].append(pair)
    weights = {k: read(f"graphs/{k}")["edge_weights_ms"] for k in parts}
    rows2 = table2_rows(smk.params.database, scores, methods)
    rows1 = table1_rows(smk.params.database, scores, weights, methods)
    Path(smk.output.table2_csv).write_text(csv_text(rows2, TABLE2_COLUMNS))
    Path(smk.output.table2_md).write_text(table2_markdown(rows2))
    Path(smk.output.table1_csv).write_text(csv_text(rows1, TABLE1_COLUMNS))
    Path(smk.output.table1_md).write_text(table1_markdown(rows1))
    frame_metrics_plot(
        smk.output.frames_plot,
        scores[parts[0]],
        methods,
        f"{smk.params.database}, {parts[0]} parts, {len(pairs)} pairs",
    )
    timings_plot(
        smk.output.timings_plot, rows1, f"{smk.params.database}: Table 1 timings"
    )
