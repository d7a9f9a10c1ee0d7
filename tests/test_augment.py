import numpy as np
import pytest
import yaml
from conftest import ROOT, bent_tubes

from partmorph.augment import (
    MEASURES,
    Sample,
    TooFewSamples,
    admission_count,
    augmentation_pairs,
    augmented_shapes,
    evaluation_pairs,
    lowest_volume_change,
    random_pairs,
    sample_alphas,
    sample_measure,
    sample_name,
    scored_samples,
)
from partmorph.errors import PartmorphError
from partmorph.io.database import Database, ingest, write_database
from partmorph.metrics import volume_change, volume_changes


def test_augmentation_pairs_are_distinct_unordered_and_seeded():
    pairs = augmentation_pairs(12, 66, seed=4)  # every unordered pair of 12
    assert len(set(pairs)) == 66 and all(s < t for s, t in pairs)
    assert augmentation_pairs(12, 10, seed=4) == augmentation_pairs(12, 10, seed=4)
    assert augmentation_pairs(12, 10, seed=4) != augmentation_pairs(12, 10, seed=5)
    with pytest.raises(PartmorphError, match="at most 66"):
        augmentation_pairs(12, 67, seed=0)


def test_sample_alphas_lie_strictly_inside():
    np.testing.assert_allclose(sample_alphas(3), [0.25, 0.5, 0.75])
    assert sample_alphas(10).min() > 0 and sample_alphas(10).max() < 1
    with pytest.raises(PartmorphError, match="at least one sample"):
        sample_alphas(0)


def test_admission_defaults_to_the_papers_growth():
    assert 71 + admission_count(71, 1000) == 200  # SCAPE -> SCAPE-A
    assert admission_count(71, 1000, count=5) == 5
    assert admission_count(71, 1000, fraction=0.1) == 100
    with pytest.raises(PartmorphError, match="not both"):
        admission_count(71, 1000, count=5, fraction=0.1)
    with pytest.raises(PartmorphError, match="admit 1001 samples: 1000 were scored"):
        admission_count(71, 1000, count=1001)
    growth = r"admit 129 samples \(the paper's growth, 71 -> 200, of 71 shapes\): 10 "
    with pytest.raises(TooFewSamples, match=growth):
        admission_count(71, 10)
    with pytest.raises(PartmorphError, match="admits no sample: 0.01 of the 10 scored"):
        admission_count(71, 10, fraction=0.01)
    with pytest.raises(PartmorphError, match=r"\(0, 1\]"):
        admission_count(71, 1000, fraction=1.5)


def test_lowest_volume_change_ranks_by_the_change_then_pair_then_alpha():
    # V in different units (as from two tetrahedralizations): the absolute
    # change decides, not V.
    samples = [
        Sample("b", "c", 0.5, V=3.0, V_lerp=3.0, P=0.0, change=3.0),
        Sample("a", "c", 0.75, V=1.0, V_lerp=1.0, P=0.0, change=1.0),
        Sample("a", "c", 0.25, V=1.0, V_lerp=1.0, P=0.0, change=1.0),
        Sample("a", "b", 0.5, V=0.5, V_lerp=0.5, P=0.0, change=2.0),
    ]
    best = lowest_volume_change(samples, 3)
    assert [(s.source, s.target, s.alpha) for s in best] == [
        ("a", "c", 0.25), ("a", "c", 0.75), ("a", "b", 0.5),
    ]  # fmt: skip
    with pytest.raises(PartmorphError, match="non-finite"):
        lowest_volume_change([Sample("a", "b", 0.5, 1.0, 1.0, 0.0, float("nan"))], 1)


def test_samples_are_ranked_by_the_chosen_volume_change_in_its_unit():
    # A pair of unlike volumes (9 and 11): at alpha 1/4 the sample's volume
    # 9.5 is on the straight line, 0.5 from it at alpha 3/4 (10); against
    # the mean (10) it is the other way round.
    source, target, unit = 9.0, 11.0, 0.5
    volumes = np.array([9.5, 10.0])
    alphas = np.array([0.25, 0.75])
    V = volume_changes(volumes, source, target, unit)
    V_lerp = volume_changes(volumes, source, target, unit, alphas)
    pair = {
        "source": "a",
        "target": "b",
        "unit": unit,
        "samples": [
            {"alpha": a, "V": v, "V_lerp": vl, "P": 0.1 * i}
            for i, (a, v, vl) in enumerate(zip(alphas, V, V_lerp, strict=True))
        ],
    }
    by_lerp = scored_samples(pair, "V_lerp")
    assert [s.change for s in by_lerp] == [0.0, 0.5]
    assert [s.V for s in by_lerp] == [1.0, 0.0] and by_lerp[1].P == 0.1
    assert lowest_volume_change(by_lerp, 1)[0].alpha == 0.25
    by_mean = scored_samples(pair, "V")
    assert [s.change for s in by_mean] == [0.5, 0.0]
    assert lowest_volume_change(by_mean, 1)[0].alpha == 0.75
    with pytest.raises(
        PartmorphError, match="unknown measure 'P'; choose one of V_lerp, V"
    ):
        scored_samples(pair, "P")


def test_auto_ranks_one_subject_by_v_and_several_by_v_lerp():
    assert sample_measure("auto", one_subject=True) == "V"
    assert sample_measure("auto", one_subject=False) == "V_lerp"
    for measure in MEASURES:
        for one in (True, False):
            assert sample_measure(measure, one) == measure
    with pytest.raises(PartmorphError, match="unknown rank 'P'; choose one of auto"):
        sample_measure("P", True)


def test_augmented_shapes_append_the_admitted_samples(tmp_path):
    X, F, _ = bent_tubes(m=4, seed=1)
    db = Database(X, F, ("s0", "s1", "s2", "s3"))
    alphas = sample_alphas(3)
    frames = {("s0", "s2"): (alphas, 0.5 * (X[0] + X[2]) + alphas[:, None, None])}
    admitted = [Sample("s0", "s2", alphas[2], 1.0, 1.0, 0.0, 1.0)]
    # s3 is itself a sample of an earlier augmentation: it stays synthesized.
    X_out, names, synthesized = augmented_shapes(X, db.names, admitted, frames, ["s3"])
    out = Database(X_out, F, names, synthesized)
    assert out.names == (*db.names, sample_name("s0", "s2", alphas[2]))
    assert out.names[-1] == "s0+s2+a7500"
    assert out.synthesized == ("s3", "s0+s2+a7500")
    assert np.array_equal(out.X[-1], frames[("s0", "s2")][1][2])
    # Written out, it re-ingests bit for bit, in natural name order: the
    # sample right after its source.
    back = ingest(write_database(out, tmp_path / "db"))
    assert back.names == ("s0", "s0+s2+a7500", "s1", "s2", "s3")
    for name in out.names:
        assert np.array_equal(back.X[back.index(name)], out.X[out.index(name)])
    with pytest.raises(PartmorphError, match="no sample at alpha 0.3"):
        augmented_shapes(
            X, db.names, [Sample("s0", "s2", 0.3, 1.0, 1.0, 0.0, 1.0)], frames
        )
    broken = {("s0", "s2"): (alphas, np.full_like(frames[("s0", "s2")][1], np.nan))}
    X_broken, names, _ = augmented_shapes(X, db.names, admitted, broken)
    with pytest.raises(PartmorphError, match="non-finite"):
        Database(X_broken, F, names)


def test_random_pairs_redraw_only_the_excluded():
    plain = random_pairs(10, 20, seed=3)
    excluded = plain[:4] + [(t, s) for s, t in plain[:4]]
    pairs = random_pairs(10, 20, seed=3, exclude=excluded)
    assert len(set(pairs)) == 20 and not set(pairs) & set(excluded)
    assert pairs[:16] == [p for p in plain if p not in excluded]
    assert random_pairs(10, 20, seed=3, exclude=[]) == plain
    with pytest.raises(PartmorphError, match="at most 89"):
        random_pairs(10, 90, seed=0, exclude=[(0, 1)])


def test_volume_changes_are_the_terms_of_V():
    volumes = np.array([0.9, 1.1, 1.4])
    terms = volume_changes(volumes, 1.0, 1.2, 0.01)
    np.testing.assert_allclose(terms, [20.0, 0.0, 30.0])
    assert volume_change(volumes, 1.0, 1.2, 0.01) == pytest.approx(terms.mean())


def test_evaluation_pairs_never_hold_an_augmentation_pair_either_way():
    augmentation = augmentation_pairs(10, 20, 3)
    pairs = evaluation_pairs(10, 30, 0, augmentation)
    assert len(set(pairs)) == 30
    banned = {p for s, t in augmentation for p in ((s, t), (t, s))}
    assert not set(pairs) & banned
    # Without augmentation they are the plain seeded random pairs; the count
    # is capped at all the ordered pairs there are.
    assert evaluation_pairs(10, 5, 0) == random_pairs(10, 5, 0)
    assert len(evaluation_pairs(4, 100, 0, [(0, 1)])) == 4 * 3 - 2


def test_the_default_configs_augmentation_leaves_its_evaluation_pairs_alone():
    # As config/config.yaml and the README say: its augmentation pairs,
    # excluded from the evaluation, happen to hold none of the 3 drawn.
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    shapes = config["database"]["generate"]["shapes"]
    evaluate, augment = config["evaluate"], config["augment"]
    excluded = augmentation_pairs(shapes, augment["pairs"], augment["seed"])
    drawn = evaluation_pairs(shapes, evaluate["pairs"], evaluate["seed"])
    assert (
        evaluation_pairs(shapes, evaluate["pairs"], evaluate["seed"], excluded) == drawn
    )
