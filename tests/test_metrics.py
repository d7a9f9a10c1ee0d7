import numpy as np
import pytest
import trimesh

from partmorph.metrics import (
    enclosed_volume,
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
        scores = score_sequence(V, V, frames, F, backend, tmp_path)
        volumes = [f["volume"] for f in scores["frames"]]
        np.testing.assert_allclose(volumes, [2.0, 0.25, 2.0], rtol=1e-6)
        assert scores["V"] == pytest.approx((2.0 - 0.25) / 3 / scores["unit"], rel=1e-6)
        # Equal ends: the interpolated volume is their mean, V_lerp is V.
        assert scores["V_lerp"] == pytest.approx(scores["V"], rel=1e-12)
        assert [f["alpha"] for f in scores["frames"]] == [0.25, 0.5, 0.75]
        assert scores["P"] == 0.0 and scores["source_P"] == 0.0


def test_fast_and_tetwild_volumes_agree_on_a_closed_mesh(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    V, F = _sphere()
    exact = enclosed_volume(V, F)
    total, mean, count = tetwild_volume(V, F, tmp_path)
    assert count > 100 and mean > 0
    assert total == pytest.approx(exact, rel=2e-3)
    assert tetwild_volume(V, F, tmp_path) == (total, mean, count)  # cached
    assert not list(tmp_path.glob("*.stl"))  # fTetWild's scratch file stays out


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
    from partmorph.geometry import close_boundaries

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
