import dataclasses

import numpy as np
import pytest
from conftest import bent_tubes

from partmorph.errors import PartmorphError
from partmorph.gradient import database_stretch
from partmorph.graphs import edge_weights, part_graphs, shortest_part_paths
from partmorph.interpolate import Interpolator
from partmorph.query import METHODS, PART_METHODS, Query
from partmorph.segmentation import segmentation_from_labels


def _tubes_interpolator(dominant: str | None = None) -> Interpolator:
    """The bent tubes' interpolator; `dominant` names its dominant part
    (default the largest)."""
    X, F, labels = bent_tubes(m=12, seed=3)
    seg = segmentation_from_labels(labels, X[0], F, dominant=dominant)
    return Interpolator.prepare(X, F, seg, edge_weights(X, labels))


@pytest.fixture
def interpolator():
    return _tubes_interpolator()


STEPS = {
    "parts": {"paths", "setup", "frames"},
    "arap": {"setup", "frames"},
    "paper": {"paths", "bezier", "merge"},
    "whole": {"paths", "bezier", "merge"},
    "linear": {"paths", "bezier", "merge"},
}


@pytest.mark.parametrize("method", METHODS)
def test_endpoints_are_the_source_and_target(interpolator, method):
    seq = interpolator.interpolate(2, 9, np.array([0.0, 0.25, 0.5, 1.0]), Query(method))
    X = interpolator.X
    assert np.array_equal(seq.frames[0], X[2])
    assert np.array_equal(seq.frames[-1], X[9])
    assert set(seq.timings_ms) == STEPS[method]


def test_parts_and_paper_walk_the_same_part_paths(interpolator):
    alphas = np.array([0.5])
    ours = interpolator.interpolate(
        0, 11, alphas, Query("parts", avoid_self_intersecting=False)
    )
    paper = interpolator.interpolate(0, 11, alphas, Query("paper"))
    assert ours.paths == paper.paths
    assert len(ours.paths) == interpolator.segmentation.part_count
    assert not np.allclose(ours.frames, paper.frames)


def test_parts_avoid_the_shapes_their_part_self_intersects_in(interpolator):
    K, m = interpolator.W.shape[:2]
    free = interpolator.interpolate(
        0, 11, np.array([0.5]), Query("parts", avoid_self_intersecting=False)
    )
    k = int(np.argmax([len(p.shapes) for p in free.paths]))
    hit = np.zeros((K, m), dtype=bool)
    hit[k, list(free.paths[k].shapes[1:-1])] = True  # as if they intersected
    known = dataclasses.replace(interpolator, self_intersecting=hit)
    ours = known.interpolate(0, 11, np.array([0.5]), Query("parts"))
    assert ours.avoided_self_intersecting
    assert not set(ours.paths[k].shapes[1:-1]) & set(np.flatnonzero(hit[k]))
    # The paper's method avoids nothing unless asked.
    paper = known.interpolate(0, 11, np.array([0.5]), Query("paper"))
    assert not paper.avoided_self_intersecting
    assert paper.paths[k] == free.paths[k]
    asked = known.interpolate(
        0, 11, np.array([0.5]), Query("paper", avoid_self_intersecting=True)
    )
    assert asked.paths[k] == ours.paths[k]
    with pytest.raises(PartmorphError, match="self-intersection mask"):
        Interpolator.prepare(
            known.X, known.F, known.segmentation, known.W, self_intersecting=hit[:1]
        )
    with pytest.raises(PartmorphError, match="synthesized shapes must be"):
        Interpolator.prepare(
            known.X, known.F, known.segmentation, known.W, synthesized=hit[0, :-1]
        )


@pytest.mark.parametrize("factor", [1.5, 0.05])  # 0.05 needs fallback factors
def test_testing_only_the_shapes_on_the_paths_avoids_as_the_full_test(
    monkeypatch, factor
):
    X, F, labels = bent_tubes(m=30, seed=5)
    seg = segmentation_from_labels(labels, X[0], F)
    W = edge_weights(X, labels)
    K, m = W.shape[:2]
    rng = np.random.default_rng(0)
    truth = rng.random((K, m)) < 0.3  # which part of which shape "intersects"
    tested = []

    def self_intersecting_parts(V, F_, labels_, K_):
        (shape,) = np.flatnonzero((X == V[0]).all(axis=(1, 2)))
        tested.append(int(shape))
        return truth[:, [shape]] if K_ == K else truth[:, [shape]].any(0, keepdims=True)

    monkeypatch.setattr("partmorph.interpolate.self_intersecting_parts",
                        self_intersecting_parts)  # fmt: skip
    lazy = Interpolator.prepare(X, F, seg, W)
    known = Interpolator.prepare(X, F, seg, W, self_intersecting=truth)
    alphas = np.array([0.5])
    lazy.interpolate(0, 29, alphas, Query("parts", factor))
    # A query tests only the shapes its paths pass through, not all m.
    assert 0 < len(tested) == len(lazy._tested_shapes) < m
    detours = fallbacks = 0
    for s, t in [(0, 29), (3, 17), (11, 2), (25, 8)]:
        for method in ("parts", "whole"):
            avoiding = Query(method, factor, avoid_self_intersecting=True)
            a = lazy.interpolate(s, t, alphas, avoiding)
            b = known.interpolate(s, t, alphas, avoiding)
            assert a.paths == b.paths
            assert np.array_equal(a.frames, b.frames)
            free = known.interpolate(
                s, t, alphas, Query(method, factor, avoid_self_intersecting=False)
            )
            detours += a.paths != free.paths
            fallbacks += any(p.fallback for p in a.paths)
    # The mask mattered, and so did the fallback at the low factor.
    assert detours > 0 and (fallbacks > 0) == (factor < 1)
    # Each shape tested once per interpolator (the parts' and the single
    # part's), and the known mask needs no test.
    single = lazy.single_part
    assert len(tested) == len(lazy._tested_shapes) + len(single._tested_shapes)
    # The whole database's test (contact routes need it) tests the rest only.
    before, done = len(tested), len(lazy._tested_shapes)
    assert np.array_equal(lazy.intersecting_parts, truth)
    assert len(tested) - before == m - done


def test_linear_is_eq_1(interpolator):
    alphas = np.linspace(0, 1, 5)
    seq = interpolator.interpolate(1, 7, alphas, Query("linear"))
    X = interpolator.X
    expected = (1 - alphas)[:, None, None] * X[1] + alphas[:, None, None] * X[7]
    np.testing.assert_allclose(seq.frames, expected, atol=1e-14)
    assert [p.shapes for p in seq.paths] == [(1, 7)]


def test_arap_needs_no_single_part(interpolator):
    interpolator.interpolate(1, 7, np.array([0.5]), Query("arap"))
    # ARAP runs on the database's own mesh ordering (the method parts'), not
    # on a one-part copy, which only the methods whole and linear build.
    assert "ordering" in vars(interpolator)
    assert "single_part" not in vars(interpolator)
    interpolator.interpolate(1, 7, np.array([0.5]), Query("linear"))
    assert "single_part" in vars(interpolator)


def test_whole_uses_the_shortest_path_of_the_summed_weights(interpolator):
    seq = interpolator.interpolate(0, 5, np.array([0.5]), Query("whole"))
    (expected,) = shortest_part_paths(interpolator.W.sum(axis=0, keepdims=True), 0, 5)
    assert seq.paths[0].shapes == expected.shapes


def test_avoided_shapes_stay_off_every_path(interpolator):
    free = interpolator.interpolate(0, 11, np.array([0.5]), Query("parts"))
    K, m = interpolator.W.shape[:2]
    k = int(np.argmax([len(p.shapes) for p in free.paths]))
    avoid = np.zeros((K, m), dtype=bool)
    avoid[k, list(free.paths[k].shapes[1:-1])] = True  # part k's intermediates
    assert avoid.any()
    seq = interpolator.interpolate(0, 11, np.array([0.5]), Query("parts"), avoid)
    assert not set(seq.paths[k].shapes[1:-1]) & set(np.flatnonzero(avoid[k]))
    others = [j for j in range(K) if j != k]
    assert [seq.paths[j] for j in others] == [free.paths[j] for j in others]
    # The whole shape (M1) avoids a shape when any part does.
    whole = interpolator.interpolate(0, 11, np.array([0.5]), Query("whole"), avoid)
    assert not set(whole.paths[0].shapes[1:-1]) & set(np.flatnonzero(avoid[k]))


@pytest.mark.parametrize("method", METHODS)
def test_an_avoid_or_index_of_the_wrong_kind_is_refused_by_every_method(
    interpolator, method
):
    # Indices, names or a mask of the wrong length once avoided every shape
    # for "parts" (spread over the mask), or failed inside numpy.
    K, m = interpolator.W.shape[:2]
    alphas, query = np.array([0.5]), Query(method)
    for avoid in (np.array([3]), ["s3"], np.zeros(m - 1, dtype=bool), np.ones((m, K))):
        with pytest.raises(PartmorphError, match="avoid must be a"):
            interpolator.interpolate(0, 11, alphas, query, avoid)
    for source in ("s0", 0.0, True):
        with pytest.raises(PartmorphError, match="source index must be an integer"):
            interpolator.interpolate(source, 11, alphas, query)
    kept = interpolator.interpolate(np.int64(0), 11, alphas, query, np.zeros(m, bool))
    assert np.array_equal(
        kept.frames, interpolator.interpolate(0, 11, alphas, query).frames
    )


def test_every_part_shares_one_alpha_whatever_its_path_length():
    X, F, labels = bent_tubes(m=12, seed=3)
    seg = segmentation_from_labels(labels, X[0], F)
    interpolator = Interpolator.prepare(X, F, seg, edge_weights(X, labels))
    alphas = np.array([0.3, 0.6])
    query = Query("paper", seam_width=2, blend_width=3, taubin_passes=0)
    seq = interpolator.interpolate(0, 11, alphas, query)
    assert len({len(p.shapes) for p in seq.paths}) > 1  # paths differ in length
    # Away from the seams (neither smoothed nor blended) and on the dominant
    # part (never translated), every vertex sits on its own part's Bezier
    # curve at the same alpha.
    from partmorph.bezier import bezier_frames

    dom = interpolator.segmentation.dominant
    smoother, blend = interpolator.seam_operators(2, 3)
    near_seams = np.union1d(smoother.region, blend.vertices)
    v = np.setdiff1d(
        np.flatnonzero(interpolator.segmentation.labels == dom), near_seams
    )
    assert len(v) > 0
    control = interpolator.X[list(seq.paths[dom].shapes)][:, v]
    np.testing.assert_allclose(
        seq.frames[:, v], bezier_frames(control, alphas), atol=1e-12
    )


def test_part_based_keeps_segment_lengths_better_than_linear():
    # Rigid segments swept through a range of bends: linear blending of the
    # two extreme poses shortens the distal segments, the part-based path
    # through the intermediate poses keeps them nearly rigid.
    sweep = np.linspace(0.0, 1.5, 9)
    X, F, labels = bent_tubes(angles=np.stack([sweep, -sweep], axis=1))
    seg = segmentation_from_labels(labels, X[0], F)
    interpolator = Interpolator.prepare(X, F, seg, edge_weights(X, labels))
    rings = np.arange(X.shape[1]).reshape(24, 12)

    def chord(V, first, last):
        return np.linalg.norm(V[rings[first]].mean(0) - V[rings[last]].mean(0))

    def length_error(frames):
        return max(
            abs(chord(V, a, b) - chord(X[0], a, b))
            for V in frames
            for a, b in ((8, 15), (16, 23))
        )

    errors = {
        method: length_error(
            interpolator.interpolate(0, 8, np.linspace(0, 1, 9), Query(method)).frames
        )
        for method in ("parts", "paper", "linear")
    }
    assert errors["parts"] < 0.5 * errors["linear"]
    assert errors["paper"] < 0.5 * errors["linear"]


def test_bad_queries_are_refused(interpolator):
    for alphas in ([1.5], [], "0.5", [[0.25, 0.5]], [np.nan]):
        with pytest.raises(PartmorphError, match=r"\(T,\) list of numbers within"):
            interpolator.interpolate(0, 1, alphas)
    with pytest.raises(PartmorphError, match=r"source index 40 outside 0\.\.11$"):
        interpolator.interpolate(40, 1, np.array([0.5]))
    # ARAP reads no graph, whose paths check the indices too.
    with pytest.raises(PartmorphError, match=r"target index -1 outside 0\.\.11$"):
        interpolator.interpolate(0, -1, np.array([0.5]), Query("arap"))


def test_seam_blending_keeps_the_endpoints():
    X, F, labels = bent_tubes(m=12, seed=3)
    seg = segmentation_from_labels(labels, X[0], F)
    interpolator = Interpolator.prepare(X, F, seg, edge_weights(X, labels))
    blended = Query("paper", blend_width=3)
    seq = interpolator.interpolate(2, 9, np.array([0.0, 0.5, 1.0]), blended)
    assert np.array_equal(seq.frames[0], X[2])
    assert np.array_equal(seq.frames[-1], X[9])


@pytest.mark.parametrize("method", ["parts", "paper", "whole"])
def test_a_sparse_graph_widened_across_clusters_gives_the_dense_sequence(method):
    # Two clusters of six poses far apart: 2 neighbours (and 4) keep every
    # shape's edges in its cluster, so the paths across widen to 8.
    X, F, labels = bent_tubes(m=12, seed=3)
    X = X + 0.01 * np.random.default_rng(5).normal(size=X.shape)
    X[6:] += (0.0, 50.0, 0.0)
    seg = segmentation_from_labels(labels, X[0], F)
    dense = Interpolator.prepare(X, F, seg, edge_weights(X, labels))
    graphs = part_graphs(X, labels, neighbours=2, dense_max_shapes=0)
    sparse = Interpolator.prepare(X, F, seg, graphs.W, whole_W=graphs.whole)
    alphas = np.array([0.0, 0.5, 1.0])
    names = tuple(f"s{i}" for i in range(12))
    for s, t in ((1, 10), (8, 3)):
        expected = dense.interpolate(s, t, alphas, Query(method))
        seq = sparse.interpolate(s, t, alphas, Query(method))
        assert np.array_equal(seq.frames, expected.frames)
        assert [p.shapes for p in seq.paths] == [p.shapes for p in expected.paths]
        summary = seq.summary(names, seg.part_names)
        assert [p["widened_neighbours"] for p in summary["paths"]] == [8] * len(
            seq.paths
        )
        assert all(p["fallback"] for p in summary["paths"])
        assert "widened_neighbours" not in str(expected.summary(names, seg.part_names))
    # Inside a cluster the 2 neighbours answer (when no shape is avoided).
    free = Query(method, avoid_self_intersecting=False)
    seq = sparse.interpolate(0, 5, alphas, free)
    assert all(p.neighbours is None for p in seq.paths)


def test_the_stretch_auto_is_the_one_the_database_calls_for(interpolator):
    alphas = np.linspace(0, 1, 5)
    chosen = database_stretch(interpolator.X, interpolator.F)
    assert chosen == "path"  # bent tubes, one subject: not the default, ends
    auto = interpolator.interpolate(2, 9, alphas, Query("parts", stretch="auto"))
    same = interpolator.interpolate(2, 9, alphas, Query("parts", stretch=chosen))
    assert auto.stretch == same.stretch == chosen
    assert np.array_equal(auto.frames, same.frames)


def test_the_stretch_auto_counts_the_measured_shapes_only():
    # Two subjects (half of the tubes 8 % larger: areas spread by 7.7 %),
    # and many synthesized in-betweens of the smaller one that would narrow
    # the spread below 5 %: the samples do not make it one subject.
    X, F, labels = bent_tubes(m=12, seed=3)
    X[6:] *= 1.08
    X = np.concatenate([X, np.repeat(X[:1], 60, axis=0)])
    seg = segmentation_from_labels(labels, X[0], F)
    synthesized = np.arange(len(X)) >= 12
    assert database_stretch(X[:12], F) == "ends"
    assert database_stretch(X, F) == "path"
    W = edge_weights(X, labels)
    assert Interpolator.prepare(X, F, seg, W).database_stretch == "path"
    augmented = Interpolator.prepare(X, F, seg, W, synthesized=synthesized)
    assert augmented.database_stretch == "ends"
    seq = augmented.interpolate(2, 9, np.linspace(0, 1, 3), Query("parts"))
    assert seq.stretch == "ends"


def test_the_progress_reaches_the_frames_and_the_summary(interpolator):
    alphas = np.linspace(0, 1, 5)
    names = tuple(f"s{i}" for i in range(len(interpolator.X)))
    parts = interpolator.segmentation.part_names
    index = interpolator.interpolate(2, 9, alphas, Query("parts", progress="index"))
    length = interpolator.interpolate(2, 9, alphas, Query("parts"))
    assert index.progress == "index" and length.progress == "length"
    assert length.summary(names, parts)["progress"] == "length"
    assert any(len(p.shapes) > 2 for p in length.paths)
    assert not np.allclose(index.frames[1:-1], length.frames[1:-1])
    paper = interpolator.interpolate(2, 9, alphas, Query("paper", progress="length"))
    assert paper.progress is None and "progress" not in paper.summary(names, parts)


@pytest.mark.parametrize("method", METHODS)
def test_the_summary_names_each_path_by_its_part(method):
    # A one-part segmentation's path was named "whole", its part "all".
    X, F, labels = bent_tubes(m=6, seed=1)
    names = tuple(f"s{i}" for i in range(len(X)))
    for K in (1, 3):
        parts = ("all",) if K == 1 else ("a", "b", "c")
        seg = segmentation_from_labels(labels if K == 3 else 0 * labels, X[0], F, parts)
        interpolator = Interpolator.prepare(X, F, seg, edge_weights(X, seg.labels))
        sequence = interpolator.interpolate(0, 5, [0.0, 0.5, 1.0], Query(method))
        named = [p["part"] for p in sequence.summary(names, parts)["paths"]]
        assert named == (list(parts) if method in PART_METHODS else ["whole"])


def _right_faces(V, F) -> np.ndarray:
    """A stand-in for the self-intersection test: the faces right of x = 0.35
    count as intersecting, so that a route's count depends on its frames."""
    return np.flatnonzero(V[F].mean(axis=1)[:, 0] > 0.35)


@pytest.mark.parametrize("dominant", [None, "part0"])
def test_contact_routes_keep_the_route_with_the_fewest_contacts(
    interpolator, monkeypatch, dominant
):
    import partmorph.interpolate as module

    if dominant is not None:  # the part whose routes are checked is dominant
        interpolator = _tubes_interpolator(dominant)

    monkeypatch.setattr(module, "self_intersecting_faces", _right_faces)
    alphas = np.linspace(0, 1, 5)
    free = {"avoid_self_intersecting": False}
    s, t = 2, 9
    own = interpolator.interpolate(s, t, alphas, Query("parts", **free))
    routed = interpolator.interpolate(
        s, t, alphas, Query("parts", contact_routes=100, **free)
    )
    gradient, F, W = interpolator.gradient, interpolator.F, interpolator.W
    stretch = interpolator.database_stretch

    def contacts(paths):
        frames = gradient.frames(paths, alphas[1:-1], stretch, progress="length")
        return sum(len(_right_faces(V, F)) for V in frames)

    default = [p.shapes for p in own.paths]
    # Every route of the first part that tries (part 0, dominant or not):
    # through each other shape.
    k = 0
    best = contacts(default)
    for m in set(range(len(interpolator.X))) - {s, t}:
        route = (
            shortest_part_paths(W, s, m)[k].shapes
            + shortest_part_paths(W, m, t)[k].shapes[1:]
        )
        if len(set(route)) == len(route):
            best = min(best, contacts([*default[:k], route, *default[k + 1 :]]))
    chosen = [p.shapes for p in routed.paths]
    assert contacts(chosen) <= best < contacts(default)
    assert chosen[k] != default[k]  # the first part to try takes a route
    assert all(p[0] == s and p[-1] == t for p in chosen)
    assert np.array_equal(routed.frames[0], interpolator.X[s])
    assert np.array_equal(routed.frames[-1], interpolator.X[t])
    assert "contacts" in routed.timings_ms and "contacts" not in own.timings_ms
    names = tuple(f"s{i}" for i in range(len(interpolator.X)))
    parts = interpolator.segmentation.part_names
    assert routed.summary(names, parts)["contact_routes"] == 100
    assert "contact_routes" not in own.summary(names, parts)


def _brute_routes(interp, k, s, t, factor, blocked, own):
    """Part k's routes by their definition: every shape's two legs searched
    alone, as `graphs.shortest_part_paths` finds them (the fallback where the
    pruning cuts a shape off), ranked by their vertex lengths, ties in shape
    order: (shapes, prune factor, fallback)."""
    routes = []
    for shape in range(len(interp.X)):
        if shape in (s, t) or blocked[k, shape]:
            continue
        there = shortest_part_paths(interp.W, s, shape, factor, blocked)[k]
        on = shortest_part_paths(interp.W, shape, t, factor, blocked)[k]
        shapes = there.shapes + on.shapes[1:]
        if len(set(shapes)) == len(shapes) and shapes != own.shapes:
            length = interp.gradient.path_lengths(shapes, k).sum()
            factor_used = max(there.prune_factor, on.prune_factor)
            routes.append(
                (length, shape, shapes, factor_used, there.fallback or on.fallback)
            )
    routes.sort(key=lambda r: r[:2])
    unique = {}  # the same route through several shapes counts once
    for route in routes:
        unique.setdefault(route[2], route[2:])
    return list(unique.values())


def _tubes_with_copies():
    """Bent tubes and exact copies of two of them: routes of exactly equal
    length, which only the shape order ranks."""
    X, F, labels = bent_tubes(m=10, seed=0)
    X = np.concatenate([X, X[[2, 5]]])
    seg = segmentation_from_labels(labels, X[0], F)
    return X, F, labels, seg


@pytest.mark.parametrize(
    "graphs, factor, s, t, cut",
    [("complete", 0.2, 1, 10, True), ("complete", 1.5, 1, 10, False),
     ("knn", 1.5, 1, 10, False), ("knn", 0.3, 4, 0, True),
     ("copies", 0.3, 2, 7, False), ("copies", 1.5, 2, 7, False)],
)  # fmt: skip
def test_part_routes_are_the_shortest_through_one_other_shape(
    graphs, factor, s, t, cut
):
    if graphs == "copies":
        X, F, labels, seg = _tubes_with_copies()
        W = edge_weights(X, labels)
    else:
        X, F, labels = bent_tubes(m=12, seed=3)
        seg = segmentation_from_labels(labels, X[0], F)
        W = edge_weights(X, labels)
    whole = None
    if graphs == "knn":  # eight neighbours of eleven: no pair needs widening
        knn = part_graphs(X, labels, neighbours=8, dense_max_shapes=0)
        W, whole = knn.W, knn.whole
    interp = Interpolator.prepare(X, F, seg, W, whole_W=whole)
    K, m = seg.part_count, len(X)
    blocked = np.zeros((K, m), dtype=bool)
    blocked[1, [0, 5]] = blocked[2, [7, s]] = True  # part 2 avoids the source
    own = shortest_part_paths(W, s, t, factor, blocked)
    fallbacks = False
    for k in range(K):
        expected = _brute_routes(interp, k, s, t, factor, blocked, own[k])
        routes = interp.part_routes(k, own[k], blocked, m, factor)
        assert [(r.shapes, r.fallback) for r in routes] == [
            (e[0], e[2]) for e in expected
        ]
        for route, (_, factor_used, _) in zip(routes, expected, strict=True):
            assert route.prune_factor == pytest.approx(factor_used, rel=1e-12)
        for count in (1, 3):
            assert (
                interp.part_routes(k, own[k], blocked, count, factor) == routes[:count]
            )
        fallbacks |= any(r.fallback for r in routes)
    assert fallbacks == cut  # some routes needed the fallback, or none


def test_routes_of_a_widened_part_take_its_widened_graph_once(monkeypatch):
    import partmorph.interpolate as module

    # Two clusters far apart: 2 neighbours keep each shape's edges in its
    # cluster, so a path across widens.
    X, F, labels = bent_tubes(m=12, seed=3)
    X = X + 0.01 * np.random.default_rng(5).normal(size=X.shape)
    X[6:] += (0.0, 50.0, 0.0)
    seg = segmentation_from_labels(labels, X[0], F)
    graphs = part_graphs(X, labels, neighbours=2, dense_max_shapes=0)
    interp = Interpolator.prepare(X, F, seg, graphs.W, whole_W=graphs.whole)
    blocked = np.zeros((seg.part_count, 12), dtype=bool)
    own = interp._paths(1, 10, 1.5, None, False)
    assert all(p.neighbours is not None for p in own)
    widened = []
    real = module.part_neighbours
    monkeypatch.setattr(
        module, "part_neighbours", lambda *a: widened.append(a[2:]) or real(*a)
    )
    routes = interp.part_routes(0, own[0], blocked, 12, 1.5)
    assert widened == [(0, own[0].neighbours)]
    assert routes and all(r.neighbours == own[0].neighbours for r in routes)
    assert all(
        r.shapes[0] == 1 and r.shapes[-1] == 10 and len(set(r.shapes)) == len(r.shapes)
        for r in routes
    )


def test_contact_routes_lower_the_scape_pairs_self_intersections(scape_dir):
    from partmorph.geometry import self_intersecting_faces
    from partmorph.io.database import ingest
    from partmorph.workflow.pipeline import build_pipeline

    db = ingest(scape_dir)
    interp = build_pipeline(db, 0, 9).interpolator
    s, t = db.index("mesh016"), db.index("mesh007")
    alphas = np.linspace(0, 1, 7)
    counts, torso = [], []
    for routes in (0, 1):
        seq = interp.interpolate(s, t, alphas, Query("parts", contact_routes=routes))
        assert np.array_equal(seq.frames[-1], interp.X[t])
        counts.append(
            sum(len(self_intersecting_faces(V, db.F)) for V in seq.frames[1:-1])
        )
        torso.append(seq.paths[interp.segmentation.dominant].shapes)
    assert counts[1] < counts[0]
    # The dominant part tries routes too, and on this pair takes one.
    assert len(torso[0]) == 2 and len(torso[1]) == 3


def test_contact_routes_try_at_most_n_routes_and_keep_off_avoided_shapes(
    interpolator, monkeypatch
):
    import partmorph.interpolate as module

    calls = []

    def counted(V, F):
        calls.append(1)
        return _right_faces(V, F)

    monkeypatch.setattr(module, "self_intersecting_faces", counted)
    alphas = np.linspace(0, 1, 5)  # three in-betweens, each tested per try
    free = {"avoid_self_intersecting": False}
    interpolator.interpolate(2, 9, alphas, Query("parts", contact_routes=1, **free))
    K = interpolator.segmentation.part_count
    # The shortest paths, and one route for each part but the dominant one,
    # which has none here: its path walks through most shapes, and a route
    # through any other one would pass through a shape twice.
    assert len(calls) == 3 * (1 + (K - 1))
    avoid = np.zeros(len(interpolator.X), dtype=bool)
    avoid[[0, 1, 4, 6]] = True
    routed = interpolator.interpolate(
        2, 9, alphas, Query("parts", contact_routes=100, **free), avoid=avoid
    )
    assert not any(avoid[list(p.shapes)].any() for p in routed.paths)
    calls.clear()
    ends = interpolator.interpolate(
        2, 9, np.array([0.0, 1.0]), Query("parts", contact_routes=3, **free)
    )
    assert not calls and np.array_equal(ends.frames[1], interpolator.X[9])
    # No shape to route through: no part has a route, and nothing is solved
    # or tested for them.
    everything = np.ones(len(interpolator.X), dtype=bool)
    interpolator.interpolate(
        2, 9, alphas, Query("parts", contact_routes=3, **free), avoid=everything
    )
    assert not calls
