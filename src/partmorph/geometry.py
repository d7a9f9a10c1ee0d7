"""Small mesh quantities shared by the stages: edges, areas, volumes, gradients."""

from __future__ import annotations

import functools

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .errors import check_mesh


def half_edges(F: np.ndarray) -> np.ndarray:
    """(3f, 2) directed edges of the triangles F (f, 3), face by face."""
    return np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])


def mesh_edges(F: np.ndarray) -> np.ndarray:
    """Unique undirected edges of a triangle mesh.

    Parameters
    ----------
    F : (f, 3) triangles.

    Returns
    -------
    E : (e, 2) int64 vertex pairs with E[:, 0] < E[:, 1], sorted.
    """
    return np.unique(np.sort(half_edges(F), axis=1), axis=0).astype(np.int64)


def vertex_components(E: np.ndarray, n: int) -> tuple[int, np.ndarray]:
    """Connected components of the graph of edges E (k, 2) over n vertices.

    Returns
    -------
    count : number of components.
    labels : (n,) component of each vertex.
    """
    A = sp.coo_matrix((np.ones(len(E)), (E[:, 0], E[:, 1])), shape=(n, n))
    return connected_components(A, directed=False)


DEGENERATE_AREA = 1e-12
"""A face whose area is below this fraction of the mean face area is
degenerate (`proper_faces`)."""


def proper_faces(area: np.ndarray) -> np.ndarray:
    """(f,) bool, which of one mesh's faces of areas (f,) are not degenerate
    (`DEGENERATE_AREA`: relative, so that it does not depend on the mesh's
    scale). A degenerate face has no map of its own (`deformation_gradients`)
    and no gradient in a Poisson solve (`poisson`)."""
    return area > DEGENERATE_AREA * max(area.mean(), 1e-300)


PLANAR_SPREAD = 1e-6
"""Points whose second singular value (about their centroid) is at most this
times their first lie on a line or at a point (`spans_a_plane`)."""


def spans_a_plane(P: np.ndarray) -> bool:
    """Whether the points P (k, 3) span at least a plane, so that a best-fit
    (Kabsch) rotation onto them is defined: more than `PLANAR_SPREAD` of
    their spread lies off their principal line."""
    if len(P) < 3:
        return False
    spread = np.linalg.svd(P - P.mean(axis=0), compute_uv=False)
    return bool(spread[1] > PLANAR_SPREAD * spread[0])


def face_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(..., f, 3) ``e1 x e2`` of every triangle of V (n, 3) or (..., n, 3):
    the normal of length twice the triangle's area (``e1 = v1 - v0``,
    ``e2 = v2 - v0``)."""
    e1 = V[..., F[:, 1], :] - V[..., F[:, 0], :]
    e2 = V[..., F[:, 2], :] - V[..., F[:, 0], :]
    return np.cross(e1, e2)


def face_areas(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(..., f) triangle areas of one mesh V (n, 3) or a batch (..., n, 3)."""
    return 0.5 * np.linalg.norm(face_normals(V, F), axis=-1)


def vertex_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(n, 3) unit area-weighted vertex normals of V (n, 3), F (f, 3).

    Isolated vertices get (0, 0, 1).
    """
    face = face_normals(V, F)
    N = np.zeros_like(V)
    for k in range(3):
        np.add.at(N, F[:, k], face)
    length = np.linalg.norm(N, axis=1, keepdims=True)
    return np.where(length > 0, N / np.where(length > 0, length, 1), [0.0, 0.0, 1.0])


def signed_volume(V: np.ndarray, F: np.ndarray) -> np.ndarray | float:
    """Enclosed volume by the divergence theorem, of V (n, 3) or (..., n, 3).

    Positive for a closed, outward-oriented surface; a self-intersecting
    surface counts overlapping regions with their winding number.
    """
    a, b, c = V[..., F[:, 0], :], V[..., F[:, 1], :], V[..., F[:, 2], :]
    volume = np.einsum("...ij,...ij->...", a, np.cross(b, c)) / 6.0
    return float(volume) if np.ndim(volume) == 0 else volume


def face_frame_entries(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Entry-major (`rotations.entries`) face frames of V (n, 3) or (..., n, 3).

    Returns
    -------
    (9, ..., f): entry (i, j) of each face's frame is ``E[3 i + j]``; its
    columns are e1, e2 and a normal of length sqrt|e1 x e2| (`face_frames`).
    """
    a = np.moveaxis(V[..., F[:, 0], :], -1, 0)
    e1 = np.moveaxis(V[..., F[:, 1], :], -1, 0) - a
    e2 = np.moveaxis(V[..., F[:, 2], :], -1, 0) - a
    normal = np.stack(
        [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ]
    )
    normal /= np.sqrt(np.sqrt(np.einsum("k...,k...->...", normal, normal))) + 1e-300
    E = np.empty((9, *e1.shape[1:]))
    E[0::3], E[1::3], E[2::3] = e1, e2, normal
    return E


def face_frames(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(..., f, 3, 3) per face the columns e1, e2 and a normal of length sqrt|e1 x e2|.

    The normal is the fourth point of the classic deformation-gradient
    construction; its length keeps the frame's scale that of the edges.
    """
    E = face_frame_entries(V, F)
    return np.moveaxis(E, 0, -1).reshape(*E.shape[1:], 3, 3)


def deformation_gradients(V0: np.ndarray, V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Affine map of every face from V0 (n, 3) to V (..., n, 3).

    Returns
    -------
    (..., f, 3, 3) J with ``J @ frame(V0) = frame(V)`` (`face_frames`);
    degenerate rest faces (`proper_faces`) get the identity frame.
    """
    rest = face_frames(V0, F)
    # The frame's normal has length sqrt(2 area).
    rest[~proper_faces(0.5 * np.sum(rest[..., 2] ** 2, axis=-1))] = np.eye(3)
    return face_frames(V, F) @ np.linalg.inv(rest)


def polar(J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Polar decomposition J = R S of (..., 3, 3) maps into a rotation and a stretch.

    Returns
    -------
    R : (..., 3, 3) proper rotations (det +1).
    S : (..., 3, 3) symmetric stretches, ``S = R.T @ J``.
    """
    U, _, Vt = np.linalg.svd(J)
    R = nearest_rotations(U, Vt)
    return R, np.swapaxes(R, -1, -2) @ J


def nearest_rotations(U: np.ndarray, Vt: np.ndarray) -> np.ndarray:
    """The proper rotations nearest the matrices ``U S Vt``, from their SVD.

    Parameters
    ----------
    U, Vt : (..., 3, 3) the singular vectors (`numpy.linalg.svd`).

    Returns
    -------
    (..., 3, 3) ``U D Vt`` with ``D = diag(1, 1, d)``, ``d = det(U Vt)``:
    where ``U Vt`` is a reflection, the last singular vector is flipped (the
    reflection guard), so that every result has det +1.
    """
    d = np.sign(np.linalg.det(U @ Vt))
    d = np.where(d == 0, 1.0, d)
    U = np.array(U)  # a copy: the caller's factors stay as they are
    U[..., :, 2] *= d[..., None]
    return U @ Vt


@functools.lru_cache(maxsize=8)
def _boundary_fans(F_bytes: bytes, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The fans that close the holes of the triangles F (given as bytes of an
    (f, 3) int64 array) over n vertices: the fan triangles (b, 3), whose
    third corner indexes the holes from n, and each hole's boundary vertices'
    loop index (for the centroids), as (members, loop) (m, 2)."""
    F = np.frombuffer(F_bytes, dtype=np.int64).reshape(-1, 3)
    H = half_edges(F)
    forward = H[:, 0] * n + H[:, 1]
    backward = H[:, 1] * n + H[:, 0]
    boundary = H[~np.isin(backward, forward)]
    if len(boundary) == 0:
        return np.zeros((0, 3), dtype=np.int64), np.zeros((0, 2), dtype=np.int64)
    _, component = vertex_components(boundary, n)
    loops, loop_of_edge = np.unique(component[boundary[:, 0]], return_inverse=True)
    members = np.unique(boundary)
    fan = np.stack([boundary[:, 1], boundary[:, 0], n + loop_of_edge], axis=1)
    member_loops = np.stack(
        [members, np.searchsorted(loops, component[members])], axis=1
    )
    return fan, member_loops


def close_boundaries(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Close every boundary loop with a fan around the loop's centroid.

    Parameters
    ----------
    V : (n, 3) vertices. F : (f, 3) consistently oriented triangles.

    Returns
    -------
    V : (n + h, 3) with one centroid per hole appended.
    F : (f + b, 3) with one triangle per boundary edge, oriented like its
        neighbour; unchanged when the mesh is closed. The added faces depend
        only on the connectivity (found once per connectivity), so a
        sequence of meshes stays in correspondence.
    """
    F64 = np.ascontiguousarray(F, dtype=np.int64)
    fan, member_loops = _boundary_fans(F64.tobytes(), len(V))
    if len(fan) == 0:
        return V, F
    members, loop = member_loops[:, 0], member_loops[:, 1]
    holes = int(loop.max()) + 1
    sums = np.zeros((holes, 3))
    np.add.at(sums, loop, V[members])
    centroids = sums / np.bincount(loop, minlength=holes)[:, None]
    return np.concatenate([V, centroids]), np.concatenate([F64, fan])


def self_intersecting_pairs(
    V: np.ndarray, F: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of triangles that intersect, non-adjacent ones or adjacent ones
    that meet beyond their shared vertex or edge.

    Uses libigl's exact-predicate self-intersection search (an AABB tree).

    Parameters
    ----------
    V : (n, 3) vertices. F : (f, 3) triangles.

    Returns
    -------
    pairs : (p, 2) int64 face index pairs.
    coplanar : (p,) bool, whether each pair is coplanar.

    Raises
    ------
    PartmorphError : V or F is not a mesh (`errors.check_mesh`).
    """
    import igl.predicates

    # libigl reads out of bounds (a crash) on a bad shape or index.
    V, F = check_mesh(V, F)
    # libigl's search has absolute tolerances (a tube 1e6 long, or a body
    # 1e-12 tall, showed false pairs): the mesh is scaled to an extent in
    # [1, 2) by a power of two, which rounds no coordinate.
    extent = float(np.ptp(V, axis=0).max())
    if 0 < extent < np.inf:
        V = np.ldexp(V, -int(np.floor(np.log2(extent))))
    _, pairs, coplanar = igl.predicates.find_self_intersections(
        np.ascontiguousarray(V, dtype=np.float64),
        np.ascontiguousarray(F, dtype=np.int64),
    )
    return pairs.reshape(-1, 2), np.asarray(coplanar, dtype=bool).reshape(-1)


def self_intersecting_faces(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Triangles that intersect a non-adjacent triangle of the same mesh
    (`self_intersecting_pairs`); triangles that only share a vertex or an
    edge do not count.

    Parameters
    ----------
    V : (n, 3) vertices. F : (f, 3) triangles.

    Returns
    -------
    (k,) sorted indices of the intersecting triangles.
    """
    return np.unique(self_intersecting_pairs(V, F)[0])
