import itertools
from itertools import pairwise

import numpy as np
import pytest
import scipy.sparse as sp
import trimesh
from conftest import bent_tubes, real_database
from scipy.sparse.csgraph import connected_components

from partmorph import graphs as graphs_module
from partmorph.align import rigid_alignment
from partmorph.augment import random_pairs
from partmorph.errors import PartmorphError
from partmorph.gradient import GradientParts
from partmorph.graphs import (
    PartGraphs,
    _bounding_coordinates,
    _fallback_thresholds,
    _nearest_of,
    edge_weights,
    knn_graphs,
    part_graphs,
    part_neighbours,
    self_intersecting_parts,
    shortest_part_paths,
    shortest_part_tree,
    symmetric_adjacency,
)
from partmorph.io.artifacts import load_artifact, save_artifact
from partmorph.io.database import ingest
from partmorph.segmentation import rigid_segmentation
from partmorph.synthetic import articulated_family


def test_gram_weights_equal_the_brute_force_sum():
    rng = np.random.default_rng(7)
    X = rng.normal(size=(9, 120, 3)) * 5 + 100.0  # far from the origin
    labels = rng.integers(0, 4, size=120)
    W = edge_weights(X, labels)
    for k in range(4):
        P = X[:, labels == k]
        brute = ((P[:, None] - P[None, :]) ** 2).sum(axis=(2, 3))
        np.testing.assert_allclose(W[k], brute, rtol=1e-10, atol=1e-8)
    assert np.array_equal(W, W.transpose(0, 2, 1))


def _paper_example():
    """The paper's Fig. 2: 7+3+5+6+4+4 = 29 against 4+19+3+2 = 28."""
    m = 11
    W = np.full((m, m), np.inf)
    np.fill_diagonal(W, 0.0)
    chain_a = [0, 1, 2, 3, 4, 5, 10]
    chain_b = [0, 6, 7, 8, 10]
    for chain, weights in ((chain_a, [7, 3, 5, 6, 4, 4]), (chain_b, [4, 19, 3, 2])):
        for (i, j), w in zip(
            zip(chain[:-1], chain[1:], strict=True), weights, strict=True
        ):
            W[i, j] = W[j, i] = w
    return W[None], chain_a, chain_b


def test_pruning_avoids_the_outlier_edge():
    W, chain_a, chain_b = _paper_example()
    (pruned,) = shortest_part_paths(W, 0, 10, factor=1.5)
    assert pruned.shapes == tuple(chain_a) and not pruned.fallback
    (plain,) = shortest_part_paths(W, 0, 10, factor=1e9)
    assert plain.shapes == tuple(chain_b)


def test_disconnecting_prune_falls_back_to_the_smallest_connecting_factor():
    W, chain_a, _ = _paper_example()
    mean = 57 / 10
    (path,) = shortest_part_paths(W, 0, 10, factor=0.5)
    # The cheapest bottleneck from 0 to 10 is 7 (chain a's heaviest edge).
    assert path.fallback
    assert path.prune_factor == pytest.approx(7 / mean)
    assert path.shapes == tuple(chain_a)


def _brute_bottleneck(W: np.ndarray, source: int, target: int) -> float:
    """The smallest threshold whose edges (finite weights) connect the two:
    every distinct weight tried in turn."""
    edge = np.isfinite(W) & ~np.eye(len(W), dtype=bool)
    for t in np.unique(W[edge]):
        graph = sp.csr_matrix(edge & (W <= t))
        _, comp = connected_components(graph, directed=False)
        if comp[source] == comp[target]:
            return float(t)
    return np.inf


def _check_fallback_factors(graphs, part, dense, mean, factor, avoid):
    """Every pair's fallback factor (`shortest_part_paths`) and every tree's
    (`shortest_part_tree`) against `_brute_bottleneck` of the `dense` (m, m)
    weights of the part with the avoided shapes' edges removed (but those of
    the ends, which are never avoided). Returns the number of fallbacks."""
    m = len(dense)
    fallbacks = 0
    for root in range(m):
        tree = shortest_part_tree(graphs, part, root, factor, avoid)
        for shape in set(range(m)) - {root}:
            allowed = dense.copy()
            off = avoid.copy()
            off[[root, shape]] = False
            allowed[off, :] = allowed[:, off] = np.inf
            best = _brute_bottleneck(allowed, root, shape)
            if not np.isfinite(best):
                with pytest.raises(PartmorphError, match="even without pruning"):
                    shortest_part_paths(graphs, root, shape, factor, avoid)
                assert tree.path(shape) is None
                continue
            path = shortest_part_paths(graphs, root, shape, factor, avoid)[part]
            fallback = best > factor * mean
            used = best / mean if fallback else factor
            assert path.fallback == fallback
            assert path.prune_factor == pytest.approx(used, rel=1e-12)
            heaviest = max(dense[a, b] for a, b in pairwise(path.shapes))
            assert heaviest <= max(best, factor * mean)
            if avoid[shape]:  # a tree's path never ends at an avoided shape
                assert tree.path(shape) is None
                continue
            assert tree.path(shape) == path.shapes
            assert tree.fallback[shape] == fallback
            assert tree.prune_factor[shape] == pytest.approx(used, rel=1e-12)
            fallbacks += fallback
    return fallbacks


@pytest.mark.parametrize("avoided", [(), (3, 8)])
def test_fallback_factors_are_the_brute_force_bottlenecks(avoided):
    rng = np.random.default_rng(5)
    m = 14
    # Few distinct weights (ties), zero weights (identical shapes) and
    # missing edges (inf), one shape (13) reached by no edge at all.
    W = np.triu(rng.integers(1, 7, size=(m, m)).astype(float), 1)
    W[np.triu(rng.random((m, m)) < 0.4, 1)] = np.inf
    W[[0, 4, 7], [2, 9, 11]] = 0.0
    W = W + W.T
    W[13, :] = W[:, 13] = np.inf
    np.fill_diagonal(W, 0.0)
    mean = W[np.isfinite(W) & ~np.eye(m, dtype=bool)].mean()
    avoid = np.isin(np.arange(m), avoided)
    # 0.05 is below every nonzero weight: all but zero-weight pairs fall back.
    assert _check_fallback_factors(W[None], 0, W, mean, 0.05, avoid) > 0


def test_fallback_factors_of_knn_graphs_are_the_brute_force_bottlenecks():
    # Two clusters that 3 neighbours never join; k-NN lists hold an edge one
    # way or both ways.
    X, labels = _two_clusters()
    S = knn_graphs(X, labels, 2, neighbours=3)
    m = len(X)
    for part in (0, 1):
        dense = np.full((m, m), np.inf)
        rows = np.repeat(np.arange(m), 3)
        dense[rows, S.neighbours[part].ravel()] = S.weights[part].ravel()
        dense = np.minimum(dense, dense.T)
        np.fill_diagonal(dense, 0.0)
        avoid = np.isin(np.arange(m), [2])
        # The mean is the complete graph's: prune half of the k-NN edges.
        factor = np.median(S.weights[part]) / S.means[part]
        fallbacks = _check_fallback_factors(
            S, part, dense, S.means[part], factor, avoid
        )
        assert fallbacks > 0


def test_fallback_factors_of_more_components_than_int32_pair_keys_hold():
    # A chain of 60,000 shapes whose every edge is pruned: 60,000 components,
    # whose pair keys (count^2 = 3.6e9) overflow 32-bit labels.
    m = 60_000
    i = np.arange(m - 1)
    w = 1.0 + np.arange(m - 1) / m
    thresholds = _fallback_thresholds(i, i + 1, w, m, 0, 0.5)
    assert np.array_equal(thresholds, np.concatenate([[0.5], w]))


def test_an_avoided_shape_is_never_passed_through():
    W, chain_a, chain_b = _paper_example()
    # Shape 3 on chain a is avoided and chain b's outlier edge (19) is pruned:
    # only the fallback factor 19 / mean connects, through chain b.
    avoid = np.zeros(11, dtype=bool)
    avoid[3] = True
    (path,) = shortest_part_paths(W, 0, 10, factor=1.5, avoid=avoid)
    assert path.shapes == tuple(chain_b)
    assert path.fallback and path.prune_factor == pytest.approx(19 / (57 / 10))
    # The pruning threshold is the whole graph's: avoiding a shape off the
    # path changes nothing.
    avoid[:] = False
    avoid[7] = True
    (path,) = shortest_part_paths(W, 0, 10, factor=1.5, avoid=avoid)
    assert path.shapes == tuple(chain_a) and not path.fallback


def test_avoiding_is_per_part_and_never_drops_the_ends():
    rng = np.random.default_rng(9)
    # Shapes along a line: the squared weights make every path step through
    # all the shapes in between.
    X = rng.normal(size=(90, 3)) + np.arange(12.0)[:, None, None] * rng.normal(size=3)
    W = edge_weights(X, np.repeat(np.arange(3), 30))
    free = shortest_part_paths(W, 2, 9, factor=10.0)
    assert len(free[1].shapes) > 2
    avoid = np.zeros((3, 12), dtype=bool)
    avoid[1] = True  # part 1 may use no intermediate at all
    avoid[:, [2, 9]] = True  # the ends stay allowed
    paths = shortest_part_paths(W, 2, 9, factor=10.0, avoid=avoid)
    assert paths[1].shapes == (2, 9)
    assert [p.shapes for p in paths[::2]] == [p.shapes for p in free[::2]]
    with pytest.raises(PartmorphError, match=r"avoid must be a \(12,\) or \(3, 12\)"):
        shortest_part_paths(W, 2, 9, avoid=np.zeros(11, dtype=bool))


def test_paths_run_from_source_to_target_in_every_part():
    rng = np.random.default_rng(8)
    X = rng.normal(size=(15, 60, 3))
    W = edge_weights(X, rng.integers(0, 3, size=60))
    for path in shortest_part_paths(W, 4, 11):
        assert path.shapes[0] == 4 and path.shapes[-1] == 11
        assert len(set(path.shapes)) == len(path.shapes)


def test_bad_queries_are_refused():
    W = np.zeros((1, 3, 3))
    with pytest.raises(PartmorphError, match="target index 5"):
        shortest_part_paths(W, 0, 5)
    for factor in (0, -1, np.inf, np.nan, "1.5", True):
        with pytest.raises(
            PartmorphError, match="^the prune factor must be a positive finite number"
        ):
            shortest_part_paths(W, 0, 1, factor=factor)


@pytest.mark.parametrize("factor, cut", [(0.4, True), (1.5, True), (1e9, False)])
def test_a_part_tree_holds_the_path_to_every_shape(factor, cut):
    rng = np.random.default_rng(12)
    # Two clusters of shapes: a small factor cuts the pruned graph apart, and
    # the shapes across the gap take the fallback.
    X = rng.normal(size=(16, 60, 3))
    X[8:] += 4.0
    labels = rng.integers(0, 2, size=60)
    W = edge_weights(X, labels)
    avoid = np.zeros((2, 16), dtype=bool)
    avoid[1, [3, 11, 12]] = True
    fallbacks = 0
    for k in range(2):
        for root in (0, 9):
            tree = shortest_part_tree(W, k, root, factor, avoid[k])
            assert tree.path(root) == (root,)
            for shape in set(range(16)) - {root}:
                if avoid[k, shape]:
                    assert tree.path(shape) is None
                    continue
                alone = shortest_part_paths(W, root, shape, factor, avoid)[k]
                assert tree.path(shape) == alone.shapes
                assert tree.prune_factor[shape] == pytest.approx(alone.prune_factor)
                assert tree.fallback[shape] == alone.fallback
                fallbacks += alone.fallback
    assert (fallbacks > 0) == cut


def test_a_part_trees_lengths_sum_its_paths_vertex_steps():
    X, F, labels = bent_tubes(m=12, seed=5)
    gp = GradientParts.prepare(X, F, labels, 0)
    W = edge_weights(X, labels)
    S = knn_graphs(X, labels, None, neighbours=3)
    avoid = np.zeros(len(X), dtype=bool)
    avoid[4] = True  # no path ends there: its length is inf
    # A small factor: some shapes take the fallback, in graphs of their own.
    for graphs, k, root, factor in ((W, 1, 0, 0.3), (W, 2, 7, 1.5), (S, 1, 3, 1.5)):
        tree = shortest_part_tree(graphs, k, root, factor, avoid)
        lengths = tree.lengths()
        assert tree.path(4) is None and lengths[4] == np.inf
        for shape in set(range(len(X))) - {4}:
            path = tree.path(shape)
            if path is None:  # a k-nearest-neighbour graph may not reach it
                assert graphs is S and lengths[shape] == np.inf
                continue
            expected = gp.path_lengths(path, k).sum() if len(path) > 1 else 0.0
            assert lengths[shape] == pytest.approx(expected, rel=1e-9)
    assert shortest_part_tree(W, 1, 0, 0.3, avoid).fallback.any()


def test_a_part_tree_that_avoids_every_other_shape_reaches_none():
    W, _, _ = _paper_example()
    tree = shortest_part_tree(W, 0, 3, avoid=np.ones(11, dtype=bool))
    assert tree.path(3) == (3,) and all(
        tree.path(j) is None for j in range(11) if j != 3
    )
    assert tree.lengths()[3] == 0 and np.isinf(np.delete(tree.lengths(), 3)).all()


def test_a_part_tree_of_a_knn_graph_follows_its_paths():
    X, labels = _two_clusters()
    S = knn_graphs(X, labels, 2, neighbours=3)
    m = len(X)
    for root in (0, m - 1):
        tree = shortest_part_tree(S, 1, root, 1.5)
        for shape in set(range(m)) - {root}:
            try:
                alone = shortest_part_paths(S, root, shape, 1.5)[1]
            except PartmorphError:  # not even the unpruned graph joins them
                assert tree.path(shape) is None
                continue
            assert tree.path(shape) == alone.shapes
            assert tree.fallback[shape] == alone.fallback
    with pytest.raises(PartmorphError, match="part index 2"):
        shortest_part_tree(S, 2, 0)
    with pytest.raises(PartmorphError, match="prune factor"):
        shortest_part_tree(S, 0, 0, factor=0.0)
    with pytest.raises(PartmorphError, match=r"got bool of shape \(3,\)"):
        shortest_part_tree(S, 0, 0, avoid=np.zeros(3, dtype=bool))


def test_graphs_artifact_round_trips(tmp_path):
    W = np.random.default_rng(9).uniform(size=(2, 4, 4))
    save_artifact(tmp_path / "g.npz", PartGraphs(W))
    assert np.array_equal(load_artifact(tmp_path / "g.npz", PartGraphs).W, W)


def _three_spheres(gaps):
    """Shapes of three unit spheres (parts 0, 1, 2) in a row along x, one per
    row (a, b) of `gaps` (s, 2): sphere 1 a from sphere 0, sphere 2 b from
    sphere 1; two spheres intersect where their gap is under 2."""
    sphere = trimesh.creation.icosphere(subdivisions=2)
    V, F = np.asarray(sphere.vertices), np.asarray(sphere.faces, dtype=np.int64)
    n = len(V)
    faces = np.concatenate([F, F + n, F + 2 * n])
    labels = np.repeat(np.arange(3), n)
    X = np.stack(
        [np.concatenate([V, V + (a, 0, 0), V + (a + b, 0, 0)]) for a, b in gaps]
    )
    return X, faces, labels


def test_self_intersecting_parts_marks_both_parts_of_a_collision():
    X, faces, labels = _three_spheres([(3.0, 3.0), (1.0, 5.0)])
    hit = self_intersecting_parts(X, faces, labels)
    assert hit.tolist() == [[False, True], [False, True], [False, False]]


def test_self_intersecting_parts_in_worker_processes_equal_one_process():
    gaps = np.random.default_rng(3).uniform(1.0, 3.0, size=(11, 2))
    X, faces, labels = _three_spheres(gaps)
    expected = np.stack([gaps[:, 0] < 2, gaps.min(axis=1) < 2, gaps[:, 1] < 2])
    assert self_intersecting_parts(X, faces, labels).tolist() == expected.tolist()
    for workers in (2, 3, 20):  # 20: more workers than shapes
        hit = self_intersecting_parts(X, faces, labels, workers=workers)
        assert hit.tolist() == expected.tolist()
    with pytest.raises(PartmorphError, match="workers must be at least 1"):
        self_intersecting_parts(X, faces, labels, workers=0)


def _dense_paths(W, pairs, factor=1.5):
    """Oracle: scipy's Dijkstra on each part's pruned complete graph."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import dijkstra

    sources = sorted({s for s, _ in pairs})
    paths = {}
    for k, Wk in enumerate(W):
        off = ~np.eye(len(Wk), dtype=bool)
        limit = factor * Wk[off].mean()
        i, j = np.nonzero(off & (Wk <= limit))
        G = sp.csr_matrix((Wk[i, j], (i, j)), shape=Wk.shape)
        _, pred = dijkstra(G, indices=sources, return_predecessors=True)
        for s, t in pairs:
            row, path = pred[sources.index(s)], [t]
            while path[-1] != s and row[path[-1]] >= 0:
                path.append(int(row[path[-1]]))
            # None: pruning disconnects the pair.
            paths[k, s, t] = tuple(reversed(path)) if path[-1] == s else None
    return paths


def test_knn_graphs_are_the_brute_force_nearest_neighbours():
    rng = np.random.default_rng(3)
    X = rng.normal(size=(40, 60, 3)) + 50.0
    labels = rng.integers(0, 3, size=60)
    W = edge_weights(X, labels)
    S = knn_graphs(X, labels, 3, neighbours=6)
    assert S.shape == W.shape and S.neighbours.shape == (3, 40, 6)
    for k in range(3):
        off = W[k] + np.diag(np.full(40, np.inf))
        assert np.array_equal(S.neighbours[k], np.argsort(off, axis=1)[:, :6])
        np.testing.assert_allclose(
            S.weights[k], np.take_along_axis(W[k], S.neighbours[k], 1), rtol=1e-9
        )
        # The exact mean of all m (m - 1) edges, from no pair.
        assert S.means[k] == pytest.approx(W[k].sum() / (40 * 39), rel=1e-12)
    # The query's symmetric adjacency: edge (i, j) wherever j is among i's
    # neighbours or i among j's, each direction with the same weight.
    A = S.adjacency.toarray()
    assert S.adjacency.has_sorted_indices and A.shape == (120, 120)
    for k in range(3):
        near = np.zeros((40, 40), dtype=bool)
        np.put_along_axis(near, S.neighbours[k], True, 1)
        block = A[40 * k : 40 * (k + 1), 40 * k : 40 * (k + 1)]
        assert np.array_equal(block != 0, near | near.T)
        np.testing.assert_allclose(block[near | near.T], W[k][near | near.T], rtol=1e-9)
        assert np.array_equal(block, block.T)
    assert not A[:40, 40:].any() and not A[40:80, 80:].any()


def _family(noise: float, m: int = 500, dims: int = 240, rank: int = 5, seed=0):
    """(m, dims) centred rows that vary in `rank` directions, plus `noise`."""
    rng = np.random.default_rng(seed)
    Y = rng.normal(size=(m, rank)) @ rng.normal(size=(rank, dims))
    Y += noise * rng.normal(size=Y.shape)
    return Y - Y.mean(axis=0)


def _squared_distances(Y):
    """(m, m) squared distances of the rows of Y, from their differences."""
    return np.stack([((Y - y) ** 2).sum(axis=1) for y in Y])


def _brute_nearest(Y, k):
    """Every row's k nearest other rows, equal distances by index."""
    exact = _squared_distances(Y)
    np.fill_diagonal(exact, np.inf)
    index = np.broadcast_to(np.arange(len(Y)), exact.shape)
    nearest = np.lexsort((index, exact), axis=1)[:, :k]
    return nearest, np.take_along_axis(exact, nearest, 1)


@pytest.mark.parametrize("noise", [0.0, 1e-2, 3.0])
def test_bounding_coordinates_bound_every_distance_from_below(noise):
    Y = _family(noise)
    norms = np.einsum("ij,ij->i", Y, Y)
    Z = _bounding_coordinates(Y, norms).astype(np.float64)
    assert Z.shape[1] <= graphs_module.BOUND_DIRECTIONS + 1
    near, exact = _squared_distances(Z), _squared_distances(Y)
    # Below, up to the float32 rounding `_nearest_of` allows for.
    rounding = graphs_module.FLOAT32_ROUNDING * (norms[:, None] + norms[None])
    assert (near <= exact + rounding).all()
    if noise == 0.0:  # five directions hold every distance
        assert Z.shape[1] == 6
        np.testing.assert_allclose(near, exact, atol=1e-5 * norms.max())


def _near_ties_far_from_the_origin(seed: int, m: int = 300, dims: int = 240):
    """(m, dims) rows: row 0 and, around it, rows whose distances to it agree
    to 1e-6, in five directions, all some 300 away from the origin, where the
    float32 bounds round by far more than the distances differ."""
    rng = np.random.default_rng(seed)
    basis = np.linalg.qr(rng.normal(size=(dims, 5)))[0].T
    u = rng.normal(size=(m, 5))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    Y = (u * (1.0 + 1e-6 * rng.random(m))[:, None]) @ basis
    Y[0] = 0.0
    return Y + 300.0 * rng.normal(size=dims) / np.sqrt(dims)


def test_the_float32_rounding_margin_keeps_near_ties_exact(monkeypatch):
    cases = [_near_ties_far_from_the_origin(seed) for seed in range(1, 5)]
    expected = [_brute_nearest(Y, 7)[0] for Y in cases]
    for Y, nearest in zip(cases, expected, strict=True):
        assert np.array_equal(_nearest_of(Y, 7)[0], nearest)
    # Without the margin, a float32 bound certifies rows it should not.
    monkeypatch.setattr(graphs_module, "FLOAT32_ROUNDING", 0.0)
    wrong = [
        (_nearest_of(Y, 7)[0] != nearest).any(axis=1).sum()
        for Y, nearest in zip(cases, expected, strict=True)
    ]
    assert sum(wrong) > 0


@pytest.mark.parametrize("noise", [0.0, 1e-2, 3.0])
def test_nearest_rows_are_the_float64_brute_force(monkeypatch, noise):
    Y = _family(noise)
    Y[1::50] = Y[::50]  # twins at distance 0: ties broken by index
    every = graphs_module._nearest_by_every_distance
    uncertified = []

    def spied(Y, norms, rows, k):
        uncertified.append(len(rows))
        return every(Y, norms, rows, k)

    monkeypatch.setattr(graphs_module, "_nearest_by_every_distance", spied)
    found, weights = _nearest_of(Y, 7)
    expected, distances = _brute_nearest(Y, 7)
    assert np.array_equal(found, expected)
    np.testing.assert_allclose(weights, distances, rtol=1e-12)
    assert (weights[::50, 0] == 0.0).all() and (weights[1::50, 0] == 0.0).all()
    # A family's bounds certify every row among its few candidates; noise
    # in 240 directions certifies few, which measure every distance.
    assert uncertified[0] == 0 if noise < 1.0 else uncertified[0] > len(Y) // 2


def test_nearest_rows_of_two_tight_clusters_are_told_apart():
    # Distances within a cluster are 1e-10 of the rows' squared norms: the
    # product n_i + n_j - 2 y_i . y_j alone would order them by its rounding.
    rng = np.random.default_rng(5)
    base = 10.0 * rng.normal(size=100)
    Y = np.concatenate(
        [
            base + 1e-6 * rng.normal(size=(150, 100)),
            -base + 1e-6 * rng.normal(size=(150, 100)),
        ]
    )
    Y -= Y.mean(axis=0)
    found, weights = _nearest_of(Y, 6)
    expected, distances = _brute_nearest(Y, 6)
    assert np.array_equal(found, expected)
    np.testing.assert_allclose(weights, distances, rtol=1e-12)


def test_a_tie_beyond_the_candidates_is_not_certified():
    # 168 integer points at squared distance 325 from the origin, in no
    # order: row 0's ten nearest are rows 1..10, however the bounds rank the
    # 168 ties (a bound without its rounding margin certifies others).
    ring = [
        v for v in itertools.product(range(-19, 20), repeat=3) if np.dot(v, v) == 325
    ]
    ring = np.random.default_rng(0).permutation(np.array(ring, dtype=np.float64))
    Y = np.concatenate([[[0.0, 0.0, 0.0]], ring])
    found, weights = _nearest_of(Y, 10)
    assert list(found[0]) == list(range(1, 11)) and (weights[0] == 325.0).all()


def test_an_edge_found_from_both_ends_keeps_one_weight():
    # Row 0 found 1 at 2.0, row 1 found 0 at 1.5 (rounding apart, in life).
    neighbours = np.array([[[1], [0], [0]]])
    weights = np.array([[[2.0], [1.5], [4.0]]])
    A = symmetric_adjacency(neighbours, weights).toarray()
    assert A[0, 1] == A[1, 0] == 1.5
    assert A[0, 2] == A[2, 0] == 4.0
    assert A[1, 2] == A[2, 1] == 0.0


def test_knn_graphs_of_every_neighbour_answer_as_the_complete_ones():
    rng = np.random.default_rng(4)
    X = rng.normal(size=(25, 40, 3))
    labels = rng.integers(0, 2, size=40)
    W = edge_weights(X, labels)
    S = knn_graphs(X, labels, 2, neighbours=24)
    avoid = rng.random((2, 25)) < 0.3
    for factor in (0.3, 1.5):  # 0.3 needs the fallback factor
        for s, t in random_pairs(25, 20, 1):
            sparse = shortest_part_paths(S, s, t, factor, avoid)
            dense = shortest_part_paths(W, s, t, factor, avoid)
            assert [(p.shapes, p.fallback) for p in sparse] == [
                (p.shapes, p.fallback) for p in dense
            ]
            # The means differ in the last bits: a sum of m (m - 1) weights
            # against 2 m S.
            assert [p.prune_factor for p in sparse] == pytest.approx(
                [p.prune_factor for p in dense], rel=1e-12
            )
            assert any(p.fallback for p in dense) == (factor == 0.3)


def test_sparse_graphs_artifact_round_trips(tmp_path):
    rng = np.random.default_rng(5)
    X = rng.normal(size=(12, 20, 3))
    labels = rng.integers(0, 2, size=20)
    graphs = part_graphs(X, labels, neighbours=4, dense_max_shapes=10)
    assert graphs.summary()["kind"] == "knn" and graphs.summary()["neighbours"] == 4
    save_artifact(tmp_path / "g.npz", graphs)
    back = load_artifact(tmp_path / "g.npz", PartGraphs)
    for a, b in ((graphs.W, back.W), (graphs.whole, back.whole)):
        assert np.array_equal(a.neighbours, b.neighbours)
        assert np.array_equal(a.weights, b.weights)
        assert np.array_equal(a.means, b.means)
        for key in ("indptr", "indices", "data"):
            assert np.array_equal(getattr(a.adjacency, key), getattr(b.adjacency, key))
    whole = knn_graphs(X, np.zeros(20, dtype=np.int64), 1, 4)
    assert np.array_equal(back.whole.neighbours, whole.neighbours)
    # An artifact without the stored adjacency (written before it was
    # stored) gets it built again, the same.
    arrays = dict(np.load(tmp_path / "g.npz"))
    np.savez(
        tmp_path / "old.npz",
        **{k: v for k, v in arrays.items() if "adjacency" not in k},
    )
    old = load_artifact(tmp_path / "old.npz", PartGraphs)
    assert (old.W.adjacency != graphs.W.adjacency).nnz == 0
    assert np.array_equal(old.W.adjacency.indptr, graphs.W.adjacency.indptr)
    dense = part_graphs(X, labels, dense_max_shapes=12)
    assert dense.whole is None and np.array_equal(dense.W, edge_weights(X, labels))


def _database(name):
    if name == "generated":
        fam = articulated_family("humanoid", shapes=1000, seed=0)
        return np.array(fam.X), fam.F
    db = ingest(real_database(name))
    return db.X, db.F


@pytest.mark.parametrize(
    "name, neighbours", [("scape", 50), ("hand", 20), ("generated", 400)]
)
def test_generous_knn_graphs_give_the_complete_graphs_paths(name, neighbours):
    X, F = _database(name)
    labels = rigid_segmentation(X, F, 8)
    X, _, _ = rigid_alignment(X, np.flatnonzero(labels == 0), reference=0)
    W = edge_weights(X, labels)
    S = knn_graphs(X, labels, None, neighbours)
    pairs = random_pairs(len(X), 100, 0)
    expected = _dense_paths(W, pairs)
    for s, t in pairs:
        for k, path in enumerate(shortest_part_paths(S, s, t)):
            if expected[k, s, t] is None:
                assert path.fallback
            else:
                assert path.shapes == expected[k, s, t], (k, s, t)


def _two_clusters(per_cluster=6, n=30, seed=11):
    """Two tight clusters of shapes far apart: shapes 0..5 and 6..11, two
    parts of n / 2 vertices; a k-NN graph with k < per_cluster keeps every
    shape's edges inside its cluster."""
    rng = np.random.default_rng(seed)
    base = rng.normal(size=(n, 3))
    offset = np.zeros((2 * per_cluster, 1, 3))
    offset[per_cluster:] = 20.0
    X = base + offset + 0.1 * rng.normal(size=(2 * per_cluster, n, 3))
    return X, np.repeat([0, 1], n // 2)


def test_part_neighbours_are_one_part_of_knn_graphs():
    X, labels = _two_clusters()
    S = knn_graphs(X, labels, 2, neighbours=5)
    for part in (0, 1):
        neighbours, weights = part_neighbours(X, labels, part, 5)
        assert np.array_equal(neighbours, S.neighbours[part])
        assert np.array_equal(weights, S.weights[part])
    # m - 1 neighbours: the complete graph.
    neighbours, weights = part_neighbours(X, labels, 1, 11)
    W = edge_weights(X, labels)
    assert [sorted(row) for row in neighbours] == [
        sorted(set(range(12)) - {i}) for i in range(12)
    ]
    np.testing.assert_allclose(
        weights, np.take_along_axis(W[1], neighbours, 1), rtol=1e-9
    )


def _widen(X, labels):
    return lambda part, k: part_neighbours(X, labels, part, k)


@pytest.mark.parametrize("factor", [1.5, 1e9])
def test_a_knn_graph_that_disconnects_the_pair_is_widened(factor):
    X, labels = _two_clusters()
    W = edge_weights(X, labels)
    S = knn_graphs(X, labels, 2, neighbours=2)
    widen = _widen(X, labels)
    for s, t in [(0, 11), (7, 2), (3, 9)]:
        sparse = shortest_part_paths(S, s, t, factor, widen=widen)
        dense = shortest_part_paths(W, s, t, factor)
        # 2 and 4 neighbours stay inside the clusters of 6; 8 reach across
        # (every edge of a shape's own cluster and 3 to the other).
        assert [p.neighbours for p in sparse] == [8, 8]
        assert [p.neighbours for p in dense] == [None, None]
        assert [(p.shapes, p.fallback) for p in sparse] == [
            (p.shapes, p.fallback) for p in dense
        ]
        assert [p.prune_factor for p in sparse] == pytest.approx(
            [p.prune_factor for p in dense], rel=1e-12
        )
        # The crossing edges are far above 1.5 x the mean: the pruning
        # falls back on the widened graph as on the dense one.
        assert all(p.fallback for p in dense) == (factor == 1.5)
    # Within a cluster nothing is widened.
    inside = shortest_part_paths(S, 0, 5, widen=widen)
    assert all(p.neighbours is None for p in inside)


def test_avoiding_every_other_shape_widens_to_the_complete_graph():
    X, labels = _two_clusters()
    W = edge_weights(X, labels)
    S = knn_graphs(X, labels, 2, neighbours=1)
    # A pair whose edge is not among 8 neighbours in part 0 (either way).
    eight, _ = part_neighbours(X, labels, 0, 8)
    s, t = next((s, t) for s in range(6) for t in range(6, 12)
                if t not in eight[s] and s not in eight[t])  # fmt: skip
    avoid = np.zeros((2, 12), dtype=bool)
    avoid[0] = True  # part 0 may step through nothing: only the direct edge
    sparse = shortest_part_paths(S, s, t, avoid=avoid, widen=_widen(X, labels))
    dense = shortest_part_paths(W, s, t, avoid=avoid)
    assert sparse[0].shapes == dense[0].shapes == (s, t)
    # 1, 2, 4, 8 neighbours do not hold the edge (s, t); 11 = m - 1 does.
    assert sparse[0].neighbours == 11 and sparse[1].neighbours == 8
    assert [(p.shapes, p.fallback) for p in sparse] == [
        (p.shapes, p.fallback) for p in dense
    ]
    assert [p.prune_factor for p in sparse] == pytest.approx(
        [p.prune_factor for p in dense], rel=1e-12
    )


def test_a_pair_even_the_widest_graph_cannot_connect_fails_naming_it():
    X, labels = _two_clusters()
    S = knn_graphs(X, labels, 2, neighbours=2)
    with pytest.raises(
        PartmorphError,
        match=r"part 0: no path from shape 0 to shape 11 in its "
        "2-nearest-neighbour graph, even without pruning",
    ):
        shortest_part_paths(S, 0, 11)  # nothing to widen with

    # With finite weights the complete graph always connects the pair (its
    # edge from source to target); missing edges (non-finite weights, as in
    # complete graphs) are what can leave it disconnected.
    def missing_edges(part, k):
        neighbours, weights = part_neighbours(X, labels, part, k)
        crossing = (neighbours < 6) != (np.arange(12) < 6)[:, None]
        return neighbours, np.where(crossing & (part == 1), np.inf, weights)

    with pytest.raises(
        PartmorphError,
        match=r"part 1: no path from shape 0 to shape 11 in its graph widened "
        "to 11 neighbours, even without pruning",
    ):
        shortest_part_paths(S, 0, 11, widen=missing_edges)
    W = edge_weights(X, labels)
    W[1, :6, 6:] = W[1, 6:, :6] = np.inf
    with pytest.raises(
        PartmorphError,
        match=r"part 1: no path from shape 0 to shape 11 in its complete graph",
    ):
        shortest_part_paths(W, 0, 11)
    with pytest.raises(PartmorphError, match=r"part 0: the widened graph has"):
        shortest_part_paths(S, 0, 11, widen=lambda part, k: (S.neighbours[0],) * 2)
