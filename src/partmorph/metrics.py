"""The paper's quality measures of an interpolated sequence: V and P, and V_lerp.

V (Eq. 4) is the mean absolute change of enclosed volume over the in-betweens,
relative to the mean of the source's and target's volumes, in units of the
source's mean tetrahedron volume. V_lerp is the same against the linear
interpolation of the two ends' volumes, so that a volume that goes from one
end's to the other's is not counted as a fault (where the ends' volumes
differ, as between two people, the paper's V counts it). P is the percentage
of triangles that intersect another, non-adjacent triangle of the same mesh.

Two volume backends: "tetwild" (the paper's: the volume of an fTetWild
tetrahedralization, robust to defects, seconds per mesh) and "fast" (the
volume of the self-union of the surface, which counts every enclosed point
once however the surface passes through itself); both take `a` from one
tetrahedralization of the source.

The fast backend measures each frame in the cheapest way that gives the
self-union's volume, and records which (`volume_method`):

- "surface": no two triangles intersect (libigl's exact search, the one P
  uses), so the closed surface's signed volume is the self-union's;
- "local": the intersections are resolved around the intersecting
  triangles only (`selfunion.local_union_volume`);
- "union": a configuration the local resolution declines as degenerate
  (coplanar or touching triangles, sharp folds) goes to CGAL's exact global
  self-union (libigl), as every frame did before;
- "signed": CGAL refused the mesh as well; the signed volume, which counts
  overlaps by their winding number, is a different measure, and the tables
  count such frames.

Every mesh is measured as a closed, outward surface (`closed_surface`): an
inside-out one (negative signed volume once closed) is reoriented, for the
fast volume and for fTetWild alike (the unit `a` included), with a warning;
holes beyond small simple ones are warned about too. `score_sequence`
gathers the warnings of its meshes.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .caching import Cache
from .errors import PartmorphError, check_faces, check_vertices
from .geometry import (
    close_boundaries,
    face_areas,
    self_intersecting_faces,
    self_intersecting_pairs,
    signed_volume,
)
from .selfunion import local_union_volume

log = logging.getLogger(__name__)

BACKENDS = ("fast", "tetwild")
TETWILD_SETTINGS = {"edge_length_fac": 0.05, "optimize": False, "epsilon": 1e-3}
"""fTetWild settings: the default ideal edge length (bbox diagonal / 20) and
envelope, without the (slow, volume-neutral) quality optimisation."""


def _tetrahedra(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """fTetWild's vertices (p, 3) and tetrahedra (t, 4) of the mesh (V, F).

    Some of fTetWild's tolerances are absolute: a body 1e-5 across crashed
    it (a segmentation fault). It meshes a copy of unit bounding-box
    diagonal, and its vertices are scaled back.

    Raises
    ------
    PartmorphError : a mesh of non-finite coordinates or of no extent (every
        vertex at one point).
    """
    import pytetwild  # imports pyvista and VTK: only when needed

    V = check_vertices(V)
    low, high = V.min(axis=0), V.max(axis=0)
    centre, diagonal = 0.5 * (low + high), float(np.linalg.norm(high - low))
    if not diagonal > 0:
        raise PartmorphError("the mesh has no extent (every vertex at one point)")
    # fTetWild leaves a __tracked_surface.stl in the working directory.
    with tempfile.TemporaryDirectory() as scratch, contextlib.chdir(scratch):
        vertices, tets = pytetwild.tetrahedralize(
            np.ascontiguousarray((V - centre) / diagonal, dtype=np.float64),
            np.ascontiguousarray(F, dtype=np.int32),
            quiet=True,
            **TETWILD_SETTINGS,
        )
    return vertices * diagonal + centre, tets


def tet_volumes(V: np.ndarray, T: np.ndarray) -> np.ndarray:
    """(t,) absolute volumes of the tetrahedra T (t, 4) over vertices V (n, 3)."""
    a, b, c, d = (V[T[:, i]] for i in range(4))
    return np.abs(np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a)) / 6.0


def tetwild_volume(
    V: np.ndarray, F: np.ndarray, cache: Cache | None = None
) -> tuple[float, float, int]:
    """Volume of a mesh by fTetWild, cached by content.

    Parameters
    ----------
    V : (n, 3) vertices. F : (f, 3) triangles.
    cache : where results are kept, keyed by V, F and the settings
        (`io.artifacts.DiskCache`); None computes every time.

    Returns
    -------
    total : sum of |tet volume|.
    mean : mean |tet volume| (the paper's unit `a`).
    count : number of tetrahedra.
    """

    def tetrahedralize() -> dict[str, float]:
        start = time.perf_counter()
        vertices, tets = _tetrahedra(V, F)
        log.info("fTetWild: %d vertices -> %d tets in %.1f s",
                 len(V), len(tets), time.perf_counter() - start)  # fmt: skip
        if len(tets) == 0:
            raise PartmorphError(
                "fTetWild produced no tetrahedra (the surface encloses no volume: "
                "flat or empty?)"
            )
        volumes = tet_volumes(vertices, tets)
        return {"total": volumes.sum(), "mean": volumes.mean(), "count": len(volumes)}

    # fTetWild differs from run to run: the first result cached is the one used.
    data = (
        tetrahedralize()
        if cache is None
        else cache(
            [np.asarray(V, dtype=np.float64), np.asarray(F, dtype=np.int64)],
            TETWILD_SETTINGS,
            tetrahedralize,
            "tetwild cache",
        )
    )
    return float(data["total"]), float(data["mean"]), int(data["count"])


VOLUME_METHODS = ("surface", "local", "union", "signed")
"""How a frame's fast volume was measured (see the module notes)."""


def cgal_union_volume(V: np.ndarray, F: np.ndarray) -> float | None:
    """Exact volume of the self-union of the closed surface (V, F) by CGAL's
    mesh boolean with an empty mesh (libigl), or None when CGAL refuses it."""
    import igl.copyleft.cgal as cgal

    try:
        U, G, _ = cgal.mesh_boolean(
            np.ascontiguousarray(V, dtype=np.float64),
            np.ascontiguousarray(F, dtype=np.int64),
            np.zeros((0, 3)),
            np.zeros((0, 3), dtype=np.int64),
            "union",
        )
    except RuntimeError:
        return None
    return abs(signed_volume(U, G)) if len(G) else 0.0


MAX_FAN_AREA = 0.01
"""Holes whose fans cover more than this fraction of the surface's area are
warned about: `close_boundaries` is meant for small simple holes (the
horse's open hoof slit: 2 holes, fans of 0.11 % of its surface); beyond
that the fans are a guess at missing surface, and the volume counts it."""


@dataclass(frozen=True, eq=False)
class ClosedSurface:
    """A mesh with its holes closed and its triangles facing outward.

    Attributes
    ----------
    V : (n + h, 3) vertices, one centroid per hole appended.
    F : (f + b, 3) the mesh's triangles, then the fans, all facing outward.
    volume : the closed surface's signed volume (>= 0).
    inside_out : whether the mesh's triangles faced inward (and were reversed).
    warnings : what the measures of the mesh should be read with.
    """

    V: np.ndarray
    F: np.ndarray
    volume: float
    inside_out: bool
    warnings: tuple[str, ...]


def closed_surface(V: np.ndarray, F: np.ndarray) -> ClosedSurface:
    """Close the holes of a mesh (`geometry.close_boundaries`) and orient it
    outward by the sign of its volume, with warnings for an inside-out mesh
    and for holes beyond small simple ones (fans over MAX_FAN_AREA of the
    surface, or a boundary that passes a vertex twice).

    Parameters
    ----------
    V : (n, 3) vertices. F : (f, 3) consistently oriented triangles.

    Returns
    -------
    The closed outward surface (`ClosedSurface`); its first f triangles are
    F's, reversed where F is inside out.
    """
    closed_V, closed_F = close_boundaries(V, F)
    warnings = []
    fans = closed_F[len(F) :]
    if len(fans):
        holes = len(closed_V) - len(V)
        fraction = face_areas(closed_V, fans).sum() / face_areas(V, F).sum()
        # A fan (b1, b0, centre) closes the boundary half-edge (b0, b1): a
        # vertex that starts two of them is where the boundary touches itself.
        touching = int(np.count_nonzero(np.bincount(fans[:, 1]) > 1))
        if fraction > MAX_FAN_AREA or touching:
            text = f"open surface: {holes} hole{'s' * (holes > 1)} closed by fans "
            text += f"of {fraction:.2%} of its area"
            if touching:
                text += f", its boundary touching itself at {touching} "
                text += f"vert{'ices' if touching > 1 else 'ex'}"
            warnings.append(text)
    signed = float(signed_volume(closed_V, closed_F))
    inside_out = signed < 0
    if inside_out:
        closed_F, signed = closed_F[:, ::-1], -signed
        warnings.append("inside-out surface: measured reoriented")
    return ClosedSurface(closed_V, closed_F, signed, inside_out, tuple(warnings))


def measure_frame(V: np.ndarray, F: np.ndarray) -> dict:
    """The fast backend's volume and P of one mesh.

    Parameters
    ----------
    V : (n, 3) vertices. F : (f, 3) consistently oriented triangles; holes
        are closed first and an inside-out mesh is reoriented
        (`closed_surface`: the horse's hoof has an open slit).

    Returns
    -------
    {"volume": the self-union's volume, "P": percentage of triangles of F
    that intersect another, "volume_method": one of VOLUME_METHODS,
    "warnings": [...]}.
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    surface = closed_surface(V, F)
    closed_V, closed_F, signed = surface.V, surface.F, surface.volume
    warnings = list(surface.warnings)
    pairs, coplanar = self_intersecting_pairs(closed_V, closed_F)
    # P counts the mesh's own triangles; the caps that close holes are not its.
    own = pairs[np.all(pairs < len(F), axis=1)]
    P = 100.0 * len(np.unique(own)) / len(F)
    if len(pairs) == 0:
        volume, method = signed, "surface"
    else:
        volume = None
        if not coplanar.any():
            volume = local_union_volume(closed_V, closed_F, pairs)
        method = "local"
        if volume is None:
            volume, method = cgal_union_volume(closed_V, closed_F), "union"
        if volume is None:
            volume, method = signed, "signed"
            warnings.append("CGAL refused the self-union: signed volume instead")
    return {"volume": volume, "P": P, "volume_method": method, "warnings": warnings}


def outward_tetwild_volume(
    V: np.ndarray, F: np.ndarray, cache: Cache | None = None
) -> tuple[tuple[float, float, int], list[str]]:
    """`tetwild_volume` of a mesh with its triangles facing outward.

    Parameters
    ----------
    V : (n, 3) vertices. F : (f, 3) consistently oriented triangles.
    cache : as for `tetwild_volume`.

    Returns
    -------
    (total, mean, count) of `tetwild_volume`, and the mesh's warnings
    (`closed_surface`).

    Notes
    -----
    fTetWild keeps the tetrahedra of positive winding number: of an
    inside-out surface it keeps almost none (the hand's `a` came out 9e-11
    instead of 1.4e-5). The reversed triangles of an inside-out copy are
    exactly the upright mesh's, so both share one cached tetrahedralization.
    """
    surface = closed_surface(V, F)
    outward = F[:, ::-1] if surface.inside_out else F
    return tetwild_volume(V, outward, cache), list(surface.warnings)


def enclosed_volume(V: np.ndarray, F: np.ndarray) -> float:
    """Volume of the region the surface encloses, self-intersections resolved
    (the fast backend's, `measure_frame`)."""
    return measure_frame(V, F)["volume"]


def self_intersection_percent(V: np.ndarray, F: np.ndarray) -> float:
    """P: percentage of triangles that intersect a non-adjacent triangle
    (`geometry.self_intersecting_faces`)."""
    return 100.0 * len(self_intersecting_faces(V, F)) / len(F)


def in_between_alphas(count: int) -> np.ndarray:
    """(count,) the times of the in-betweens of an evenly spaced sequence:
    i / (count + 1), i = 1..count (the ends excluded)."""
    return np.arange(1, count + 1) / (count + 1)


def volume_changes(
    volumes: np.ndarray,
    source: float,
    target: float,
    unit: float,
    alphas: np.ndarray | None = None,
) -> np.ndarray:
    """Each in-between's term of Eq. 4: |vol* - vol_i| / a.

    Parameters
    ----------
    volumes : (m,) volumes of the in-betweens I_1..I_m.
    source, target : volumes of the source and target.
    unit : a, the mean tetrahedron volume of the source.
    alphas : (m,) the in-betweens' times. None: vol* is the mean of the
        source's and target's volumes (Eq. 4, the paper's V). Given: vol*_i is
        the linear interpolation (1 - alpha_i) source + alpha_i target (V_lerp,
        which does not count a volume that changes from one end's to the
        other's as a fault).

    Returns
    -------
    (m,) volume changes; their mean is V (`volume_change`).
    """
    volumes = np.asarray(volumes, dtype=np.float64)
    if alphas is None:
        reference = 0.5 * (source + target)
    else:
        alphas = np.asarray(alphas, dtype=np.float64)
        reference = (1.0 - alphas) * source + alphas * target
    return np.abs(reference - volumes) / unit


def volume_change(
    volumes: np.ndarray,
    source: float,
    target: float,
    unit: float,
    alphas: np.ndarray | None = None,
) -> float:
    """Eq. 4: V = (1/a) (1/m) sum_i |vol* - vol_i|, vol* = (source + target) / 2,
    or V_lerp with vol*_i the interpolated volume when `alphas` are given.

    Parameters
    ----------
    volumes : (m,) volumes of the in-betweens I_1..I_m.
    source, target : volumes of the source and target.
    unit : a, the mean tetrahedron volume of the source.
    alphas : (m,) the in-betweens' times, for V_lerp (`volume_changes`).
    """
    return float(volume_changes(volumes, source, target, unit, alphas).mean())


def _check_meshes(
    source: np.ndarray,
    target: np.ndarray,
    frames: Sequence[np.ndarray] | np.ndarray,
    F: np.ndarray,
    unit_mesh: np.ndarray | None,
) -> None:
    """Refuse what `score_sequence` cannot score: meshes that are not (n, 3)
    finite vertices of the source's n, or faces outside them."""
    n = len(check_vertices(source, "source"))
    meshes = [("target", target)]
    meshes += [(f"frame {i}", V) for i, V in enumerate(frames, start=1)]
    meshes += [] if unit_mesh is None else [("unit mesh", unit_mesh)]
    for name, V in meshes:
        if np.shape(V) != (n, 3):
            raise PartmorphError(
                f"{name}: vertices of shape {np.shape(V)}, not the source's ({n}, 3)"
            )
        check_vertices(V, name)
    check_faces(F, n, "the sequence")


def score_sequence(
    source: np.ndarray,
    target: np.ndarray,
    frames: Sequence[np.ndarray] | np.ndarray,
    F: np.ndarray,
    backend: str = "fast",
    cache: Cache | None = None,
    unit_mesh: np.ndarray | None = None,
    alphas: np.ndarray | None = None,
    memo: dict | None = None,
) -> dict:
    """V, V_lerp and P of a sequence of in-betweens.

    Parameters
    ----------
    source, target : (n, 3) the end shapes.
    frames : (m, n, 3) the in-betweens I_1..I_m (without the end shapes).
    F : (f, 3) triangles shared by all.
    backend : "fast" or "tetwild" (see the module notes).
    cache : where tetrahedralizations are kept (`tetwild_volume`).
    unit_mesh : (n, 3) the mesh whose tetrahedralization gives `a`; default
        the source (the paper's). One shared mesh puts many sequences in one
        unit, so that their volume changes compare.
    alphas : (m,) the in-betweens' times, for V_lerp; default evenly spaced,
        i / (m + 1) (`in_between_alphas`).
    memo : a dict kept across calls that share F and the backend (the
        methods of one pair): each mesh is measured once.

    Returns
    -------
    {"V", "V_lerp", "P", "source_P", "target_P", "unit", "source_volume",
    "target_volume", "source_volume_method", "target_volume_method",
    "source_warnings", "target_warnings", "warnings",
    "frames": [{"alpha", "volume", "P", "volume_method", "warnings"}, ...]};
    "warnings" gathers every mesh's (`closed_surface`, `measure_frame`),
    each prefixed by its mesh: "source: ", "target: ", "unit mesh: " (a
    given `unit_mesh`) or "frame i (alpha ...): " (i from 1).

    Raises
    ------
    PartmorphError : an unknown backend, no frames, times that do not match
        them, or a mesh that cannot be scored (not (n, 3) finite vertices of
        the source's n, or faces outside them), named.
    """
    if backend not in BACKENDS:
        raise PartmorphError(
            f"unknown volume backend {backend!r}; choose one of {', '.join(BACKENDS)}"
        )
    if len(frames) == 0:
        raise PartmorphError("no in-between frames to score")
    _check_meshes(source, target, frames, F, unit_mesh)
    alphas = in_between_alphas(len(frames)) if alphas is None else alphas
    alphas = np.asarray(alphas, dtype=np.float64).reshape(-1)
    if len(alphas) != len(frames):
        raise PartmorphError(f"{len(alphas)} times for {len(frames)} frames")
    memo = {} if memo is None else memo
    (total, unit, _), unit_warnings = outward_tetwild_volume(
        source if unit_mesh is None else unit_mesh, F, cache
    )

    def measure(V: np.ndarray) -> dict:
        key = hashlib.sha1(np.ascontiguousarray(V, dtype=np.float64).tobytes())
        key = (backend, key.hexdigest())
        if key not in memo:
            if backend == "fast":
                memo[key] = measure_frame(V, F)
            else:
                (volume, _, _), warnings = outward_tetwild_volume(V, F, cache)
                memo[key] = {
                    "volume": volume,
                    "P": self_intersection_percent(V, F),
                    "volume_method": "tetwild",
                    "warnings": warnings,
                }
        return memo[key]

    ends = measure(source), measure(target)
    # The source's tetrahedralization is the one `a` came from (even uncached).
    use_total = backend == "tetwild" and unit_mesh is None
    source_volume = total if use_total else ends[0]["volume"]
    target_volume = ends[1]["volume"]
    measured = []
    for i, V in enumerate(frames, start=1):
        measured.append(measure(V))
        log.info("scored frame %d of %d", i, len(frames))
    volumes = np.array([m["volume"] for m in measured])
    # Where each warning comes from; the source's cover the unit mesh's then.
    warnings = [f"source: {w}" for w in ends[0]["warnings"]]
    warnings += [f"target: {w}" for w in ends[1]["warnings"]]
    if unit_mesh is not None:
        warnings += [f"unit mesh: {w}" for w in unit_warnings]
    warnings += [
        f"frame {i} (alpha {a:.3g}): {w}"
        for i, (a, m) in enumerate(zip(alphas, measured, strict=True), start=1)
        for w in m["warnings"]
    ]
    return {
        "V": volume_change(volumes, source_volume, target_volume, unit),
        "V_lerp": volume_change(volumes, source_volume, target_volume, unit, alphas),
        "P": float(np.mean([m["P"] for m in measured])),
        "source_P": ends[0]["P"],
        "target_P": ends[1]["P"],
        "unit": unit,
        "source_volume": source_volume,
        "target_volume": target_volume,
        "source_volume_method": ends[0]["volume_method"],
        "target_volume_method": ends[1]["volume_method"],
        "source_warnings": ends[0]["warnings"],
        "target_warnings": ends[1]["warnings"],
        "warnings": warnings,
        "frames": [
            {"alpha": float(a), **m} for a, m in zip(alphas, measured, strict=True)
        ],
    }
