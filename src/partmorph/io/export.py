"""Writing an interpolated sequence: numbered meshes, one `.npz`, a summary."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import PartmorphError
from .artifacts import atomic_directory, save_npz, write_json
from .meshes import write_meshes

MESH_FORMATS = ("ply", "obj", "off")


Progress = Callable[[int, int], None]
"""Called with (frames done, frames in all) after each frame written."""


def _write_meshes(
    directory: Path,
    frames: np.ndarray,
    F: np.ndarray,
    fmt: str,
    progress: Progress | None = None,
) -> None:
    if fmt not in MESH_FORMATS:
        raise PartmorphError(
            f"unknown mesh format {fmt!r}; choose one of {', '.join(MESH_FORMATS)}"
        )
    digits = max(3, len(str(len(frames) - 1)))
    names = [f"frame_{i:0{digits}d}.{fmt}" for i in range(len(frames))]
    write_meshes(directory, names, frames, F, progress)


def write_frames(
    out_dir: str | os.PathLike,
    frames: np.ndarray,
    F: np.ndarray,
    mesh_format: str = "ply",
) -> Path:
    """Write `frame_000.<fmt>` ... into a new directory, all or nothing.

    Parameters
    ----------
    out_dir : a directory that does not exist yet (or is empty).
    frames : (T, n, 3) vertex positions.
    F : (f, 3) triangles.
    mesh_format : "ply" (binary float64), "obj" or "off".
    """
    with atomic_directory(out_dir) as tmp:
        _write_meshes(tmp, frames, F, mesh_format)
    return Path(out_dir)


def write_sequence(
    out_dir: str | os.PathLike,
    frames: np.ndarray,
    F: np.ndarray,
    alphas: np.ndarray,
    summary: dict[str, Any],
    mesh_format: str = "ply",
    extras: Callable[[Path], None] | None = None,
    progress: Progress | None = None,
) -> Path:
    """Write the frames, `frames.npz` and `summary.json` into a new directory.

    Parameters
    ----------
    out_dir : a directory that does not exist yet (or is empty); it appears
        complete or not at all.
    frames : (T, n, 3) vertex positions.
    F : (f, 3) triangles.
    alphas : (T,) times of the frames.
    summary : JSON-serialisable description of the run.
    mesh_format : "ply" (binary float64), "obj" or "off".
    extras : called with the (temporary) directory to add more files to it,
        which then appear together with the frames or not at all.
    progress : see `Progress`.
    """
    with atomic_directory(out_dir) as tmp:
        _write_meshes(tmp, frames, F, mesh_format, progress)
        save_npz(tmp / "frames.npz", {"frames": frames, "F": F, "alphas": alphas})
        write_json(tmp / "summary.json", summary)
        if extras is not None:
            extras(tmp)
    return Path(out_dir)
