import numpy as np
import pytest
from conftest import bent_tubes

from partmorph.align import rigid_alignment
from partmorph.errors import PartmorphError
from partmorph.graphs import edge_weights
from partmorph.io.artifacts import save_artifact
from partmorph.io.database import Database
from partmorph.query import Query
from partmorph.segmentation import rigid_segmentation, segmentation_from_labels
from partmorph.workflow.pipeline import build_pipeline, database_segmentation


def _database(m=10, seed=4):
    X, F, labels = bent_tubes(m=m, seed=seed)
    # Each pose somewhere else: the alignment has work to do.
    rng = np.random.default_rng(seed)
    X = X + rng.normal(scale=3.0, size=(m, 1, 3))
    return Database(X, F, tuple(f"s{i}" for i in range(m))), labels


@pytest.mark.parametrize("reference", [0, 3])
def test_the_pipeline_is_its_stages_on_one_reference(reference):
    db, _ = _database()
    pipeline = build_pipeline(db, reference, parts=3)
    # The stages written out: the parts' areas and the alignment on `reference`.
    labels = rigid_segmentation(db.X, db.F, 3)
    seg = segmentation_from_labels(labels, db.X[reference], db.F)
    dominant = np.flatnonzero(labels == seg.dominant)
    X, R, t = rigid_alignment(db.X, dominant, reference)
    assert np.array_equal(pipeline.segmentation.labels, labels)
    assert pipeline.segmentation.dominant == seg.dominant
    assert np.array_equal(pipeline.aligned.X, X)
    assert np.array_equal(pipeline.aligned.X[reference], db.X[reference])
    assert np.array_equal(pipeline.R, R) and np.array_equal(pipeline.t, t)
    assert pipeline.reference == reference
    assert np.array_equal(pipeline.graphs.W, edge_weights(X, labels))
    assert pipeline.interpolator.X is pipeline.aligned.X
    frames = pipeline.interpolator.interpolate(1, 8, [0.0, 1.0], Query("paper"))
    assert np.array_equal(frames.frames[0], X[1])


def test_parts_come_from_labels_a_label_file_or_an_origin(tmp_path):
    db, truth = _database()
    given = database_segmentation(db, 0, labels=truth, dominant="part1")
    assert np.array_equal(given.labels, truth)
    assert given.part_names[given.dominant] == "part1"
    path = tmp_path / "labels.txt"
    path.write_text(" ".join(map(str, truth)))
    read = database_segmentation(db, 0, labels=path)
    assert np.array_equal(read.labels, truth)
    # An origin's parts are kept as they are, its dominant part too.
    save_artifact(tmp_path / "segmentation.npz", given)
    inherited = database_segmentation(
        db, 0, parts=2, labels=path, inherit=tmp_path / "segmentation.npz"
    )
    assert np.array_equal(inherited.labels, truth)
    assert inherited.dominant == given.dominant
    assert inherited.part_names == given.part_names
    small, _ = _database()
    small = Database(small.X[:, :-1], small.F[(small.F < small.X.shape[1] - 1).all(1)],
                     small.names)  # fmt: skip
    with pytest.raises(PartmorphError, match="segmentation.npz: .* labels for"):
        database_segmentation(small, 0, inherit=tmp_path / "segmentation.npz")


def test_the_synthesized_shapes_reach_the_method_parts():
    db, labels = _database()
    marked = Database(db.X, db.F, db.names, db.names[2:4])
    pipeline = build_pipeline(marked, 0, labels=labels)
    assert pipeline.aligned.synthesized == db.names[2:4]
    np.testing.assert_array_equal(
        pipeline.interpolator.gradient.synthesized, marked.synthesized_mask
    )


def test_without_graphs_only_the_methods_that_take_no_path_run():
    db, labels = _database()
    weighed = build_pipeline(db, 0, labels=labels)
    bare = build_pipeline(db, 0, labels=labels, graphs=False)
    assert bare.graphs is None and bare.weights_ms is None
    alphas = np.linspace(0.0, 1.0, 4)
    for method in ("linear", "arap"):
        with_graphs = weighed.interpolator.interpolate(1, 8, alphas, Query(method))
        without = bare.interpolator.interpolate(1, 8, alphas, Query(method))
        np.testing.assert_array_equal(without.frames, with_graphs.frames)
    for method in ("parts", "paper", "whole"):
        with pytest.raises(PartmorphError, match=f"'{method}' walks the graphs"):
            bare.interpolator.interpolate(1, 8, alphas, Query(method))
