import pickle

import igl
import numpy as np
import pytest
import scipy.sparse as sp
import trimesh
from conftest import tube

from partmorph.errors import PartmorphError
from partmorph.geometry import deformation_gradients, face_areas, face_frame_entries
from partmorph.poisson import (
    PoissonSolver,
    assembled_system,
    mesh_ordering,
    place_components,
    target_gradients,
)
from partmorph.rotations import inverse_entries


def _sphere(subdivisions=2):
    mesh = trimesh.creation.icosphere(subdivisions=subdivisions)
    return np.asarray(mesh.vertices), np.asarray(mesh.faces, dtype=np.int64)


def test_a_mesh_comes_back_from_its_own_gradients():
    V, F = _sphere()
    rng = np.random.default_rng(1)
    W = V * [1.5, 1.0, 0.6] + 0.05 * rng.normal(size=V.shape)
    solver = PoissonSolver.prepare(V, F)
    A = target_gradients(deformation_gradients(V, W, F)[None, solver.faces])
    (solved,) = solver.solve(A)
    np.testing.assert_allclose(solved - solved.mean(0), W - W.mean(0), atol=1e-9)


def test_no_frames_solve_to_an_empty_sequence():
    V, F = _sphere()
    solver = PoissonSolver.prepare(V, F)
    assert solver.solve(np.empty((3, len(solver.faces), 0, 3))).shape == (0, len(V), 3)


def test_every_component_is_placed_and_unused_vertices_follow_the_goal():
    V, F = _sphere(1)
    n = len(V)
    # Two spheres, one unreferenced vertex and a degenerate (zero-area) face.
    V2 = np.concatenate([V, V + [3.0, 0, 0], [[9.0, 9.0, 9.0]]])
    F2 = np.concatenate([F, F + n, [[0, 0, 1]]])
    solver = PoissonSolver.prepare(V2, F2)
    assert len(solver.faces) == 2 * len(F)  # the degenerate face has no weight
    assert solver.components[-1] == -1
    assert len(np.unique(solver.components[:-1])) == 2
    W = V2 * 1.2
    A = target_gradients(deformation_gradients(V2, W, F2)[None, solver.faces])
    solved = solver.solve(A)
    goal = W[None] + [0.5, -0.25, 2.0]
    anchor = np.zeros(len(V2), dtype=bool)
    anchor[:n] = True  # the first sphere places itself; the second has no anchor
    placed = place_components(solved, solver.components, anchor, goal)
    np.testing.assert_allclose(placed[0], goal[0], atol=1e-9)


def test_a_mesh_of_only_degenerate_faces_is_left_at_its_goal():
    V = np.array([[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])  # collinear: no area
    solver = PoissonSolver.prepare(V, np.array([[0, 1, 2]]))
    assert len(solver.faces) == 0 and (solver.components < 0).all()
    solved = solver.solve(np.zeros((3, 0, 1, 3)))
    goal = V[None] + 1.0
    placed = place_components(solved, solver.components, np.ones(3, bool), goal)
    np.testing.assert_array_equal(placed, goal)


def test_a_numerically_singular_rest_mesh_is_refused():
    # One vertex 1e20 away turns its faces into needles whose Laplacian has
    # a zero pivot.
    V, F = tube()
    V[0] = 1e20
    with pytest.raises(PartmorphError, match="the source shape's Laplacian is"):
        PoissonSolver.prepare(V, F)


def _direct_solution(V, F, targets):
    """Oracle: scipy's direct solve of V's full system (one component, its
    first vertex pinned), for (3, f, T, 3) targets."""
    ordering = mesh_ordering(F, len(V))
    L, divergence = _system(V, F, ordering)
    rhs = divergence @ targets.reshape(3 * len(F), -1)
    X = np.zeros((len(V), rhs.shape[1]))
    X[ordering.unknowns] = sp.linalg.spsolve(L.tocsc(), rhs)
    return X.reshape(len(V), -1, 3).transpose(1, 0, 2)


def test_rest_shapes_of_one_ordering_take_its_factorisation_in_turn():
    V, F = tube()
    rng = np.random.default_rng(7)
    rests = [V + 0.02 * rng.normal(size=V.shape) for _ in range(2)]
    ordering = mesh_ordering(F, len(V))
    solvers = [PoissonSolver.prepare(R, F, ordering) for R in rests]
    assert solvers[0].factor is solvers[1].factor is ordering.factor
    # Maps no shape fits exactly: the least-squares solution depends on
    # which rest shape's Laplacian solves it.
    targets = rng.normal(size=(3, len(F), 2, 3))
    expected = [_direct_solution(R, F, targets) for R in rests]
    for i in (0, 1, 0):  # the first solves again after the second took over
        np.testing.assert_allclose(
            solvers[i].solve(targets), expected[i], rtol=0, atol=1e-9
        )
    # The same triangles in another order share the factorisation too.
    assert ordering.for_faces(F[::-1]).factor is ordering.factor
    # A rest shape of needles, none degenerate by area, is numerically
    # indefinite (a negative pivot): it is refused on the shared structure,
    # and the others still solve right.
    needle = V.copy()
    needle[0] = [0.0, 0.0, -1e8]
    with pytest.raises(PartmorphError, match="the source shape's Laplacian is"):
        PoissonSolver.prepare(needle, F, ordering)
    for i in (0, 1):  # the owner before the failure first
        np.testing.assert_allclose(
            solvers[i].solve(targets), expected[i], rtol=0, atol=1e-9
        )
    # A pickled copy has a factorisation of its own, made at its first solve.
    copy = pickle.loads(pickle.dumps(solvers[0]))
    assert copy.factor is not solvers[0].factor
    np.testing.assert_allclose(copy.solve(targets), expected[0], rtol=0, atol=1e-9)


def _system(V, F, ordering):
    inverse, _ = inverse_entries(face_frame_entries(V, F))
    return assembled_system(inverse, face_areas(V, F), ordering.assembly)


def test_the_system_is_libigls_cotangent_laplacian_and_area_weighted_divergence():
    V, F = _sphere()
    V = V * [1.5, 1.0, 0.6] + 0.05 * np.random.default_rng(4).normal(size=V.shape)
    ordering = mesh_ordering(F, len(V))
    L, divergence = _system(V, F, ordering)
    rows = ordering.unknowns
    np.testing.assert_allclose(
        L.toarray(), -igl.cotmatrix(V, F)[rows][:, rows].toarray(), atol=1e-12
    )
    G = igl.grad(V, F)
    expected = (G.T @ sp.diags(np.tile(face_areas(V, F), 3)))[rows]
    np.testing.assert_allclose(divergence.toarray(), expected.toarray(), atol=1e-14)


def test_an_ordering_serves_the_same_faces_in_another_order():
    V, F = _sphere()
    ordering = mesh_ordering(F, len(V))
    shuffle = np.random.default_rng(5).permutation(len(F))
    L, divergence = _system(V, F, ordering)
    L2, divergence2 = _system(V, F[shuffle], ordering.for_faces(F[shuffle]))
    # The same sums in another order.
    np.testing.assert_allclose(L2.toarray(), L.toarray(), rtol=1e-14, atol=0)
    columns = (np.arange(3)[:, None] * len(F) + shuffle).reshape(-1)
    np.testing.assert_array_equal(
        divergence2.toarray(), divergence.toarray()[:, columns]
    )
    # A solver handed the ordering of the faces in the other order still fits.
    W = V * 1.3
    solver = PoissonSolver.prepare(V, F[shuffle], ordering)
    A = target_gradients(deformation_gradients(V, W, F[shuffle])[None])
    (solved,) = solver.solve(A)
    np.testing.assert_allclose(solved - solved.mean(0), W - W.mean(0), atol=1e-9)
    assert ordering.has_triangles(F[shuffle][:, [1, 2, 0]])


def test_an_ordering_of_other_triangles_is_not_reused():
    V, F = _sphere(1)
    ordering = mesh_ordering(F, len(V))
    with pytest.raises(PartmorphError, match="not those of the mesh ordering"):
        ordering.for_faces(F[1:])
    # Two spheres handed the ordering of one: the solver makes its own.
    V2 = np.concatenate([V, V + [3.0, 0, 0]])
    F2 = np.concatenate([F, F + len(V)])
    assert not ordering.has_triangles(F2)
    W = V2 * 0.8
    solver = PoissonSolver.prepare(V2, F2, ordering)
    assert len(np.unique(solver.components)) == 2
    A = target_gradients(deformation_gradients(V2, W, F2)[None])
    (solved,) = solver.solve(A)
    for half in (slice(0, len(V)), slice(len(V), None)):
        got, want = solved[half], W[half]
        np.testing.assert_allclose(got - got.mean(0), want - want.mean(0), atol=1e-9)
