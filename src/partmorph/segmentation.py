"""Parts of the template: labels, their adjacency, interfaces and the dominant part.

Labels come from a user file or from `rigid_segmentation`, which finds K
near-rigid parts from the database itself: faces whose rotation across all
poses agrees are merged bottom-up (Ward linkage restricted to neighbouring
regions), so every part is connected and the result is deterministic.
"""

from __future__ import annotations

import heapq
from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import scipy.sparse as sp

from .errors import PartmorphError
from .geometry import (
    deformation_gradients,
    face_areas,
    half_edges,
    mesh_edges,
    polar,
    spans_a_plane,
    vertex_components,
)

MAX_PARTS = 1000
"""Most automatic parts (`--parts`, `segment.parts`, `evaluate.parts`): the
paper's databases take 2 to 11, and every part has a path and a graph of
its own."""
MAX_SEGMENTATION_SHAPES = 1000
"""Most shapes that feed the automatic segmentation (`segment.max_shapes`):
its features hold nine numbers per face and shape."""
SEGMENTATION_SHAPES = 64
"""Shapes that feed the automatic segmentation by default (`segment.max_shapes`)."""


@dataclass(frozen=True, eq=False)
class Segmentation:
    """Per-vertex part labels with their adjacency structure.

    Attributes
    ----------
    labels : (n,) int64 part index of every vertex, in 0..K-1.
    part_names : the K part names.
    dominant : index of the dominant part (the torso), kept fixed when merging.
    adjacency : (P, 2) int64 pairs (a, b), a < b, of parts that share an edge.
    interface_vertices : (Q,) int64 vertices of all interfaces, concatenated;
        interface p holds the vertices on either side of the edges between
        the parts ``adjacency[p]``.
    interface_offsets : (P + 1,) int64 start of each interface in
        `interface_vertices`.
    """

    ARTIFACT: ClassVar[str] = "segmentation"

    labels: np.ndarray
    part_names: tuple[str, ...]
    dominant: int
    adjacency: np.ndarray
    interface_vertices: np.ndarray
    interface_offsets: np.ndarray

    @property
    def part_count(self) -> int:
        return len(self.part_names)

    def interface(self, p: int) -> np.ndarray:
        """Vertices of interface `p` (both sides of ``adjacency[p]``)."""
        lo, hi = self.interface_offsets[p], self.interface_offsets[p + 1]
        return self.interface_vertices[lo:hi]

    def arrays(self) -> dict[str, np.ndarray]:
        """The arrays of its artifact (`io.artifacts.save_artifact`)."""
        return {
            "labels": self.labels,
            "part_names": np.array(self.part_names),
            "dominant": np.int64(self.dominant),
            "adjacency": self.adjacency,
            "interface_vertices": self.interface_vertices,
            "interface_offsets": self.interface_offsets,
        }

    @classmethod
    def from_arrays(cls, d: Mapping[str, np.ndarray], source: object) -> Segmentation:
        """Read back `arrays`; `source` (the file) is named in errors."""
        try:
            return cls(
                d["labels"],
                tuple(str(s) for s in d["part_names"]),
                int(d["dominant"]),
                d["adjacency"],
                d["interface_vertices"],
                d["interface_offsets"],
            )
        except KeyError as key:
            raise PartmorphError(
                f"{source}: not a segmentation artifact (no {key})"
            ) from None


def segmentation_from_labels(
    labels: np.ndarray,
    V: np.ndarray,
    F: np.ndarray,
    part_names: tuple[str, ...] | None = None,
    dominant: str | None = None,
) -> Segmentation:
    """Build the adjacency, interfaces and dominant part of a labelling.

    Parameters
    ----------
    labels : (n,) integer part index per vertex, in 0..K-1, every part used.
    V : (n, 3) template vertices (for part areas).
    F : (f, 3) triangles.
    part_names : K names (default "part0", "part1", ...).
    dominant : name of the dominant part; default the part with the largest
        area, ties broken by the number of neighbouring parts.

    Raises
    ------
    PartmorphError : labels that are not one integer per vertex, negative or
        unused labels, names that do not match, an unknown
        dominant part, or one whose vertices in V do not span a plane (the
        shapes are aligned on it).
    """
    given = np.asarray(labels)
    if given.shape != (len(V),) or not np.issubdtype(given.dtype, np.integer):
        raise PartmorphError(
            f"part labels must be one integer per vertex ({len(V)},), got "
            f"{given.dtype} of shape {given.shape}"
        )
    if given.min() < 0:
        raise PartmorphError(f"part labels must not be negative, got {given.min()}")
    labels = given.astype(np.int64)
    K = int(labels.max()) + 1
    used = np.bincount(labels, minlength=K) > 0
    if not used.all():
        raise PartmorphError(f"part labels must use every index 0..{K - 1}")
    names = part_names or tuple(f"part{k}" for k in range(K))
    if len(names) != K:
        raise PartmorphError(f"{len(names)} part names for {K} parts")

    E = mesh_edges(F)
    cut = E[labels[E[:, 0]] != labels[E[:, 1]]]
    pair = np.sort(labels[cut], axis=1)
    adjacency, which = np.unique(pair, axis=0, return_inverse=True)
    adjacency = adjacency.reshape(-1, 2).astype(np.int64)
    which = which.reshape(-1)
    chunks = [np.unique(cut[which == p]) for p in range(len(adjacency))]
    offsets = np.zeros(len(chunks) + 1, dtype=np.int64)
    offsets[1:] = np.cumsum([len(c) for c in chunks])
    vertices = np.concatenate(chunks) if chunks else np.zeros(0, dtype=np.int64)

    if dominant is None:
        area = np.bincount(
            labels[F].reshape(-1),
            weights=np.repeat(face_areas(V, F) / 3.0, 3),
            minlength=K,
        )
        degree = np.bincount(adjacency.reshape(-1), minlength=K)
        dominant_index = int(np.lexsort((-degree, -area))[0])
    else:
        if dominant not in names:
            raise PartmorphError(
                f"unknown dominant part {dominant!r}; parts are {', '.join(names)}"
            )
        dominant_index = names.index(dominant)
    # Every shape is aligned on the dominant part (`align.rigid_alignment`).
    if not spans_a_plane(V[labels == dominant_index]):
        count = int(np.sum(labels == dominant_index))
        raise PartmorphError(
            f"the dominant part {names[dominant_index]!r} ({count} "
            f"{'vertex' if count == 1 else 'vertices'}) does "
            "not span a plane: the shapes cannot be aligned on it; choose "
            "another dominant part"
        )
    return Segmentation(
        labels,
        tuple(names),
        dominant_index,
        adjacency,
        vertices.astype(np.int64),
        offsets,
    )


def _face_adjacency(F: np.ndarray) -> np.ndarray:
    """(a, 2) pairs of faces that share an edge."""
    E = np.sort(half_edges(F), axis=1)
    face = np.tile(np.arange(len(F)), 3)
    order = np.lexsort((E[:, 1], E[:, 0]))
    E, face = E[order], face[order]
    same = (E[1:] == E[:-1]).all(axis=1)
    return np.stack([face[:-1][same], face[1:][same]], axis=1)


def _ward_regions(
    features: np.ndarray, pairs: np.ndarray, K: int, weight: np.ndarray
) -> np.ndarray:
    """Merge neighbouring items bottom-up (Ward linkage) until K regions remain;
    items of zero weight (zero-area faces) join their neighbours at no cost."""
    count = len(features)
    mean = features.copy()
    size = weight.astype(np.float64).copy()
    neighbours: list[set[int]] = [set() for _ in range(count)]
    for a, b in pairs:
        if a != b:
            neighbours[a].add(int(b))
            neighbours[b].add(int(a))
    parent = np.arange(count)
    version = np.zeros(count, dtype=np.int64)

    def cost(a: int, others: np.ndarray) -> np.ndarray:
        diff = mean[others] - mean[a]
        total = size[a] + size[others]
        # Weightless regions (zero-area faces) join at no cost: 0 / 0 is 0.
        factor = np.divide(
            size[a] * size[others], total, out=np.zeros_like(total), where=total > 0
        )
        return factor * np.einsum("ij,ij->i", diff, diff)

    heap: list[tuple[float, int, int, int, int]] = []
    for a in range(count):
        others = np.array(sorted(b for b in neighbours[a] if b > a), dtype=np.int64)
        if len(others):
            for b, c in zip(others, cost(a, others), strict=True):
                heap.append((float(c), a, int(b), 0, 0))
    heapq.heapify(heap)
    regions = count
    while regions > K and heap:
        c, a, b, va, vb = heapq.heappop(heap)
        if version[a] != va or version[b] != vb or parent[a] != a or parent[b] != b:
            continue
        # Merge b into a.
        total = size[a] + size[b]
        if total > 0:
            mean[a] = (size[a] * mean[a] + size[b] * mean[b]) / total
        else:  # two weightless regions: their plain mean, not 0 / 0
            mean[a] = 0.5 * (mean[a] + mean[b])
        size[a] = total
        parent[b] = a
        version[a] += 1
        neighbours[a] |= neighbours[b]
        neighbours[a] -= {a, b}
        for o in neighbours[b]:
            if o != a:
                neighbours[o].discard(b)
                neighbours[o].add(a)
        neighbours[b] = set()
        regions -= 1
        others = np.array(sorted(neighbours[a]), dtype=np.int64)
        if len(others):
            for o, co in zip(others, cost(a, others), strict=True):
                lo, hi = (a, int(o)) if a < o else (int(o), a)
                heapq.heappush(
                    heap, (float(co), lo, hi, int(version[lo]), int(version[hi]))
                )
    # Resolve the merge forest to roots.
    root = parent.copy()
    while True:
        nxt = root[root]
        if np.array_equal(nxt, root):
            break
        root = nxt
    return root


def _connected_parts(labels: np.ndarray, E: np.ndarray, n: int) -> np.ndarray:
    """Give every part's stray pieces to the neighbouring part they touch most."""
    labels = labels.copy()
    for _ in range(100):
        ncomp, comp = vertex_components(E[labels[E[:, 0]] == labels[E[:, 1]]], n)
        comp_label = np.zeros(ncomp, dtype=np.int64)
        comp_label[comp] = labels
        comp_size = np.bincount(comp, minlength=ncomp)
        # The largest component of each label keeps it.
        order = np.lexsort((np.arange(ncomp), -comp_size, comp_label))
        first = np.r_[True, comp_label[order[1:]] != comp_label[order[:-1]]]
        keep = np.zeros(ncomp, dtype=bool)
        keep[order[first]] = True
        stray = ~keep[comp]
        if not stray.any():
            return labels
        # Stray vertices take the most frequent label among kept neighbours.
        both = np.concatenate([E, E[:, ::-1]])
        src_stray = stray[both[:, 0]] & ~stray[both[:, 1]]
        votes = sp.coo_matrix(
            (
                np.ones(src_stray.sum()),
                (both[src_stray, 0], labels[both[src_stray, 1]]),
            ),
            shape=(n, labels.max() + 1),
        ).tocsr()
        has_vote = np.asarray(votes.sum(axis=1)).ravel() > 0
        change = stray & has_vote
        labels[change] = np.asarray(votes[change].argmax(axis=1)).ravel()
    return labels


def rigid_segmentation(
    X: np.ndarray, F: np.ndarray, K: int, max_shapes: int = SEGMENTATION_SHAPES
) -> np.ndarray:
    """Find K connected, near-rigid parts from the motion across the database.

    Parameters
    ----------
    X : (m, n, 3) database vertices (alignment not needed: the features are
        invariant to each shape's global rotation).
    F : (f, 3) triangles.
    K : number of parts.
    max_shapes : use at most this many shapes (evenly spaced) for the features.

    Returns
    -------
    labels : (n,) int64 vertex labels 0..K'-1, part 0 having the largest area;
        K' < K when some of the K regions cannot stay connected (their stray
        pieces join a neighbour), which happens for K near the face count.

    Notes
    -----
    Each face is described by its rotations to every shape (polar part of the
    deformation gradient); faces of one rigid part share them. Neighbouring
    regions are merged with the smallest increase of the within-region
    variance (Ward), weighted by face area, so merging is cheap inside a rigid
    part and expensive across a joint. Vertices take the area-weighted
    majority label of their faces.
    """
    m, n, _ = X.shape
    f = len(F)
    E = mesh_edges(F)
    components, _ = vertex_components(E, n)
    if not 1 <= K <= min(f, n):
        raise PartmorphError(
            f"cannot segment into {K} parts: K must be between 1 and the number of "
            f"vertices or faces, whichever is smaller ({min(f, n)})"
        )
    if K < components:
        raise PartmorphError(
            f"cannot segment into {K} connected parts: the mesh has {components} "
            "separate components"
        )
    area = face_areas(X[0], F)
    if K == 1:
        return np.zeros(n, dtype=np.int64)
    pick = np.unique(np.linspace(1, m - 1, min(m - 1, max_shapes)).round().astype(int))
    # Rotation of every face from shape 0 into each picked shape.
    R, _ = polar(deformation_gradients(X[0], X[pick], F))
    features = np.ascontiguousarray(R.transpose(1, 0, 2, 3).reshape(f, -1))
    root = _ward_regions(features, _face_adjacency(F), K, area / area.mean())
    _, face_label = np.unique(root, return_inverse=True)
    votes = sp.coo_matrix(
        (np.repeat(area, 3), (F.reshape(-1), np.repeat(face_label, 3))),
        shape=(n, face_label.max() + 1),
    ).tocsr()
    labels = np.asarray(votes.argmax(axis=1)).ravel().astype(np.int64)
    labels = _connected_parts(labels, E, n)
    # Renumber by decreasing area (ties by first vertex) for a stable order.
    vertex_area = np.bincount(F.reshape(-1), weights=np.repeat(area, 3), minlength=n)
    present = np.unique(labels)
    part_area = np.bincount(labels, weights=vertex_area)[present]
    first = np.array([np.argmax(labels == p) for p in present])
    order = present[np.lexsort((first, -part_area))]
    remap = np.zeros(labels.max() + 1, dtype=np.int64)
    remap[order] = np.arange(len(order))
    return remap[labels]


def face_parts(F: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """(f,) the part of every triangle: that of two or more of its vertices,
    else that of its first.

    Parameters
    ----------
    F : (f, 3) triangles.
    labels : (n,) part index per vertex.
    """
    L = labels[F]
    return np.where(L[:, 1] == L[:, 2], L[:, 1], L[:, 0])


def vertices_by_part(labels: np.ndarray, K: int) -> tuple[np.ndarray, np.ndarray]:
    """The vertices grouped by part.

    Parameters
    ----------
    labels : (n,) part index per vertex, in 0..K-1.
    K : number of parts.

    Returns
    -------
    order : (n,) vertex indices, part by part, each part's in increasing order.
    bounds : (K + 1,) offsets into `order`: part k's vertices are
        ``order[bounds[k]:bounds[k + 1]]``.
    """
    order = np.argsort(labels, kind="stable")
    return order, np.searchsorted(labels[order], np.arange(K + 1))


def label_agreement(found: np.ndarray, truth: np.ndarray) -> float:
    """Fraction of vertices in the majority true part of their found part.

    Parameters
    ----------
    found, truth : (n,) integer labellings of the same vertices.

    Returns
    -------
    A purity in (0, 1]; 1 when every found part lies inside one true part.
    Swap the arguments for the converse (every true part inside one found).
    """
    counts = np.zeros((found.max() + 1, truth.max() + 1))
    np.add.at(counts, (found, truth), 1)
    return float(counts.max(axis=1).sum() / len(truth))
