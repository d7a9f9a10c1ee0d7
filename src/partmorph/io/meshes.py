"""Reading and writing meshes, keeping the vertex order."""

from __future__ import annotations

import io
import math
import os
import re
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import PartmorphError, indices_outside
from .artifacts import atomic_path

if TYPE_CHECKING:
    import trimesh

MESH_SUFFIXES = (".off", ".obj", ".ply")


def coordinate_limit(n: int) -> float:
    """The largest coordinate magnitude accepted in meshes of `n` vertices.

    Notes
    -----
    Eq. 2's graph weights sum the squared distances of n vertices between two
    shapes. `graphs.edge_weights` gets them from Gram matrices of coordinates
    centred over the shapes, each then within twice the limit L: a Gram entry
    is at most 3 n (2 L)**2 and ``g_ii + g_jj - 2 g_ij`` at most four of
    them, 48 n L**2, the largest float for this L. Beyond it they can be inf
    and the weights NaN.
    """
    return math.sqrt(np.finfo(np.float64).max / (48 * n))


def coordinate_problem(X: np.ndarray) -> tuple[tuple[int, ...], str] | None:
    """The first vertex whose coordinates are unusable, and what is wrong.

    Parameters
    ----------
    X : (..., n, 3) vertex positions: one mesh (n, 3) or a database (m, n, 3).

    Returns
    -------
    None when every coordinate is finite and within `coordinate_limit(n)`;
    else the index of the vertex in X (its last entry the vertex, the others
    the shape) and a description, "... at vertex <v>".
    """
    n = X.shape[-2]
    limit = coordinate_limit(n)
    bad = ~(np.abs(X) <= limit).all(axis=-1)  # NaN compares false too
    if not bad.any():
        return None
    where = tuple(int(i) for i in np.unravel_index(np.argmax(bad), bad.shape))
    V = X[where]
    if not np.isfinite(V).all():
        return where, f"non-finite coordinates (NaN or inf) at vertex {where[-1]}"
    return where, (
        f"a coordinate of magnitude {np.abs(V).max():.3g} at vertex {where[-1]}, "
        f"beyond the {limit:.3g} allowed with {n} vertices (the squared vertex "
        "distances of Eq. 2 must sum to a finite number); rescale the shapes"
    )


def _declared_counts(path: Path, data: bytes) -> tuple[int, int] | None:
    """The vertex and face counts a mesh file announces, or None when it has
    no readable header (trimesh then says what is wrong).

    OFF and PLY headers give them; an OBJ file has a "v" line per vertex and
    an "f" line per face.
    """
    kind = path.suffix.lower()
    if kind == ".obj":
        lines = (rb"^[ \t]*%s[ \t]" % key for key in (b"v", b"f"))
        return tuple(len(re.findall(line, data, re.MULTILINE)) for line in lines)
    if kind == ".ply":
        header = data[: data.find(b"end_header")]
        elements = (rb"^element %s (\S+)" % key for key in (b"vertex", b"face"))
        found = [re.search(element, header, re.MULTILINE) for element in elements]
        if found[0] is None:
            return None
        # No face element: a point cloud, of no faces.
        words = [found[0].group(1), found[1].group(1) if found[1] else b"0"]
    else:
        # "OFF" or "COFF", then the counts "n f e"; "#" starts a comment.
        words = re.sub(rb"#[^\n]*", b"", data[:65536]).split(maxsplit=3)[:3]
        if len(words) < 3 or words[0] not in (b"OFF", b"COFF"):
            return None
        words = words[1:]
    text = tuple(w.decode("latin-1") for w in words)
    if not all(t.isascii() and t.isdigit() for t in text):
        raise PartmorphError(
            f"{path}: its header's vertex and face counts {text} are not counts"
        )
    return int(text[0]), int(text[1])


def _one_mesh(scene: trimesh.Scene) -> trimesh.Trimesh:
    """A loaded scene as one mesh: its only mesh when it holds one,
    untransformed, as a PLY or OFF file and most OBJ files do; else all of
    them concatenated (`Scene.to_mesh`, which copies every mesh twice: a
    third of the time of reading a database).
    """
    import trimesh

    nodes = scene.graph.nodes_geometry
    if len(nodes) == 1:
        transform, name = scene.graph[nodes[0]]
        mesh = scene.geometry.get(name)
        if isinstance(mesh, trimesh.Trimesh) and np.array_equal(transform, np.eye(4)):
            return mesh
    return scene.to_mesh()


USE_MATERIAL = re.compile(rb"^[ \t]*usemtl\b[^\n]*", re.MULTILINE)
"""An OBJ file's "usemtl" lines (`read_mesh` drops them)."""

NO_AREA = 1e-10
"""A mesh whose `_area_sine` is at most this has no surface area: its
vertices lie at a point or on a line, up to the rounding of the areas
(about 1e-16 of the same), whatever its scale (`read_mesh`)."""


def _area_sine(V: np.ndarray, F: np.ndarray) -> float:
    """Twice the surface area over the sum of each triangle's two shortest
    edge lengths multiplied: the sines of the triangles' largest angles,
    weighted; 0 for a mesh on a line, near 1 for a healthy one (a needle's
    largest angle is near a right angle, whatever its far corner)."""
    corners = V[F]
    edges = corners - np.roll(corners, 1, axis=1)  # c0 - c2, c1 - c0, c2 - c1
    lengths = np.linalg.norm(edges, axis=2)
    scale = lengths.max()
    if not scale > 0:
        return 0.0
    edges /= scale  # no overflow at the coordinate limits
    lengths = np.sort(lengths / scale, axis=1)
    bound = np.sum(lengths[:, 0] * lengths[:, 1])  # 0: no area either
    twice_area = np.linalg.norm(np.cross(edges[:, 1], edges[:, 2]), axis=1).sum()
    return float(twice_area / bound) if bound > 0 else 0.0


PLY_AS_WRITTEN = {"fix_texture": False}
"""trimesh's PLY reader otherwise gives each corner of a face with its own
texture coordinates (MeshLab's per-face "texcoord") its own vertex."""

HEADER_BYTES = 65536
"""What `mesh_counts` reads of an OFF or PLY file (its header), at most."""


def _announced(
    path: Path, header_only: bool = False
) -> tuple[bytes, tuple[int, int] | None]:
    """A mesh file's bytes (with `header_only`, of an OFF or PLY file, the
    first `HEADER_BYTES`) and the vertex and face counts it announces (None:
    no readable header), refusing what no header check lets through: not a
    mesh file, no such file, more than its bytes can hold, a point cloud."""
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise PartmorphError(
            f"{path}: not a mesh file (expected one of {', '.join(MESH_SUFFIXES)})"
        )
    if not path.is_file():
        raise PartmorphError(f"{path}: no such file")
    head = header_only and path.suffix.lower() != ".obj"  # OBJ: count lines
    try:
        with path.open("rb") as file:
            data = file.read(HEADER_BYTES if head else -1)
            size = os.fstat(file.fileno()).st_size
    except OSError as error:
        raise PartmorphError(f"{path}: cannot read the mesh ({error})") from None
    if head and len(data) < size and b"end_header" not in data and data[:3] == b"ply":
        return _announced(path)  # a long PLY header: read it all
    counts = _declared_counts(path, data)
    # Every vertex and face takes a few bytes even in binary PLY: a header
    # that announces more is damaged, and must not size any array.
    if counts is not None and 3 * counts[0] + 4 * counts[1] > size:
        raise PartmorphError(
            f"{path}: its header announces {counts[0]} vertices and {counts[1]} "
            f"faces, more than its {size} bytes can hold"
        )
    if counts is not None and counts[0] > 0 and counts[1] == 0:
        raise PartmorphError(
            f"{path}: has {counts[0]} vertices but no faces (a point cloud, not a mesh)"
        )
    return data, counts


def read_mesh(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read a triangle mesh file (OFF, OBJ or PLY) without reordering anything.

    The file must hold exactly the vertices and triangles that its header
    announces (OFF, PLY) or that its "v" and "f" lines do (OBJ); polygons
    with more sides are refused, not split. Only positions and triangles are
    read: an OBJ's materials and a PLY's per-face texture coordinates do not
    split it.

    Parameters
    ----------
    path : path of the mesh file.

    Returns
    -------
    V : (n, 3) float64 vertex positions, all finite and within
        `coordinate_limit(n)`.
    F : (f, 3) int64 triangle indices, all within 0..n-1.
    """
    path = Path(path)
    data, counts = _announced(path)
    if path.suffix.lower() == ".obj":
        # trimesh splits an OBJ by material, each piece with its own copy of
        # the vertices and its faces regrouped; only positions and triangles
        # are read, so the materials go, and the file's order stays.
        data = USE_MATERIAL.sub(b"", data)
    import trimesh  # half a second: not at import (the workflow's parse)

    try:
        # Warnings about what is damaged (NaN casts, ...): refused below.
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            mesh = _one_mesh(
                trimesh.load_scene(
                    io.BytesIO(data),
                    file_type=path.suffix[1:].lower(),
                    process=False,
                    maintain_order=True,
                    **PLY_AS_WRITTEN if path.suffix.lower() == ".ply" else {},
                )
            )
        V = np.asarray(mesh.vertices, dtype=np.float64)
        F = np.asarray(mesh.faces, dtype=np.int64)
    except MemoryError:  # the machine's limit, not the file's fault
        raise
    except Exception as error:  # trimesh raises many types for bad files
        kind = path.suffix[1:].upper()
        if kind == "OBJ":
            announced = ""
        elif counts is None:  # trimesh's own words would be all it says
            announced = f": no {kind} header gives its vertex and face counts"
        else:
            announced = (
                f" of the {counts[0]} vertices and {counts[1]} faces its header "
                "announces, truncated or damaged?"
            )
        raise PartmorphError(
            f"{path}: cannot read the mesh{announced} ({error})"
        ) from None
    if V.ndim != 2 or V.shape[1] != 3 or len(V) == 0:
        raise PartmorphError(f"{path}: no vertices could be read")
    if F.ndim != 2 or F.shape[1] != 3 or len(F) == 0:
        raise PartmorphError(f"{path}: no triangle faces could be read")
    problem = coordinate_problem(V)
    if problem is not None:
        raise PartmorphError(f"{path}: has {problem[1]}")
    if indices_outside(F, len(V)):
        raise PartmorphError(f"{path}: face indices out of range")
    # trimesh skips face lines it cannot read, ignores missing ones and splits
    # polygons into triangles: what was read must be what the file announces.
    if counts is not None and counts != (len(V), len(F)):
        announced = (
            f"has {counts[0]} vertex lines and {counts[1]} face lines"
            if path.suffix.lower() == ".obj"
            else f"announces {counts[0]} vertices and {counts[1]} triangles"
        )
        raise PartmorphError(
            f"{path}: {announced} but {len(V)} and {len(F)} were read (a truncated "
            "or damaged file, or faces that are not triangles)"
        )
    if _area_sine(V, F) <= NO_AREA:
        raise PartmorphError(
            f"{path}: has no surface area (every triangle degenerate: its "
            "vertices at one point or on one line)"
        )
    return V, F


def mesh_counts(path: str | os.PathLike) -> tuple[int, int]:
    """The vertex and face counts of a mesh file, from its header when it has
    one (OFF, PLY; an OBJ file's "v" and "f" lines), without reading its
    vertices: the refusals of `read_mesh` that the header shows; a file with
    no readable header is read whole (`read_mesh` names what is wrong).

    Parameters
    ----------
    path : path of the mesh file.

    Returns
    -------
    (n, f) the counts of vertices and triangles.
    """
    _, counts = _announced(Path(path), header_only=True)
    if counts is None or 0 in counts:
        V, F = read_mesh(path)
        return len(V), len(F)
    return counts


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
            import trimesh

            mesh = trimesh.Trimesh(vertices=V, faces=F, process=False)
            mesh.export(tmp, file_type=kind, digits=17)


def write_meshes(
    directory: Path,
    names: Sequence[str],
    X: np.ndarray,
    F: np.ndarray,
    progress: Callable[[int, int], None] | None = None,
) -> None:
    """Write mesh i of a sequence as ``directory / names[i]`` (`write_mesh`).

    Parameters
    ----------
    directory : an existing directory.
    names : one file name per mesh; its suffix chooses the format.
    X : (m, n, 3) vertex positions.
    F : (f, 3) triangle indices, shared.
    progress : optional callable(done, m) after each mesh.
    """
    for i, (name, V) in enumerate(zip(names, X, strict=True)):
        write_mesh(directory / name, V, F)
        if progress is not None:
            progress(i + 1, len(X))
