"""Merging the separately interpolated parts into one mesh per frame."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .bezier import bezier_frames
from .geometry import mesh_edges
from .segmentation import Segmentation

TAUBIN_LAMBDA = 0.6307
TAUBIN_MU = -0.6732


def part_tree(segmentation: Segmentation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The merge tree: parts reached outward from the dominant part.

    Returns
    -------
    parent : (K,) parent part of each part, -1 for the dominant part and for
        parts not connected to it.
    interface : (K,) index into ``segmentation.adjacency`` of the interface
        between each part and its parent, -1 where there is no parent.
    order : (K,) parts in breadth-first order (parents before children).

    Notes
    -----
    Where the adjacency has cycles, a part's parent is the neighbour nearest
    the dominant part with the largest interface.
    """
    K = segmentation.part_count
    sizes = np.diff(segmentation.interface_offsets)
    neighbours: list[list[tuple[int, int]]] = [[] for _ in range(K)]
    for p, (a, b) in enumerate(segmentation.adjacency):
        neighbours[a].append((int(b), p))
        neighbours[b].append((int(a), p))
    parent = np.full(K, -1, dtype=np.int64)
    interface = np.full(K, -1, dtype=np.int64)
    level = np.full(K, -1, dtype=np.int64)
    level[segmentation.dominant] = 0
    queue = deque([segmentation.dominant])
    order = []
    while queue:
        a = queue.popleft()
        order.append(a)
        for b, p in sorted(neighbours[a], key=lambda bp: (-sizes[bp[1]], bp[0])):
            if level[b] < 0:
                level[b] = level[a] + 1
                parent[b], interface[b] = a, p
                queue.append(b)
    order += [k for k in range(K) if level[k] < 0]
    return parent, interface, np.array(order, dtype=np.int64)


def interface_centroids(X: np.ndarray, segmentation: Segmentation) -> np.ndarray:
    """Centroid of every interface in every shape.

    Parameters
    ----------
    X : (m, n, 3) aligned database.
    segmentation : the parts.

    Returns
    -------
    (P, m, 3) centroid of interface p (both sides) in shape i.
    """
    return np.stack(
        [
            X[:, segmentation.interface(p)].mean(axis=1)
            for p in range(len(segmentation.adjacency))
        ]
    ).reshape(-1, len(X), 3)


def interface_translations(
    centroids: np.ndarray,
    paths: list[tuple[int, ...]],
    segmentation: Segmentation,
    alphas: np.ndarray,
) -> np.ndarray:
    """Translation of every part that joins it to its parent at each time.

    Parameters
    ----------
    centroids : (P, m, 3) interface centroids from `interface_centroids`.
    paths : K paths of shape indices, one per part.
    segmentation : the parts.
    alphas : (T,) times.

    Returns
    -------
    (T, K, 3) translations; zero for the dominant part.

    Notes
    -----
    The interface's centroid as the child's own curves place it is moved onto
    its centroid as the parent's curves (already translated) place it. All
    paths start at the source and end at the target, so at alpha = 0 and 1
    both agree and the translation is exactly zero. A Bezier curve of
    centroids is the centroid of the vertices' curves, so only centroids are
    evaluated.
    """
    parent, interface, order = part_tree(segmentation)
    T, K = len(alphas), segmentation.part_count
    shift = np.zeros((T, K, 3))
    for child in order:
        if parent[child] < 0:
            continue
        C = centroids[interface[child]]
        own = bezier_frames(C[list(paths[child])], alphas)
        par = bezier_frames(C[list(paths[parent[child]])], alphas)
        shift[:, child] = shift[:, parent[child]] + par - own
    return shift


@dataclass(frozen=True, eq=False)
class SeamSmoother:
    """Uniform-Laplacian Taubin smoothing restricted to the seams between parts.

    Attributes
    ----------
    region : (r,) vertices that are smoothed (within `width` rings of a seam).
    ring : (b,) their fixed neighbours outside the region.
    inner, outer : (r, r) and (r, b) sparse matrices of one lambda/mu pass
        pair: ``U_region <- inner @ U_region + outer @ U_ring``.
    edge_length : mean edge length of the template, the scale for stopping.
    """

    region: np.ndarray
    ring: np.ndarray
    inner: sp.csr_matrix
    outer: sp.csr_matrix
    edge_length: float


def seam_smoother(
    V: np.ndarray,
    F: np.ndarray,
    labels: np.ndarray,
    width: int = 2,
    lam: float = TAUBIN_LAMBDA,
    mu: float = TAUBIN_MU,
) -> SeamSmoother:
    """Prepare seam smoothing for one segmentation.

    Parameters
    ----------
    V : (n, 3) template vertices (for the length scale).
    F : (f, 3) triangles.
    labels : (n,) part labels.
    width : number of vertex rings on each side of a seam that are smoothed
        (0 disables smoothing).
    lam, mu : Taubin's shrink and inflate factors.
    """
    n = len(V)
    E = mesh_edges(F)
    A = sp.coo_matrix(
        (np.ones(2 * len(E)), (np.r_[E[:, 0], E[:, 1]], np.r_[E[:, 1], E[:, 0]])),
        shape=(n, n),
    ).tocsr()
    inside = np.zeros(n, dtype=bool)
    cut = E[labels[E[:, 0]] != labels[E[:, 1]]]
    if width > 0:
        inside[cut.reshape(-1)] = True
        for _ in range(width - 1):
            grown = inside | ((A @ inside.astype(np.float64)) > 0)
            if np.array_equal(grown, inside):
                break  # the rings cover the seams' components: wider is the same
            inside = grown
    region = np.flatnonzero(inside)
    ring = np.flatnonzero(((A @ inside.astype(np.float64)) > 0) & ~inside)
    rows = A[region]
    degree = np.asarray(rows.sum(axis=1)).ravel()
    rows = sp.diags(1.0 / np.maximum(degree, 1)) @ rows
    Ar, Ab = rows[:, region], rows[:, ring]
    eye = sp.identity(len(region), format="csr")
    # One pass x <- x + f (A x - x), first with f = lam then with f = mu.
    step_lam, step_mu = (1 - lam) * eye + lam * Ar, (1 - mu) * eye + mu * Ar
    inner = (step_mu @ step_lam).tocsr()
    outer = (lam * step_mu @ Ab + mu * Ab).tocsr()
    length = float(np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1).mean())
    return SeamSmoother(region, ring, inner, outer, length)


def taubin_seams(
    U: np.ndarray,
    smoother: SeamSmoother,
    passes: int = 20,
    tol: float = 1e-4,
    ring: np.ndarray | None = None,
) -> np.ndarray:
    """Taubin-smooth a per-vertex field on the seam region only.

    Parameters
    ----------
    U : (T, n, 3) field (one per frame), or (T, r, 3) its values on
        ``smoother.region`` when `ring` is given.
    smoother : from `seam_smoother`.
    passes : at most this many lambda/mu pass pairs.
    tol : a frame stops when a pass moves its region vertices by less than
        `tol` mean edge lengths (root mean square).
    ring : (T, b, 3) the field on ``smoother.ring`` (held fixed).

    Returns
    -------
    The smoothed field, shaped like `U`; outside the region it is unchanged.
    """
    r = len(smoother.region)
    if r == 0 or passes == 0:
        return U
    full = ring is None
    region_values = U[:, smoother.region] if full else U
    ring_values = U[:, smoother.ring] if full else ring
    T = U.shape[0]
    S = region_values.transpose(1, 0, 2).reshape(r, 3 * T)
    fixed = smoother.outer @ ring_values.transpose(1, 0, 2).reshape(-1, 3 * T)
    active = np.ones(T, dtype=bool)
    limit = r * (tol * smoother.edge_length) ** 2
    for _ in range(passes):
        step = smoother.inner @ S + fixed - S
        if not active.all():
            step.reshape(r, T, 3)[:, ~active] = 0.0
        S += step
        moved = np.einsum("ij,ij->j", step, step).reshape(T, 3).sum(axis=1)
        active &= moved >= limit
        if not active.any():
            break
    smoothed = S.reshape(r, T, 3).transpose(1, 0, 2)
    if not full:
        return smoothed
    out = U.copy()
    out[:, smoother.region] = smoothed
    return out


@dataclass(frozen=True, eq=False)
class SeamBlend:
    """Vertices near a seam and how much they follow the part across it.

    Attributes
    ----------
    vertices : (b,) vertices within `width` rings of a seam.
    other : (b,) the part across the nearest seam.
    weight : (b,) share of that part's motion: 1/2 on the seam, falling
        linearly to 0 at `width` + 1 rings.
    """

    vertices: np.ndarray
    other: np.ndarray
    weight: np.ndarray


def seam_blend(F: np.ndarray, labels: np.ndarray, width: int) -> SeamBlend:
    """Prepare the blending of neighbouring parts' motions across the seams.

    Parameters
    ----------
    F : (f, 3) triangles.
    labels : (n,) part labels.
    width : rings on each side of a seam that blend (0 disables blending).
    """
    n = len(labels)
    E = mesh_edges(F)
    both = np.concatenate([E, E[:, ::-1]])
    ring = np.full(n, np.iinfo(np.int64).max)
    other = np.full(n, -1)
    across = both[labels[both[:, 0]] != labels[both[:, 1]]]
    if width > 0 and len(across):
        # First ring: the seam vertices; the smallest part across decides.
        order = np.lexsort((labels[across[:, 1]], across[:, 0]))
        first = across[order][np.r_[True, np.diff(across[order, 0]) != 0]]
        ring[first[:, 0]], other[first[:, 0]] = 1, labels[first[:, 1]]
        inside = both[labels[both[:, 0]] == labels[both[:, 1]]]
        for step in range(2, width + 1):
            grow = inside[
                (ring[inside[:, 0]] == step - 1) & (ring[inside[:, 1]] > step)
            ]
            if len(grow) == 0:
                break  # the rings cover the parts: no later step adds any
            ring[grow[:, 1]], other[grow[:, 1]] = step, other[grow[:, 0]]
    vertices = np.flatnonzero(other >= 0)
    weight = 0.5 * (1.0 - (ring[vertices] - 1) / max(width, 1))
    return SeamBlend(vertices, other[vertices], weight)


def merge_parts(
    frames: np.ndarray,
    X: np.ndarray,
    paths: list[tuple[int, ...]],
    alphas: np.ndarray,
    segmentation: Segmentation,
    smoother: SeamSmoother,
    passes: int = 20,
    centroids: np.ndarray | None = None,
    blend: SeamBlend | None = None,
) -> np.ndarray:
    """Join separately interpolated parts into one mesh per frame.

    Parameters
    ----------
    frames : (T, n, 3) every part on its own Bezier curve.
    X : (m, n, 3) aligned database.
    paths : K part paths (shape indices, source first, target last).
    alphas : (T,) times.
    segmentation : the parts.
    smoother : seam smoothing prepared by `seam_smoother`.
    passes : Taubin passes (0 disables smoothing).
    centroids : (P, m, 3) `interface_centroids(X, segmentation)`, if at hand.
    blend : from `seam_blend`: near a seam, a vertex's position is mixed
        with where the part across the seam (its curves and translation)
        would put it, like skinning weights at a joint. None: no blending
        (the paper's merge).

    Returns
    -------
    (T, n, 3) merged frames.

    Notes
    -----
    Parts are translated to meet their parents (`interface_translations`),
    optionally blended across the seams, then the seams are smoothed. Every
    part's curve passes through the source at alpha = 0 and the target at
    alpha = 1, so neither the translations nor the blending change the
    endpoints. The smoothing acts on the deviation from the straight line
    between source and target (Eq. 1, the method linear): that line has no
    seams, so seams that already agree (alpha = 0 and 1) are left exactly as
    they are, and only the mismatch the parts introduce is smoothed.
    """
    if centroids is None:
        centroids = interface_centroids(X, segmentation)
    shift = interface_translations(centroids, paths, segmentation, alphas)
    merged = frames + shift[:, segmentation.labels]
    if blend is not None and len(blend.vertices):
        _blend_across_seams(merged, X, paths, alphas, shift, blend)
    _smooth_seams(merged, X[paths[0][0]], X[paths[0][-1]], alphas, smoother, passes)
    return merged


def _blend_across_seams(
    merged: np.ndarray,
    X: np.ndarray,
    paths: list[tuple[int, ...]],
    alphas: np.ndarray,
    shift: np.ndarray,
    blend: SeamBlend,
) -> None:
    """Mix, in place, each vertex near a seam with where the part across it
    would put it (`merge_parts`' `blend`).

    Parameters
    ----------
    merged : (T, n, 3) the translated parts, changed in place.
    X : (m, n, 3) aligned database.
    paths : K part paths.
    alphas : (T,) times.
    shift : (T, K, 3) the parts' translations (`interface_translations`).
    blend : from `seam_blend`.
    """
    across = np.empty((len(alphas), len(blend.vertices), 3))
    for k in np.unique(blend.other):
        sel = blend.other == k
        control = X[np.ix_(paths[k], blend.vertices[sel])]
        across[:, sel] = bezier_frames(control, alphas) + shift[:, k, None]
    # Written as a correction so that where both agree (the endpoints)
    # the result is bit-for-bit unchanged.
    w = blend.weight[None, :, None]
    merged[:, blend.vertices] += w * (across - merged[:, blend.vertices])


def _smooth_seams(
    merged: np.ndarray,
    source: np.ndarray,
    target: np.ndarray,
    alphas: np.ndarray,
    smoother: SeamSmoother,
    passes: int,
) -> None:
    """Taubin-smooth, in place, the seam region's deviation from the straight
    line between source and target (`merge_parts`' Notes).

    Parameters
    ----------
    merged : (T, n, 3) merged frames, changed in place on ``smoother.region``.
    source, target : (n, 3) the sequence's ends.
    alphas : (T,) times.
    smoother : from `seam_smoother`.
    passes : Taubin passes (0 disables smoothing).
    """
    region, ring = smoother.region, smoother.ring
    a = np.asarray(alphas, dtype=np.float64)[:, None, None]
    straight_region = (1.0 - a) * source[region] + a * target[region]
    straight_ring = (1.0 - a) * source[ring] + a * target[ring]
    merged[:, region] = straight_region + taubin_seams(
        merged[:, region] - straight_region,
        smoother,
        passes=passes,
        ring=merged[:, ring] - straight_ring,
    )
