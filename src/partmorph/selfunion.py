"""Volume of a self-intersecting closed surface's self-union, resolved locally.

The self-union of an outward-oriented closed surface is the region of winding
number >= 1. Its boundary is the part of the surface whose outer side has
winding number 0, so by the divergence theorem

    vol = (1/3) sum_f d_f * area(R_f),  R_f = {x in f : w just outside f = 0},

with d_f = n_f . x for any x on face f (unit normal n_f). This is what CGAL's
self-union computes, but CGAL remeshes every face with exact constructions
(0.2-1.5 s per SCAPE frame, about 1 ms per intersecting face); here only the
intersecting faces are looked at, in double precision:

- a face that crosses no other face has one winding number on its outer
  side, and so does every edge-connected patch of such faces: one query per
  patch decides whether the patch lies on the union's boundary;
- a face that crosses others is cut by its intersection segments (one per
  intersecting pair, from libigl's exact search), along which the winding
  number on the face changes by one. R_f's area follows from its boundary
  by Green's theorem: the pieces of the face's edges (cut where a sheet
  passes through them) and of its segments (cut where two segments cross),
  each classified by one query just beside it.

A query's winding number is the signed count of the triangles a ray from it
crosses on its way to infinity (`winding_numbers`), and every query is
checked against its mirror across its own sheet, which must lie exactly one
deeper. Where the configuration is degenerate (coplanar faces, a vertex on
another face's plane that is not a shared vertex, faces crossing at a tiny
angle, a neighbour folded flat onto a face, a failed mirror check),
`local_union_volume` returns None and the caller falls back to the global
exact boolean.
"""

from __future__ import annotations

import functools
import logging

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .geometry import face_normals, half_edges

log = logging.getLogger(__name__)

OFFSET = 1e-6
"""Query offset, relative to the mesh's bounding-box diagonal."""
LIFT = 1e-3
"""A query's step off its face, relative to its step along the face: small,
so that a neighbour folded sharply over the face stays above it."""
MIN_SINE = 1e-3
"""Two crossing faces at a smaller angle's sine count as degenerate."""
_EDGE_END = 1e-9
"""Crossings this close to a segment's end (in its parameter) do not split it."""


def _reach(
    start: np.ndarray, stop: np.ndarray, width: np.ndarray, eps: float
) -> np.ndarray:
    """How far to step off each piece start -> stop, on a face of the given
    width (its smallest height), for its query: eps, or less on a short
    piece or a thin face, where eps could cross a neighbouring sheet."""
    length = np.linalg.norm(stop - start, axis=1)
    return np.minimum(eps, 0.1 * np.minimum(length, width))


def face_neighbours(F: np.ndarray) -> np.ndarray:
    """(f, 3) the face across each face's edge k (corner k to k + 1), or -1
    where that edge is a boundary or non-manifold (not exactly two faces).

    It depends only on the connectivity, so it is found once for the frames
    of a sequence (cached by F's content); the array is read-only.
    """
    return _face_neighbours(np.ascontiguousarray(F, dtype=np.int64).tobytes())


@functools.lru_cache(maxsize=8)
def _face_neighbours(F_bytes: bytes) -> np.ndarray:
    F = np.frombuffer(F_bytes, dtype=np.int64).reshape(-1, 3)
    f = len(F)
    E = np.sort(half_edges(F), axis=1)
    slot = np.arange(3 * f)  # slot k * f + i: edge k of face i
    _, edge, count = np.unique(E, axis=0, return_inverse=True, return_counts=True)
    edge = edge.reshape(-1)
    manifold = np.flatnonzero(count[edge] == 2)
    order = manifold[np.argsort(edge[manifold], kind="stable")].reshape(-1, 2)
    neighbours = np.full(3 * f, -1)
    neighbours[order[:, 0]] = slot[order[:, 1]] % f
    neighbours[order[:, 1]] = slot[order[:, 0]] % f
    neighbours = np.ascontiguousarray(neighbours.reshape(3, f).T)
    neighbours.setflags(write=False)
    return neighbours


def _clearance(
    X: np.ndarray,
    face: np.ndarray,
    V: np.ndarray,
    F: np.ndarray,
    N: np.ndarray,
    neighbours: np.ndarray,
) -> np.ndarray:
    """(q,) how far the points X (q, 3), on faces `face`, are from the planes
    of those faces' neighbours: a neighbour folded sharply over a face lies
    that close above it."""
    g = neighbours[face]  # (q, 3)
    distance = np.abs(np.einsum("qkj,qkj->qk", X[:, None] - V[F[g, 0]], N[g]))
    return np.where(g >= 0, distance, np.inf).min(axis=1)


def _plane_crossings(
    T: np.ndarray, s: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """Where the triangles T (p, 3, 3) cross planes at signed distances s (p, 3).

    Returns the two ends (p, 3) each of the triangle's intersection with its
    plane, and for each the local index (0..2) of the edge it lies inside
    (edge k runs from corner k to corner k + 1), or -1 for a corner. A corner
    on the plane (a vertex the two triangles share) is an end; the triangle
    touches the plane only there when its other corners lie on one side, and
    both ends are then that corner. None when two corners lie on the plane.
    """
    zero = s == 0.0
    if np.any(zero.sum(axis=1) > 1):
        return None
    rows = np.arange(len(T))
    positive = s > 0
    # The lonely corner is alone on its side of the plane (or on it).
    lonely = np.where(
        positive[:, 0] == positive[:, 1],
        2,
        np.where(positive[:, 0] == positive[:, 2], 1, 0),
    )
    touching = zero.any(axis=1)
    lonely = np.where(touching, np.argmax(zero, axis=1), lonely)
    nxt, prv = (lonely + 1) % 3, (lonely + 2) % 3

    def crossing(i: np.ndarray, j: np.ndarray) -> np.ndarray:
        si, sj = s[rows, i], s[rows, j]
        return T[rows, i] + (si / (si - sj))[:, None] * (T[rows, j] - T[rows, i])

    first, first_edge = crossing(lonely, nxt), lonely.copy()
    second, second_edge = crossing(lonely, prv), prv.copy()
    # A corner on the plane: it is one end, the opposite edge's crossing the
    # other (or the corner again, when the opposite edge does not cross).
    opposite = touching & (positive[rows, nxt] != positive[rows, prv])
    with np.errstate(invalid="ignore", divide="ignore"):
        far = crossing(nxt, prv)
    corner = T[rows, lonely]
    first = np.where(touching[:, None], corner, first)
    first_edge = np.where(touching, -1, first_edge)
    second = np.where(
        opposite[:, None], far, np.where(touching[:, None], corner, second)
    )
    second_edge = np.where(opposite, nxt, np.where(touching, -1, second_edge))
    return first, second, first_edge, second_edge


def _segments(
    V: np.ndarray, F: np.ndarray, N: np.ndarray, pairs: np.ndarray
) -> tuple[np.ndarray, np.ndarray] | None:
    """The intersection segment of each intersecting pair (f, g).

    Returns
    -------
    ends : (p, 2, 3) the segment's two ends.
    edge_of : (p, 2, 2) per end, the local edge of f (column 0) or of g
        (column 1) it lies on, -1 where it lies inside that triangle.
    Or None when a pair is degenerate (a corner on the other's plane, or the
    two triangles (nearly) coplanar).
    """
    f, g = pairs[:, 0], pairs[:, 1]
    Tf, Tg = V[F[f]], V[F[g]]
    direction = np.cross(N[f], N[g])
    if np.any(np.linalg.norm(direction, axis=1) < 1e-9):
        return None
    s_f = np.einsum("pkj,pj->pk", Tf - Tg[:, :1], N[g])  # f's corners to g's plane
    s_g = np.einsum("pkj,pj->pk", Tg - Tf[:, :1], N[f])
    # A shared vertex lies on both planes exactly.
    shared = F[f][:, :, None] == F[g][:, None, :]  # (p, 3 of f, 3 of g)
    s_f[shared.any(axis=2)] = 0.0
    s_g[shared.any(axis=1)] = 0.0
    on_f, on_g = _plane_crossings(Tf, s_f), _plane_crossings(Tg, s_g)
    if on_f is None or on_g is None:
        return None
    points = np.stack([on_f[0], on_f[1], on_g[0], on_g[1]], axis=1)  # (p, 4, 3)
    edges = np.stack([on_f[2], on_f[3], on_g[2], on_g[3]], axis=1)
    t = np.einsum("pkj,pj->pk", points, direction)
    # Each triangle's interval along the line; the segment is their overlap.
    lo_f, hi_f = np.argmin(t[:, :2], axis=1), np.argmax(t[:, :2], axis=1)
    lo_g, hi_g = 2 + np.argmin(t[:, 2:], axis=1), 2 + np.argmax(t[:, 2:], axis=1)
    rows = np.arange(len(pairs))
    lo = np.where(t[rows, lo_f] >= t[rows, lo_g], lo_f, lo_g)
    hi = np.where(t[rows, hi_f] <= t[rows, hi_g], hi_f, hi_g)
    ends = np.stack([points[rows, lo], points[rows, hi]], axis=1)
    edge_of = np.full((len(pairs), 2, 2), -1)
    for k, end in enumerate((lo, hi)):
        from_g = end >= 2
        edge_of[rows, k, from_g.astype(int)] = edges[rows, end]
    return ends, edge_of


def _matching(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All index pairs (i, j) with a[i] == b[j], for integer labels a, b."""
    order = np.argsort(b, kind="stable")
    lo = np.searchsorted(b[order], a, side="left")
    hi = np.searchsorted(b[order], a, side="right")
    sizes = hi - lo
    i = np.repeat(np.arange(len(a)), sizes)
    k = np.arange(int(sizes.sum())) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    return i, order[np.repeat(lo, sizes) + k]


def _split_parameters(
    A: np.ndarray, B: np.ndarray, face: np.ndarray, N: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Where segments A[i] -> B[i] on faces face[i] cross another segment of
    the same face (triple points).

    Returns the crossed segments' indices and the crossings' parameters in
    (0, 1) along them.
    """
    a, b = _matching(face, face)
    a, b = a[a < b], b[a < b]
    n = N[face[a]]
    da, db = B[a] - A[a], B[b] - A[b]
    denominator = np.einsum("pj,pj->p", np.cross(da, db), n)
    valid = denominator != 0
    denominator = np.where(valid, denominator, 1.0)
    w = A[b] - A[a]
    ta = np.einsum("pj,pj->p", np.cross(w, db), n) / denominator
    tb = np.einsum("pj,pj->p", np.cross(w, da), n) / denominator
    inside = (
        valid
        & (ta > _EDGE_END) & (ta < 1 - _EDGE_END)
        & (tb > _EDGE_END) & (tb < 1 - _EDGE_END)
    )  # fmt: skip
    return np.concatenate([a[inside], b[inside]]), np.concatenate(
        [ta[inside], tb[inside]]
    )


def _pieces(
    A: np.ndarray,
    B: np.ndarray,
    owner: np.ndarray,
    t: np.ndarray,
    shortest: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cut each segment A[i] -> B[i] at the parameters t of its cuts (owner
    names each cut's segment).

    Returns the pieces' starts (q, 3), ends (q, 3) and segment index (q,);
    pieces shorter than `shortest` (two sheets through one point of an edge)
    are left out, as their share of any area is nil.
    """
    m = len(A)
    owner = np.concatenate([np.arange(m), np.arange(m), owner])
    t = np.concatenate([np.zeros(m), np.ones(m), t])
    order = np.lexsort((t, owner))
    owner, t = owner[order], t[order]
    same = owner[1:] == owner[:-1]
    segment, lo, hi = owner[:-1][same], t[:-1][same], t[1:][same]
    direction = B[segment] - A[segment]
    starts = A[segment] + lo[:, None] * direction
    stops = A[segment] + hi[:, None] * direction
    keep = np.linalg.norm(stops - starts, axis=1) > shortest
    return starts[keep], stops[keep], segment[keep]


def _room(
    X: np.ndarray,
    face: np.ndarray,
    own: np.ndarray,
    A: np.ndarray,
    B: np.ndarray,
    segment_face: np.ndarray,
) -> np.ndarray:
    """(q,) each point X[i]'s distance, within its face face[i], to the
    nearest segment A[j] -> B[j] of that face other than own[i] (inf if none)."""
    i, j = _matching(face, segment_face)
    keep = j != own[i]
    i, j = i[keep], j[keep]
    d = B[j] - A[j]
    length2 = np.einsum("ij,ij->i", d, d)
    along = np.einsum("ij,ij->i", X[i] - A[j], d)
    t = np.clip(along / np.where(length2 > 0, length2, 1.0), 0, 1)
    distance = np.linalg.norm(X[i] - (A[j] + t[:, None] * d), axis=1)
    room = np.full(len(X), np.inf)
    np.minimum.at(room, i, distance)
    return room


GRID_CELL = 1.0
"""The rays' grid cell, relative to the triangles' median extent."""
_NEAR_EDGE = 1e-10
"""A ray passing this close to a triangle's edge (in barycentric coordinates)
is ambiguous, and is cast again along another axis."""


def _ray_candidates(
    P: np.ndarray, F: np.ndarray, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The (query, triangle) pairs whose projections may overlap: the query
    points q (m, 2) inside the bounding boxes of the triangles F over the
    projected vertices P (n, 2), found on a grid of about the triangles'
    size."""
    T = P[F]
    lo, hi = T.min(axis=1), T.max(axis=1)
    origin = np.minimum(P.min(axis=0), q.min(axis=0))
    cell = GRID_CELL * float(np.median(np.max(hi - lo, axis=1)))
    cell = cell if cell > 0 else 1.0
    first = np.floor((lo - origin) / cell).astype(np.int64)
    last = np.floor((hi - origin) / cell).astype(np.int64)
    cells = np.floor((q - origin) / cell).astype(np.int64)
    width = int(max(last.max(), cells.max())) + 1
    key = cells[:, 0] * width + cells[:, 1]
    order = np.argsort(key, kind="stable")
    key = key[order]
    # Every grid cell of every triangle's box, looked up among the queries'.
    span = last - first + 1
    counts = span[:, 0] * span[:, 1]
    face = np.repeat(np.arange(len(F)), counts)
    k = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    tall = np.repeat(span[:, 1], counts)
    box = (np.repeat(first[:, 0], counts) + k // tall) * width + (
        np.repeat(first[:, 1], counts) + k % tall
    )
    begin = np.searchsorted(key, box, side="left")
    sizes = np.searchsorted(key, box, side="right") - begin
    face = np.repeat(face, sizes)
    k = np.arange(int(sizes.sum())) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    query = order[np.repeat(begin, sizes) + k]
    # Only the triangles whose box holds the query's point.
    inside = np.all((lo[face] <= q[query]) & (q[query] <= hi[face]), axis=1)
    return query[inside], face[inside]


def _ray_counts(
    V: np.ndarray, F: np.ndarray, N: np.ndarray, Q: np.ndarray, axis: int
) -> tuple[np.ndarray, np.ndarray]:
    """Winding numbers at Q (q, 3) by casting rays along +axis to infinity:
    the signed count of the triangles they cross (+1 where a ray leaves
    through a triangle's front). Also whether a ray grazed an edge."""
    plane = [k for k in range(3) if k != axis]
    P = V[:, plane]
    query, face = _ray_candidates(P, F, Q[:, plane])
    a, b, c = (P[F[face, k]] for k in range(3))
    x = Q[query][:, plane]
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (
        c[:, 0] - a[:, 0]
    )
    flat = det == 0  # the ray runs along the triangle's plane
    det = np.where(flat, 1.0, det)
    u = (
        (x[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
        - (x[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    ) / det
    v = (
        (b[:, 0] - a[:, 0]) * (x[:, 1] - a[:, 1])
        - (b[:, 1] - a[:, 1]) * (x[:, 0] - a[:, 0])
    ) / det
    covered = ~flat & (u >= 0) & (v >= 0) & (u + v <= 1)
    # Ahead of the query: its offset from the triangle's plane and the ray
    # point opposite ways along the normal.
    normal = N[face]
    height = np.einsum("ij,ij->i", Q[query] - V[F[face, 0]], normal)
    ahead = height * normal[:, axis] < 0
    hit = covered & ahead
    sign = np.where(normal[:, axis] > 0, 1, -1)
    count = np.bincount(query[hit], weights=sign[hit], minlength=len(Q))
    graze = (
        ~flat
        & ahead
        & (np.minimum(np.minimum(np.abs(u), np.abs(v)), np.abs(1 - u - v)) < _NEAR_EDGE)
        & (u > -_NEAR_EDGE) & (v > -_NEAR_EDGE) & (u + v < 1 + _NEAR_EDGE)
    )  # fmt: skip
    graze |= flat & (height == 0)  # a ray in a triangle's plane
    ambiguous = np.bincount(query[graze], minlength=len(Q)) > 0
    return np.rint(count).astype(np.int64), ambiguous


def winding_numbers(
    V: np.ndarray, F: np.ndarray, N: np.ndarray, Q: np.ndarray
) -> np.ndarray | None:
    """Winding numbers of the closed surface (V, F) at points Q (q, 3),
    however close to it, or None where one cannot be told.

    A ray from each point runs along a coordinate axis to infinity (winding
    number 0), and the signed count of the triangles it crosses, tested in
    double precision, is the point's winding number. The first axis is the
    one along which the surface is thinnest (its rays cross the fewest
    layers); a ray that grazes a triangle's edge is cast again along the
    others.
    """
    w = np.zeros(len(Q), dtype=np.int64)
    todo = np.arange(len(Q))
    for axis in np.argsort(V.max(axis=0) - V.min(axis=0), kind="stable"):
        if len(todo) == 0:
            break
        count, ambiguous = _ray_counts(V, F, N, Q[todo], axis)
        w[todo[~ambiguous]] = count[~ambiguous]
        todo = todo[ambiguous]
    return None if len(todo) else w


def _edge_cuts(
    V: np.ndarray,
    F: np.ndarray,
    pairs: np.ndarray,
    ends: np.ndarray,
    edge_of: np.ndarray,
    faces: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Where a segment ends on an edge of a crossing face, i.e. where a sheet
    passes through it: the edges (3 i + k: edge k of faces[i]) and the
    parameters in (0, 1) along them."""
    local = np.full(len(F), -1)
    local[faces] = np.arange(len(faces))
    slot, t = [], []
    for column in range(2):
        for k in range(2):
            edge = edge_of[:, k, column]
            p = np.flatnonzero(edge >= 0)
            face = pairs[p, column]
            a = V[F[face, edge[p]]]
            b = V[F[face, (edge[p] + 1) % 3]]
            t.append(
                np.einsum("ij,ij->i", ends[p, k] - a, b - a)
                / np.einsum("ij,ij->i", b - a, b - a)
            )
            slot.append(3 * local[face] + edge[p])
    slot, t = np.concatenate(slot), np.concatenate(t)
    keep = (t > _EDGE_END) & (t < 1 - _EDGE_END)
    return slot[keep], t[keep]


def local_union_volume(V: np.ndarray, F: np.ndarray, pairs: np.ndarray) -> float | None:
    """Volume of the self-union of a closed surface, given its intersecting pairs.

    Parameters and the None case as `union_face_areas`; the volume is
    (1/3) sum_f d_f area_f, with V's own origin.
    """
    V = np.asarray(V, dtype=np.float64)
    V = V - V.mean(axis=0)  # small d_f: the sums cancel less
    F = np.asarray(F, dtype=np.int64)
    found = _union_areas(V, F, pairs)
    if found is None:
        return None
    areas, N = found
    return float(np.dot(np.einsum("ij,ij->i", N, V[F[:, 0]]), areas)) / 3.0


def union_face_areas(
    V: np.ndarray, F: np.ndarray, pairs: np.ndarray
) -> np.ndarray | None:
    """Each face's area on the boundary of the surface's self-union.

    Parameters
    ----------
    V : (n, 3) vertices. F : (f, 3) triangles of a closed, consistently
        oriented surface.
    pairs : (p, 2) the pairs of faces that intersect (libigl's exact search),
        none of them coplanar.

    Returns
    -------
    (f,) the area of each face whose outer side has winding number 0 (the
    boundary of the region of winding number >= 1), or None when the
    configuration is degenerate (see the module notes) and the caller must
    use a global exact boolean.
    """
    found = _union_areas(
        np.asarray(V, dtype=np.float64), np.asarray(F, dtype=np.int64), pairs
    )
    return None if found is None else found[0]


def _union_areas(
    V: np.ndarray, F: np.ndarray, pairs: np.ndarray
) -> tuple[np.ndarray, np.ndarray] | None:
    """`union_face_areas`, and the unit face normals (f, 3) it computed."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    neighbours = face_neighbours(F)
    cross = face_normals(V, F)
    double_area = np.linalg.norm(cross, axis=1)
    if np.any(double_area == 0):
        log.debug("degenerate: a zero-area face")
        return None
    N = cross / double_area[:, None]

    def width(face: np.ndarray) -> np.ndarray:
        # A face's smallest height.
        longest = np.linalg.norm(V[F[face][:, [1, 2, 0]]] - V[F[face]], axis=2).max(
            axis=1
        )
        return double_area[face] / longest

    diagonal = float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))
    eps, shortest = OFFSET * diagonal, 1e-12 * diagonal

    def lift(X: np.ndarray, face: np.ndarray, height: np.ndarray) -> np.ndarray:
        # Off the face, but below any neighbour folded over it.
        clear = 0.5 * _clearance(X, face, V, F, N, neighbours)
        return np.minimum(height, clear)[:, None] * N[face]

    crossing = np.zeros(len(F), dtype=bool)
    crossing[pairs.reshape(-1)] = True
    # Patches of faces that cross nothing: one winding number each.
    free = np.flatnonzero(~crossing)
    linked = (neighbours >= 0) & ~crossing[:, None]
    linked &= ~crossing[np.maximum(neighbours, 0)]
    i, k = np.nonzero(linked)
    A = sp.csr_matrix((np.ones(len(i)), (i, neighbours[i, k])), shape=(len(F),) * 2)
    # Crossing faces are left on their own; their labels drop out here.
    _, patch = np.unique(
        connected_components(A, directed=False)[1][free], return_inverse=True
    )
    count = int(patch.max()) + 1 if len(patch) else 0
    best = np.full(count, -1)
    order = np.argsort(double_area[free], kind="stable")
    best[patch[order]] = free[order]  # the largest face of each patch
    centres = V[F[best]].mean(axis=1)
    up = lift(centres, best, np.minimum(eps, 0.1 * width(best)))
    queries = [centres + up, centres - up]

    seg_a = seg_b = seg_start = seg_stop = np.zeros((0, 3))
    on = by = owner = np.zeros(0, dtype=np.int64)
    faces = np.flatnonzero(crossing)
    cuts = np.zeros(0, dtype=np.int64), np.zeros(0)
    if len(pairs):
        found = _segments(V, F, N, pairs)
        if found is None:
            log.debug("degenerate: a corner on a plane, or nearly coplanar faces")
            return None
        ends, edge_of = found
        # Each pair's segment lies on both faces; on face `on`, the other
        # face `by` is a sheet whose outer side has the lower winding number.
        on = np.concatenate([pairs[:, 0], pairs[:, 1]])
        by = np.concatenate([pairs[:, 1], pairs[:, 0]])
        seg_a, seg_b = np.tile(ends[:, 0], (2, 1)), np.tile(ends[:, 1], (2, 1))
        seg_start, seg_stop, owner = _pieces(
            seg_a, seg_b, *_split_parameters(seg_a, seg_b, on, N), shortest
        )
        cuts = _edge_cuts(V, F, pairs, ends, edge_of, faces)
    seg_face, seg_sheet = on[owner], by[owner]
    # What a query near a piece must not step over: the face's other
    # segments and its edges.
    edge_a = V[F[faces]].reshape(-1, 3)
    edge_b = V[F[faces][:, [1, 2, 0]]].reshape(-1, 3)
    edge_of_face = np.repeat(faces, 3)
    walls_a = np.concatenate([seg_a, edge_a])
    walls_b = np.concatenate([seg_b, edge_b])
    walls_face = np.concatenate([on, edge_of_face])

    normal = np.einsum("ij,ij->i", N[seg_sheet], N[seg_face])
    side = N[seg_sheet] - normal[:, None] * N[seg_face]
    sine = np.linalg.norm(side, axis=1)
    if np.any(sine < MIN_SINE):
        log.debug("degenerate: two faces cross at a small angle")
        return None
    side /= sine[:, None]
    mid = 0.5 * (seg_start + seg_stop)
    room = _room(mid, seg_face, owner, walls_a, walls_b, walls_face)
    reach = np.minimum(_reach(seg_start, seg_stop, width(seg_face), eps), 0.25 * room)
    step = reach[:, None] * side
    # Off f, but on the same side of the sheet as the step along f.
    up = lift(mid, seg_face, LIFT * reach * sine)
    queries += [mid + step + up, mid - step + up]

    # The crossing faces' edges, cut where a sheet passes through them.
    edge_start, edge_stop, edge = _pieces(edge_a, edge_b, *cuts, shortest)
    edge_face = edge_of_face[edge]
    inward = np.cross(N[edge_face], edge_stop - edge_start)
    inward /= np.linalg.norm(inward, axis=1)[:, None]
    mid = 0.5 * (edge_start + edge_stop)
    room = _room(mid, edge_face, len(seg_a) + edge, walls_a, walls_b, walls_face)
    reach = np.minimum(
        _reach(edge_start, edge_stop, width(edge_face), eps), 0.25 * room
    )
    foot = mid + reach[:, None] * inward
    up = lift(foot, edge_face, LIFT * reach)
    queries += [foot + up, foot - up]

    # A query and its mirror must be told apart.
    if any(
        np.any(np.linalg.norm(queries[i] - queries[i + 1], axis=1) < shortest)
        for i in (0, 2, 4)
    ):
        log.debug("degenerate: a neighbour folded flat onto a face")
        return None
    sizes = [len(q) for q in queries]
    w = winding_numbers(V, F, N, np.concatenate(queries))
    if w is None:
        log.debug("degenerate: a ray grazes an edge along every axis")
        return None
    out_patch, in_patch, out_seg, in_seg, out_edge, in_edge = np.split(
        w, np.cumsum(sizes)[:-1]
    )
    # Each query's mirror across its sheet lies one winding number deeper.
    if not (
        np.all(in_patch == out_patch + 1)
        and np.all(in_seg == out_seg + 1)
        and np.all(in_edge == out_edge + 1)
    ):
        log.debug("degenerate: a query and its mirror disagree")
        return None

    area = np.zeros(len(F))
    area[free] = np.where(out_patch[patch] == 0, 0.5 * double_area[free], 0.0)
    # Green's theorem on each crossing face f: the boundary of R_f, counter-
    # clockwise about n_f, is made of the pieces of f's edges that R_f lies
    # along (in their own direction) and of the segment pieces that have R_f
    # on one side: the sheet's outer side (0 | 1) or, past an inverted fold,
    # its inner side (-1 | 0).
    twice = np.zeros(len(F))
    kept = out_edge == 0
    np.add.at(
        twice,
        edge_face[kept],
        np.einsum(
            "ij,ij->i", N[edge_face[kept]], np.cross(edge_start[kept], edge_stop[kept])
        ),
    )
    kept = (out_seg == 0) | (in_seg == 0)
    a, b = seg_start[kept], seg_stop[kept]
    towards = np.where((out_seg[kept] == 0)[:, None], side[kept], -side[kept])
    flip = np.einsum("ij,ij->i", np.cross(N[seg_face[kept]], b - a), towards) < 0
    a, b = np.where(flip[:, None], b, a), np.where(flip[:, None], a, b)
    np.add.at(
        twice, seg_face[kept], np.einsum("ij,ij->i", N[seg_face[kept]], np.cross(a, b))
    )
    area[faces] = 0.5 * twice[faces]
    return area, N
