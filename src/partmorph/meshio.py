"""Reading and writing single meshes, keeping the vertex order."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import trimesh

from .artifacts import atomic_path
from .errors import PartmorphError

MESH_SUFFIXES = (".off", ".obj", ".ply")


def read_mesh(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read a triangle mesh file (OFF, OBJ or PLY) without reordering anything.

    Parameters
    ----------
    path : path of the mesh file.

    Returns
    -------
    V : (n, 3) float64 vertex positions, all finite.
    F : (f, 3) int64 triangle indices, all within 0..n-1.
    """
    path = Path(path)
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise PartmorphError(
            f"{path}: not a mesh file (expected one of {', '.join(MESH_SUFFIXES)})"
        )
    if not path.is_file():
        raise PartmorphError(f"{path}: no such file")
    try:
        mesh = trimesh.load(path, process=False, force="mesh", maintain_order=True)
        V = np.asarray(mesh.vertices, dtype=np.float64)
        F = np.asarray(mesh.faces, dtype=np.int64)
    except Exception as error:  # trimesh raises many types for bad files
        raise PartmorphError(f"{path}: cannot read the mesh ({error})") from None
    if V.ndim != 2 or V.shape[1] != 3 or len(V) == 0:
        raise PartmorphError(f"{path}: no vertices could be read")
    if F.ndim != 2 or F.shape[1] != 3 or len(F) == 0:
        raise PartmorphError(f"{path}: no triangle faces could be read")
    if not np.isfinite(V).all():
        raise PartmorphError(f"{path}: has non-finite coordinates (NaN or inf)")
    if F.min() < 0 or F.max() >= len(V):
        raise PartmorphError(f"{path}: face indices out of range")
    return V, F


def _ply_bytes(V: np.ndarray, F: np.ndarray) -> bytes:
    # trimesh's exporter always writes float32; frames must keep float64 so
    # that frame 0 is the source exactly.
    header = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(V)}\nproperty double x\nproperty double y\n"
        f"property double z\nelement face {len(F)}\n"
        "property list uchar int vertex_indices\nend_header\n"
    )
    faces = np.empty(len(F), dtype=[("count", "u1"), ("index", "<i4", (3,))])
    faces["count"], faces["index"] = 3, F
    return header.encode() + np.asarray(V, dtype="<f8").tobytes() + faces.tobytes()


def write_mesh(path: str | os.PathLike, V: np.ndarray, F: np.ndarray) -> None:
    """Write one mesh, atomically: binary float64 PLY, or OBJ / OFF text.

    Parameters
    ----------
    path : output path; its suffix (.ply, .obj, .off) chooses the format.
    V : (n, 3) vertex positions.
    F : (f, 3) triangle indices.
    """
    path = Path(path)
    kind = path.suffix.lower().lstrip(".")
    with atomic_path(path) as tmp:
        if kind == "ply":
            tmp.write_bytes(_ply_bytes(V, F))
        else:
            mesh = trimesh.Trimesh(vertices=V, faces=F, process=False)
            mesh.export(tmp, file_type=kind, digits=17)
