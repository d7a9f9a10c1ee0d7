import numpy as np
from conftest import bent_tubes

from partmorph.bezier import bezier_frames
from partmorph.geometry import mesh_edges
from partmorph.merge import (
    interface_centroids,
    interface_translations,
    merge_parts,
    part_tree,
    seam_blend,
    seam_smoother,
    taubin_seams,
)
from partmorph.segmentation import segmentation_from_labels


def _setup(width=2):
    X, F, labels = bent_tubes()
    seg = segmentation_from_labels(labels, X[0], F)
    return X, F, seg, seam_smoother(X[0], F, labels, width)


def _unmerged(X, seg):
    """Fixed part paths, three times, and every part on its own curves."""
    paths = [(1, 4, 6), (1, 6), (1, 0, 2, 6)]
    alphas = np.array([0.0, 0.5, 1.0])
    frames = np.empty((3, *X.shape[1:]))
    for k, path in enumerate(paths):
        v = np.flatnonzero(seg.labels == k)
        frames[:, v] = bezier_frames(X[list(path)][:, v], alphas)
    return paths, alphas, frames


def _longest_seam_edge(F, labels):
    """A function of V (..., n, 3): its longest edge across a seam."""
    E = mesh_edges(F)
    E = E[labels[E[:, 0]] != labels[E[:, 1]]]
    return lambda V: np.linalg.norm(
        V[..., E[:, 0], :] - V[..., E[:, 1], :], axis=-1
    ).max()


def test_the_tree_grows_outward_from_the_dominant_part():
    X, F, seg, _ = _setup()
    parent, _, order = part_tree(seg)
    # Three collinear segments: the middle one touches both others.
    assert sorted(seg.adjacency.tolist()) == [[0, 1], [1, 2]]
    assert parent[seg.dominant] == -1
    assert order[0] == seg.dominant
    assert (parent >= 0).sum() == 2


def test_translations_vanish_at_the_endpoints_and_join_the_parts():
    X, F, seg, _ = _setup()
    paths = [(0, 3, 5), (0, 5), (0, 2, 6, 5)]
    alphas = np.array([0.0, 0.4, 1.0])
    shift = interface_translations(interface_centroids(X, seg), paths, seg, alphas)
    assert np.array_equal(shift[[0, 2]], np.zeros((2, 3, 3)))
    assert np.abs(shift[1]).max() > 0
    parent, interface, _ = part_tree(seg)
    for child in range(3):
        if parent[child] < 0:
            continue
        I = seg.interface(interface[child])
        own = bezier_frames(X[list(paths[child])][:, I], alphas[1:2])[0].mean(0)
        par = bezier_frames(X[list(paths[parent[child]])][:, I], alphas[1:2])[0].mean(0)
        par = par + shift[1, parent[child]]
        np.testing.assert_allclose(own + shift[1, child], par, atol=1e-12)


def test_smoothing_stays_on_the_seams():
    X, F, seg, smoother = _setup(width=2)
    rng = np.random.default_rng(10)
    U = rng.normal(size=(2, X.shape[1], 3))
    out = taubin_seams(U, smoother)
    outside = np.setdiff1d(np.arange(X.shape[1]), smoother.region)
    assert np.array_equal(out[:, outside], U[:, outside])
    assert np.abs(out[:, smoother.region] - U[:, smoother.region]).max() > 1e-3
    # Smoothing reduces the roughness of the field on the region.
    E = mesh_edges(F)
    E = E[np.isin(E, smoother.region).all(axis=1)]

    def roughness(field):
        return np.linalg.norm(field[0, E[:, 0]] - field[0, E[:, 1]])

    assert roughness(out) < 0.5 * roughness(U)


def test_a_zero_field_stops_at_once_and_stays_zero():
    X, F, seg, smoother = _setup()
    U = np.zeros((3, X.shape[1], 3))
    assert np.array_equal(taubin_seams(U, smoother), U)


def test_merge_returns_the_source_and_target_exactly():
    X, F, seg, smoother = _setup()
    paths, alphas, frames = _unmerged(X, seg)
    merged = merge_parts(frames, X, paths, alphas, seg, smoother)
    assert np.abs(merged[0] - X[1]).max() < 1e-12
    assert np.abs(merged[2] - X[6]).max() < 1e-12
    # In between, merging closes the gaps at the seams: no edge across a
    # seam is longer than the longest such edge in the database, while the
    # unmerged parts tear apart.
    longest_seam_edge = _longest_seam_edge(F, seg.labels)
    assert longest_seam_edge(frames[1]) > longest_seam_edge(X)
    assert longest_seam_edge(merged[1]) < longest_seam_edge(X)


def test_blending_across_seams_keeps_the_endpoints_and_closes_the_seams():
    X, F, seg, smoother = _setup()
    blend = seam_blend(F, seg.labels, 3)
    # Three rings on each side of both seams, weights 1/2, 1/3, 1/6.
    assert len(blend.vertices) == 2 * 2 * 3 * 12
    assert sorted(np.unique(blend.weight.round(6))) == [0.166667, 0.333333, 0.5]
    assert (blend.other != seg.labels[blend.vertices]).all()
    paths, alphas, frames = _unmerged(X, seg)
    plain = merge_parts(frames, X, paths, alphas, seg, smoother)
    blended = merge_parts(frames, X, paths, alphas, seg, smoother, blend=blend)
    assert np.abs(blended[0] - X[1]).max() < 1e-12
    assert np.abs(blended[2] - X[6]).max() < 1e-12
    longest_seam_edge = _longest_seam_edge(F, seg.labels)
    assert longest_seam_edge(blended[1]) < longest_seam_edge(plain[1])


def _last_growing_width(prepare, same):
    """The smallest width w whose preparation `same` judges equal to w + 1's."""
    width = 1
    while not same(prepare(width), prepare(width + 1)):
        width += 1
    return width


def test_a_huge_seam_width_stops_where_the_rings_stop_growing():
    X, F, labels = bent_tubes()

    def same(a, b):
        return np.array_equal(a.region, b.region)

    stop = _last_growing_width(lambda w: seam_smoother(X[0], F, labels, w), same)
    # A width of 10**9 returns at all: the rings are not grown 10**9 times.
    huge = seam_smoother(X[0], F, labels, 10**9)
    expected = seam_smoother(X[0], F, labels, stop)
    assert len(huge.region) == X.shape[1]  # one tube: the rings reach it all
    assert np.array_equal(huge.region, expected.region)
    assert np.array_equal(huge.ring, expected.ring)
    assert (huge.inner != expected.inner).nnz == 0
    assert (huge.outer != expected.outer).nnz == 0


def test_a_huge_blend_width_stops_where_the_rings_stop_growing():
    _, F, labels = bent_tubes()

    def same(a, b):
        return np.array_equal(a.vertices, b.vertices)

    stop = _last_growing_width(lambda w: seam_blend(F, labels, w), same)
    huge, expected = seam_blend(F, labels, 10**9), seam_blend(F, labels, stop)
    assert len(huge.vertices) == len(labels)
    assert np.array_equal(huge.vertices, expected.vertices)
    assert np.array_equal(huge.other, expected.other)
    # The weights still fall over the asked width: ring r has 1/2 (1 - (r-1)/w).
    ring = 1 + np.rint((1 - 2 * expected.weight) * stop)
    np.testing.assert_allclose(huge.weight, 0.5 * (1 - (ring - 1) / 10**9))
