import re

import numpy as np
import pytest
import trimesh

from partmorph.errors import PartmorphError
from partmorph.geometry import close_boundaries, face_areas
from partmorph.io.artifacts import DiskCache
from partmorph.metrics import (
    MAX_FAN_AREA,
    enclosed_volume,
    measure_frame,
    score_sequence,
    self_intersection_percent,
    tetwild_volume,
    volume_change,
    volume_changes,
)


def _box(scale=1.0):
    mesh = trimesh.creation.box(extents=(2.0 * scale, 1.0 * scale, 1.0 * scale))
    return np.asarray(mesh.vertices), np.asarray(mesh.faces, dtype=np.int64)


def _sphere(radius=1.0, center=(0.0, 0.0, 0.0)):
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=radius)
    return np.asarray(mesh.vertices) + center, np.asarray(mesh.faces, dtype=np.int64)


def test_volume_change_by_hand():
    # vol* = (2 + 2) / 2 = 2; frames 2, 1.5 (a shrunk frame), 2.5; a = 0.25:
    # V = (0 + 0.5 + 0.5) / 3 / 0.25 = 4/3.
    assert volume_change(np.array([2.0, 1.5, 2.5]), 2.0, 2.0, 0.25) == pytest.approx(
        4 / 3
    )


def test_box_sequence_with_a_shrunk_frame(tmp_path):
    V, F = _box()
    frames = np.stack([V, 0.5 * V, V])  # the middle frame has 1/8 the volume
    for backend in ("fast", "tetwild"):
        scores = score_sequence(V, V, frames, F, backend, DiskCache(tmp_path))
        volumes = [f["volume"] for f in scores["frames"]]
        np.testing.assert_allclose(volumes, [2.0, 0.25, 2.0], rtol=1e-6)
        assert scores["V"] == pytest.approx((2.0 - 0.25) / 3 / scores["unit"], rel=1e-6)
        # Equal ends: the interpolated volume is their mean, V_lerp is V.
        assert scores["V_lerp"] == pytest.approx(scores["V"], rel=1e-12)
        assert [f["alpha"] for f in scores["frames"]] == [0.25, 0.5, 0.75]
        assert scores["P"] == 0.0 and scores["source_P"] == 0.0


def test_a_sequence_that_cannot_be_scored_is_refused_naming_the_mesh():
    # A NaN frame scored V = nan and P = 0; a short one failed inside numpy.
    V, F = _box()
    nan = V.copy()
    nan[5, 1] = np.nan
    cases = [
        ((V, V, [V, nan], F), r"frame 2: non-finite coordinates \(NaN or inf\) at "
         "vertex 5"),
        ((V, V[:-1], [V], F), r"target: vertices of shape \(7, 3\), not the "
         r"source's \(8, 3\)"),
        ((V, V, [V], F + 1), r"face indices outside the 8 vertices 0..7"),
        ((V, V, [V], F[:, :2]), r"faces must be \(f, 3\) indices, got shape \(12, 2\)"),
    ]  # fmt: skip
    for args, message in cases:
        with pytest.raises(PartmorphError, match=message):
            score_sequence(*args)
    with pytest.raises(PartmorphError, match="unit mesh: non-finite"):
        score_sequence(V, V, [V], F, unit_mesh=nan)


def test_fast_and_tetwild_volumes_agree_on_a_closed_mesh(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    V, F = _sphere()
    exact = enclosed_volume(V, F)
    total, mean, count = tetwild_volume(V, F, DiskCache(tmp_path))
    assert count > 100 and mean > 0
    assert total == pytest.approx(exact, rel=2e-3)
    assert tetwild_volume(V, F, DiskCache(tmp_path)) == (total, mean, count)  # cached
    assert not list(tmp_path.glob("*.stl"))  # fTetWild's scratch file stays out


@pytest.mark.parametrize("scale", [1e-8, 1e4])
def test_tetwild_volume_scales_with_the_mesh(tmp_path, monkeypatch, scale):
    # fTetWild crashed (a segmentation fault) on small meshes.
    monkeypatch.chdir(tmp_path)
    V, F = _sphere()
    total, mean, count = tetwild_volume(V * scale + 3 * scale, F)
    assert count > 100
    assert total == pytest.approx(enclosed_volume(V, F) * scale**3, rel=2e-3)
    with pytest.raises(PartmorphError, match="no extent"):
        tetwild_volume(0 * V + 1, F)
    V[0, 0] = np.nan
    with pytest.raises(PartmorphError, match="non-finite coordinates"):
        tetwild_volume(V, F)


def test_overlapping_spheres_count_their_union_once():
    V1, F1 = _sphere()
    V2, F2 = _sphere(center=(1.0, 0.0, 0.0))
    V = np.concatenate([V1, V2])
    F = np.concatenate([F1, F2 + len(V1)])
    single = enclosed_volume(V1, F1)
    union = enclosed_volume(V, F)
    assert single < union < 2 * single - 0.1  # the lens is counted once


def test_self_intersection_is_zero_on_a_sphere_and_positive_on_two():
    V, F = _sphere()
    assert self_intersection_percent(V, F) == 0.0
    V2, F2 = _sphere(center=(1.0, 0.0, 0.0))
    both = self_intersection_percent(
        np.concatenate([V, V2]), np.concatenate([F, F2 + len(V)])
    )
    assert 0.0 < both < 50.0


def test_an_open_mesh_is_closed_before_measuring():
    V, F = _box()
    open_faces = F[1:]  # remove one triangle: a hole with 3 boundary edges
    closed_V, closed_F = close_boundaries(V, open_faces)
    assert len(closed_V) == len(V) + 1 and len(closed_F) == len(F) - 1 + 3
    assert trimesh.Trimesh(closed_V, closed_F, process=False).is_watertight
    assert enclosed_volume(V, open_faces) == pytest.approx(2.0)


def test_v_lerp_measures_against_the_interpolated_volume():
    # Volumes that go straight from the source's to the target's are no
    # change for V_lerp, but are for the paper's V (against their mean).
    alphas = np.array([0.25, 0.5, 0.75])
    volumes = (1 - alphas) * 2.0 + alphas * 4.0
    assert volume_change(volumes, 2.0, 4.0, 0.5, alphas) == 0.0
    assert volume_change(volumes, 2.0, 4.0, 0.5) == pytest.approx(
        (0.5 + 0.0 + 0.5) / 3 / 0.5
    )
    # By hand, off the line: |2.5 - 2.0| / 0.5 at alpha 0.
    assert volume_changes(
        np.array([2.0]), 2.0, 4.0, 0.5, np.array([0.25])
    ) == pytest.approx([1.0])


def _ellipsoid():
    # Unlike a sphere or a box, fTetWild keeps almost nothing of it inside out.
    V, F = _sphere()
    return V * [1.0, 0.3, 0.2], F


@pytest.mark.parametrize("backend", ["fast", "tetwild"])
def test_an_inside_out_sequence_scores_like_the_upright_one(tmp_path, backend):
    V, F = _ellipsoid()
    frames = np.stack([1.1 * V, 1.05 * V])
    upright = score_sequence(V, 1.2 * V, frames, F, backend, DiskCache(tmp_path))
    flipped = score_sequence(
        V, 1.2 * V, frames, F[:, ::-1], backend, DiskCache(tmp_path)
    )
    # fTetWild sees the same outward surface: the same (cached) tetrahedra.
    assert flipped["unit"] == upright["unit"]
    assert flipped["V"] == pytest.approx(upright["V"], rel=1e-12)
    assert flipped["V_lerp"] == pytest.approx(upright["V_lerp"], rel=1e-12)
    assert upright["warnings"] == []
    inside_out = "inside-out surface: measured reoriented"
    assert flipped["source_warnings"] == flipped["target_warnings"] == [inside_out]
    assert flipped["warnings"][:2] == [f"source: {inside_out}", f"target: {inside_out}"]
    assert flipped["warnings"][2] == f"frame 1 (alpha 0.333): {inside_out}"
    assert all(f["warnings"] == [inside_out] for f in flipped["frames"])


def test_holes_beyond_small_simple_ones_are_warned_about():
    V, F = _sphere()
    # One triangle missing: a small simple hole, as the horse's hoof.
    assert measure_frame(V, F[1:])["warnings"] == []
    # Two triangles that share only a vertex: the boundary touches itself.
    shared = np.flatnonzero(np.any(F == F[0, 0], axis=1))
    apart = [f for f in shared[1:] if len(np.intersect1d(F[f], F[0])) == 1]
    touching = measure_frame(V, np.delete(F, [0, apart[0]], axis=0))["warnings"]
    # ... which is warned about though its fans are small (under 1 %).
    assert len(touching) == 1 and re.fullmatch(
        r"open surface: 1 hole closed by fans of 0\.\d\d% of its area, "
        r"its boundary touching itself at 1 vertex",
        touching[0],
    )
    # A large hole: beyond MAX_FAN_AREA of the surface.
    cap = V[:, 2] > 0.8  # the vertices of a cap
    big = F[~np.any(cap[F], axis=1)]
    closed_V, closed_F = close_boundaries(V, big)
    fans = face_areas(closed_V, closed_F[len(big) :]).sum()
    fraction = fans / face_areas(V, big).sum()
    assert fraction > MAX_FAN_AREA
    (warning,) = measure_frame(V, big)["warnings"]
    assert (
        warning == f"open surface: 1 hole closed by fans of {fraction:.2%} of its area"
    )
    scores = score_sequence(V, V, [V], big, cache=None)
    assert scores["source_warnings"] == scores["frames"][0]["warnings"] == [warning]
    assert f"frame 1 (alpha 0.5): {warning}" in scores["warnings"]


def test_the_first_tetrahedralization_cached_is_the_one_every_job_uses(
    tmp_path, monkeypatch
):
    # fTetWild differs from run to run. Two jobs tetrahedralize one mesh at
    # once; the other job caches its result while this one computes: this
    # one returns the other's figures, and leaves only that entry.
    V, F = _box()
    tets = {
        "other": np.array([[0, 1, 2, 4]]),
        "this": np.array([[0, 1, 2, 4], [0, 1, 2, 5]]),
    }
    monkeypatch.setattr(
        "partmorph.metrics._tetrahedra", lambda V_, F_: (V, tets["other"])
    )
    other = tetwild_volume(V, F, DiskCache(tmp_path))
    (entry,) = tmp_path.iterdir()
    cached = entry.read_bytes()
    entry.unlink()

    def meanwhile(V_, F_):
        entry.write_bytes(cached)  # the other job finishes first
        return V, tets["this"]

    monkeypatch.setattr("partmorph.metrics._tetrahedra", meanwhile)
    assert tetwild_volume(V, F, None) != other  # what this job computes
    assert tetwild_volume(V, F, DiskCache(tmp_path)) == other
    assert [p.name for p in tmp_path.iterdir()] == [entry.name]
