import json
import warnings

import numpy as np
import pytest
import yaml
from conftest import bent_tubes

from partmorph.errors import PartmorphError
from partmorph.geometry import face_areas
from partmorph.io.artifacts import load_artifact, save_artifact
from partmorph.io.labels import read_label_file
from partmorph.segmentation import (
    Segmentation,
    face_parts,
    rigid_segmentation,
    segmentation_from_labels,
    vertices_by_part,
)
from partmorph.segmentation import label_agreement as agreement


def test_rigid_segmentation_recovers_rigid_segments():
    X, F, truth = bent_tubes(m=10, seed=1)
    labels = rigid_segmentation(X, F, 3)
    assert agreement(labels, truth) > 0.95
    assert agreement(truth, labels) > 0.95
    # Deterministic, and part 0 is the largest.
    assert np.array_equal(labels, rigid_segmentation(X, F, 3))
    sizes = np.bincount(labels)
    assert len(sizes) == 3 and sizes.argmax() == 0


def test_zero_area_faces_weigh_nothing_and_raise_no_warning():
    X, F, truth = bent_tubes(m=10, seed=1)
    # One vertex on its neighbour in every shape: the two faces on their
    # edge have no area, and Ward's cost of joining them was 0 / 0.
    a, b = F[len(F) // 2, :2]
    X = X.copy()
    X[:, b] = X[:, a]
    assert (face_areas(X[0], F) == 0).sum() == 2
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        labels = rigid_segmentation(X, F, 3)
    assert agreement(labels, truth) > 0.95
    assert agreement(truth, labels) > 0.95


def test_rigid_segmentation_ignores_global_motion():
    X, F, truth = bent_tubes(m=10, seed=1)
    rng = np.random.default_rng(2)
    angle = rng.uniform(0, 2 * np.pi, size=10)
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros((10, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1
    moved = np.einsum("mij,mnj->mni", R, X) + rng.normal(size=(10, 1, 3))
    assert np.array_equal(rigid_segmentation(moved, F, 3), rigid_segmentation(X, F, 3))


def test_impossible_part_counts_are_refused():
    X, F, _ = bent_tubes(m=3)
    with pytest.raises(PartmorphError, match="cannot segment into 100000 parts"):
        rigid_segmentation(X, F, 100000)
    with pytest.raises(PartmorphError, match="cannot segment into 0 parts"):
        rigid_segmentation(X, F, 0)


def test_adjacency_interfaces_and_dominant_part():
    X, F, truth = bent_tubes(m=3)
    seg = segmentation_from_labels(truth, X[0], F, ("low", "mid", "high"))
    assert seg.adjacency.tolist() == [[0, 1], [1, 2]]
    # The interface between low and mid holds the two rings of 12 vertices
    # on either side of the cut.
    I = seg.interface(0)
    assert np.bincount(truth[I]).tolist() == [12, 12]
    # The open ends leave the middle segment the largest area.
    assert seg.part_names[seg.dominant] == "mid"
    named = segmentation_from_labels(truth, X[0], F, ("low", "mid", "high"), "high")
    assert named.dominant == 2
    with pytest.raises(PartmorphError, match="unknown dominant part 'head'"):
        segmentation_from_labels(truth, X[0], F, ("low", "mid", "high"), "head")


def test_a_dominant_part_that_spans_no_plane_is_refused():
    # The shapes are aligned on it: on one vertex, or on a line, the
    # rotation is undefined (it once went through, frames visibly turned).
    X, F, truth = bent_tubes(m=3)
    labels = truth.copy()
    labels[0] = 3  # a part of one vertex, named the dominant one
    with pytest.raises(PartmorphError, match=r"'part3' \(1 vertex\) does not span"):
        segmentation_from_labels(labels, X[0], F, dominant="part3")
    line = X[0].copy()
    line[truth == 1] *= [0, 0, 1]  # the middle part's vertices on the z axis
    with pytest.raises(PartmorphError, match=r"'part1' \(\d+ vertices\) does not"):
        segmentation_from_labels(truth, line, F, dominant="part1")
    assert segmentation_from_labels(labels, X[0], F, dominant="part1").dominant == 1


def test_labels_that_are_not_one_integer_per_vertex_are_refused():
    X, F, truth = bent_tubes(m=3)
    cases = [
        (truth + 0.5, r"one integer per vertex \(\d+,\), got float64"),
        (truth[:-1], r"one integer per vertex \(\d+,\), got int64 of shape"),
        (truth[:, None], r"one integer per vertex"),
        (truth - 1, r"must not be negative, got -1"),
    ]
    for labels, message in cases:
        with pytest.raises(PartmorphError, match=message):
            segmentation_from_labels(labels, X[0], F)


def test_segmentation_artifact_round_trips(tmp_path):
    X, F, truth = bent_tubes(m=3)
    seg = segmentation_from_labels(truth, X[0], F)
    save_artifact(tmp_path / "s.npz", seg)
    back = load_artifact(tmp_path / "s.npz", Segmentation)
    assert np.array_equal(back.labels, seg.labels)
    assert back.part_names == seg.part_names and back.dominant == seg.dominant
    assert np.array_equal(back.interface(1), seg.interface(1))


def test_label_files_in_every_format(tmp_path):
    labels = np.array([3, 3, 7, 7, 7, 9])
    (tmp_path / "l.txt").write_text("\n".join(map(str, labels)))
    found, names = read_label_file(tmp_path / "l.txt", 6)
    assert found.tolist() == [0, 0, 1, 1, 1, 2] and names == ("part3", "part7", "part9")
    parts = {"torso": [0, 1], "arm": [2, 3, 4], "hand": [5]}
    (tmp_path / "l.json").write_text(json.dumps(parts))
    (tmp_path / "l.yaml").write_text(yaml.safe_dump(parts, sort_keys=False))
    for name in ("l.json", "l.yaml"):
        found, names = read_label_file(tmp_path / name, 6)
        assert found.tolist() == [0, 0, 1, 1, 1, 2]
        assert names == ("torso", "arm", "hand")


@pytest.mark.parametrize(
    "content, suffix, message",
    [
        ("0 1 1", ".txt", "has 3 labels but the meshes have 6"),
        ("0 1 x 1 1 1", ".txt", "one integer label per vertex"),
        ('{"a": [0, 1, 2], "b": [3, 4]}', ".json", "1 vertices belong to no part"),
        ('{"a": [0, 1, 2], "b": [2, 3, 4, 5]}', ".json", "repeats vertices"),
        (
            '{"a": [0, 1, 2, 1], "b": [3, 4, 5]}',
            ".json",
            "part 'a' lists vertex 1 more than once",
        ),
        ('{"a": [0, 1, 2, 3, 4, 9]}', ".json", "outside 0..5"),
        ("[1, 2", ".json", "not valid JSON/YAML"),
    ],
)
def test_bad_label_files_are_refused(tmp_path, content, suffix, message):
    path = tmp_path / f"labels{suffix}"
    path.write_text(content)
    with pytest.raises(PartmorphError, match=message):
        read_label_file(path, 6)


# Nine levels of nine aliases: 378 bytes that stand for 9**9 indices.
ALIAS_BOMB = "a: &a [0, 0, 0, 0, 0, 0, 0, 0, 0]\n" + "".join(
    f"{chr(c + 1)}: &{chr(c + 1)} [{', '.join(['*' + chr(c)] * 9)}]\n"
    for c in range(ord("a"), ord("i"))
)
HOSTILE_LABELS = {
    "non-utf8": (b"0 1 \xff\xfe 1 1", ".txt", r"labels.txt: not UTF-8 text \(byte 4\)"),
    "20-digit": (
        b"12345678901234567890\n" * 6,
        ".txt",
        "one integer label per vertex",
    ),
    "ragged": (b'{"a": [0, [1, 2]], "b": [3, 4, 5]}', ".json", "'a' needs a non-empty"),
    "float": (b'{"a": [0, 1.5, 2], "b": [3, 4, 5]}', ".json", "list of integer vertex"),
    "bool": (b'{"a": [true, 0, 2, 3, 4, 5]}', ".json", "part 'a' needs a non-empty"),
    "json-twice": (
        b'{"a": [0, 1, 2], "a": [3, 4, 5]}',
        ".json",
        "two parts are named 'a'",
    ),
    "yaml-1-'1'": (
        b"1: [0, 1, 2]\n'1': [3, 4, 5]\n",
        ".yaml",
        "two parts are named '1'",
    ),
    "yaml-null": (b"~: [0, 1, 2]\nb: [3, 4, 5]\n", ".yaml", r"no name \(None\)"),
    "json-empty": (b'{"": [0, 1, 2], "b": [3, 4, 5]}', ".json", r"no name \(''\)"),
    "yaml-blank": (b"' ': [0, 1, 2]\nb: [3, 4, 5]\n", ".yaml", "a part has no name"),
    "alias": (b"a: [&z 0, *z, 1, 2]\nb: [3, 4, 5]\n", ".yaml", "line 1: YAML aliases"),
    "alias-bomb": (ALIAS_BOMB.encode(), ".yaml", "line 2: YAML aliases .* not allowed"),
    "one-line": (b"a: [0, 1\nb: 2", ".yaml", r"not valid JSON/YAML \([^\n]*\)$"),
    "deep": (b"[" * 100_000, ".json", "nested too deeply"),
}


@pytest.mark.parametrize(
    "content, suffix, message", HOSTILE_LABELS.values(), ids=HOSTILE_LABELS
)
def test_hostile_label_files_are_refused(tmp_path, content, suffix, message):
    path = tmp_path / f"labels{suffix}"
    path.write_bytes(content)
    with pytest.raises(PartmorphError, match=message):
        read_label_file(path, 6)


@pytest.mark.parametrize("kind", ["humanoid", "hand"])
def test_rigid_segmentation_recovers_the_synthetic_ground_truth(kind):
    from partmorph.synthetic import articulated_family

    family = articulated_family(kind, shapes=16)
    K = len(family.part_names)
    labels = rigid_segmentation(family.X, family.F, K)
    assert len(np.unique(labels)) == K
    assert agreement(labels, family.labels) > 0.9
    assert agreement(family.labels, labels) > 0.9


def test_stray_pieces_join_a_neighbouring_part_and_parts_stay_whole():
    from partmorph.geometry import mesh_edges
    from partmorph.segmentation import _connected_parts

    X, F, truth = bent_tubes(m=3)
    labels = truth.copy()
    rings = np.arange(X.shape[1]).reshape(24, 12)
    labels[rings[20]] = 0  # a ring of part 2 wrongly in part 0, far from it
    fixed = _connected_parts(labels, mesh_edges(F), X.shape[1])
    assert np.array_equal(fixed, truth)  # the stray ring goes back to part 2


def test_a_face_belongs_to_the_part_of_most_of_its_vertices():
    labels = np.array([0, 0, 1, 1, 2])
    F = np.array([[0, 1, 2], [2, 0, 3], [4, 2, 3], [0, 2, 4]])
    assert face_parts(F, labels).tolist() == [0, 1, 1, 0]  # all differ: the first


def test_vertices_by_part_lists_each_part_in_vertex_order():
    labels = np.random.default_rng(8).integers(0, 5, size=200)
    labels[labels == 3] = 4  # part 3 is empty
    order, bounds = vertices_by_part(labels, 6)
    assert len(bounds) == 7 and bounds[0] == 0 and bounds[-1] == 200
    for k in range(6):
        expected = np.flatnonzero(labels == k)
        assert order[bounds[k] : bounds[k + 1]].tolist() == expected.tolist()
