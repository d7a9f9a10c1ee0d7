"""Rendering cost per frame and the sizes of what people look at.

Usage: python benchmarks/bench_render.py [NAME] [--frames 7] [--height 360]

Interpolates `--frames` frames between the first two shapes of a real
database (default scape, 12500 vertices) and measures, in one run: the time
per rendered frame (offscreen VTK, one camera for all, plotter set-up
included), the time to write the `.glb`, and the file sizes of the `.glb`,
the filmstrip PNG, the GIF and the viewer folder. Prints JSON.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from partmorph.io.database import ingest
from partmorph.io.gltf import write_glb
from partmorph.present.render import (
    fit_camera,
    grid,
    in_between_steps,
    render_frames,
    save_gif,
    save_png,
)
from partmorph.present.viewer import write_viewer

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("name", nargs="?", default="scape")
    parser.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data")
    parser.add_argument("--frames", type=int, default=7)
    parser.add_argument("--height", type=int, default=360)
    args = parser.parse_args()
    db = ingest(args.data / args.name)
    alphas = np.linspace(0, 1, args.frames)[:, None, None]
    frames = (1 - alphas) * db.X[0] + alphas * db.X[1]
    camera = fit_camera(db.X)
    out = {"database": args.name, "vertices": db.vertex_count, "frames": args.frames}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        start = time.perf_counter()
        pictures = render_frames(frames, db.F, camera, args.height)
        out["render_s_per_frame"] = (time.perf_counter() - start) / args.frames
        start = time.perf_counter()
        longer = render_frames(in_between_steps(frames, 4), db.F, camera, args.height)
        out["render_s_per_frame_25"] = (time.perf_counter() - start) / len(longer)
        start = time.perf_counter()
        write_glb(tmp / "s.glb", frames, db.F)
        out["glb_write_s"] = time.perf_counter() - start
        save_png(tmp / "strip.png", grid([pictures]))
        save_gif(tmp / "s.gif", longer)
        write_viewer(
            tmp / "viewer", [("m", "m", tmp / "s.glb")], "t", camera.up, camera.view
        )
        sizes = {
            "glb": tmp / "s.glb",
            "filmstrip_png": tmp / "strip.png",
            "gif": tmp / "s.gif",
        }
        out["bytes"] = {k: p.stat().st_size for k, p in sizes.items()}
        out["bytes"]["viewer"] = sum(
            p.stat().st_size for p in (tmp / "viewer").iterdir()
        )
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
