"""Tests of the procedural articulated shape families (partmorph.synthetic)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import trimesh
from scipy.sparse.csgraph import connected_components

from partmorph import synthetic
from partmorph.families import GENERATED_VERTICES_AT_LEAST
from partmorph.io.artifacts import DiskCache
from partmorph.synthetic import SyntheticFamily, articulated_family, vertex_count

KINDS = ("humanoid", "hand")
N_PARTS = {"humanoid": 10, "hand": 15}
ROOT = {"humanoid": "torso", "hand": "palm"}


@pytest.fixture(scope="module", params=KINDS)
def family(request) -> SyntheticFamily:
    return articulated_family(request.param, shapes=24, seed=0)


def kabsch(P: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares rotation R (3, 3) and translation t (3,) with
    Q ~ P @ R.T + t, for point sets P, Q (n, 3)."""
    p0, q0 = P.mean(axis=0), Q.mean(axis=0)
    U, _, Vt = np.linalg.svd((P - p0).T @ (Q - q0))
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    R = Vt.T @ np.diag([1.0, 1.0, d]) @ U.T
    return R, q0 - R @ p0


def edges(F: np.ndarray) -> np.ndarray:
    return np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])


def n_components(n: int, edges: np.ndarray) -> int:
    A = sp.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), (n, n))
    return connected_components(A, directed=False)[0]


def kind_of(fam: SyntheticFamily) -> str:
    return "humanoid" if fam.part_names[0] == "torso" else "hand"


# ---------------------------------------------------------------- structure


def test_shapes_dtypes_and_fixed_connectivity(family):
    m, n, _ = family.X.shape
    K = len(family.part_names)
    assert m == 24
    assert family.X.dtype == np.float64 and family.X.shape == (m, n, 3)
    assert np.isfinite(family.X).all()
    assert family.F.dtype == np.int64 and family.F.ndim == 2
    assert family.F.shape[1] == 3
    assert family.F.min() == 0 and family.F.max() == n - 1
    assert len(np.unique(family.F)) == n  # no unreferenced vertices
    assert 1500 <= n <= 4000
    assert family.labels.shape == (n,) and family.labels.dtype == np.int64
    assert family.weights.shape == (n, K)
    assert family.transforms.shape == (m, K, 4, 4)
    assert family.joints.shape == (K, 3)
    assert family.names == tuple(f"pose_{k:03d}" for k in range(m))
    assert len(set(family.names)) == m
    # the rest pose is centred at the origin, the others are moved away
    assert np.allclose(family.X[0].mean(axis=0), 0.0, atol=1e-12)
    size = np.ptp(family.X[0], axis=0).max()
    shifts = np.linalg.norm(family.X[1:].mean(axis=1), axis=1)
    assert np.median(shifts) > 0.05 * size


def test_arrays_are_read_only(family):
    for a in (family.X, family.F, family.labels, family.weights, family.transforms):
        assert not a.flags.writeable
    with pytest.raises(ValueError):
        family.X[0, 0, 0] = 1.0


@pytest.mark.parametrize("kind", KINDS)
def test_shapes_argument(kind):
    fam = articulated_family(kind, shapes=2, seed=3)
    assert fam.X.shape[0] == 2 and len(fam.names) == 2


def test_every_shape_is_a_closed_oriented_connected_surface(family):
    F = family.F
    vol0 = None
    for k, V in enumerate(family.X):
        mesh = trimesh.Trimesh(V, F, process=False)
        assert mesh.is_watertight, k
        assert mesh.is_winding_consistent, k
        assert mesh.euler_number == 2, k  # genus 0
        vol = mesh.volume
        assert vol > 0, k
        vol0 = vol if vol0 is None else vol0
        # linear blend skinning must not collapse the shape
        assert abs(vol / vol0 - 1.0) < 0.1, k
        n_faces_cc = len(
            trimesh.graph.connected_components(
                mesh.face_adjacency, nodes=np.arange(len(F)), min_len=1
            )
        )
        assert n_faces_cc == 1, k
    assert n_components(family.X.shape[1], edges(family.F)) == 1
    # no degenerate triangles, decent triangle quality
    mesh = trimesh.Trimesh(family.X[0], F, process=False)
    assert mesh.area_faces.min() > 1e-3 * mesh.area_faces.mean()
    assert np.degrees(mesh.face_angles.min()) > 10.0


def test_little_self_intersection(family):
    pymeshlab = pytest.importorskip("pymeshlab")
    for k in range(0, family.X.shape[0], 3):
        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(family.X[k], family.F))
        ms.compute_selection_by_self_intersections_per_face()
        assert ms.current_mesh().selected_face_number() <= 0.01 * len(family.F), k


# ---------------------------------------------------------------- parts


def test_parts_and_skeleton_tree(family):
    kind = kind_of(family)
    K = len(family.part_names)
    assert K == N_PARTS[kind]
    assert len(family.parent) == K and len(set(family.part_names)) == K
    assert family.part_names[0] == ROOT[kind]
    assert family.parent[0] == -1
    assert all(0 <= family.parent[b] < b for b in range(1, K))  # a rooted tree
    assert family.labels.min() == 0 and family.labels.max() == K - 1
    names = family.part_names
    if kind == "humanoid":
        assert set(names) == {
            "torso",
            "head",
            *(f"{p}_{s}" for p in ("upper_arm", "lower_arm") for s in "lr"),
            *(f"{p}_{s}" for p in ("upper_leg", "lower_leg") for s in "lr"),
        }
        assert names[family.parent[names.index("lower_arm_l")]] == "upper_arm_l"
        assert names[family.parent[names.index("lower_leg_r")]] == "upper_leg_r"
    else:
        depth = {b: 0 for b in range(K)}
        for b in range(1, K):
            depth[b] = depth[family.parent[b]] + 1
        chains = [b for b in range(K) if b not in family.parent]  # fingertips
        assert len(chains) == 5
        assert sorted(depth[b] for b in chains) == [2, 3, 3, 3, 3]
        assert names[chains[0]].startswith("thumb")


def test_labels_are_argmax_weights_and_connected(family):
    W = family.weights
    assert np.all(W >= 0) and np.all(W <= 1)
    assert np.allclose(W.sum(axis=1), 1.0)
    assert np.array_equal(family.labels, W.argmax(axis=1))
    n = family.X.shape[1]
    E = edges(family.F)
    for b, name in enumerate(family.part_names):
        verts = np.flatnonzero(family.labels == b)
        assert len(verts) > 0, name
        inside = (family.labels[E[:, 0]] == b) & (family.labels[E[:, 1]] == b)
        # components of the label's induced subgraph, counted on its vertices
        A = sp.coo_matrix((np.ones(inside.sum()), (E[inside, 0], E[inside, 1])), (n, n))
        cc = connected_components(A, directed=False)[1]
        assert len(np.unique(cc[verts])) == 1, name
    fl = family.face_labels
    assert fl.shape == (len(family.F),) and set(np.unique(fl)) == set(range(len(W.T)))


def test_skinning_reproduces_shapes(family):
    V0 = np.c_[family.X[0], np.ones(len(family.X[0]))]
    for k in (0, 1, 7, 23):
        per_part = np.einsum("bij,nj->bni", family.transforms[k, :, :3, :], V0)
        X = np.einsum("nb,bni->ni", family.weights, per_part)
        assert np.allclose(X, family.X[k], atol=1e-10)
        R = family.transforms[k, :, :3, :3]
        assert np.allclose(R @ R.transpose(0, 2, 1), np.eye(3), atol=1e-12)
        assert np.allclose(np.linalg.det(R), 1.0)
    assert np.array_equal(family.transforms[0], np.tile(np.eye(4), (len(R), 1, 1)))


def test_part_interiors_move_rigidly(family):
    X = family.X
    size = np.ptp(X[0], axis=0).max()
    for b, name in enumerate(family.part_names):
        core = family.weights[:, b] > 1.0 - 1e-9
        assert core.sum() >= 10, name  # a usable rigid interior
        P = X[0, core]
        for k in range(1, X.shape[0]):
            R, t = kabsch(P, X[k, core])
            residual = np.abs(P @ R.T + t - X[k, core]).max()
            assert residual < 1e-9 * size, (name, k)
            assert np.allclose(R, family.transforms[k, b, :3, :3], atol=1e-8)
    # joints are blended over a band of vertices, not a hard seam
    blended = family.weights.max(axis=1) < 0.9
    assert blended.sum() > 0.05 * X.shape[1]


def test_limbs_take_varied_poses(family):
    """Each part's rotation relative to its parent varies across the set."""
    T = family.transforms
    for b in range(1, len(family.part_names)):
        rel = np.linalg.inv(T[:, family.parent[b]]) @ T[:, b]  # (m, 4, 4)
        R = rel[:, :3, :3]
        cos = (np.einsum("mii->m", R[1:]) - 1.0) / 2.0
        angles = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
        assert angles.max() > 30.0 and np.ptp(angles) > 20.0, family.part_names[b]
        # the joint centre stays put in the parent's frame
        j = np.r_[family.joints[b], 1.0]
        assert np.allclose(rel @ j, np.tile(j, (len(rel), 1)), atol=1e-12)


# ---------------------------------------------------------------- seeds


def test_same_arguments_give_identical_bytes(tmp_path):
    # pymeshlab's remeshing depends on the process's allocations: the first
    # result is kept in a cache (as the CLI and the workflow keep theirs).
    cache = DiskCache(tmp_path)
    a = articulated_family("hand", shapes=3, seed=5, resolution=32, cache=cache)
    synthetic._rest_model.cache_clear()  # rebuild the mesh from scratch
    b = articulated_family("hand", shapes=3, seed=5, resolution=32, cache=cache)
    assert a.X.tobytes() == b.X.tobytes()
    assert a.F.tobytes() == b.F.tobytes()
    assert a.labels.tobytes() == b.labels.tobytes()
    assert a.weights.tobytes() == b.weights.tobytes()
    assert (a.part_names, a.parent, a.names) == (b.part_names, b.parent, b.names)


@pytest.mark.parametrize("kind", KINDS)
def test_seed_changes_poses_only(kind):
    a = articulated_family(kind, shapes=6, seed=0)
    b = articulated_family(kind, shapes=6, seed=1)
    assert np.array_equal(a.F, b.F)
    assert np.array_equal(a.labels, b.labels)
    assert np.array_equal(a.X[0], b.X[0])
    for k in range(1, 6):
        assert np.abs(a.X[k] - b.X[k]).max() > 1e-2 * np.ptp(a.X[0])
    # the first shapes do not depend on the number of shapes
    c = articulated_family(kind, shapes=24, seed=0)
    assert np.array_equal(c.X[:6], a.X)


def test_global_motion_flag_keeps_joint_angles():
    a = articulated_family("humanoid", shapes=5, seed=2)
    b = articulated_family("humanoid", shapes=5, seed=2, global_motion=False)
    assert np.array_equal(a.X[0], b.X[0])
    for k in range(1, 5):
        R, t = kabsch(b.X[k], a.X[k])  # a is a rigid motion of b
        assert np.abs(b.X[k] @ R.T + t - a.X[k]).max() < 1e-9
        torso = b.weights[:, 0] > 1.0 - 1e-9
        assert np.allclose(b.X[k, torso], b.X[0, torso])


# ---------------------------------------------------------------- errors


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"kind": "octopus"}, "unknown kind"),
        ({"kind": 3}, "unknown kind"),
        ({"shapes": 1}, "shapes"),
        ({"shapes": 0}, "shapes"),
        ({"shapes": 2.5}, "shapes"),
        ({"shapes": True}, "shapes"),
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"resolution": 4}, "resolution"),
        ({"resolution": 10_000}, "resolution"),
        ({"resolution": 64.0}, "resolution"),
    ],
)
def test_invalid_arguments_raise_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        articulated_family(**kwargs)


def test_no_generated_mesh_has_fewer_vertices_than_the_workflow_assumes():
    for kind in KINDS:
        counts = [vertex_count(kind, r) for r in (24, 25, 26, 28)]
        assert min(counts) == counts[0] >= GENERATED_VERTICES_AT_LEAST
        assert counts == sorted(counts)
