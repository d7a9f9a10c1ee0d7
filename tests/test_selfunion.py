import numpy as np
import pytest
import trimesh
from conftest import real_database

import partmorph.metrics as metrics
from partmorph.geometry import close_boundaries, self_intersecting_pairs, signed_volume
from partmorph.io.database import ingest
from partmorph.metrics import (
    cgal_union_volume,
    measure_frame,
    self_intersection_percent,
)
from partmorph.selfunion import (
    face_neighbours,
    local_union_volume,
    union_face_areas,
    winding_numbers,
)
from partmorph.synthetic import articulated_family


def _sphere(center=(0.0, 0.0, 0.0), subdivisions=3, radius=1.0):
    mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    return np.asarray(mesh.vertices) + center, np.asarray(mesh.faces, dtype=np.int64)


def _two_spheres(offset, subdivisions=3):
    V1, F1 = _sphere(subdivisions=subdivisions)
    V2, F2 = _sphere(offset, subdivisions)
    return np.concatenate([V1, V2]), np.concatenate([F1, F2 + len(V1)])


def _cgal_face_areas(V, F):
    """Each face's area on CGAL's self-union (by the union's birth faces)."""
    import igl.copyleft.cgal as cgal

    U, G, J = cgal.mesh_boolean(
        V, F, np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), "union"
    )
    areas = 0.5 * np.linalg.norm(
        np.cross(U[G[:, 1]] - U[G[:, 0]], U[G[:, 2]] - U[G[:, 0]]), axis=1
    )
    return np.bincount(J, weights=areas, minlength=len(F))


def test_face_neighbours_by_hand():
    # Two triangles sharing the edge 1-2, plus a third on the edge 2-3.
    F = np.array([[0, 1, 2], [2, 1, 3], [3, 4, 2]])
    expected = np.array([[-1, 1, -1], [0, -1, 2], [-1, -1, 1]])
    np.testing.assert_array_equal(face_neighbours(F), expected)


def test_winding_numbers_match_libigl_right_beside_the_surface():
    import igl

    rng = np.random.default_rng(0)
    V, F = _two_spheres((0.7, 0.2, 0.1))
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    N /= np.linalg.norm(N, axis=1)[:, None]
    faces = rng.integers(0, len(F), 200)
    centres = V[F[faces]].mean(axis=1)
    Q = np.concatenate([centres + 1e-9 * N[faces], centres - 1e-9 * N[faces]])
    Q = np.concatenate([Q, rng.uniform(-1.5, 2.5, size=(200, 3))])
    np.testing.assert_array_equal(
        winding_numbers(V, F, N, Q), np.rint(igl.winding_number(V, F, Q))
    )


def test_a_sphere_is_its_own_union():
    V, F = _sphere()
    assert local_union_volume(V, F, np.zeros((0, 2))) == pytest.approx(
        signed_volume(V, F), rel=1e-12
    )


@pytest.mark.parametrize("offset", [(1.0, 0.0, 0.0), (0.5, 0.3, 0.2), (0.1, 0.2, 0.3)])
def test_two_spheres_agree_with_cgal_face_by_face(offset):
    V, F = _two_spheres(offset)
    pairs, coplanar = self_intersecting_pairs(V, F)
    assert len(pairs) > 0 and not coplanar.any()
    areas = union_face_areas(V, F, pairs)
    assert areas is not None
    np.testing.assert_allclose(areas, _cgal_face_areas(V, F), rtol=0, atol=1e-12)
    assert local_union_volume(V, F, pairs) == pytest.approx(
        cgal_union_volume(V, F), rel=1e-12
    )


def test_a_degenerate_configuration_is_declined_and_measured_by_cgal():
    # Coarse spheres one radius apart: vertices of one lie on the other's
    # triangles' planes, which the local resolution declines.
    V, F = _two_spheres((1.0, 0.0, 0.0), subdivisions=1)
    pairs, _ = self_intersecting_pairs(V, F)
    assert local_union_volume(V, F, pairs) is None
    measured = measure_frame(V, F)
    assert measured["volume_method"] == "union"
    assert measured["volume"] == cgal_union_volume(V, F)


@pytest.mark.parametrize("kind", ["humanoid", "hand"])
def test_self_intersecting_generated_poses_agree_with_cgal(kind):
    family = articulated_family(kind, shapes=12, seed=0)
    # Linear blending of two poses folds the mesh into itself.
    frames = [0.5 * (family.X[1] + family.X[7]), 0.3 * family.X[2] + 0.7 * family.X[9]]
    frames += [V for V in family.X if len(self_intersecting_pairs(V, family.F)[0])]
    local = 0
    for V in frames:
        measured = measure_frame(V, family.F)
        local += measured["volume_method"] == "local"
        assert measured["volume"] == pytest.approx(
            cgal_union_volume(V, family.F), rel=1e-12
        )
        assert measured["P"] == self_intersection_percent(V, family.F)
    assert local >= 1


def test_no_intersection_never_calls_a_boolean(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a boolean ran on a frame without intersections")

    monkeypatch.setattr(metrics, "cgal_union_volume", refuse)
    monkeypatch.setattr(metrics, "local_union_volume", refuse)
    V, F = _sphere()
    measured = measure_frame(V, F)
    assert measured["volume_method"] == "surface" and measured["P"] == 0.0
    assert measured["volume"] == signed_volume(V, F)


def test_a_frame_cgal_refuses_is_recorded_as_signed(monkeypatch):
    monkeypatch.setattr(metrics, "cgal_union_volume", lambda V, F: None)
    monkeypatch.setattr(metrics, "local_union_volume", lambda *a, **k: None)
    V, F = _two_spheres((0.5, 0.3, 0.2))
    measured = measure_frame(V, F)
    assert measured["volume_method"] == "signed"
    assert measured["warnings"] and "signed" in measured["warnings"][0]
    assert measured["volume"] == pytest.approx(abs(signed_volume(V, F)))


def test_an_inside_out_surface_is_measured_reoriented():
    V, F = _sphere()
    measured = measure_frame(V, F[:, ::-1])
    assert measured["volume"] == pytest.approx(signed_volume(V, F), rel=1e-12)
    assert "inside-out" in measured["warnings"][0]
    # Through the local resolution too, in a sequence with upright frames.
    V2, F2 = _two_spheres((0.5, 0.3, 0.2))
    upright = measure_frame(V2, F2)
    scores = metrics.score_sequence(V2, V2, [V2], F2[:, ::-1], cache=None)
    assert scores["frames"][0]["volume_method"] == upright["volume_method"] == "local"
    assert scores["frames"][0]["volume"] == pytest.approx(upright["volume"], rel=1e-12)


def test_score_sequence_records_each_frames_volume_method():
    V, F = _sphere()
    V2, F2 = _two_spheres((0.5, 0.3, 0.2))
    # One mesh of two spheres; "frames" that move the second one.
    frames = np.stack(
        [V2, V2 + np.r_[np.zeros((len(V), 3)), np.full((len(V), 3), 5.0)]]
    )
    scores = metrics.score_sequence(frames[1], frames[1], frames, F2, cache=None)
    assert [f["volume_method"] for f in scores["frames"]] == ["local", "surface"]
    assert scores["source_volume_method"] == "surface"


def test_the_horses_open_hoof_is_closed_and_agrees_with_cgal():
    db = ingest(real_database("horse"))
    closed_V, closed_F = close_boundaries(db.X[0], db.F)
    assert len(closed_F) > len(db.F)  # the hoof's slit is open
    rng = np.random.default_rng(0)
    methods = set()
    for i in [0, *rng.choice(len(db.X), 4, replace=False)]:
        # A linear blend of two poses intersects itself.
        for V in (db.X[i], 0.5 * (db.X[i] + db.X[(i + 5) % len(db.X)])):
            measured = measure_frame(V, db.F)
            methods.add(measured["volume_method"])
            expected = cgal_union_volume(*close_boundaries(V, db.F))
            assert measured["volume"] == pytest.approx(expected, rel=1e-12)
            assert measured["P"] == self_intersection_percent(V, db.F)
    assert "surface" in methods
