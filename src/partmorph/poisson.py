"""Meshes from per-face gradients: the least-squares (Poisson) reconstruction.

Both gradient-domain methods end here: ARAP (M5) and the part-based `parts`.
Given a target 3 x 3 map per face of a rest mesh (how the face should be
rotated and stretched), the vertices that fit those maps best in the
area-weighted least-squares sense solve one sparse Laplace system, whose
factorisation is made once per rest mesh and reused for every frame (made
again only if another rest mesh's has replaced it meanwhile).

The rest meshes of one connectivity (a database's shapes) share the
factorisation's structure: qdldl's LDL^T orders the unknowns (AMD) and builds
the elimination tree at the first rest mesh, and every later one is a
numeric factorisation on that structure, a third of a fresh one's time
(`LaplacianFactor`).
"""

from __future__ import annotations

import itertools
import threading
from dataclasses import dataclass, field, replace

import numpy as np
import qdldl
import scipy.sparse as sp

from .errors import PartmorphError
from .geometry import face_frame_entries, proper_faces, vertex_components
from .rotations import inverse_entries

_owners = itertools.count()
"""Every `PoissonSolver` draws its own number from here: the owner of its
connectivity's `LaplacianFactor` (never reused, as an id() could be)."""


class LaplacianFactor:
    """The LDL^T factorisation of one connectivity's Laplacians, each rest
    shape's in turn.

    The first rest shape pays for the fill-reducing order (AMD) and the
    elimination tree; every later one only for the numbers on that
    structure. One rest shape's numbers are held at a time: a solve for a
    rest shape whose numbers another has since replaced factorises its own
    again (a pair kept beside another still solves right, at the cost of a
    factorisation). A lock makes each factorisation and its solve one step.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._solver: qdldl.Solver | None = None
        self._pattern: tuple[np.ndarray, np.ndarray] | None = None
        self._owner: int | None = None

    def __getstate__(self) -> dict:
        # Neither the lock nor qdldl's factor pickles: a copy starts empty,
        # and its solvers factorise again at their first solve.
        return {}

    def __setstate__(self, state: dict) -> None:
        self.__init__()

    def factorise(self, owner: int, U: sp.csc_matrix) -> None:
        """Factorise the upper triangle U of a rest shape's Laplacian for
        `owner`.

        Raises
        ------
        PartmorphError : a pivot is not positive: the Laplacian, positive
            definite in exact arithmetic, is numerically singular.
        """
        with self._lock:
            self._factorise(owner, U)

    def solve(self, owner: int, U: sp.csc_matrix, rhs: np.ndarray) -> np.ndarray:
        """(u, k) the solutions of the k right-hand sides `rhs` (u, k) with
        `owner`'s Laplacian, whose upper triangle is U."""
        with self._lock:
            if self._owner != owner:
                self._factorise(owner, U)
            solved = [self._solver.solve(b) for b in np.ascontiguousarray(rhs.T)]
            return np.stack(solved, axis=1) if solved else np.empty(rhs.shape)

    def _factorise(self, owner: int, U: sp.csc_matrix) -> None:
        self._owner = None
        pattern = (U.indptr, U.indices)
        same = self._pattern is not None and all(
            np.array_equal(a, b) for a, b in zip(pattern, self._pattern, strict=True)
        )
        try:
            if same:
                # The numbers only (qdldl does not report its pivots here).
                self._solver.update(U, upper=True)
            else:
                self._solver = qdldl.Solver(U, upper=True)
                # Copies: `update` trusts the pattern to be this one.
                self._pattern = (U.indptr.copy(), U.indices.copy())
        except RuntimeError:  # a zero pivot
            self._solver, self._pattern = None, None
            _singular()
        _, D, _ = self._solver.factors()
        if not (D > 0).all():
            _singular()
        self._owner = owner


def _singular() -> None:
    # Positive definite in exact arithmetic, not in floats when faces are
    # needles (a vertex very far from its neighbours).
    raise PartmorphError(
        "the source shape's Laplacian is numerically singular: its triangles "
        "are too degenerate (a vertex far away from its neighbours?) for the "
        "gradient-domain solve"
    ) from None


@dataclass(frozen=True, eq=False)
class MeshOrdering:
    """What a Poisson system of one connectivity needs besides its geometry.

    Attributes
    ----------
    components : (n,) connected component of each vertex, -1 for a vertex on
        no face.
    unknowns : (u,) the vertices solved for: all but the first of each
        component, in the order of the Laplacian's rows.
    assembly : where every face's terms go in the Laplacian and the
        divergence of the unknowns (`SystemAssembly`); it depends on the
        order of the faces, the rest on their set only.
    factor : the factorisation every rest shape of this connectivity takes
        in turn (`LaplacianFactor`); an ordering for the faces in another
        order (`for_faces`) shares it, since the Laplacian is the same.
    """

    components: np.ndarray
    unknowns: np.ndarray
    assembly: SystemAssembly
    factor: LaplacianFactor = field(default_factory=LaplacianFactor)

    def has_triangles(self, F: np.ndarray) -> bool:
        """Whether F (f, 3) holds the triangles this ordering was made for,
        in any order (and with their corners in any order)."""
        F = np.asarray(F, dtype=np.int64)
        faces = self.assembly.faces
        return F.shape == faces.shape and np.array_equal(
            _sorted_triangles(F), _sorted_triangles(faces)
        )

    def for_faces(self, F: np.ndarray) -> MeshOrdering:
        """The same ordering for F (f, 3), the same triangles in another
        order (`has_triangles`): only the assembly changes.

        Raises
        ------
        PartmorphError : F holds other triangles (its components and pins
            could differ: make a new `mesh_ordering`).
        """
        F = np.asarray(F, dtype=np.int64)
        if np.array_equal(self.assembly.faces, F):
            return self
        if not self.has_triangles(F):
            raise PartmorphError(
                "the faces are not those of the mesh ordering in another order"
            )
        return self._reassembled(F)

    def _reassembled(self, F: np.ndarray) -> MeshOrdering:
        """This ordering with the assembly of F, unchecked (`for_faces`)."""
        return replace(
            self, assembly=SystemAssembly.of(F, len(self.components), self.unknowns)
        )


@dataclass(frozen=True, eq=False)
class SystemAssembly:
    """The sparsity of a connectivity's Poisson system, and where each
    face's terms go in it, so that a rest shape's system is two gathers.

    A face's three vertices a, b contribute ``area <grad phi_a, grad phi_b>``
    to the Laplacian's entry (a, b) and ``area grad phi_a[j]`` to the
    divergence's entry (a, (j, face)).

    Attributes
    ----------
    faces : (f, 3) the triangles this is for.
    laplacian_indptr, laplacian_indices : the (u, u) Laplacian's CSC
        pattern.
    laplacian_slots : (9, f) the entry of local pair (a, b) (row 3 a + b) of
        every face in that pattern's data, or its length (no entry) where a
        or b is no unknown.
    upper_indptr, upper_indices : the CSC pattern of the Laplacian's upper
        triangle (diagonal included), the half its factorisation reads.
    upper_entries : the entries of the whole pattern's data that the upper
        triangle keeps, in order.
    divergence_indptr, divergence_indices : the (u, 3f) divergence's CSR
        pattern, its columns the gradient's rows (axis j, face).
    divergence_slots : the flat index, in a (3, 3, f) array of the faces'
        area-weighted gradients (local vertex a, axis j, face), of every
        entry of that pattern's data.
    """

    faces: np.ndarray
    laplacian_indptr: np.ndarray
    laplacian_indices: np.ndarray
    laplacian_slots: np.ndarray
    upper_indptr: np.ndarray
    upper_indices: np.ndarray
    upper_entries: np.ndarray
    divergence_indptr: np.ndarray
    divergence_indices: np.ndarray
    divergence_slots: np.ndarray

    @classmethod
    def of(cls, F: np.ndarray, n: int, unknowns: np.ndarray) -> SystemAssembly:
        """The assembly of triangles F (f, 3) over n vertices, whose unknowns
        are `unknowns` (u,), in the order of the system's rows."""
        u, f = len(unknowns), len(F)
        position = np.full(n, -1, dtype=np.int64)
        position[unknowns] = np.arange(u)
        P = position[F].T  # (3, f) every corner's unknown, -1 if pinned
        # Laplacian: the nine (a, b) pairs of every face, column-major keys.
        rows = np.repeat(P, 3, axis=0)
        cols = np.tile(P, (3, 1))
        known = (rows >= 0) & (cols >= 0)
        keys, slot = np.unique(cols[known] * u + rows[known], return_inverse=True)
        slots = np.full((9, f), len(keys), dtype=np.int64)
        slots[known] = slot
        upper = np.flatnonzero(keys % u <= keys // u)
        # Divergence: entry (a, (j, face)) of every corner a and axis j.
        corner = np.broadcast_to(P[:, None, :], (3, 3, f)).reshape(-1)
        column = np.broadcast_to(
            np.arange(3)[:, None] * f + np.arange(f), (3, 3, f)
        ).reshape(-1)
        flat = np.flatnonzero(corner >= 0)
        flat = flat[np.lexsort((column[flat], corner[flat]))]
        return cls(
            F,
            np.searchsorted(keys, np.arange(u + 1) * u),
            keys % u,
            slots,
            np.searchsorted(keys[upper], np.arange(u + 1) * u),
            keys[upper] % u,
            upper,
            np.searchsorted(corner[flat], np.arange(u + 1)),
            column[flat],
            flat,
        )

    def upper_triangle(self, L: sp.csc_matrix) -> sp.csc_matrix:
        """The upper triangle of a Laplacian L (u, u) of this assembly."""
        return sp.csc_matrix(
            (L.data[self.upper_entries], self.upper_indices, self.upper_indptr),
            shape=L.shape,
        )


def _sorted_triangles(F: np.ndarray) -> np.ndarray:
    """The triangles F (f, 3), each with its corners sorted, in lexicographic
    order: equal for two arrays of the same triangles in any order."""
    corners = np.sort(F, axis=1)
    return corners[np.lexsort(corners.T[::-1])]


def mesh_ordering(F: np.ndarray, n: int) -> MeshOrdering:
    """The components, unknowns and system assembly of a triangle mesh.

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
    return MeshOrdering(components, unknowns, SystemAssembly.of(F, n, unknowns))


@dataclass(frozen=True, eq=False)
class PoissonSolver:
    """A rest mesh's factorised Laplace system.

    Attributes
    ----------
    faces : (g,) the rest mesh's non-degenerate faces: the ones a target
        gradient is given for, in this order.
    inverse_frames : (9, g) entry-major inverses of their frames
        (`geometry.face_frame_entries`): a map from the rest mesh is a
        frame of the other times these.
    components : (n,) connected component of each vertex over those faces,
        -1 for a vertex that lies on none of them (unreferenced, or only on
        degenerate faces): the solve cannot place it.
    unknowns : (u,) vertices solved for, in the order of the system's rows;
        every component's first vertex is held at the origin (the gradients
        leave a translation per component free), and the vertices of no
        component are left at 0.
    divergence : (u, 3g) ``G.T @ diag(area)`` on the unknowns' rows, G the
        (3g, n) gradient operator of the faces.
    laplacian : (u, u) CSC upper triangle of the unknowns' Laplacian
        ``D @ G``, which `factor` factorises.
    factor : the connectivity's `LaplacianFactor`, None without unknowns.
    owner : this solver's number with `factor`.
    """

    faces: np.ndarray
    inverse_frames: np.ndarray
    components: np.ndarray
    unknowns: np.ndarray
    divergence: sp.csr_matrix
    laplacian: sp.csc_matrix
    factor: LaplacianFactor | None
    owner: int

    @classmethod
    def prepare(
        cls, V: np.ndarray, F: np.ndarray, ordering: MeshOrdering | None = None
    ) -> PoissonSolver:
        """Build and factorise the system of one rest mesh.

        Parameters
        ----------
        V : (n, 3) rest vertices.
        F : (f, 3) triangles.
        ordering : `mesh_ordering(F)`, the connectivity's components,
            assembly and factorisation, to reuse across rest shapes of one
            connectivity (it is used when no face of V is degenerate; made
            for the faces in another order, it costs a new assembly).

        Raises
        ------
        PartmorphError : the Laplacian is numerically singular (needle
            triangles).
        """
        V = np.asarray(V, dtype=np.float64)
        F = np.asarray(F, dtype=np.int64)
        frames = face_frame_entries(V, F)
        # Its normal has length sqrt(2 area).
        area = 0.5 * (frames[2] ** 2 + frames[5] ** 2 + frames[8] ** 2)
        good = proper_faces(area)
        faces = np.flatnonzero(good) if not good.all() else np.arange(len(F))
        if ordering is None or not good.all():
            ordering = mesh_ordering(F[faces], len(V))
        elif not np.array_equal(ordering.assembly.faces, F):
            # The same triangles in another order need a new assembly only;
            # other triangles, a new ordering.
            if ordering.has_triangles(F):
                ordering = ordering._reassembled(F)
            else:
                ordering = mesh_ordering(F, len(V))
        inverse, _ = inverse_entries(
            frames[:, faces] if len(faces) < len(F) else frames
        )
        L, divergence = assembled_system(inverse, area[faces], ordering.assembly)
        # The Laplacian is symmetric positive definite once the pins are
        # out: an LDL^T of its upper half, without pivoting.
        upper = ordering.assembly.upper_triangle(L)
        factor = ordering.factor if len(ordering.unknowns) else None
        owner = next(_owners)
        if factor is not None:
            factor.factorise(owner, upper)
        return cls(
            faces, inverse, ordering.components, ordering.unknowns, divergence,
            upper, factor, owner,
        )  # fmt: skip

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
        if self.factor is not None:
            X[self.unknowns] = self.factor.solve(self.owner, self.laplacian, rhs)
        return X.reshape(self.vertex_count, T, 3).transpose(1, 0, 2)


def assembled_system(
    inverse: np.ndarray, area: np.ndarray, assembly: SystemAssembly
) -> tuple[sp.csc_matrix, sp.csr_matrix]:
    """The Laplacian and divergence of one rest shape.

    Parameters
    ----------
    inverse : (9, g) entry-major inverses of the face frames
        (`geometry.face_frame_entries`) of the rest shape's faces
        `assembly.faces`, none degenerate.
    area : (g,) their areas.
    assembly : `SystemAssembly` of those faces.

    Returns
    -------
    L : (u, u) CSC ``G.T @ diag(area) @ G`` on the unknowns (the cotangent
        Laplacian, positive semi-definite), G the (3g, n) gradient operator
        of the faces (its rows all x-derivatives, then y, then z).
    divergence : (u, 3g) CSR ``G.T @ diag(area)`` on the same rows.
    """
    g = len(area)
    # The hat functions' gradients (corner a, axis j, face): the first two
    # rows of a frame's inverse are those of corners 1 and 2 (the dual basis
    # of e1, e2 in the face's plane), and the three sum to 0.
    weighted = np.empty((3, 3, g))
    weighted[1], weighted[2] = inverse[0:3], inverse[3:6]
    weighted[0] = -weighted[1] - weighted[2]
    # <grad phi_a, grad phi_b> of every corner pair.
    terms = np.empty((3, 3, g))
    terms[1, 1] = np.einsum("jf,jf->f", weighted[1], weighted[1])
    terms[1, 2] = terms[2, 1] = np.einsum("jf,jf->f", weighted[1], weighted[2])
    terms[2, 2] = np.einsum("jf,jf->f", weighted[2], weighted[2])
    terms[0, 1] = terms[1, 0] = -terms[1, 1] - terms[1, 2]
    terms[0, 2] = terms[2, 0] = -terms[1, 2] - terms[2, 2]
    terms[0, 0] = -terms[0, 1] - terms[0, 2]
    terms *= area
    weighted *= area
    u = len(assembly.laplacian_indptr) - 1
    nnz = len(assembly.laplacian_indices)
    data = np.bincount(
        assembly.laplacian_slots.reshape(-1),
        weights=terms.reshape(-1),
        minlength=nnz + 1,
    )[:nnz]  # the last bin gathers the pinned vertices' terms
    L = sp.csc_matrix(
        (data, assembly.laplacian_indices, assembly.laplacian_indptr), shape=(u, u)
    )
    divergence = sp.csr_matrix(
        (
            weighted.reshape(-1)[assembly.divergence_slots],
            assembly.divergence_indices,
            assembly.divergence_indptr,
        ),
        shape=(u, 3 * g),
    )
    return L, divergence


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
