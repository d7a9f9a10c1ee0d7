"""Meshes from per-face gradients: the least-squares (Poisson) reconstruction.

Both gradient-domain methods end here: ARAP (M5) and the part-based `parts`.
Given a target 3 x 3 map per face of a rest mesh (how the face should be
rotated and stretched), the vertices that fit those maps best in the
area-weighted least-squares sense solve one sparse Laplace system, whose
factorisation is made once per rest mesh and reused for every frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import igl
import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from .errors import PartmorphError
from .geometry import face_areas, vertex_components

DEGENERATE_AREA = 1e-12
"""A face whose area is below this fraction of the mean face area is
degenerate: it has no gradient, and it gets no weight in the solve."""


@dataclass(frozen=True, eq=False)
class MeshOrdering:
    """What a Poisson system of one connectivity needs besides its geometry.

    Attributes
    ----------
    components : (n,) connected component of each vertex, -1 for a vertex on
        no face.
    unknowns : (u,) the vertices solved for: all but the first of each
        component.
    order : (u,) a fill-reducing order of the unknowns (minimum degree).
    """

    components: np.ndarray
    unknowns: np.ndarray
    order: np.ndarray


def mesh_ordering(F: np.ndarray, n: int) -> MeshOrdering:
    """The components, unknowns and elimination order of a triangle mesh.

    Parameters
    ----------
    F : (f, 3) the triangles that carry a gradient.
    n : number of vertices.
    """
    F = np.asarray(F, dtype=np.int64)
    used = np.unique(F)
    # Edges with repeats are fine for the components: no need to dedupe.
    ring = F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    _, labels = vertex_components(ring, n)
    components = np.full(n, -1, dtype=np.int64)
    components[used] = labels[used]
    # The first (smallest) vertex of each component is held fixed.
    _, first = np.unique(components[used], return_index=True)
    free = np.ones(n, dtype=bool)
    free[components < 0] = False
    free[used[first]] = False
    unknowns = np.flatnonzero(free)
    if len(unknowns) == 0:
        return MeshOrdering(components, unknowns, unknowns)
    # The pattern of the Laplacian is the vertex adjacency: SuperLU's minimum
    # degree ordering of it, once per connectivity.
    index = np.full(n, -1)
    index[unknowns] = np.arange(len(unknowns))
    rows, cols = index[ring[:, 0]], index[ring[:, 1]]
    keep = (rows >= 0) & (cols >= 0)
    u = len(unknowns)
    pattern = sp.coo_matrix(
        (np.ones(2 * keep.sum()), (np.r_[rows[keep], cols[keep]],
                                   np.r_[cols[keep], rows[keep]])),
        shape=(u, u),
    ).tocsc() + sp.identity(u, format="csc") * (2 * len(ring))  # fmt: skip
    symbolic = splu(
        pattern,
        permc_spec="MMD_AT_PLUS_A",
        diag_pivot_thresh=0.0,
        options={"SymmetricMode": True},
    )
    return MeshOrdering(components, unknowns, np.argsort(symbolic.perm_c))


@dataclass(frozen=True, eq=False)
class PoissonSolver:
    """A rest mesh's factorised Laplace system.

    Attributes
    ----------
    faces : (g,) the rest mesh's non-degenerate faces: the ones a target
        gradient is given for, in this order.
    components : (n,) connected component of each vertex over those faces,
        -1 for a vertex that lies on none of them (unreferenced, or only on
        degenerate faces): the solve cannot place it.
    unknowns : (u,) vertices solved for, in the factor's order; every
        component's first vertex is held at the origin (the gradients leave a
        translation per component free), and the vertices of no component are
        left at 0.
    divergence : (u, 3g) ``G.T @ diag(area)`` on the unknowns' rows, G the
        (3g, n) gradient operator of the faces.
    factor : SuperLU factorisation of the unknowns' Laplacian ``D @ G``.
    """

    faces: np.ndarray
    components: np.ndarray
    unknowns: np.ndarray
    divergence: sp.csr_matrix
    factor: object

    @classmethod
    def prepare(
        cls, V: np.ndarray, F: np.ndarray, ordering: MeshOrdering | None = None
    ) -> PoissonSolver:
        """Build and factorise the system of one rest mesh.

        Parameters
        ----------
        V : (n, 3) rest vertices.
        F : (f, 3) triangles.
        ordering : `mesh_ordering(F)`, the connectivity's components and
            fill-reducing order, to reuse across rest shapes of one
            connectivity (it is used when no face of V is degenerate).
        """
        V = np.asarray(V, dtype=np.float64)
        F = np.asarray(F, dtype=np.int64)
        area = face_areas(V, F)
        good = area > DEGENERATE_AREA * max(area.mean(), 1e-300)
        faces = np.flatnonzero(good) if not good.all() else np.arange(len(F))
        if ordering is None or not good.all():
            ordering = mesh_ordering(F[faces], len(V))
        G = igl.grad(V, F[faces]).tocsr()
        divergence = (G.T @ sp.diags(np.tile(area[faces], 3))).tocsr()
        unknowns = ordering.unknowns
        factor = None
        if len(unknowns):
            # In the fill-reducing order, which keeps the factor small; the
            # Laplacian is symmetric positive definite once the pins are out,
            # so no pivoting either.
            order = unknowns[ordering.order]
            # The whole Laplacian, then its rows and columns in that order:
            # cheaper than permuting the (3g, n) gradient's columns.
            L = (divergence @ G).tocsr()[order][:, order].tocsc()
            try:
                factor = splu(
                    L,
                    permc_spec="NATURAL",
                    diag_pivot_thresh=0.0,
                    options={"SymmetricMode": True},
                )
            except RuntimeError:  # "Factor is exactly singular"
                # Positive definite in exact arithmetic, not in floats when
                # faces are needles (a vertex very far from its neighbours).
                raise PartmorphError(
                    "the source shape's Laplacian is numerically singular: its "
                    "triangles are too degenerate (a vertex far away from its "
                    "neighbours?) for the gradient-domain solve"
                ) from None
            unknowns = order
        return cls(faces, ordering.components, unknowns, divergence[unknowns], factor)

    @property
    def vertex_count(self) -> int:
        return len(self.components)

    def solve(self, targets: np.ndarray) -> np.ndarray:
        """The vertices whose face gradients best fit the target gradients.

        Parameters
        ----------
        targets : (3, g, T, 3) per axis j, face (`faces`), frame t and
            coordinate c, the wanted derivative of coordinate c along axis j:
            the layout of the gradient operator's rows (all x-derivatives,
            then y, then z) by the columns of the right-hand sides.
            `target_gradients` writes it from (T, g, 3, 3) maps.

        Returns
        -------
        (T, n, 3) positions, up to one translation per component (each
        component's first vertex is at the origin); vertices of no component
        are at the origin.
        """
        _, g, T, _ = targets.shape
        rhs = self.divergence @ targets.reshape(3 * g, 3 * T)
        X = np.zeros((self.vertex_count, 3 * T))
        if len(self.unknowns):
            X[self.unknowns] = self.factor.solve(np.ascontiguousarray(rhs))
        return X.reshape(-1, T, 3).transpose(1, 0, 2)


def target_gradients(A: np.ndarray) -> np.ndarray:
    """(3, g, T, 3) `PoissonSolver.solve`'s layout of (T, g, 3, 3) face maps
    (``A[t, f, c, j]``: the derivative of coordinate c along axis j)."""
    return np.ascontiguousarray(A.transpose(3, 1, 0, 2))


def place_components(
    X: np.ndarray, components: np.ndarray, anchor: np.ndarray, goal: np.ndarray
) -> np.ndarray:
    """Translate each component of solved frames to where it belongs.

    Parameters
    ----------
    X : (T, n, 3) frames from `PoissonSolver.solve`.
    components : (n,) `PoissonSolver.components`.
    anchor : (n,) bool, the vertices that place their component: its
        translation puts their centroid on the goal's centroid of the same
        vertices. A component without anchor vertices is placed by all its
        vertices.
    goal : (T, n, 3) positions; only the anchor vertices, the vertices of
        anchorless components and the vertices of no component are read.

    Returns
    -------
    (T, n, 3) translated frames; vertices of no component are at the goal.
    """
    placed = components >= 0
    if not placed.any():  # the solve placed nothing: every vertex at its goal
        return goal.copy()
    C = int(components.max()) + 1
    has_anchor = np.bincount(components[placed & anchor], minlength=C) > 0
    use = np.flatnonzero(placed & (anchor | ~has_anchor[np.maximum(components, 0)]))
    # Each component's mean offset of its placing vertices, by one sparse
    # averaging matrix (C, used) over all frames and coordinates at once.
    weight = np.bincount(components[use], minlength=C).astype(np.float64)
    mean = sp.csr_matrix(
        (1.0 / weight[components[use]], (components[use], np.arange(len(use)))),
        shape=(C, len(use)),
    )
    offset = (goal[:, use] - X[:, use]).transpose(1, 0, 2).reshape(len(use), -1)
    shift = (mean @ offset).reshape(C, len(X), 3).transpose(1, 0, 2)
    out = goal.copy() if not placed.all() else np.empty_like(X)
    out[:, placed] = X[:, placed] + shift[:, components[placed]]
    return out
