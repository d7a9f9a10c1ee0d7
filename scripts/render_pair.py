"""Rule render_pair: filmstrip, methods side by side, GIF, path map and viewer."""

import sys

sys.stderr = open(snakemake.log[0], "w")
sys.path.insert(0, f"{snakemake.scriptdir}/../src")  # the checkout's library

import json
import time
from pathlib import Path

from partmorph.io.artifacts import load_npz, write_json
from partmorph.io.database import Database
from partmorph.present.paper import METHOD_NAMES
from partmorph.present.plots import path_map_paths, path_map_plot
from partmorph.present.render import (
    filmstrip_and_animation,
    fit_camera,
    frame_labels,
    grid,
    render_frames,
    save_gif,
    save_png,
)
from partmorph.present.viewer import bundle_path, write_viewer
from partmorph.workflow.stage import stage

smk = snakemake
params, methods = smk.params.render, smk.params.methods
source, target = smk.wildcards.source, smk.wildcards.target
with stage(smk) as log:
    db = Database.load(smk.input.aligned)
    camera = fit_camera(db.X, params["up"], params["view"])
    bundle_path()  # fail before rendering if the viewer cannot be made
    frames = {m: load_npz(smk.input[f"{m}_frames"], "frames") for m in methods}
    alphas = frames[methods[0]]["alphas"]
    main = "parts" if "parts" in methods else methods[0]
    start = time.perf_counter()
    strip, animation = filmstrip_and_animation(
        frames[main]["frames"], db.F, camera, alphas, source, target,
        params["height"], params["gif_steps"],
    )  # fmt: skip
    per_frame_ms = 1e3 * (time.perf_counter() - start) / len(animation)
    pictures = {main: animation[:: params["gif_steps"]]}
    for m in methods:
        if m != main:
            pictures[m] = render_frames(
                frames[m]["frames"], db.F, camera, params["height"]
            )
    save_png(smk.output.filmstrip, strip)
    save_png(
        smk.output.methods,
        grid(
            [pictures[m] for m in methods],
            [METHOD_NAMES.get(m, m) for m in methods],
            frame_labels(alphas, source, target),
        ),
    )
    save_gif(smk.output.gif, animation)
    summaries = {
        m: json.loads(Path(smk.input[f"{m}_summary"]).read_text()) for m in methods
    }
    paths = path_map_paths(summaries, main, db.index)
    if paths:
        path_map_plot(
            smk.output.paths,
            db.X,
            db.names,
            paths,
            f"{source} -> {target}: each part's shortest path",
        )
    else:
        save_png(
            smk.output.paths, grid([[pictures[main][0]]], column_labels=["no paths"])
        )
    write_viewer(
        smk.output.viewer,
        [
            (m, METHOD_NAMES.get(m, m), smk.input[f"{m}_glb"])
            for m in [main, *[m for m in methods if m != main]]
        ],
        f"{source} -> {target}",
        camera.up,
        camera.view,
    )
    write_json(smk.output.timings, {"render_ms_per_frame": per_frame_ms})
    log.info("rendered %d pictures of Ours, %.0f ms each", len(animation), per_frame_ms)
