import numpy as np
import pytest
from conftest import tube

from partmorph.errors import PartmorphError
from partmorph.graphs import edge_weights
from partmorph.io.artifacts import save_npz
from partmorph.io.database import (
    SYNTHESIZED_FILE,
    Database,
    announced_vertex_count,
    ingest,
    mesh_files,
    write_database,
)
from partmorph.io.meshes import coordinate_limit, mesh_counts, read_mesh, write_mesh


def _write_db(directory, count=3, suffixes=("ply", "obj", "off")):
    V, F = tube(rings=5, sections=6)
    directory.mkdir()
    for i in range(count):
        write_mesh(directory / f"s{i}.{suffixes[i % len(suffixes)]}", V + i, F)
    return V, F


def test_ingest_reads_a_mix_of_formats_in_natural_order(tmp_path):
    V, F = tube(rings=5, sections=6)
    (tmp_path / "db").mkdir()
    for name, ext in (("10", "obj"), ("2", "ply"), ("1", "off")):
        write_mesh(tmp_path / "db" / f"{name}.{ext}", V + int(name), F)
    (tmp_path / "db" / "README.md").write_text("not a mesh")
    # macOS's resource fork beside a mesh, and any hidden file: no shapes.
    (tmp_path / "db" / "._1.off").write_bytes(b"\x00\x05\x16\x07\x00\x02\x00\x00Mac")
    write_mesh(tmp_path / "db" / ".hidden.off", V, F)
    db = ingest(tmp_path / "db")
    assert db.names == ("1", "2", "10")
    assert announced_vertex_count(tmp_path / "db", mesh_files(tmp_path / "db")) == len(
        V
    )
    np.testing.assert_array_equal(db.X[2], V + 10)
    assert np.array_equal(db.F, F)


def test_database_artifact_is_reproducible(tmp_path):
    _write_db(tmp_path / "db")
    db = ingest(tmp_path / "db")
    db.save(tmp_path / "a.npz")
    db.save(tmp_path / "b.npz")
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    back = Database.load(tmp_path / "a.npz")
    assert np.array_equal(back.X, db.X) and back.names == db.names


@pytest.mark.parametrize(
    "damage, message",
    [
        ("vertices", "has 29 vertices but"),
        ("faces", "faces differ"),
        ("nan", "non-finite"),
        ("garbage", "s1.obj: (cannot read the mesh|no vertices could be read)"),
        ("points", r"s1.obj: has 30 vertices but no faces \(a point cloud"),
    ],
)
def test_bad_databases_name_the_file_and_the_problem(tmp_path, damage, message):
    V, F = _write_db(tmp_path / "db")
    bad = tmp_path / "db" / "s1.obj"
    if damage == "vertices":
        write_mesh(bad, V[:-1], F[(F < len(V) - 1).all(axis=1)])
    elif damage == "faces":
        write_mesh(bad, V, F[:, [0, 2, 1]])
    elif damage == "nan":
        W = V.copy()
        W[3, 1] = np.nan
        write_mesh(bad, W, F)
    elif damage == "points":
        bad.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in V))
    else:
        bad.write_text("this is not an obj file\x00\x01")
    with pytest.raises(PartmorphError, match=message) as info:
        ingest(tmp_path / "db")
    assert "s1.obj" in str(info.value)


@pytest.mark.parametrize(
    "count, damaged, message",
    [
        (4, {0: "flip"}, r"db/s0.ply: its faces differ from those of the other 3 "
         r"shapes \(s1.obj, s2.off, s3.ply\); all shapes must share the same face "
         r"array$"),
        (4, {0: "truncate"}, r"db/s0.ply: its faces differ .* other 3 shapes"),
        (4, {0: "vertices"}, r"db/s0.ply: has 29 vertices but the other 3 shapes "
         r"\(s1.obj, s2.off, s3.ply\) have 30; all shapes must be in one-to-one"),
        (5, {1: "flip", 3: "truncate"}, r"db/s1.obj, .*db/s3.ply: their faces "
         r"differ from those of the other 3 shapes \(s0.ply, s2.off, s4.obj\)"),
        (2, {0: "flip"}, r"db: no face array is shared by most shapes "
         r"\(same faces: s0.ply \| s1.obj\)"),
        (2, {1: "vertices"}, r"db: no vertex count is shared by most shapes "
         r"\(30 vertices: s0.ply \| 29 vertices: s1.obj\)"),
        (4, {0: "flip", 1: "flip"}, r"same faces: s0.ply, s1.obj \| s2.off, s3.ply"),
    ],
)  # fmt: skip
def test_the_files_that_differ_from_the_majority_are_named(
    tmp_path, count, damaged, message
):
    V, F = _write_db(tmp_path / "db", count)
    files = sorted((tmp_path / "db").iterdir(), key=lambda p: p.name)
    for i, damage in damaged.items():
        if damage == "flip":
            write_mesh(files[i], V, np.concatenate([F[:1, ::-1], F[1:]]))
        elif damage == "truncate":
            write_mesh(files[i], V, F[:-1])
        else:
            write_mesh(files[i], V[:-1], F[(F < len(V) - 1).all(axis=1)])
    with pytest.raises(PartmorphError, match=message):
        ingest(tmp_path / "db")


def test_a_missing_or_empty_directory_is_refused(tmp_path):
    with pytest.raises(PartmorphError, match="not a directory"):
        ingest(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(PartmorphError, match="at least two mesh files"):
        ingest(tmp_path / "empty")


def test_broken_symbolic_links_among_the_meshes_are_refused(tmp_path):
    _write_db(tmp_path / "db")
    (tmp_path / "db" / "s3.off").symlink_to(tmp_path / "gone.off")
    (tmp_path / "db" / "loop.ply").symlink_to(tmp_path / "db" / "loop.ply")
    (tmp_path / "db" / "notes.txt").symlink_to(tmp_path / "gone.txt")  # not a mesh
    message = r"db: broken symbolic links \(dangling or looping\) among the mesh "
    with pytest.raises(PartmorphError, match=message + "files: loop.ply, s3.off;"):
        ingest(tmp_path / "db")


def test_unknown_shape_names_list_the_known_ones(tmp_path):
    _write_db(tmp_path / "db")
    with pytest.raises(PartmorphError, match="unknown shape name 'nope'.*s0, s1, s2"):
        ingest(tmp_path / "db").index("nope")


def test_ply_frames_keep_double_precision(tmp_path):
    V, F = tube(rings=4, sections=5)
    V = V + np.pi * 1e-3
    write_mesh(tmp_path / "m.ply", V, F)
    back, faces = read_mesh(tmp_path / "m.ply")
    assert np.array_equal(back, V) and np.array_equal(faces, F)


def test_coordinates_beyond_the_limit_are_refused_naming_file_and_vertex(tmp_path):
    V, F = tube(rings=5, sections=6)
    W = V.copy()
    W[7, 2] = 1e300  # finite, but its square is not
    write_mesh(tmp_path / "m.ply", W, F)
    with pytest.raises(PartmorphError, match=r"m.ply: has a coordinate of magnitude "
                       r"1e\+300 at vertex 7, beyond the"):  # fmt: skip
        read_mesh(tmp_path / "m.ply")
    W[7, 2] = -0.999 * coordinate_limit(len(V))
    write_mesh(tmp_path / "m.ply", W, F)
    assert np.array_equal(read_mesh(tmp_path / "m.ply")[0], W)
    W[7, 2] = -1.001 * coordinate_limit(len(V))
    X = np.stack([V, V + 1, W])
    with pytest.raises(PartmorphError, match="shape 'c' has a coordinate .* vertex 7"):
        Database(X, F, ("a", "b", "c"))
    save_npz(tmp_path / "db.npz", {"X": X, "F": F, "names": np.array(["a", "b", "c"])})
    with pytest.raises(PartmorphError, match=r"db.npz: shape 'c' has a coordinate"):
        Database.load(tmp_path / "db.npz")


def test_eq2_weights_stay_finite_at_the_coordinate_limit():
    n = 30
    limit = coordinate_limit(n)
    # The extremes: centring moves the lone positive shape to 4/3 of the limit.
    X = np.stack([np.full((n, 3), sign * limit) for sign in (1, -1, -1)])
    W = edge_weights(X, np.zeros(n, dtype=np.int64), 1)
    brute = ((X[:, None] - X[None, :]) ** 2).sum(axis=(2, 3))  # 12 n limit**2 at most
    assert np.isfinite(W).all()
    np.testing.assert_allclose(W[0], brute, rtol=1e-12)


def _off(V, F, counts=None, faces=None):
    n, f = counts or (len(V), len(F))
    lines = [f"{x!r} {y!r} {z!r}" for x, y, z in V.tolist()]
    lines += faces or [f"3 {a} {b} {c}" for a, b, c in F.tolist()]
    return f"OFF\n{n} {f} 0\n" + "\n".join(lines) + "\n"


@pytest.mark.parametrize(
    "name, text, message",
    [
        ("truncated.off", lambda V, F: _off(V, F)[:-400],
         r"48 triangles but 30 and 10 were read \(a truncated"),
        ("cut.off", lambda V, F: "\n".join(_off(V, F).splitlines()[:22]),
         "cannot read the mesh of the 30 vertices and 48 faces its header announces, "
         r"truncated or damaged\? \(cannot reshape"),
        ("dropped.off", lambda V, F: _off(V, F).replace("\n3 0 1 7\n", "\n3 0 1\n"),
         "48 triangles but 30 and 47 were read"),
        ("quad.off", lambda V, F: _off(V, F, faces=["4 0 1 7 6"] * 48),
         "48 triangles but 30 and 96 were read .*not triangles"),
        ("more.off", lambda V, F: _off(V, F, counts=(30, 49)), "49 triangles but"),
        ("huge.off", lambda V, F: _off(V, F, counts=(10**12, 48)),
         r"announces 1000000000000 vertices and 48 faces, more than its \d+ bytes"),
        ("negative.off", lambda V, F: _off(V, F, counts=(30, -1)),
         r"its header's vertex and face counts \('30', '-1'\) are not counts"),
        ("huge.ply", lambda V, F: _ascii_ply(V, F).replace("face 48", "face 10000000"),
         "announces 30 vertices and 10000000 faces, more than its"),
        ("dropped.obj", lambda V, F: "v 1 0 0\n" * 30 + "f 1 2 3\nf 1 2\n",
         "has 30 vertex lines and 2 face lines but 30 and 1 were read"),
    ],
)  # fmt: skip
def test_files_that_do_not_hold_what_they_announce_are_refused(
    tmp_path, name, text, message
):
    V, F = tube(rings=5, sections=6)
    (tmp_path / name).write_text(text(V, F))
    with pytest.raises(PartmorphError, match=f"{name}: .*{message}"):
        read_mesh(tmp_path / name)


def _ascii_ply(V, F):
    header = (
        f"ply\nformat ascii 1.0\nelement vertex {len(V)}\nproperty double x\n"
        f"property double y\nproperty double z\nelement face {len(F)}\n"
        "property list uchar int vertex_indices\nend_header\n"
    )
    return header + _off(V, F).split("\n", 2)[2]


def test_synthesized_shapes_survive_writing_ingesting_and_the_artifact(tmp_path):
    _write_db(tmp_path / "db", count=4)
    db = ingest(tmp_path / "db")
    assert db.synthesized == () and not db.synthesized_mask.any()
    marked = Database(db.X, db.F, db.names, ("s3", "s1"))
    np.testing.assert_array_equal(marked.synthesized_mask, [False, True, False, True])
    write_database(marked, tmp_path / "out")
    back = ingest(tmp_path / "out")
    assert set(back.synthesized) == {"s1", "s3"}
    back.save(tmp_path / "a.npz")
    assert set(Database.load(tmp_path / "a.npz").synthesized) == {"s1", "s3"}


@pytest.mark.parametrize(
    ("listed", "message"),
    [
        (b"s1\ns9\n", "'s9' is not among the shapes"),
        (b"s1\ns2\ns1\n", "'s1' is listed twice"),
        (b"s1\n\xff\n", "not UTF-8 text"),
    ],
)
def test_a_bad_list_of_synthesized_shapes_is_refused(tmp_path, listed, message):
    _write_db(tmp_path / "db")
    (tmp_path / "db" / SYNTHESIZED_FILE).write_bytes(listed)
    with pytest.raises(PartmorphError, match=f"{SYNTHESIZED_FILE}: .*{message}"):
        ingest(tmp_path / "db")


def test_a_synthesized_name_must_be_a_shape_and_old_artifacts_have_none(tmp_path):
    _write_db(tmp_path / "db")
    db = ingest(tmp_path / "db")
    with pytest.raises(PartmorphError, match="'s7' is not among the shapes"):
        Database(db.X, db.F, db.names, ("s7",))
    # An artifact written before shapes could be synthesized.
    save_npz(tmp_path / "old.npz", {"X": db.X, "F": db.F, "names": np.array(db.names)})
    assert Database.load(tmp_path / "old.npz").synthesized == ()


def test_a_name_with_spaces_round_trips_as_synthesized(tmp_path):
    V, F = tube(rings=5, sections=6)
    X = np.stack([V, V + 1, V + 2])
    db = Database(X, F, ("a", " b ", "c"), (" b ",))
    write_database(db, tmp_path / "out")
    assert ingest(tmp_path / "out").synthesized == (" b ",)


def test_a_byte_order_mark_and_windows_line_ends_are_no_part_of_a_name(tmp_path):
    _write_db(tmp_path / "db")
    (tmp_path / "db" / SYNTHESIZED_FILE).write_bytes(b"\xef\xbb\xbfs1\r\ns2\r\n")
    assert ingest(tmp_path / "db").synthesized == ("s1", "s2")


@pytest.mark.parametrize("collapse", ["point", "line", "slanted line"])
def test_a_mesh_of_no_surface_area_is_refused(tmp_path, collapse):
    # A collapsed shape once went through as a part-less straight blend.
    V, F = tube(rings=4, sections=5)
    if collapse == "point":
        V = 0 * V + 2.0
    else:  # projected on the z axis, or on a slanted line (areas of rounding)
        d = np.array([0.0, 0.0, 1.0] if collapse == "line" else [1.0, 2.0, 3.0])
        d /= np.linalg.norm(d)
        V = (V @ d)[:, None] * d
    write_mesh(tmp_path / "flat.ply", V, F)
    with pytest.raises(PartmorphError, match="flat.ply: has no surface area"):
        read_mesh(tmp_path / "flat.ply")
    V[:2] += [[1e-3, 0, 0], [0, 1e-3, 0]]  # a triangle of some area: a mesh
    write_mesh(tmp_path / "flat.ply", V, F)
    assert read_mesh(tmp_path / "flat.ply")[0].shape == V.shape


def test_a_ply_point_cloud_is_named_as_one(tmp_path):
    import trimesh

    V = np.random.default_rng(0).normal(size=(20, 3))
    trimesh.PointCloud(V).export(tmp_path / "points.ply")
    with pytest.raises(PartmorphError, match="has 20 vertices but no faces"):
        read_mesh(tmp_path / "points.ply")


def test_an_obj_of_several_materials_is_read_whole_in_file_order(tmp_path):
    # trimesh alone splits it into one mesh per material, each with its own
    # copies of the vertices, and regroups the faces by material.
    path = tmp_path / "two.obj"
    corners = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\n"
    faces = "f 4 5 6\nusemtl b\nf 1 2 3\nusemtl a\nf 1 2 4\n"
    for extra in ("usemtl a\n", "mtllib m.mtl\no a\n", "  usemtl   c d\n"):
        path.write_text(corners + extra + faces)
        V, F = read_mesh(path)
        assert V.shape == (6, 3) and np.array_equal(V[3], [0, 0, 1])
        assert F.tolist() == [[3, 4, 5], [0, 1, 2], [0, 1, 3]]
    path.write_text(corners + "o a\nf 4 5 6\no b\nf 1 2 3\n")
    V, F = read_mesh(path)
    assert np.array_equal(V[3], [0, 0, 1]) and F.tolist() == [[3, 4, 5], [0, 1, 2]]


def test_a_ply_of_per_face_texture_coordinates_is_read_as_written(tmp_path):
    # As MeshLab writes them; trimesh alone gives each textured corner its
    # own vertex.
    V, F = tube(rings=3, sections=5)
    header = ["ply", "format ascii 1.0", f"element vertex {len(V)}",
              *(f"property double {c}" for c in "xyz"), f"element face {len(F)}",
              "property list uchar int vertex_indices",
              "property list uchar float texcoord", "end_header"]  # fmt: skip
    lines = [*header, *(" ".join(map(repr, map(float, v))) for v in V),
             *(f"3 {a} {b} {c} 6 " + " ".join([str(i / len(F))] * 6)
               for i, (a, b, c) in enumerate(F))]  # fmt: skip
    (tmp_path / "t.ply").write_text("\n".join(lines) + "\n")
    W, G = read_mesh(tmp_path / "t.ply")
    assert np.array_equal(W, V) and np.array_equal(G, F)


def test_the_headers_give_the_counts_and_name_the_odd_file(tmp_path):
    V, F = _write_db(tmp_path / "db")  # one file of each format
    for path in sorted((tmp_path / "db").iterdir()):
        assert mesh_counts(path) == (len(V), len(F))
    assert announced_vertex_count(tmp_path / "db") == len(V)
    W, G = tube(rings=6, sections=6)
    write_mesh(tmp_path / "db" / "s3.off", W, G)
    with pytest.raises(PartmorphError, match=f"s3.off: has {len(W)} vertices but"):
        announced_vertex_count(tmp_path / "db")
    # No readable header: read whole, and what is wrong is named.
    message = "s3.off: cannot read the mesh: no OFF header gives its vertex and face"
    (tmp_path / "db" / "s3.off").write_text("not a mesh")
    with pytest.raises(PartmorphError, match=message):
        announced_vertex_count(tmp_path / "db")
    # A PLY file or random bytes under the OFF suffix.
    for wrong in ((tmp_path / "db" / "s0.ply").read_bytes(), bytes(range(256))):
        (tmp_path / "db" / "s3.off").write_bytes(wrong)
        with pytest.raises(PartmorphError, match=message):
            announced_vertex_count(tmp_path / "db")
