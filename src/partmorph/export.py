"""Writing an interpolated sequence: numbered meshes, one `.npz`, a summary."""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from .artifacts import save_npz, write_json
from .errors import PartmorphError
from .meshio import write_mesh

MESH_FORMATS = ("ply", "obj", "off")


def write_sequence(
    out_dir: str | os.PathLike,
    frames: np.ndarray,
    F: np.ndarray,
    alphas: np.ndarray,
    summary: dict[str, Any],
    mesh_format: str = "ply",
) -> Path:
    """Write `frame_000.<fmt>` ..., `frames.npz` and `summary.json` to `out_dir`.

    Parameters
    ----------
    out_dir : a directory that does not exist yet (or is empty); it appears
        complete or not at all.
    frames : (T, n, 3) vertex positions.
    F : (f, 3) triangles.
    alphas : (T,) times of the frames.
    summary : JSON-serialisable description of the run.
    mesh_format : "ply" (binary), "obj" or "off".
    """
    out_dir = Path(out_dir)
    if mesh_format not in MESH_FORMATS:
        raise PartmorphError(
            f"unknown mesh format {mesh_format!r}; "
            f"choose one of {', '.join(MESH_FORMATS)}"
        )
    if out_dir.exists() and (not out_dir.is_dir() or any(out_dir.iterdir())):
        raise PartmorphError(
            f"{out_dir} already exists and is not empty; choose a new output "
            "directory (nothing is overwritten)"
        )
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        digits = max(3, len(str(len(frames) - 1)))
        for i, V in enumerate(frames):
            write_mesh(tmp / f"frame_{i:0{digits}d}.{mesh_format}", V, F)
        save_npz(tmp / "frames.npz", {"frames": frames, "F": F, "alphas": alphas})
        write_json(tmp / "summary.json", summary)
        if out_dir.exists():
            out_dir.rmdir()
        os.rename(tmp, out_dir)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out_dir
