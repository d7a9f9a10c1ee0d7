"""Per-part dissimilarity graphs over the database and their shortest paths."""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, dijkstra

from .artifacts import load_npz, save_npz
from .errors import PartmorphError
from .geometry import self_intersecting_faces
from .segmentation import face_parts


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
    m, n, _ = X.shape
    order = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[order], np.arange(K + 1))
    # Gathering columns of the flat (m, 3n) view is far faster than
    # fancy-indexing the vertex axis of (m, n, 3).
    columns = (3 * order[:, None] + np.arange(3)).reshape(-1)
    Y = X.reshape(m, 3 * n)[:, columns]
    Y -= Y.mean(axis=0)
    W = np.empty((K, m, m))
    for k in range(K):
        Yk = Y[:, 3 * bounds[k] : 3 * bounds[k + 1]]
        G = Yk @ Yk.T
        g = np.diag(G)
        W[k] = np.maximum(g[:, None] + g[None, :] - 2.0 * G, 0.0)
        np.fill_diagonal(W[k], 0.0)
    return W


@dataclass(frozen=True)
class PartPath:
    """The shortest path of one part.

    Attributes
    ----------
    shapes : shape indices from the source to the target.
    prune_factor : the pruning factor that was used.
    fallback : True when the configured factor disconnected source and
        target and the smallest connecting factor was used instead.
    """

    shapes: tuple[int, ...]
    prune_factor: float
    fallback: bool


def pruned_graph(W: np.ndarray, factor: float) -> np.ndarray:
    """Weights with the edges above ``factor`` x the mean edge weight removed.

    Parameters
    ----------
    W : (..., m, m) symmetric weights of one or more graphs; +inf marks an
        absent edge.
    factor : pruning factor (the paper: 1.5).

    Returns
    -------
    (..., m, m) weights with removed edges set to +inf.
    """
    limit = factor * mean_edge_weight(W)
    return np.where(W <= np.asarray(limit)[..., None, None], W, np.inf)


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


def _edges(G: np.ndarray) -> sp.csr_matrix:
    """Sparse graph of the finite off-diagonal weights (zero weights stay edges)."""
    i, j = np.nonzero(np.isfinite(G) & ~np.eye(len(G), dtype=bool))
    return sp.csr_matrix((G[i, j], (i, j)), shape=G.shape)


def _dijkstra(G: np.ndarray, source: int, target: int) -> tuple[int, ...] | None:
    _, pred = dijkstra(
        _edges(G), directed=False, indices=source, return_predecessors=True
    )
    return _trace(pred, source, target)


def _trace(pred: np.ndarray, source: int, target: int) -> tuple[int, ...] | None:
    """The path to `target` in a predecessor array, None when unreachable."""
    if pred[target] < 0 and target != source:
        return None
    path = [target]
    while path[-1] != source:
        path.append(int(pred[path[-1]]))
    return tuple(reversed(path))


def shortest_part_paths(
    W: np.ndarray,
    source: int,
    target: int,
    factor: float = 1.5,
    avoid: np.ndarray | None = None,
) -> list[PartPath]:
    """Dijkstra from source to target in every part's pruned graph.

    Parameters
    ----------
    W : (K, m, m) part weights from `edge_weights`.
    source, target : shape indices.
    factor : prune edges heavier than factor x the mean edge weight.
    avoid : (m,) or (K, m) bool, shapes a part's path must not pass through
        (for example `self_intersecting_parts`); the source and target are
        always allowed. The pruning threshold is still that of the whole
        graph, so avoiding shapes changes no other edge.

    Returns
    -------
    K `PartPath`s. When pruning disconnects source and target, the smallest
    factor that connects them (the bottleneck of the minimum spanning tree
    path) is used and the path is marked as a fallback.
    """
    K, m, _ = W.shape
    for name, index in (("source", source), ("target", target)):
        if not 0 <= index < m:
            raise PartmorphError(f"{name} index {index} outside 0..{m - 1}")
    if not (np.isfinite(factor) and factor > 0):
        raise PartmorphError(
            f"the prune factor must be a positive finite number, got {factor}"
        )
    blocked = np.zeros((K, m), dtype=bool)
    if avoid is not None:
        avoid = np.asarray(avoid, dtype=bool)
        if avoid.shape not in ((m,), (K, m)):
            raise PartmorphError(
                f"avoid mask of shape {avoid.shape} does not match "
                f"{K} parts and {m} shapes"
            )
        blocked[:] = avoid
        blocked[:, [source, target]] = False
    # Avoided shapes lose their edges (rows and columns) after pruning.
    cut = blocked[:, :, None] | blocked[:, None, :]
    pruned = np.where(cut, np.inf, pruned_graph(W, factor))
    # One Dijkstra call over the block-diagonal union of all part graphs.
    k, i, j = np.nonzero(np.isfinite(pruned) & ~np.eye(m, dtype=bool))
    union = sp.csr_matrix((pruned[k, i, j], (k * m + i, k * m + j)), shape=(K * m,) * 2)
    starts = np.arange(K) * m + source
    _, pred = dijkstra(union, directed=False, indices=starts, return_predecessors=True)
    paths = []
    for k in range(K):
        path = _trace(pred[k, k * m : (k + 1) * m] - k * m, source, target)
        used, fallback = factor, False
        if path is None:
            allowed = np.where(cut[k], np.inf, W[k])
            bottleneck = _bottleneck(allowed, source, target)
            if not np.isfinite(bottleneck):
                raise PartmorphError(
                    f"part {k}: no path from shape {source} to shape {target} "
                    "even without pruning"
                )
            used, fallback = bottleneck / mean_edge_weight(W[k]), True
            path = _dijkstra(
                np.where(allowed <= bottleneck, allowed, np.inf), source, target
            )
        paths.append(PartPath(path, float(used), fallback))
    return paths


def self_intersecting_parts(
    X: np.ndarray, F: np.ndarray, labels: np.ndarray, K: int | None = None
) -> np.ndarray:
    """Which parts of which shapes self-intersect: the shapes to `avoid`.

    Parameters
    ----------
    X : (m, n, 3) database vertices.
    F : (f, 3) triangles.
    labels : (n,) part index per vertex, 0..K-1.
    K : number of parts (default ``labels.max() + 1``).

    Returns
    -------
    (K, m) bool, True where a triangle of part k (`segmentation.face_parts`)
    of shape i intersects a non-adjacent
    triangle (`geometry.self_intersecting_faces`): an arm through the torso
    marks both parts.
    """
    K = int(labels.max()) + 1 if K is None else K
    face_part = face_parts(F, labels)
    hit = np.zeros((K, len(X)), dtype=bool)
    for i, V in enumerate(X):
        hit[face_part[self_intersecting_faces(V, F)], i] = True
    return hit


def _bottleneck(W: np.ndarray, source: int, target: int) -> float:
    """Smallest threshold t such that the edges <= t connect source and target."""
    candidates = np.unique(W[np.isfinite(W) & ~np.eye(len(W), dtype=bool)])

    def connects(t: float) -> bool:
        _, comp = connected_components(
            _edges(np.where(W <= t, W, np.inf)), directed=False
        )
        return comp[source] == comp[target]

    if len(candidates) == 0 or not connects(candidates[-1]):
        return np.inf
    lo, hi = 0, len(candidates) - 1  # binary search on the sorted weights
    while lo < hi:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if connects(candidates[mid]) else (mid + 1, hi)
    return float(candidates[lo])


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

    hit: np.ndarray

    def save(self, path: str | os.PathLike) -> None:
        save_npz(path, {"self_intersecting": np.asarray(self.hit, dtype=bool)})

    @classmethod
    def load(cls, path: str | os.PathLike) -> SelfIntersections:
        data = load_npz(path, "intersections")
        if "self_intersecting" not in data:
            raise PartmorphError(f"{path}: not an intersections artifact")
        return cls(data["self_intersecting"].astype(bool))


@dataclass(frozen=True, eq=False)
class PartGraphs:
    """The graphs artifact: Eq. 2 weights of every part.

    Attributes
    ----------
    W : (K, m, m) float64 part weights.
    """

    W: np.ndarray

    def save(self, path: str | os.PathLike) -> None:
        save_npz(path, {"W": self.W})

    @classmethod
    def load(cls, path: str | os.PathLike) -> PartGraphs:
        data = load_npz(path, "graphs")
        if "W" not in data:
            raise PartmorphError(f"{path}: not a graphs artifact (no W)")
        return cls(data["W"])
