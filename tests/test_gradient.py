from dataclasses import replace

import numpy as np
import pytest
from conftest import bent_tubes, real_database, twisting_tubes
from scipy.spatial.transform import Rotation

from partmorph.arap import ArapMorph
from partmorph.bezier import bezier_frames, length_times
from partmorph.errors import PartmorphError
from partmorph.geometry import (
    close_boundaries,
    deformation_gradients,
    polar,
    self_intersecting_faces,
    signed_volume,
)
from partmorph.gradient import (
    ONE_SUBJECT_AREA_SPREAD,
    SYMMETRIC,
    UPPER,
    GradientParts,
    _determinant,
    _determinant_power,
    area_spread,
    database_stretch,
)
from partmorph.graphs import edge_weights, shortest_part_paths
from partmorph.io.database import ingest
from partmorph.rotations import entries, matrices, multiply_entries
from partmorph.segmentation import segmentation_from_labels


def _prepared(X, F, labels):
    seg = segmentation_from_labels(labels, X[0], F)
    return GradientParts.prepare(X, F, seg.labels, seg.dominant), seg


def _paths(X, labels, source, target):
    W = edge_weights(X, labels)
    return [p.shapes for p in shortest_part_paths(W, source, target)]


def _volume(V, F):
    return signed_volume(*close_boundaries(V, F))


def test_the_ends_are_the_source_and_target_bit_for_bit():
    X, F, labels = bent_tubes(m=10, seed=4)
    parts, _ = _prepared(X, F, labels)
    paths = _paths(X, labels, 2, 7)
    frames = parts.frames(paths, np.array([0.0, 0.4, 1.0]))
    assert np.array_equal(frames[0], X[2]) and np.array_equal(frames[-1], X[7])
    # The solve itself reproduces them too (the exact ends are not a patch).
    near = parts.frames(paths, np.array([1e-9, 1.0 - 1e-9]))
    np.testing.assert_allclose(near[0], X[2], atol=1e-7)
    np.testing.assert_allclose(near[1], X[7], atol=1e-7)


def test_with_direct_paths_the_middle_frame_is_arap():
    # One step per part: every face turns along its geodesic and stretches
    # halfway, as in ARAP; at alpha = 1/2 the normalised quaternion blend is
    # exactly the geodesic midpoint, so the frames agree up to placement.
    X, F, labels = bent_tubes(m=6, seed=5)
    parts, seg = _prepared(X, F, labels)
    direct = [(1, 4)] * seg.part_count
    ours = parts.frames(direct, np.array([0.5]))[0]
    arap = ArapMorph.prepare(X[1], X[4], F).frames(np.array([0.5]))[0]
    np.testing.assert_allclose(ours - ours.mean(0), arap - arap.mean(0), atol=1e-9)


def test_the_dominant_part_follows_its_centroid_curve():
    X, F, labels = bent_tubes(m=10, seed=6)
    parts, seg = _prepared(X, F, labels)
    paths = _paths(X, labels, 0, 9)
    alphas = np.array([0.25, 0.5])
    frames = parts.frames(paths, alphas)
    dom = labels == seg.dominant
    path = list(paths[seg.dominant])
    expected = bezier_frames(X[path][:, dom].mean(axis=1)[:, None], alphas)[:, 0]
    np.testing.assert_allclose(frames[:, dom].mean(axis=1), expected, atol=1e-12)


def test_progress_by_length_times_each_part_by_its_own_paths_length():
    X, F, labels = bent_tubes(m=10, seed=4)
    parts, seg = _prepared(X, F, labels)
    paths = [(2, 5, 7)] + [(2, 7)] * (seg.part_count - 1)
    alphas = np.array([0.2, 0.5, 0.9])
    times = parts.part_times(paths, alphas, "length")
    part0 = labels == 0
    lengths = [np.linalg.norm(X[b][part0] - X[a][part0]) for a, b in [(2, 5), (5, 7)]]
    np.testing.assert_array_equal(times[0], length_times(np.array(lengths), alphas))
    assert all(np.array_equal(t, alphas) for t in times[1:])  # one step each
    assert all(t is alphas for t in parts.part_times(paths, alphas, "index"))
    with pytest.raises(PartmorphError, match="unknown progress 'fast'; choose one"):
        parts.part_times(paths, alphas, "fast")


def test_every_parts_faces_turn_at_that_parts_own_time():
    X, F, labels = bent_tubes(m=10, seed=4)
    parts, seg = _prepared(X, F, labels)
    paths = _paths(X, labels, 2, 7)
    alphas = np.array([0.3, 0.6])
    curves, target_stretch, flat = parts.controls(paths, "ends")
    faces = np.arange(len(parts.F))
    times = parts.part_times(paths, alphas, "length")
    k = next(k for k in range(seg.part_count) if k != seg.dominant)
    held = list(times)
    held[k] = np.zeros_like(alphas)  # part k still at its source's rotations
    A = parts._maps(alphas, held, curves, target_stretch, flat, faces)
    moving = parts._maps(alphas, times, curves, target_stretch, flat, faces)
    blocks = parts.part_faces(seg.part_count)
    # Entry (i, j) of a face's map is A[j, face, time, i] (the solve's layout).
    maps = np.stack([A[j, blocks[k], :, i] for i in range(3) for j in range(3)])
    stretch = target_stretch[:, blocks[k], None]
    expected = (1.0 - alphas) * np.eye(3).reshape(9, 1, 1) + alphas * stretch
    np.testing.assert_allclose(maps, expected, atol=1e-12)
    assert not np.allclose(moving[:, blocks[k]], A[:, blocks[k]])
    others = np.ones(len(parts.F), dtype=bool)
    others[blocks[k]] = False
    np.testing.assert_array_equal(A[:, others], moving[:, others])


def test_with_the_ends_stretch_a_path_shape_lends_its_parts_pose():
    X, F, labels = bent_tubes(m=10, seed=4)
    parts, seg = _prepared(X, F, labels)
    paths = _paths(X, labels, 2, 7)
    k = max(range(seg.part_count), key=lambda k: len(paths[k]))
    path = list(paths[k])
    assert len(path) > 2
    curves, *_ = parts.controls(paths, "ends")
    C = curves[k][:4] / np.linalg.norm(curves[k][:4], axis=0)
    faces = parts.F[parts.part_faces(seg.part_count)[k]]
    vertices = labels == k
    # Oracle: the part's best-fit rotation from the source to each path
    # shape, times each face's rest of its turn to the target (its polar
    # rotation with the part's taken out), slerped by the steps taken.
    pose = [
        Rotation.align_vectors(
            X[i][vertices] - X[i][vertices].mean(axis=0),
            X[path[0]][vertices] - X[path[0]][vertices].mean(axis=0),
        )[0]
        for i in path
    ]
    turn = Rotation.from_matrix(
        polar(deformation_gradients(X[path[0]], X[path[-1]], faces))[0]
    )
    rest = (pose[-1].inv() * turn).as_rotvec()
    for c in range(len(path)):
        expected = (
            pose[c] * Rotation.from_rotvec(rest * c / (len(path) - 1))
        ).as_quat()
        dots = np.abs(np.sum(C[:, :, c].T * expected, axis=1))
        np.testing.assert_allclose(dots, 1.0, atol=1e-9)
    # The form of a path shape lends nothing: stretching one part of an inner
    # shape along the right singular vectors of its best fit turns its faces
    # but keeps its best-fit rotation, and so the frames.
    inner = path[1]
    source = X[path[0]][vertices] - X[path[0]][vertices].mean(axis=0)
    centre = X[inner][vertices].mean(axis=0)
    _, _, Vt = np.linalg.svd(source.T @ (X[inner][vertices] - centre))
    M = Vt.T @ np.diag([1.3, 0.8, 1.1]) @ Vt
    grown = X.copy()
    grown[inner, vertices] = centre + (X[inner][vertices] - centre) @ M
    other, _ = _prepared(grown, F, labels)
    alphas = np.array([0.25, 0.5, 0.75])
    np.testing.assert_allclose(
        other.frames(paths, alphas, "ends"),
        parts.frames(paths, alphas, "ends"),
        atol=1e-10,
    )
    assert not np.allclose(
        other.frames(paths, alphas, "path"), parts.frames(paths, alphas, "path")
    )


def test_a_part_on_a_line_keeps_the_sources_pose():
    # Two vertices have no best-fit rotation (any spin about their line fits):
    # the part keeps the source's pose, and each face turns all the way by
    # its rest, straight from the identity to the target's rotation.
    X, F, labels = bent_tubes(m=10, seed=4)
    parts, seg = _prepared(X, F, labels)
    k = seg.part_count  # a new part of two vertices
    line = replace(
        parts, labels=np.where(np.isin(np.arange(len(labels)), [0, 1]), k, labels)
    )
    path = [2, 5, 8, 7]
    target = Rotation.random(6, random_state=1).as_quat().T
    target *= np.where(target[3] < 0, -1.0, 1.0)
    rotations = line._posed_rotations(path, k, target)
    assert rotations.shape == (4, 2, 6)
    for c, u in enumerate([1 / 3, 2 / 3]):
        expected = Rotation.from_rotvec(u * Rotation.from_quat(target.T).as_rotvec())
        dots = np.abs(np.sum(rotations[:, c].T * expected.as_quat(), axis=1))
        np.testing.assert_allclose(dots, 1.0, atol=1e-12)


def test_progress_by_length_keeps_the_ends_and_places_by_the_dominant_time():
    X, F, labels = bent_tubes(m=10, seed=6)
    parts, seg = _prepared(X, F, labels)
    paths = _paths(X, labels, 0, 9)
    assert any(len(path) > 2 for path in paths)
    alphas = np.array([0.0, 0.25, 0.5, 1.0])
    frames = parts.frames(paths, alphas, progress="length")
    assert np.array_equal(frames[0], X[0]) and np.array_equal(frames[-1], X[9])
    inner = alphas[1:-1]
    time = parts.part_times(paths, inner, "length")[seg.dominant]
    dom = labels == seg.dominant
    path = list(paths[seg.dominant])
    expected = bezier_frames(X[path][:, dom].mean(axis=1)[:, None], time)[:, 0]
    np.testing.assert_allclose(frames[1:-1, dom].mean(axis=1), expected, atol=1e-12)
    # Direct paths have one step: the same frames as by index, bit for bit.
    direct = [(0, 9)] * seg.part_count
    np.testing.assert_array_equal(
        parts.frames(direct, alphas, progress="length"), parts.frames(direct, alphas)
    )


@pytest.mark.parametrize(("stretch", "thinnest"), [("path", 0.95), ("ends", 0.87)])
def test_a_turn_beyond_pi_is_followed_the_long_way_without_folding(stretch, thinnest):
    X, F, labels = twisting_tubes(turn=1.5 * np.pi, m=7)
    # One subject: "auto" (the method parts' default) takes the path's stretch.
    assert database_stretch(X, F) == "path"
    parts, _ = _prepared(X, F, labels)
    paths = _paths(X, labels, 0, 6)
    assert len(paths[1]) > 2  # the twisting part walks through the database
    alphas = np.linspace(0, 1, 7)[1:-1]
    frames = parts.frames(paths, alphas, stretch)
    arap = ArapMorph.prepare(X[0], X[6], F).frames(alphas)
    end = np.flatnonzero(np.isclose(X[0][:, 2], 3.0))  # the far ring

    def turned(V):
        """Mean turn of the far ring about the tube's axis, in degrees."""
        a = np.arctan2(V[end, 1], V[end, 0]) - np.arctan2(X[0][end, 1], X[0][end, 0])
        return np.degrees(np.angle(np.exp(1j * a).mean()))

    # Half-way, the part has turned half of the whole 270 degrees, the right
    # way round; ARAP turns the short way (-90 degrees in all).
    middle = len(alphas) // 2
    assert abs(turned(frames[middle]) - 135.0) < 10.0
    assert turned(arap[middle]) < 0.0
    volume = _volume(X[0], F)
    changes = [abs(_volume(V, F) - volume) / volume for V in frames]
    assert max(changes) < 0.015
    assert all(len(self_intersecting_faces(V, F)) == 0 for V in frames)
    # ARAP's faces turn the short way, those past pi the other way round than
    # their neighbours: the tube pinches shut there (a candy wrapper). The
    # ends' stretch turns each face's rest (beyond the part's own rigid turn)
    # straight to the target's, which misses the twist's shear on the way and
    # thins the tube more than the path's stretch, which follows the
    # database's.
    assert min(_thinnest(V, X[0]) for V in arap) < 0.3 * 0.3
    assert min(_thinnest(V, X[0]) for V in frames) > thinnest * 0.3
    assert min(_volume(V, F) for V in arap) < 0.85 * volume


def _thinnest(V, rest):
    """The smallest mean ring radius of a tube about its own axis."""
    rings = np.unique(np.round(rest[:, 2], 6))
    radii = []
    for z in rings:
        ring = V[np.isclose(rest[:, 2], z)]
        radii.append(np.linalg.norm(ring - ring.mean(axis=0), axis=1).mean())
    return min(radii)


def test_unreferenced_vertices_and_degenerate_faces_still_interpolate():
    X, F, labels = bent_tubes(m=8, seed=7)
    m, n, _ = X.shape
    # One vertex no face uses, and one zero-area face, in every shape.
    X2 = np.concatenate([X, np.zeros((m, 1, 3))], axis=1)
    F2 = np.concatenate([F, [[0, 0, 1]]])
    labels2 = np.append(labels, labels[0])
    parts, seg = _prepared(X2, F2, labels2)
    paths = _paths(X2, labels2, 1, 6)
    frames = parts.frames(paths, np.array([0.0, 0.5, 1.0]))
    assert np.isfinite(frames).all()
    # The rest of the mesh is as without the extra vertex and face.
    plain, _ = _prepared(X, F, labels)
    np.testing.assert_allclose(
        frames[1, :n], plain.frames(_paths(X, labels, 1, 6), np.array([0.5]))[0],
        atol=1e-9,
    )  # fmt: skip
    # The unused vertex follows its part's Bezier curve (Eq. 3): here it
    # stays at the origin, where it is in every shape.
    np.testing.assert_allclose(frames[1, n], 0.0, atol=1e-12)


@pytest.mark.parametrize("seed", [8, 9])
def test_parts_keep_their_volume_better_than_linear_blending(seed):
    X, F, labels = bent_tubes(m=12, seed=seed)
    parts, _ = _prepared(X, F, labels)
    paths = _paths(X, labels, 0, 11)
    alphas = np.linspace(0, 1, 7)[1:-1]
    frames = parts.frames(paths, alphas)
    linear = (1 - alphas)[:, None, None] * X[0] + alphas[:, None, None] * X[11]
    volume = _volume(X[0], F)

    def change(seq):
        return np.mean([abs(_volume(V, F) - volume) for V in seq]) / volume

    assert change(frames) < 0.5 * change(linear)


def test_a_non_manifold_edge_still_interpolates():
    X, F, labels = bent_tubes(m=8, seed=10)
    m, n, _ = X.shape
    # A fin: one extra vertex and a face on an edge two tube faces share.
    a, b = F[0, 0], F[0, 1]
    tip = X[:, a] + 0.2 * (X[:, a] - X[:, F[0, 2]])
    X2 = np.concatenate([X, tip[:, None]], axis=1)
    F2 = np.concatenate([F, [[a, b, n]]])
    labels2 = np.append(labels, labels[a])
    parts, _ = _prepared(X2, F2, labels2)
    frames = parts.frames(_paths(X2, labels2, 0, 7), np.array([0.0, 0.5, 1.0]))
    assert np.isfinite(frames).all()
    assert np.array_equal(frames[0], X2[0]) and np.array_equal(frames[2], X2[7])


def test_the_path_stretch_keeps_the_ends_and_the_volume():
    X, F, labels = bent_tubes(m=12, seed=8)
    parts, _ = _prepared(X, F, labels)
    paths = _paths(X, labels, 0, 11)
    alphas = np.array([0.0, 0.3, 0.7, 1.0])
    frames = parts.frames(paths, alphas, stretch="path")
    assert np.array_equal(frames[0], X[0]) and np.array_equal(frames[-1], X[11])
    linear = (1 - alphas)[:, None, None] * X[0] + alphas[:, None, None] * X[11]
    volume = _volume(X[0], F)

    def change(seq):
        return np.mean([abs(_volume(V, F) - volume) for V in seq[1:-1]]) / volume

    assert change(frames) < 0.5 * change(linear)


def test_the_database_says_whether_it_holds_one_subject():
    # One subject's poses: bent at two joints, whose skin stretches a little.
    X, F, _ = bent_tubes(m=12, seed=4)
    assert area_spread(X, F) < 0.5 * ONE_SUBJECT_AREA_SPREAD
    assert database_stretch(X, F) == "path"
    # Each shape another size, as other people are: one shape scaled, whose
    # area spread is the squared sizes' exactly.
    sizes = np.random.default_rng(4).uniform(0.85, 1.15, size=len(X))
    scaled = X[0] * sizes[:, None, None]
    spread = np.std(sizes**2) / np.mean(sizes**2)
    assert area_spread(scaled, F) == pytest.approx(spread, rel=1e-9)
    assert spread > ONE_SUBJECT_AREA_SPREAD
    assert database_stretch(scaled, F) == "ends"


@pytest.mark.parametrize(("name", "stretch"), [("horse", "path"), ("hand", "ends")])
def test_auto_picks_path_for_one_horse_and_ends_for_many_hands(name, stretch):
    db = ingest(real_database(name))
    assert database_stretch(db.X, db.F) == stretch


def test_a_product_takes_a_symmetric_matrix_as_views_of_its_six_entries():
    rng = np.random.default_rng(1)
    A, B = rng.normal(size=(2, 7, 3, 3))
    S = np.swapaxes(B, 1, 2) @ B + np.eye(3)  # symmetric positive definite
    six = entries(S)[UPPER]
    product = multiply_entries(entries(A), [six[i] for i in SYMMETRIC])
    np.testing.assert_allclose(matrices(product), A @ S, atol=1e-12)
    np.testing.assert_allclose(
        _determinant_power(_determinant([six[i] for i in SYMMETRIC]), -1 / 3),
        np.linalg.det(S) ** (-1 / 3),
        rtol=1e-12,
    )


def test_a_face_degenerate_in_the_target_leaves_the_path_stretch_finite():
    X, F, labels = bent_tubes(m=10, seed=4)
    X = X.copy()
    a, b, _ = F[5]
    X[7, a] = X[7, b]  # face 5 has no area in the target
    parts, _ = _prepared(X, F, labels)
    paths = _paths(X, labels, 2, 7)
    frames = parts.frames(paths, np.array([0.5, 1.0 - 1e-12]), stretch="path")
    assert np.isfinite(frames).all()
    np.testing.assert_allclose(frames[1], X[7], atol=1e-6)


def _with_synthesized(parts, synthesized):
    return GradientParts.prepare(
        parts.X, parts.F, parts.labels, parts.dominant, parts.ordering, synthesized
    )


@pytest.mark.parametrize("stretch", ["ends", "path"])
def test_a_synthesized_shape_lends_no_maps_but_its_place_on_the_path(stretch):
    X, F, labels = bent_tubes(m=12, seed=8)
    parts, seg = _prepared(X, F, labels)
    paths = _paths(X, labels, 0, 11)
    k = max(range(seg.part_count), key=lambda k: len(paths[k]))
    assert len(paths[k]) >= 4  # a path with at least two inner shapes
    path = paths[k]
    synthesized = np.zeros(len(X), dtype=bool)
    synthesized[path[1]] = True  # the first inner shape: measured on both sides
    measured_curves, *_ = parts.controls(paths, stretch)
    curves, *_ = _with_synthesized(parts, synthesized).controls(paths, stretch)
    vertices = labels == k
    before, here, after = (X[path[i]][vertices] for i in range(3))
    w = np.linalg.norm(here - before) / (
        np.linalg.norm(here - before) + np.linalg.norm(after - here)
    )
    between = (1 - w) * measured_curves[k][..., 0] + w * measured_curves[k][..., 2]
    np.testing.assert_allclose(curves[k][..., 1], between, atol=1e-12)
    # Its measured neighbours and every other part keep their own maps.
    np.testing.assert_array_equal(
        np.delete(curves[k], 1, axis=-1), np.delete(measured_curves[k], 1, axis=-1)
    )
    for j in set(range(seg.part_count)) - {k}:
        if path[1] not in paths[j]:
            np.testing.assert_array_equal(curves[j], measured_curves[j])


def test_synthesized_shapes_still_say_which_way_round_a_part_turns():
    # The database holds only the two ends of a 270-degree twist; the poses in
    # between are synthesized. Their maps are not blended, yet the chain of
    # their small steps still turns the part the long way round.
    X, F, labels = twisting_tubes(turn=1.5 * np.pi, m=7)
    parts, _ = _prepared(X, F, labels)
    paths = _paths(X, labels, 0, 6)
    assert len(paths[1]) > 2
    synthesized = np.zeros(len(X), dtype=bool)
    synthesized[1:6] = True
    frames = _with_synthesized(parts, synthesized).frames(paths, np.array([0.5]))
    end = np.flatnonzero(np.isclose(X[0][:, 2], 3.0))
    a = np.arctan2(frames[0][end, 1], frames[0][end, 0]) - np.arctan2(
        X[0][end, 1], X[0][end, 0]
    )
    assert abs(np.degrees(np.angle(np.exp(1j * a).mean())) - 135.0) < 10.0


def test_synthesized_shapes_off_the_path_or_at_its_ends_change_nothing():
    X, F, labels = bent_tubes(m=12, seed=8)
    parts, _ = _prepared(X, F, labels)
    paths = _paths(X, labels, 0, 11)
    alphas = np.linspace(0, 1, 5)
    off_path = np.ones(len(X), dtype=bool)
    off_path[[s for path in paths for s in path]] = False
    ends = np.zeros(len(X), dtype=bool)
    ends[[0, 11]] = True  # the query's own ends lend their maps
    assert off_path.any()
    for synthesized in (off_path, ends):
        marked = _with_synthesized(parts, synthesized)
        for stretch in ("ends", "path"):
            np.testing.assert_array_equal(
                marked.frames(paths, alphas, stretch),
                parts.frames(paths, alphas, stretch),
            )


def test_a_synthesized_mask_must_be_one_bool_per_shape():
    X, F, labels = bent_tubes(m=6, seed=8)
    parts, _ = _prepared(X, F, labels)
    for mask in (np.zeros(5, dtype=bool), np.array([2, 3]), np.zeros(6, dtype=int)):
        with pytest.raises(PartmorphError, match="synthesized shapes must be"):
            _with_synthesized(parts, mask)


@pytest.mark.parametrize("stretch", ["ends", "path"])
def test_a_rerouted_pair_solves_as_the_frames_of_its_paths(stretch):
    X, F, labels = bent_tubes(m=12, seed=3)
    parts, _ = _prepared(X, F, labels)
    paths = _paths(X, labels, 1, 10)
    j = next(j for j in range(12) if j not in paths[2])
    via = _paths(X, labels, 1, j)[2] + _paths(X, labels, j, 10)[2][1:]
    rerouted = [*paths[:2], via, *paths[3:]]
    assert via != paths[2]
    alphas = np.linspace(0, 1, 5)
    pair = parts.rerouted(parts.pair(paths, stretch), 2, via)
    frames = parts.frames(rerouted, alphas, stretch, progress="length")
    assert pair.paths == tuple(map(tuple, rerouted))
    assert np.array_equal(parts.solve(pair, alphas[1:-1], "length"), frames[1:-1])
    given = parts.frames(rerouted, alphas, stretch, progress="length", pair=pair)
    assert np.array_equal(given, frames)
    with pytest.raises(PartmorphError, match="prepared pair is of other paths"):
        parts.frames(paths, alphas, stretch, pair=pair)
