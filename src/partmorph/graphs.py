"""Per-part dissimilarity graphs over the database and their shortest paths."""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from itertools import repeat
from typing import Any, ClassVar

import faiss
import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import (
    breadth_first_order,
    connected_components,
    dijkstra,
    minimum_spanning_tree,
)

from .errors import PartmorphError, check_index
from .geometry import self_intersecting_faces
from .query import PRUNE_FACTOR, check_prune_factor
from .segmentation import face_parts, vertices_by_part

DENSE_MAX_SHAPES = 2000
"""Largest database whose part graphs are complete (`edge_weights`, as in
the paper); larger ones get k-nearest-neighbour graphs (`knn_graphs`)."""
DEFAULT_NEIGHBOURS = 32
"""Neighbours per shape of a `knn_graphs` graph."""
MAX_DENSE_SHAPES = 10_000
"""Largest `dense_max_shapes` (`--dense-max-shapes`, `graphs.dense_max_shapes`):
a complete graph holds 8 m**2 bytes per part, 800 MB at 10**4 shapes."""
MAX_NEIGHBOURS = 1000
"""Most neighbours of a `knn_graphs` graph (`--neighbours`,
`graphs.neighbours`): 16 m k bytes per part for the neighbour lists and
12 to 24 m k for the symmetric adjacency a query walks, 3 to 4 GB at 10**5
shapes; the search's temporaries add some five arrays of 8 k candidates
by `ROW_BLOCK` rows (its second round), 1.3 GB at k = 1000. A query the
kNN graph cannot connect widens its part's graph beyond it
(`shortest_part_paths`)."""


def _part_coordinates(
    X: np.ndarray, labels: np.ndarray, K: int
) -> tuple[np.ndarray, np.ndarray]:
    """The database's coordinates grouped by part and centred on their mean.

    Returns
    -------
    Y : (m, 3n) float64, the columns of part k are ``3 bounds[k]:3 bounds[k+1]``.
    bounds : (K + 1,) vertex offsets of the parts.
    """
    m, n, _ = X.shape
    order, bounds = vertices_by_part(labels, K)
    # Gathering columns of the flat (m, 3n) view is far faster than
    # fancy-indexing the vertex axis of (m, n, 3); `take` keeps the rows
    # contiguous (``[:, columns]`` returns a column-major array, whose rows
    # `knn_graphs` would gather five times slower).
    columns = (3 * order[:, None] + np.arange(3)).reshape(-1)
    Y = np.take(X.reshape(m, 3 * n), columns, axis=1)
    Y -= Y.mean(axis=0)
    return Y, bounds


def edge_weights(X: np.ndarray, labels: np.ndarray, K: int | None = None) -> np.ndarray:
    """Eq. 2 dissimilarities between all pairs of shapes, per part.

    Parameters
    ----------
    X : (m, n, 3) aligned database vertices.
    labels : (n,) part index per vertex, 0..K-1.
    K : number of parts (default ``labels.max() + 1``).

    Returns
    -------
    W : (K, m, m) float64, ``W[k, i, j]`` = sum over the vertices v of part k of
        ``||X[i, v] - X[j, v]||**2``; symmetric with a zero diagonal.

    Notes
    -----
    One Gram matrix per part: ``d_ij = g_ii + g_jj - 2 g_ij``. The shapes are
    centred on their mean first, which keeps the cancellation error small.
    """
    K = int(labels.max()) + 1 if K is None else K
    m = len(X)
    Y, bounds = _part_coordinates(X, labels, K)
    W = np.empty((K, m, m))
    for k in range(K):
        Yk = Y[:, 3 * bounds[k] : 3 * bounds[k + 1]]
        G = Yk @ Yk.T
        g = np.diag(G)
        W[k] = np.maximum(g[:, None] + g[None, :] - 2.0 * G, 0.0)
        np.fill_diagonal(W[k], 0.0)
    return W


@dataclass(frozen=True, eq=False)
class KnnGraphs:
    """Sparse Eq. 2 graphs: every shape's k nearest shapes, per graph.

    Attributes
    ----------
    neighbours : (G, m, k) int64, ``neighbours[g, i]`` the k shapes nearest
        to shape i in graph g (never i itself), nearest first.
    weights : (G, m, k) float64 Eq. 2 weights of those edges.
    means : (G,) float64 mean weight of all the m (m - 1) edges of each
        complete graph: the pruning threshold's mean is that of the dense
        graph, not of the kept edges.
    adjacency : (G m, G m) CSR, the G undirected graphs as one block-diagonal
        symmetric matrix (node g m + i is shape i of graph g; edge (i, j)
        wherever j is among i's neighbours or i among j's), which a query
        walks as it is (`shortest_part_paths`); built from the neighbours
        when not given (`symmetric_adjacency`).
    """

    neighbours: np.ndarray
    weights: np.ndarray
    means: np.ndarray
    adjacency: sp.csr_matrix | None = None

    def __post_init__(self) -> None:
        if self.adjacency is None:
            adjacency = symmetric_adjacency(self.neighbours, self.weights)
            object.__setattr__(self, "adjacency", adjacency)

    @property
    def shape(self) -> tuple[int, int, int]:
        """(G, m, m), the shape of the dense weights these graphs stand for."""
        G, m, _ = self.neighbours.shape
        return G, m, m


def symmetric_adjacency(neighbours: np.ndarray, weights: np.ndarray) -> sp.csr_matrix:
    """The undirected k-nearest-neighbour graphs as one symmetric CSR matrix.

    Parameters
    ----------
    neighbours : (G, m, k) int64, each shape's neighbours per graph.
    weights : (G, m, k) their edge weights.

    Returns
    -------
    (G m, G m) block-diagonal CSR matrix, every row's columns sorted, every
    edge once per direction, with one weight: an edge found from both its
    ends keeps the smaller of its two weights (Eq. 2 is symmetric: they
    differ by rounding at most); zero weights (identical shapes) stay stored.
    """
    G, m, k = neighbours.shape
    node = np.arange(G * m, dtype=np.int64).reshape(G, m, 1)
    head = np.broadcast_to(node, (G, m, k)).reshape(-1)
    tail = (neighbours + (np.arange(G, dtype=np.int64) * m)[:, None, None]).reshape(-1)
    w = weights.reshape(-1)
    low, high = np.minimum(head, tail), np.maximum(head, tail)
    order = np.lexsort((w, high, low))
    edge = low[order] * (G * m) + high[order]
    once = order[np.r_[True, edge[1:] != edge[:-1]]]
    low, high, w = low[once], high[once], w[once]
    rows, columns = np.concatenate([low, high]), np.concatenate([high, low])
    order = np.lexsort((columns, rows))
    indptr = np.zeros(G * m + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows, minlength=G * m), out=indptr[1:])
    data = np.concatenate([w, w])[order]
    return sp.csr_matrix((data, columns[order], indptr), shape=(G * m, G * m))


def knn_graphs(
    X: np.ndarray,
    labels: np.ndarray,
    K: int | None = None,
    neighbours: int = DEFAULT_NEIGHBOURS,
    progress=None,
) -> KnnGraphs:
    """Eq. 2 k-nearest-neighbour graphs of every part, in O(K m k) memory.

    Parameters
    ----------
    X : (m, n, 3) aligned database vertices.
    labels : (n,) part index per vertex, 0..K-1.
    K : number of parts (default ``labels.max() + 1``).
    neighbours : k, neighbours per shape (at most m - 1 are kept).
    progress : optional callable(done, total) called after each part.

    Returns
    -------
    `KnnGraphs` of K graphs.

    Notes
    -----
    Eq. 2's weight of part k is the squared L2 distance between the shapes'
    flattened part coordinates, so the neighbours are exact nearest
    neighbours, in float64 (`_nearest_of`: a search among lower bounds in at
    most 65 dimensions, each shape's few candidates then measured exactly),
    and the weights those of `edge_weights`, to rounding. The complete
    graph's mean edge weight is exact without any pair: over the ordered
    pairs i != j the sum of ``||y_i - y_j||**2`` is ``2 m S`` with S the
    sum of ``||y_i - mean||**2``.

    A path of the pruned complete graph only steps along edges (u, v) with
    no shape w closer to both (``W_uw + W_wv < W_uv`` would be shorter):
    short edges, which the k nearest neighbours hold when k is generous. A
    query on these graphs therefore gives the dense graph's paths when no
    shape is avoided and pruning leaves source and target connected; with
    avoided shapes or a fallback factor it answers on the kept edges only,
    and where even those cannot connect the pair, on a widened graph
    (`shortest_part_paths`' `widen`).
    """
    return KnnGraphs(*_nearest(X, labels, K, neighbours, progress))


BOUND_DIRECTIONS = 64
"""Most principal directions of a graph's coordinates in which `_nearest_of`
bounds its distances (`_bounding_coordinates`)."""
BOUND_LEFT_OUT = 1e-6
"""The share of the sampled coordinates' variance the bounding directions
may leave out: fewer directions where that is enough."""
BOUND_SAMPLE = 4 * BOUND_DIRECTIONS
"""Shapes, evenly spaced, whose coordinates give the bounding directions."""
SPARE_CANDIDATES = 8
"""Candidates beyond k (and the shape itself) that `_nearest_of` measures
per shape before it needs a wider search."""
FLOAT32_ROUNDING = 1e-4
"""Bound on the float32 rounding of a squared distance between bounding
coordinates (their cast, and faiss's sums), relative to the two squared
norms: some (2 d + 7) units of 6e-8 at worst, d <= `BOUND_DIRECTIONS` + 1,
8e-6; ten times that."""
FLOAT64_ROUNDING = 4 * np.finfo(np.float64).eps
"""Bound on the float64 rounding of ``n_i + n_j - 2 y_i . y_j`` per
coordinate, relative to the two squared norms: D coordinates round it by at
most D times this."""
ROW_BLOCK = 4096
"""Rows `_nearest_of` searches at a time (its temporaries are a few arrays
of this many rows by the candidates)."""


def _bounding_coordinates(Y: np.ndarray, norms: np.ndarray) -> np.ndarray:
    """(m, d + 1) float32 coordinates whose distances bound those of Y from
    below.

    The first d are Y's projection on d orthonormal leading principal
    directions (those of at most `BOUND_SAMPLE` evenly spaced rows; at most
    `BOUND_DIRECTIONS`, fewer where they leave at most `BOUND_LEFT_OUT` of
    the sample's variance), the last the norm of what the projection leaves
    (from `norms`, (m,) the rows' squared norms). A projection shortens every
    distance, and the norms of two rests differ by at most their distance, so
    ``||z_i - z_j|| <= ||y_i - y_j||``: within a family of shapes, whose
    coordinates vary in few directions, nearly equal.
    """
    m = len(Y)
    sample = Y[np.unique(np.linspace(0, m - 1, min(m, BOUND_SAMPLE)).astype(int))]
    # The sample's Gram matrix is small: its eigenvectors give the directions.
    energy, mix = np.linalg.eigh(sample @ sample.T)
    energy, mix = np.maximum(energy[::-1], 0.0), mix[:, ::-1]
    left = energy[::-1].cumsum()[::-1]  # left[d]: the variance d directions leave
    enough = np.flatnonzero(left <= BOUND_LEFT_OUT * energy.sum())
    d = min(BOUND_DIRECTIONS, int(enough[0]) if len(enough) else len(energy))
    d = max(d, 1)
    # Orthonormal to rounding, whatever the spectrum: the bound needs it.
    directions, _ = np.linalg.qr(sample.T @ mix[:, :d])
    Z = np.empty((m, d + 1))
    Z[:, :-1] = Y @ directions
    rest = norms - np.einsum("ij,ij->i", Z[:, :-1], Z[:, :-1])
    Z[:, -1] = np.sqrt(np.maximum(rest, 0.0))
    return Z.astype(np.float32)


def _closest(
    distances: np.ndarray, candidates: np.ndarray, rows: np.ndarray, k: int
) -> tuple[np.ndarray, np.ndarray]:
    """The k nearest of each row's candidates, nearest first (equal
    distances by index): (r, k) candidates and their (r, k) distances, of
    (r, c) `distances` to (r, c) `candidates` of the shapes `rows` (r,), the
    rows themselves left out."""
    distances = np.where(candidates == rows[:, None], np.inf, distances)
    order = np.lexsort((candidates, distances), axis=1)[:, :k]
    return (
        np.take_along_axis(candidates, order, 1),
        np.take_along_axis(distances, order, 1),
    )


def _candidate_distances(
    Y: np.ndarray, rows: np.ndarray, candidates: np.ndarray
) -> np.ndarray:
    """(r, c) Eq. 2 weights, the squared distances from the rows `rows` (r,)
    of Y (m, D) to their (r, c) candidates, from their differences (exact to
    the distance's own rounding, the same bits from both ends of an edge,
    0 between equal rows).

    A few rows at a time, 2 MB of gathered candidates, which stay in the
    cache (blocks of 128 MB would stream through memory three times).
    """
    r, c = candidates.shape
    out = np.empty((r, c))
    step = max(1, 2**18 // (c * Y.shape[1]))
    for lo in range(0, r, step):
        near = Y[candidates[lo : lo + step]]
        near -= Y[rows[lo : lo + step], None]
        out[lo : lo + step] = np.einsum("ijk,ijk->ij", near, near)
    return out


def _nearest_of(
    Y: np.ndarray, k: int, norms: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Every row's k nearest other rows of Y by squared L2 distance, exactly
    in float64.

    Parameters
    ----------
    Y : (m, D) rows, centred (their mean at the origin: the roundings'
        bounds are relative to the rows' norms).
    k : neighbours per row, < m.
    norms : (m,) the rows' squared norms, if at hand.

    Returns
    -------
    (m, k) int64 indices, nearest first (equal distances by index), and their
    (m, k) squared distances, from the rows' differences
    (`_candidate_distances`).

    Notes
    -----
    Each row's nearest rows by the lower bounds of `_bounding_coordinates`
    (a faiss ``IndexFlatL2`` search in d + 1 <= 65 dimensions, instead of D)
    are its candidates: k + 1 + `SPARE_CANDIDATES` of them, measured
    exactly. Where even the farthest candidate's bound, less its float32
    rounding, is beyond the k-th nearest measured, no other row can be as
    near, and the candidates hold the answer. The rows it does not certify
    are searched again among eight times as many candidates, and the rest
    against every row (`_nearest_by_every_distance`). Within a family of
    shapes nearly every row is certified at once; coordinates of no low
    dimension (noise) cost a float64 product with every row.
    """
    m = len(Y)
    norms = np.einsum("ij,ij->i", Y, Y) if norms is None else norms
    index_of = np.empty((m, k), dtype=np.int64)
    weights = np.empty((m, k))
    unsure = np.arange(m)
    first = k + 1 + SPARE_CANDIDATES
    if first < m:
        Z = _bounding_coordinates(Y, norms)
        index = faiss.IndexFlatL2(Z.shape[1])
        index.add(Z)
        for count in (first, 8 * first):
            if count >= m or not len(unsure):
                break
            rows, pending = unsure, []
            for lo in range(0, len(rows), ROW_BLOCK):
                block = rows[lo : lo + ROW_BLOCK]
                bound, candidates = index.search(Z[block], count)
                found, distances = _closest(
                    _candidate_distances(Y, block, candidates), candidates, block, k
                )
                rounding = FLOAT32_ROUNDING * (norms[block] + norms.max())
                sure = bound[:, -1] - rounding > distances[:, -1]
                index_of[block[sure]] = found[sure]
                weights[block[sure]] = distances[sure]
                pending.append(block[~sure])
            unsure = np.concatenate(pending)
    index_of[unsure], weights[unsure] = _nearest_by_every_distance(Y, norms, unsure, k)
    return index_of, weights


def _nearest_by_every_distance(
    Y: np.ndarray, norms: np.ndarray, rows: np.ndarray, k: int
) -> tuple[np.ndarray, np.ndarray]:
    """`_nearest_of` of the rows `rows` (r,) no bound certified, among every
    row of Y (m, D): a float64 product (``n_i + n_j - 2 y_i . y_j``, in
    blocks of 128 MB) finds the rows within its rounding (D
    `FLOAT64_ROUNDING`) of each one's k-th nearest, which are measured again
    from their differences."""
    index_of = np.empty((len(rows), k), dtype=np.int64)
    weights = np.empty((len(rows), k))
    m = len(Y)
    step = max(1, 2**24 // m)
    for lo in range(0, len(rows), step):
        block = rows[lo : lo + step]
        estimate = norms[block, None] + norms[None, :]
        estimate -= 2.0 * (Y[block] @ Y.T)
        estimate[np.arange(len(block)), block] = np.inf
        kth = np.partition(estimate, k - 1, axis=1)[:, k - 1]
        rounding = Y.shape[1] * FLOAT64_ROUNDING * (norms[block] + norms.max())
        reach = kth + 2.0 * rounding
        for i in range(len(block)):
            near, one = np.flatnonzero(estimate[i] <= reach[i])[None], block[i : i + 1]
            distances = _candidate_distances(Y, one, near)
            found, distances = _closest(distances, near, one, k)
            index_of[lo + i], weights[lo + i] = found[0], distances[0]
    return index_of, weights


def _nearest(
    X: np.ndarray, labels: np.ndarray, K: int | None, neighbours: int, progress=None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`knn_graphs`' arrays: (neighbours, weights, means)."""
    K = int(labels.max()) + 1 if K is None else K
    m = len(X)
    k = min(int(neighbours), m - 1)
    if k < 1:
        raise PartmorphError(f"neighbours must be >= 1, got {neighbours}")
    Y, bounds = _part_coordinates(X, labels, K)
    index_of = np.empty((K, m, k), dtype=np.int64)
    weights = np.empty((K, m, k))
    means = np.empty(K)
    for part in range(K):
        # One contiguous block per part, whose rows the distances gather.
        Yk = np.ascontiguousarray(Y[:, 3 * bounds[part] : 3 * bounds[part + 1]])
        norms = np.einsum("ij,ij->i", Yk, Yk)
        means[part] = 2.0 * norms.sum() / (m - 1)
        index_of[part], weights[part] = _nearest_of(Yk, k, norms)
        if progress is not None:
            progress(part + 1, K)
    return index_of, weights, means


def part_graphs(
    X: np.ndarray,
    labels: np.ndarray,
    K: int | None = None,
    neighbours: int = DEFAULT_NEIGHBOURS,
    dense_max_shapes: int = DENSE_MAX_SHAPES,
) -> PartGraphs:
    """The graphs artifact of a database: complete graphs (`edge_weights`) up
    to `dense_max_shapes` shapes, k-nearest-neighbour graphs (`knn_graphs`)
    of the parts and of the whole shape beyond.

    Parameters
    ----------
    X : (m, n, 3) aligned database vertices.
    labels : (n,) part index per vertex, 0..K-1.
    K : number of parts (default ``labels.max() + 1``).
    neighbours : k of the sparse graphs.
    dense_max_shapes : the largest m that gets complete graphs.

    Returns
    -------
    `PartGraphs`.
    """
    K = int(labels.max()) + 1 if K is None else K
    if len(X) <= dense_max_shapes:
        return PartGraphs(edge_weights(X, labels, K))
    whole = np.zeros(len(labels), dtype=np.int64)
    return PartGraphs(
        knn_graphs(X, labels, K, neighbours), knn_graphs(X, whole, 1, neighbours)
    )


def part_neighbours(
    X: np.ndarray, labels: np.ndarray, part: int, neighbours: int
) -> tuple[np.ndarray, np.ndarray]:
    """One part's k-nearest-neighbour graph, exactly as `knn_graphs` makes it:
    the `widen` of `shortest_part_paths`.

    Parameters
    ----------
    X : (m, n, 3) aligned database vertices.
    labels : (n,) part index per vertex.
    part : the part.
    neighbours : k (at most m - 1 are kept: m - 1 is the complete graph).

    Returns
    -------
    neighbours : (m, k) int64; weights : (m, k) float64, as one graph of
    `KnnGraphs`.
    """
    inside = labels == part
    one = np.zeros(np.count_nonzero(inside), dtype=np.int64)
    # The arrays alone: a widened graph needs no query adjacency.
    found, weights, _ = _nearest(X[:, inside], one, 1, neighbours)
    return found[0], weights[0]


Widen = Callable[[int, int], tuple[np.ndarray, np.ndarray]]
"""``widen(part, k) -> (neighbours, weights)``: part's k-nearest-neighbour
graph with k neighbours per shape, (m, k) each (`part_neighbours`)."""


@dataclass(frozen=True)
class PartPath:
    """The shortest path of one part.

    Attributes
    ----------
    shapes : shape indices from the source to the target.
    prune_factor : the pruning factor that was used.
    fallback : True when the configured factor disconnected source and
        target and the smallest connecting factor was used instead.
    neighbours : the k of the widened k-nearest-neighbour graph the path was
        found in, when the part's graph (even unpruned) could not connect
        source and target; None when the path needed no widening.
    """

    shapes: tuple[int, ...]
    prune_factor: float
    fallback: bool
    neighbours: int | None = None


def mean_edge_weight(W: np.ndarray) -> np.ndarray | float:
    """Mean weight of the edges (finite off-diagonal entries) of each graph.

    Parameters
    ----------
    W : (..., m, m) symmetric weights.

    Returns
    -------
    (...) means (a float for a single graph).
    """
    edge = np.isfinite(W) & ~np.eye(W.shape[-1], dtype=bool)
    total = np.where(edge, W, 0.0).sum(axis=(-2, -1))
    mean = total / np.maximum(edge.sum(axis=(-2, -1)), 1)
    return float(mean) if np.ndim(mean) == 0 else mean


def _csr(rows: np.ndarray, columns: np.ndarray, w: np.ndarray, size: int):
    """Sparse graph of edges sorted by row (zero weights stay edges)."""
    indptr = np.zeros(size + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows, minlength=size), out=indptr[1:])
    return sp.csr_matrix((w, columns, indptr), shape=(size, size))


def traced_path(pred: np.ndarray, source: int, target: int) -> tuple[int, ...] | None:
    """The path from `source` to `target` in Dijkstra's predecessors (m,)
    from `source`, None when unreachable."""
    if pred[target] < 0 and target != source:
        return None
    path = [target]
    while path[-1] != source:
        path.append(int(pred[path[-1]]))
    return tuple(reversed(path))


def _dijkstra(
    i: np.ndarray, j: np.ndarray, w: np.ndarray, m: int, source: int, target: int
) -> tuple[int, ...] | None:
    return traced_path(_predecessors(_csr(i, j, w, m), source), source, target)


def shortest_part_paths(
    W: np.ndarray | KnnGraphs,
    source: int,
    target: int,
    factor: float = PRUNE_FACTOR,
    avoid: np.ndarray | None = None,
    widen: Widen | None = None,
) -> list[PartPath]:
    """Dijkstra from source to target in every part's pruned graph.

    Parameters
    ----------
    W : (K, m, m) part weights from `edge_weights`, or `KnnGraphs` of K parts.
    source, target : shape indices.
    factor : prune edges heavier than factor x the mean edge weight; positive
        and finite (`query.Query` checks the queries').
    avoid : (m,) or (K, m) bool, shapes a part's path must not pass through
        (for example `self_intersecting_parts`); the source and target are
        always allowed. The pruning threshold is still that of the whole
        graph, so avoiding shapes changes no other edge.
    widen : for `KnnGraphs`, the graph of a part with more neighbours
        (`part_neighbours` of the database); ignored for complete graphs.

    Returns
    -------
    K `PartPath`s. When pruning disconnects source and target, the smallest
    factor that connects them (the bottleneck of the minimum spanning tree
    path) is used and the path is marked as a fallback. When a part's
    k-nearest-neighbour graph disconnects them even unpruned (after
    avoidance), its graph is widened to 2k, 4k, ... neighbours, up to m - 1
    (the complete graph), until it connects them; the pruning and its
    fallback then apply to the widened graph, and the path records its k.

    Raises
    ------
    PartmorphError : naming the part, source and target, when even the widest
    graph cannot connect them: for complete graphs, missing (non-finite)
    edges; for k-nearest-neighbour graphs, no `widen`. With `widen` and
    finite weights this cannot happen: the complete graph has the edge from
    the source to the target, which are never avoided.
    """
    K, m, _ = W.shape
    check_index("source", source, m)
    check_index("target", target, m)
    check_prune_factor(factor)
    blocked = np.zeros((K, m), dtype=bool)
    if avoid is not None:
        blocked[:] = avoid_mask(avoid, m, K)
        blocked[:, [source, target]] = False
    union, directed, means = _kept_union(W, blocked, factor)
    # One Dijkstra call over the block-diagonal union of all part graphs.
    starts = np.arange(K) * m + source
    _, pred = dijkstra(
        union, directed=directed, indices=starts, return_predecessors=True
    )
    paths = []
    for k in range(K):
        path = traced_path(pred[k, k * m : (k + 1) * m] - k * m, source, target)
        if path is not None:
            paths.append(PartPath(path, float(factor), False))
            continue
        limit = factor * means[k]
        pi, pj, pw = _part_edges(W, k, blocked[k])
        bottleneck = _fallback_thresholds(pi, pj, pw, m, source, limit)[target]
        neighbours = None
        if isinstance(W, KnnGraphs):
            width = W.neighbours.shape[2]
            while not np.isfinite(bottleneck) and widen is not None and width < m - 1:
                width = neighbours = min(2 * width, m - 1)
                pi, pj, pw = _widened_edges(widen, k, width, blocked[k])
                bottleneck = _fallback_thresholds(pi, pj, pw, m, source, limit)[target]
        if not np.isfinite(bottleneck):
            if not isinstance(W, KnnGraphs):
                graph = "complete graph"
            elif neighbours is None:
                graph = f"{width}-nearest-neighbour graph"
            else:
                graph = f"graph widened to {width} neighbours"
            raise PartmorphError(
                f"part {k}: no path from shape {source} to shape {target} in its "
                f"{graph}, even without pruning"
            )
        # The configured factor disconnected the part's graph (the union
        # above); a widened graph may connect the pair within it, else the
        # smallest connecting factor is the fallback, as for any graph.
        fallback = bottleneck > limit
        light = pw <= (bottleneck if fallback else limit)
        path = _dijkstra(pi[light], pj[light], pw[light], m, source, target)
        used = bottleneck / means[k] if fallback else factor
        paths.append(PartPath(path, float(used), bool(fallback), neighbours))
    return paths


@dataclass(frozen=True, eq=False)
class PartTree:
    """One part's shortest paths from one shape, its root, to every other,
    each the path `shortest_part_paths` would find from the root to that
    shape (`shortest_part_tree`).

    Attributes
    ----------
    root : the shape the paths start from.
    predecessors : (g, m) int, Dijkstra's predecessors from the root in each
        graph the paths took: the pruned graph first, then one per factor a
        fallback needed.
    steps : (g, m) float, the length of each shape's last step there (the
        square root of its edge's Eq. 2 weight; 0 where it has none).
    graph : (m,) int, the row of `predecessors` that holds each shape's
        path; -1 where no path reaches it.
    prune_factor : (m,) float, the pruning factor of each shape's path.
    fallback : (m,) bool, where the configured factor cut the shape off, and
        the smallest connecting one was used (`PartPath.fallback`).
    """

    root: int
    predecessors: np.ndarray
    steps: np.ndarray
    graph: np.ndarray
    prune_factor: np.ndarray
    fallback: np.ndarray

    def path(self, shape: int) -> tuple[int, ...] | None:
        """The path from the root to `shape`, None when none reaches it."""
        g = self.graph[shape]
        if g < 0:
            return None
        return traced_path(self.predecessors[g], self.root, int(shape))

    def lengths(self) -> np.ndarray:
        """(m,) every shape's path length: the sum of its steps' L2 distances
        of the part's vertices (the square roots of their Eq. 2 weights, as
        `gradient.GradientParts.path_lengths` measures them from the
        vertices); inf where no path reaches a shape."""
        m = len(self.graph)
        total = np.full(m, np.inf)
        total[self.root] = 0.0
        pairs = zip(self.predecessors, self.steps, strict=True)
        for g, (pred, steps) in enumerate(pairs):
            parent = np.where(pred >= 0, pred, np.arange(m))
            length = steps.copy()
            # Pointer doubling: after each round a shape's length spans twice
            # as many steps towards the root (its own parent, of length 0).
            while np.any(parent != parent[parent]):
                length += length[parent]
                parent = parent[parent]
            members = self.graph == g
            members[self.root] = False
            total[members] = length[members]
        return total


def shortest_part_tree(
    W: np.ndarray | KnnGraphs,
    part: int,
    root: int,
    factor: float = PRUNE_FACTOR,
    avoid: np.ndarray | None = None,
    neighbours: int | None = None,
    widen: Widen | None = None,
) -> PartTree:
    """Dijkstra from one shape to every other in one part's pruned graph,
    each path the one `shortest_part_paths` finds from `root` to that shape:
    one search, and one more for each factor the shapes the pruning cuts off
    need, where a search per shape would take m.

    Parameters
    ----------
    W : (K, m, m) part weights from `edge_weights`, or `KnnGraphs` of K parts.
    part : the part whose graph it is. root : the shape the paths start from.
    factor : the pruning factor (`shortest_part_paths`).
    avoid : (m,) bool, shapes the paths must not pass through (the root is
        always allowed; a path may end at an avoided shape only if it is
        the root).
    neighbours : with `widen`, the k of a widened k-nearest-neighbour graph
        to search instead of the part's own (a `PartPath.neighbours`).

    Returns
    -------
    The `PartTree`. A shape the pruning cuts off from the root takes the
    fallback: the smallest factor that connects them. One minimum spanning
    tree gives every shape's at once, and one search serves all the shapes
    that need the same factor (every shape of a pruned component does: the
    edges within it are lighter than any edge into it). A shape no edge of
    the (widened) graph reaches, even unpruned, has no path
    (`shortest_part_paths` would widen a k-nearest-neighbour graph further).
    """
    K, m, _ = W.shape
    check_index("part", part, K)
    check_index("root", root, m)
    check_prune_factor(factor)
    blocked = np.zeros(m, dtype=bool)
    if avoid is not None:
        blocked |= avoid_mask(avoid, m)
    blocked[root] = False
    if neighbours is None:
        i, j, w = _part_edges(W, part, blocked)
    else:
        i, j, w = _widened_edges(widen, part, neighbours, blocked)
    mean = W.means[part] if isinstance(W, KnnGraphs) else mean_edge_weight(W[part])
    light = w <= factor * mean
    pruned = _csr(i[light], j[light], w[light], m)
    predecessors = [_predecessors(pruned, root)]
    steps = [_tree_steps(pruned, predecessors[0])]
    reached = predecessors[0] >= 0
    reached[root] = True
    graph = np.where(reached, 0, -1)
    used = np.full(m, float(factor))
    fallback = np.zeros(m, dtype=bool)
    # Avoided shapes have no edges: they are no path's end.
    cut_off = ~reached & ~blocked
    thresholds = np.full(m, np.inf)  # inf: no edge reaches it, even unpruned
    if cut_off.any():
        thresholds = _fallback_thresholds(i, j, w, m, root, factor * mean)
    for bottleneck in np.unique(thresholds[cut_off & np.isfinite(thresholds)]):
        members = np.flatnonzero(cut_off & (thresholds == bottleneck))
        within = w <= bottleneck
        widened = _csr(i[within], j[within], w[within], m)
        predecessors.append(_predecessors(widened, root))
        steps.append(_tree_steps(widened, predecessors[-1]))
        graph[members] = len(predecessors) - 1
        used[members] = bottleneck / mean
        fallback[members] = True
    return PartTree(
        root, np.array(predecessors), np.array(steps), graph, used, fallback
    )


def _tree_steps(graph: sp.csr_matrix, pred: np.ndarray) -> np.ndarray:
    """(m,) the length of every shape's last step in Dijkstra's predecessors
    `pred` of an undirected `graph` of Eq. 2 weights: the square root of its
    edge's weight (0 where a shape has no predecessor). The edge may be
    stored one way only (a k-nearest-neighbour list); an absent entry reads
    0, and weights are never negative."""
    shapes = np.flatnonzero(pred >= 0)
    steps = np.zeros(len(pred))
    if not len(shapes):  # (scipy indexes no entries as a sparse matrix)
        return steps
    forth = np.asarray(graph[pred[shapes], shapes]).ravel()
    back = np.asarray(graph[shapes, pred[shapes]]).ravel()
    steps[shapes] = np.sqrt(np.maximum(forth, back))
    return steps


def _predecessors(graph: sp.csr_matrix, source: int) -> np.ndarray:
    """(m,) Dijkstra's predecessors from `source` in an undirected graph."""
    _, pred = dijkstra(graph, directed=False, indices=source, return_predecessors=True)
    return pred


def _kept_union(
    W: np.ndarray | KnnGraphs, blocked: np.ndarray, factor: float
) -> tuple[sp.csr_matrix, bool, np.ndarray]:
    """Every part graph's kept edges (not pruned, not out of an avoided
    shape) as one block-diagonal sparse graph.

    Returns
    -------
    union : (K m, K m) CSR; directed : whether Dijkstra should take it as
    directed (it is then symmetric); means : (K,) each graph's mean edge
    weight (the pruning's).
    """
    K, m, _ = W.shape
    if isinstance(W, KnnGraphs):
        # The stored symmetric adjacency as it is: pruned edges and the edges
        # out of avoided shapes weigh inf, which Dijkstra never takes (an
        # avoided shape can still be reached, never left; it is never the
        # target). No edge list, no transpose: a few vector operations.
        indptr, data = W.adjacency.indptr, W.adjacency.data.copy()
        for k, (lo, hi) in enumerate(zip(indptr[:-1:m], indptr[m::m], strict=True)):
            block = data[lo:hi]
            block[block > factor * W.means[k]] = np.inf
        rows = np.flatnonzero(blocked.reshape(-1))
        if len(rows):
            lengths = indptr[rows + 1] - indptr[rows]
            start = np.repeat(indptr[rows] - np.cumsum(lengths) + lengths, lengths)
            data[start + np.arange(lengths.sum())] = np.inf
        union = sp.csr_matrix((data, W.adjacency.indices, indptr), shape=(K * m,) * 2)
        return union, True, W.means
    means = np.atleast_1d(mean_edge_weight(W))
    rows, columns, weights = [], [], []
    symmetric = True
    for k in range(K):
        # Part by part (no edge list of all K m^2 entries at once); zero
        # weights (identical shapes) stay edges.
        i, j, w = _part_edges(W, k, blocked[k], factor * means[k])
        rows.append(i + k * m)
        columns.append(j + k * m)
        weights.append(w)
        symmetric = symmetric and np.array_equal(W[k], W[k].T)
    rows, columns = np.concatenate(rows), np.concatenate(columns)
    union = _csr(rows, columns, np.concatenate(weights), K * m)
    # `edge_weights`' are symmetric bit for bit: Dijkstra can take the edges
    # as they are, without adding the transpose.
    return union, symmetric, means


def _part_edges(
    W: np.ndarray | KnnGraphs, part: int, blocked: np.ndarray, limit: float = np.inf
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The allowed edges (i, j, w), sorted by i, of one part's graph; of a
    complete graph, only those of weight <= `limit` (the pruning's)."""
    if isinstance(W, KnnGraphs):
        return _allowed_edges(W.neighbours[part], W.weights[part], blocked)
    # Non-finite weights are no edges; avoided shapes lose their edges,
    # whatever their weight.
    edge = W[part] <= min(limit, np.finfo(np.float64).max)
    edge[blocked] = False
    edge[:, blocked] = False
    np.fill_diagonal(edge, False)
    i, j = np.nonzero(edge)
    return i, j, W[part][edge]


def _allowed_edges(
    neighbours: np.ndarray, weights: np.ndarray, blocked: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The edges (i, j, w), sorted by i, of an (m, k) neighbour graph that
    join no avoided shape."""
    m, width = np.shape(neighbours)
    i = np.repeat(np.arange(m), width)
    j = np.asarray(neighbours, dtype=np.int64).reshape(-1)
    w = np.asarray(weights, dtype=np.float64).reshape(-1)
    allowed = ~(blocked[i] | blocked[j])
    return i[allowed], j[allowed], w[allowed]


def _widened_edges(
    widen: Widen, part: int, width: int, blocked: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The allowed edges (sorted by first shape) of `widen(part, width)`."""
    m = len(blocked)
    neighbours, weights = widen(part, width)
    if np.shape(neighbours) != (m, width) or np.shape(weights) != (m, width):
        raise PartmorphError(
            f"part {part}: the widened graph has neighbours of shape "
            f"{np.shape(neighbours)} and weights of shape {np.shape(weights)}, "
            f"not ({m}, {width})"
        )
    return _allowed_edges(neighbours, weights, blocked)


INTERSECTION_CHUNKS_PER_WORKER = 4
"""`self_intersecting_parts` hands each worker about this many chunks of
shapes, so that a slow chunk (shapes with many intersections) does not leave
the other workers idle at the end."""


def self_intersecting_parts(
    X: np.ndarray,
    F: np.ndarray,
    labels: np.ndarray,
    K: int | None = None,
    workers: int = 1,
) -> np.ndarray:
    """Which parts of which shapes self-intersect: the shapes to `avoid`.

    Parameters
    ----------
    X : (m, n, 3) database vertices.
    F : (f, 3) triangles.
    labels : (n,) part index per vertex, 0..K-1.
    K : number of parts (default ``labels.max() + 1``).
    workers : processes that test the shapes (default 1: this process).
        libigl's test holds the GIL, so only processes run it side by
        side. They are forked, so they read X without a copy, and each
        takes chunks of contiguous shapes; where the platform cannot fork,
        or X holds one shape, this process tests every shape. The result
        does not depend on the count.

    Returns
    -------
    (K, m) bool, True where a triangle of part k (`segmentation.face_parts`)
    of shape i intersects a non-adjacent
    triangle (`geometry.self_intersecting_faces`): an arm through the torso
    marks both parts.
    """
    K = int(labels.max()) + 1 if K is None else K
    if workers < 1:
        raise PartmorphError(f"workers must be at least 1, got {workers}")
    face_part = face_parts(F, labels)
    m = len(X)
    chunk = max(1, -(-m // (workers * INTERSECTION_CHUNKS_PER_WORKER)))
    starts = range(0, m, chunk)
    if workers == 1 or len(starts) < 2 or "fork" not in mp.get_all_start_methods():
        return _intersecting_parts_of(X, F, face_part, K)
    # Forked workers inherit the arrays (the initializer's arguments are not
    # pickled under fork); each returns only its chunk's (K, c) bools.
    with ProcessPoolExecutor(
        min(workers, len(starts)),
        mp_context=mp.get_context("fork"),
        initializer=_share_shapes,
        initargs=(X, F, face_part, K),
    ) as pool:
        try:
            hits = list(pool.map(_intersecting_chunk, starts, repeat(chunk)))
        except BrokenProcessPool as error:
            raise PartmorphError(
                "the self-intersection test's worker processes stopped (out of "
                "memory?); fewer workers need less"
            ) from error
    return np.concatenate(hits, axis=1)


def _intersecting_parts_of(
    X: np.ndarray, F: np.ndarray, face_part: np.ndarray, K: int
) -> np.ndarray:
    """(K, len(X)) bool `self_intersecting_parts` of the shapes X, each
    triangle's part `face_part` (f,)."""
    hit = np.zeros((K, len(X)), dtype=bool)
    for i, V in enumerate(X):
        hit[face_part[self_intersecting_faces(V, F)], i] = True
    return hit


_SHARED_SHAPES: tuple = ()
"""A forked worker's (X, F, face_part, K) (`self_intersecting_parts`)."""


def _share_shapes(X: np.ndarray, F: np.ndarray, face_part: np.ndarray, K: int) -> None:
    """A forked worker's initializer: keeps its (inherited) arrays."""
    global _SHARED_SHAPES
    _SHARED_SHAPES = (X, F, face_part, K)


def _intersecting_chunk(start: int, size: int) -> np.ndarray:
    """A worker's chunk: `_intersecting_parts_of` shapes start..start+size."""
    X, F, face_part, K = _SHARED_SHAPES
    return _intersecting_parts_of(X[start : start + size], F, face_part, K)


def _fallback_thresholds(
    i: np.ndarray, j: np.ndarray, w: np.ndarray, m: int, root: int, limit: float
) -> np.ndarray:
    """(m,) for every shape, the smallest threshold t >= `limit` such that
    the edges (i, j) of weight w <= t connect it to `root` (sorted by i):
    `limit` where the pruned edges (w <= limit) already do, inf where no
    edges do.

    The heaviest edge on the way in a minimum spanning tree is the lightest
    such maximum over all paths. The tree spans the pruned components, each
    pair of them joined by its lightest edge (heavier than `limit`, or the
    pruning would have joined them). One tree gives every shape's threshold
    at once.
    """
    light = w <= limit
    _, component = connected_components(
        _csr(i[light], j[light], w[light], m), directed=False
    )
    component = component.astype(np.int64)  # pair keys reach count^2
    count = component.max() + 1
    ci, cj = component[i], component[j]
    between = ci != cj
    ci, cj, cw = ci[between], cj[between], w[between]
    pairs, pair = np.unique(
        np.minimum(ci, cj) * count + np.maximum(ci, cj), return_inverse=True
    )
    lightest = np.full(len(pairs), np.inf)
    np.minimum.at(lightest, pair, cw)
    # The weights are > limit >= 0: scipy's zero-as-no-edge reads none away.
    joins = sp.csr_matrix(
        (lightest, (pairs // count, pairs % count)), shape=(count, count)
    )
    tree = minimum_spanning_tree(joins)
    tree = (tree + tree.T).tocsr()
    order, pred = breadth_first_order(tree, component[root], directed=False)
    heaviest = np.full(count, np.inf)
    heaviest[order[0]] = limit
    parents = pred[order[1:]]
    steps = np.asarray(tree[parents, order[1:]]).ravel() if len(parents) else ()
    # Breadth-first order reaches every parent before its children.
    for c, parent, step in zip(order[1:], parents, steps, strict=True):
        heaviest[c] = max(heaviest[parent], step)
    return heaviest[component]


def avoid_mask(avoid: Any, m: int, K: int | None = None) -> np.ndarray:
    """An `avoid` argument checked, as given.

    Parameters
    ----------
    avoid : what the caller passed.
    m : number of shapes.
    K : number of parts, when a mask may give each part its own (K, m)
        shapes; None: only (m,).

    Returns
    -------
    The (m,) or (K, m) bool mask.

    Raises
    ------
    PartmorphError : anything else (shape indices or names among them).
    """
    mask = np.asarray(avoid)
    shapes = [(m,)] if K is None else [(m,), (K, m)]
    if mask.dtype != bool or mask.shape not in shapes:
        allowed = " or ".join(str(s) for s in shapes)
        indices = (
            "" if K is None
            else " (`graphs.avoided_shapes(K, m, indices)` makes one of shape indices)"
        )  # fmt: skip
        raise PartmorphError(
            f"avoid must be a {allowed} bool mask of the shapes, got {mask.dtype} "
            f"of shape {mask.shape}{indices}"
        )
    return mask


def avoided_shapes(K: int, m: int, shapes: Sequence[int] = ()) -> np.ndarray:
    """The `avoid` mask of `shortest_part_paths` that keeps every part off
    the given shapes.

    Parameters
    ----------
    K : number of parts. m : number of shapes.
    shapes : indices of the shapes to avoid.

    Returns
    -------
    (K, m) bool.
    """
    avoid = np.zeros((K, m), dtype=bool)
    avoid[:, list(shapes)] = True
    return avoid


@dataclass(frozen=True, eq=False)
class SelfIntersections:
    """The intersections artifact: `self_intersecting_parts` of a database.

    Attributes
    ----------
    hit : (K, m) bool, True where part k of shape i self-intersects.
    """

    ARTIFACT: ClassVar[str] = "intersections"

    hit: np.ndarray

    def arrays(self) -> dict[str, np.ndarray]:
        """The arrays of its artifact (`io.artifacts.save_artifact`)."""
        return {"self_intersecting": np.asarray(self.hit, dtype=bool)}

    @classmethod
    def from_arrays(
        cls, data: Mapping[str, np.ndarray], source: object
    ) -> SelfIntersections:
        """Read back `arrays`; `source` (the file) is named in errors."""
        if "self_intersecting" not in data:
            raise PartmorphError(f"{source}: not an intersections artifact")
        return cls(data["self_intersecting"].astype(bool))


@dataclass(frozen=True, eq=False)
class PartGraphs:
    """The graphs artifact: Eq. 2 weights of every part.

    Attributes
    ----------
    W : (K, m, m) float64 complete part graphs (`edge_weights`), or their
        `KnnGraphs`.
    whole : the whole shape's `KnnGraphs` (one graph) beside sparse part
        graphs; None beside complete ones, whose sum is the whole shape's.
    """

    ARTIFACT: ClassVar[str] = "graphs"

    W: np.ndarray | KnnGraphs
    whole: KnnGraphs | None = None

    def __post_init__(self) -> None:
        if isinstance(self.W, KnnGraphs) != isinstance(self.whole, KnnGraphs):
            raise PartmorphError(
                "sparse part graphs need the whole shape's sparse graph, and "
                "complete ones none"
            )

    @property
    def whole_graph(self) -> np.ndarray | KnnGraphs:
        """The whole shape's graph: (1, m, m) weights or one `KnnGraphs`."""
        return self.W.sum(axis=0, keepdims=True) if self.whole is None else self.whole

    def summary(self) -> dict:
        """JSON-ready description: which graphs, and the pruning's means."""
        if self.whole is None:
            K, m, _ = self.W.shape
            return {"kind": "complete", "parts": K, "shapes": m}
        K, m, k = self.W.neighbours.shape
        return {
            "kind": "knn",
            "parts": K,
            "shapes": m,
            "neighbours": k,
            "mean_edge_weight": self.W.means.tolist(),
            "whole_mean_edge_weight": float(self.whole.means[0]),
            "exact_for": "queries that avoid no shape and need no fallback "
            "factor, when every edge of the complete graph's path joins "
            "k-nearest neighbours (graphs.knn_graphs)",
        }

    def arrays(self) -> dict[str, np.ndarray]:
        """The arrays of its artifact (`io.artifacts.save_artifact`)."""
        if self.whole is None:
            return {"W": self.W}
        arrays = {}
        for prefix, graphs in (("", self.W), ("whole_", self.whole)):
            arrays[f"{prefix}neighbours"] = graphs.neighbours
            arrays[f"{prefix}weights"] = graphs.weights
            arrays[f"{prefix}means"] = graphs.means
            # The query-ready form too: building it costs more than a query.
            arrays[f"{prefix}adjacency_indptr"] = graphs.adjacency.indptr
            arrays[f"{prefix}adjacency_indices"] = graphs.adjacency.indices
            arrays[f"{prefix}adjacency_weights"] = graphs.adjacency.data
        return arrays

    @classmethod
    def from_arrays(cls, data: Mapping[str, np.ndarray], source: object) -> PartGraphs:
        """Read back `arrays`; `source` (the file) is named in errors."""
        if "W" in data:
            return cls(data["W"])

        def graphs(prefix: str) -> KnnGraphs:
            neighbours = data[f"{prefix}neighbours"].astype(np.int64)
            size = neighbours.shape[0] * neighbours.shape[1]
            stored = [
                f"{prefix}adjacency_{key}" for key in ("weights", "indices", "indptr")
            ]
            # An artifact from before the adjacency was stored: built again.
            adjacency = (
                sp.csr_matrix(tuple(data[key] for key in stored), shape=(size, size))
                if all(key in data for key in stored)
                else None
            )
            return KnnGraphs(
                neighbours, data[f"{prefix}weights"], data[f"{prefix}means"], adjacency
            )

        try:
            parts, whole = graphs(""), graphs("whole_")
        except KeyError:
            raise PartmorphError(
                f"{source}: not a graphs artifact (no W, no neighbours)"
            ) from None
        return cls(parts, whole)
