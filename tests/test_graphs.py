import numpy as np
import pytest
import trimesh

from partmorph.errors import PartmorphError
from partmorph.graphs import (
    PartGraphs,
    edge_weights,
    self_intersecting_parts,
    shortest_part_paths,
)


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
    with pytest.raises(PartmorphError, match="avoid mask of shape"):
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
    for factor in (0, -1, np.inf, np.nan):
        with pytest.raises(PartmorphError, match="prune factor"):
            shortest_part_paths(W, 0, 1, factor=factor)


def test_graphs_artifact_round_trips(tmp_path):
    W = np.random.default_rng(9).uniform(size=(2, 4, 4))
    PartGraphs(W).save(tmp_path / "g.npz")
    assert np.array_equal(PartGraphs.load(tmp_path / "g.npz").W, W)


def test_self_intersecting_parts_marks_both_parts_of_a_collision():
    sphere = trimesh.creation.icosphere(subdivisions=2)
    V, F = np.asarray(sphere.vertices), np.asarray(sphere.faces, dtype=np.int64)
    n = len(V)
    faces = np.concatenate([F, F + n, F + 2 * n])
    labels = np.repeat(np.arange(3), n)
    apart = np.concatenate([V, V + (3.0, 0, 0), V + (6.0, 0, 0)])
    touching = np.concatenate([V, V + (1.0, 0, 0), V + (6.0, 0, 0)])
    hit = self_intersecting_parts(np.stack([apart, touching]), faces, labels)
    assert hit.tolist() == [[False, True], [False, True], [False, False]]
