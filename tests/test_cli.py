"""End to end: the real CLI on the real databases, and its refusals."""

import base64
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from partmorph.cli import _exports, _joined_axes, _said
from partmorph.graphs import self_intersecting_parts
from partmorph.io.database import ingest
from partmorph.io.meshes import read_mesh, write_mesh
from partmorph.segmentation import rigid_segmentation


def run_cli(*args, python=(), cwd=None):
    """The CLI in a fresh interpreter started with the options `python`, in
    the folder `cwd` (default this one)."""
    return subprocess.run(
        [sys.executable, *python, "-m", "partmorph.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
    )


def interpolate(db, out, *extra, source="0", target="20", frames=5, python=()):
    return run_cli(
        "interpolate", db, "--source", source, "--target", target,
        "--frames", frames, "--out", out, *extra, python=python,
    )  # fmt: skip


def test_hand_end_to_end_and_byte_identical(hand_dir, tmp_path):
    runs = [tmp_path / "a", tmp_path / "b"]
    for out in runs:
        result = interpolate(hand_dir, out, "--parts", 6)
        assert result.returncode == 0, result.stderr
    files = sorted(p.name for p in runs[0].iterdir())
    assert files == [f"frame_{i:03d}.ply" for i in range(5)] + [
        "frames.npz",
        "summary.json",
    ]
    for name in files[:-1]:
        assert (runs[0] / name).read_bytes() == (runs[1] / name).read_bytes(), name
    summaries = [json.loads((out / "summary.json").read_text()) for out in runs]
    timings = [s.pop("timings_ms") for s in summaries]
    assert summaries[0] == summaries[1]
    assert set(timings[0]) == {"edge_weights", "paths", "setup", "frames"}
    assert all(v >= 0 for v in timings[0].values())

    source, _ = read_mesh(hand_dir / "0.off")
    first, _ = read_mesh(runs[0] / "frame_000.ply")
    assert np.array_equal(first, source)  # frame 0 is the input source exactly
    # The last frame is the target, moved rigidly: same shape up to a rotation.
    target, _ = read_mesh(hand_dir / "20.off")
    last, _ = read_mesh(runs[0] / "frame_004.ply")
    d_target = np.linalg.norm(target[:100, None] - target[None, :100], axis=2)
    d_last = np.linalg.norm(last[:100, None] - last[None, :100], axis=2)
    np.testing.assert_allclose(d_last, d_target, atol=1e-9)
    paths = summaries[0]["paths"]
    assert len(paths) == 6
    assert all(p["shapes"][0] == "0" and p["shapes"][-1] == "20" for p in paths)


def test_contact_routes_reach_the_summary(hand_dir, tmp_path):
    result = interpolate(hand_dir, tmp_path / "o", "--parts", 6, "--contact-routes", 1)
    assert result.returncode == 0, result.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["contact_routes"] == 1 and "contacts" in summary["timings_ms"]


def test_options_the_method_does_not_use_are_named_not_dropped(hand_dir, tmp_path):
    result = interpolate(
        hand_dir, tmp_path / "o", "--method", "arap", "--parts", 2,
        "--contact-routes", 2, "--seam-width", 5, "--avoid", "3",
        "--neighbours", 5, "--dense-max-shapes", 10, "--up", "y",
        "--export", "glb", "--no-avoid-self-intersecting", frames=3,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    warnings = [line for line in result.stderr.splitlines() if "warning" in line]
    assert warnings == [
        "partmorph: warning: --seam-width applies only to --method paper; "
        "ignored for arap",
        # The switch as typed, not its opposite.
        "partmorph: warning: --no-avoid-self-intersecting applies only to --method "
        "parts, paper or whole; ignored for arap",
        "partmorph: warning: --contact-routes applies only to --method parts; "
        "ignored for arap",
        "partmorph: warning: --avoid applies only to --method parts, paper or "
        "whole; ignored for arap",
        "partmorph: warning: --neighbours applies only to --method parts, paper "
        "or whole; ignored (arap walks no graph)",
        "partmorph: warning: --dense-max-shapes applies only to --method parts, "
        "paper or whole; ignored (arap walks no graph)",
        "partmorph: warning: --up applies only to --export png, gif or viewer; "
        "ignored (no picture is made)",
    ]
    # Each is named only where it is unused.
    for i, used in enumerate(
        [("--method", "parts", "--neighbours", 5, "--view", "z", "--export", "png"),
         ("--method", "whole", "--dense-max-shapes", 10, "--up", "y",
          "--export", "viewer")]
    ):  # fmt: skip
        result = interpolate(
            hand_dir, tmp_path / f"p{i}", "--parts", 2, *used, frames=3
        )
        assert result.returncode == 0, result.stderr
        assert "warning" not in result.stderr


@pytest.mark.parametrize("method", ["whole", "linear"])
def test_hand_baselines(hand_dir, tmp_path, method):
    result = interpolate(
        hand_dir, tmp_path / "o", "--method", method, "--format", "obj",
        "--avoid", "1", "--avoid-self-intersecting",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert [p["part"] for p in summary["paths"]] == ["whole"]
    if method in ("linear", "arap"):  # no path, so nothing is avoided
        assert summary["avoid"] == {"shapes": []}
        assert not summary["avoided_self_intersecting"]
    else:
        assert summary["avoid"] == {"shapes": ["1"]}
        assert summary["avoided_self_intersecting"]
    if method == "linear":
        assert summary["paths"][0]["shapes"] == ["0", "20"]
        # No path, so no graphs are built or timed.
        assert summary["graphs"] is None
        assert "edge_weights" not in summary["timings_ms"]
    else:
        assert summary["graphs"]["kind"] == "complete"
        assert "edge_weights" in summary["timings_ms"]
    assert (tmp_path / "o" / "frame_004.obj").exists()


def test_avoided_shapes_are_not_walked_through(hand_dir, tmp_path):
    def paths(out, *extra):
        result = interpolate(hand_dir, out, "--parts", 6, *extra)
        assert result.returncode == 0, result.stderr
        summary = json.loads((out / "summary.json").read_text())
        return summary, {s for p in summary["paths"] for s in p["shapes"][1:-1]}

    _, used = paths(tmp_path / "free", "--no-avoid-self-intersecting")
    assert used
    avoided = sorted(used)[:2]
    # The ends are always allowed, so they are not recorded as avoided.
    summary, used = paths(
        tmp_path / "avoid", "--avoid", " , ".join([*avoided, "0"]),
        "--no-avoid-self-intersecting",
    )  # fmt: skip
    assert not used & set(avoided)
    assert summary["avoid"] == {"shapes": avoided}
    assert not summary["avoided_self_intersecting"]
    # By default every part of "parts" keeps off the shapes in which that
    # part self-intersects; the paper's method does so when asked.
    db = ingest(hand_dir)
    labels = rigid_segmentation(db.X, db.F, 6)
    hit = self_intersecting_parts(db.X, db.F, labels)
    assert hit.any()
    for extra in ((), ("--method", "paper", "--avoid-self-intersecting")):
        summary, _ = paths(tmp_path / f"clean{len(extra)}", *extra)
        assert summary["avoided_self_intersecting"]
        for k, path in enumerate(summary["paths"]):
            assert path["part"] == f"part{k}"
            inner = [db.index(name) for name in path["shapes"][1:-1]]
            assert not hit[k, inner].any()


def test_scape_end_to_end(scape_dir, tmp_path):
    out = tmp_path / "scape"
    result = interpolate(
        scape_dir, out, "--parts", 9, source="mesh000", target="mesh030"
    )
    assert result.returncode == 0, result.stderr
    frames = np.load(out / "frames.npz")["frames"]
    assert frames.shape == (5, 12500, 3) and np.isfinite(frames).all()
    source, F = read_mesh(scape_dir / "mesh000.off")
    assert np.array_equal(frames[0], source)
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary["paths"]) == 9
    # Part-based interpolation keeps the surface area far better than linear
    # blending, which shrinks the limbs of a turning body.
    lin = tmp_path / "lin"
    interpolate(
        scape_dir, lin, "--method", "linear", source="mesh000", target="mesh030"
    )
    linear = np.load(lin / "frames.npz")["frames"]

    def area(V):
        return (
            0.5
            * np.linalg.norm(
                np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1
            ).sum()
        )

    rest = area(source)
    assert abs(area(frames[2]) - rest) < abs(area(linear[2]) - rest)


def _copy_hand(hand_dir, tmp_path, names=("0", "1", "2", "20")):
    db = tmp_path / "db"
    db.mkdir()
    for name in names:
        shutil.copy(hand_dir / f"{name}.off", db / f"{name}.off")
    return db


@pytest.mark.parametrize(
    "case, message",
    [
        ("vertices", "1.off: has 1514 vertices"),
        ("faces", "2.off: its faces differ"),
        ("nan", "1.off: has non-finite coordinates"),
        ("unreadable", "2.off"),
        ("unknown", "unknown shape name 'nope'"),
        ("parts", "--parts must be between 1 and 1000, got 99999"),
        ("frames", "--frames must be between 2 and"),
        ("seam width", "--seam-width must be between 0 and 1000, got 1000000000"),
        ("blend width", "--blend-width must be between 0 and 1000, got 1000000000"),
        ("taubin passes", "--taubin-passes must be between 0 and 1000, got -1"),
        ("contact routes", "--contact-routes must be between 0 and 100, got 101"),
        ("neighbours", "--neighbours must be between 1 and 1000, got 0"),
        ("dense", "--dense-max-shapes must be between 0 and 10000, got 10001"),
        ("labels", "has 3 labels but the meshes have 1515 vertices"),
        ("export", "--export: unknown 'mp5'"),
        ("axis", "unknown axis 'w'"),
        ("avoid", "unknown shape name 'nope'"),
        ("prune", "--prune-factor must be a positive finite number, got 0"),
        ("infinite prune", "--prune-factor must be a positive finite number, got inf"),
        ("same ends", "--source and --target are both '0'"),
        ("under a file", "a_file is not a directory"),
        ("parallel", "the view direction must not be parallel to up"),
    ],
)
def test_bad_inputs_fail_clearly_and_write_nothing(hand_dir, tmp_path, case, message):
    db = _copy_hand(hand_dir, tmp_path)
    extra, source, target, frames = [], "0", "20", 5
    V, F = read_mesh(db / "1.off")
    if case == "vertices":
        keep = (F < len(V) - 1).all(axis=1)
        write_mesh(db / "1.off", V[:-1], F[keep])
    elif case == "faces":
        write_mesh(db / "2.off", V, F[::-1])
    elif case == "nan":
        (db / "1.off").write_text(_with_nan(db / "1.off"))
    elif case == "unreadable":
        (db / "2.off").write_bytes(b"\x00\xffgarbage")
    elif case == "unknown":
        source = "nope"
    elif case == "parts":
        extra = ["--parts", 99999]
    elif case == "frames":
        frames = 1
    elif case in ("seam width", "blend width"):
        extra = ["--method", "paper", f"--{case.replace(' ', '-')}", 10**9]
    elif case == "taubin passes":
        extra = ["--method", "paper", "--taubin-passes", -1]
    elif case == "contact routes":
        extra = ["--contact-routes", 101]
    elif case == "neighbours":
        extra = ["--neighbours", 0]
    elif case == "dense":
        extra = ["--dense-max-shapes", 10001]
    elif case == "labels":
        (tmp_path / "labels.txt").write_text("0 1 2")
        extra = ["--labels", tmp_path / "labels.txt"]
    elif case == "export":
        extra = ["--export", "glb,mp5"]
    elif case == "axis":
        extra = ["--export", "png", "--up", "w"]
    elif case == "avoid":
        extra = ["--avoid", "1, nope"]
    elif case == "prune":
        extra = ["--prune-factor", "0"]
    elif case == "infinite prune":
        extra = ["--prune-factor", "inf"]
    elif case == "same ends":
        target = "0"
    elif case == "parallel":
        extra = ["--export", "png", "--up", "y", "--view", "-y"]  # -y: the value
    out = tmp_path / "out"
    if case == "under a file":
        (tmp_path / "a_file").write_text("")
        out = tmp_path / "a_file" / "out"
    result = interpolate(db, out, *extra, source=source, target=target, frames=frames)
    assert result.returncode != 0
    assert message in result.stderr
    assert "Traceback" not in result.stderr
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".out")] == []


def test_sparse_graphs_of_every_neighbour_give_the_dense_sequence(hand_dir, tmp_path):
    db = _copy_hand(hand_dir, tmp_path)  # four shapes
    runs = {"dense": [], "sparse": ["--dense-max-shapes", 3, "--neighbours", 3]}
    summaries = {}
    for name, extra in runs.items():
        out = tmp_path / name
        result = interpolate(db, out, "--parts", 4, "--method", "paper", *extra)
        assert result.returncode == 0, result.stderr
        summaries[name] = json.loads((out / "summary.json").read_text())
        summaries[name].pop("timings_ms")
    assert summaries["dense"].pop("graphs")["kind"] == "complete"
    graphs = summaries["sparse"].pop("graphs")
    assert graphs["kind"] == "knn" and graphs["neighbours"] == 3
    # Three neighbours of four shapes: the complete graph, the same paths
    # (the fallback factors differ in the last bits: the means are summed
    # over the edges or found in closed form).
    paths = {name: summary.pop("paths") for name, summary in summaries.items()}
    assert summaries["sparse"] == summaries["dense"]
    for dense, sparse in zip(paths["dense"], paths["sparse"], strict=True):
        assert sparse["prune_factor"] == pytest.approx(dense.pop("prune_factor"))
        assert {**sparse, "prune_factor": None} == {**dense, "prune_factor": None}
    frames = [np.load(tmp_path / name / "frames.npz")["frames"] for name in runs]
    assert np.array_equal(*frames)


@pytest.mark.parametrize("method", ["parts", "paper", "whole", "linear", "arap"])
def test_zero_area_faces_leak_no_runtime_warning(hand_dir, tmp_path, method):
    db = _copy_hand(hand_dir, tmp_path)
    for path in db.iterdir():
        V, F = read_mesh(path)
        V[F[0, 1]] = V[F[0, 0]]  # the two faces on this edge lose their area
        write_mesh(path, V, F)
    out = tmp_path / "out"
    warnings_fail = ("-W", "error::RuntimeWarning")
    result = interpolate(db, out, "--method", method, frames=3, python=warnings_fail)
    assert result.returncode == 0, result.stderr
    assert np.isfinite(np.load(out / "frames.npz")["frames"]).all()


@pytest.mark.parametrize("parts", ["automatic", "labels"])
def test_huge_coordinates_are_refused_or_harmless(hand_dir, tmp_path, parts):
    from partmorph.io.meshes import coordinate_limit

    db = _copy_hand(hand_dir, tmp_path)
    V, F = read_mesh(db / "0.off")
    extra = []
    if parts == "labels":
        (tmp_path / "labels.txt").write_text(
            " ".join(str(i % 5) for i in range(len(V)))
        )
        extra = ["--labels", tmp_path / "labels.txt"]
    V[0] = 1e300
    write_mesh(db / "0.off", V, F)
    result = interpolate(db, tmp_path / "out", *extra)
    assert "0.off: has a coordinate of magnitude 1e+300 at vertex 0" in result.stderr
    # Just within the limit: a result, or a one-line refusal and no output.
    V[0] = 0.999 * coordinate_limit(len(V))
    write_mesh(db / "0.off", V, F)
    result = interpolate(db, tmp_path / "out", *extra)
    assert "Traceback" not in result.stderr
    if result.returncode:
        assert result.stderr.count("partmorph: error:") == 1
        assert not (tmp_path / "out").exists()
    else:
        assert np.isfinite(np.load(tmp_path / "out" / "frames.npz")["frames"]).all()


def _with_nan(path):
    lines = path.read_text().splitlines()
    lines[2] = "nan 0.0 0.0"  # first vertex line after the OFF header lines
    return "\n".join(lines) + "\n"


def test_an_existing_output_is_never_overwritten(hand_dir, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "mine.txt").write_text("precious")
    result = interpolate(hand_dir, out)
    assert result.returncode != 0 and "already exists and is not empty" in result.stderr
    assert [p.name for p in out.iterdir()] == ["mine.txt"]


@pytest.mark.parametrize("command", ["interpolate", "generate"])
def test_an_empty_output_path_is_named(hand_dir, tmp_path, command):
    # Path("") is the current directory: the error would name ".".
    args = (
        [hand_dir, "--source", "0", "--target", "1", "--frames", 3]
        if command == "interpolate"
        else ["hand", "--shapes", 2]
    )
    result = run_cli(command, *args, "--out", "", cwd=tmp_path)
    assert result.returncode == 2
    assert "argument --out: an empty path" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_metrics_scores_any_sequence_of_files(hand_dir, tmp_path):
    out = tmp_path / "arap"
    result = interpolate(hand_dir, out, "--method", "arap")
    assert result.returncode == 0, result.stderr
    frames = sorted(out.glob("frame_*.ply"))
    result = run_cli(
        "metrics", "--source", frames[0], "--target", frames[-1], *frames[1:-1],
        "--cache", tmp_path / "cache",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    scores = json.loads(result.stdout)
    assert set(scores) >= {"V", "P", "source_P", "target_P", "frames"}
    assert len(scores["frames"]) == 3 and scores["V"] >= 0
    assert all(f["volume"] > 0 for f in scores["frames"])
    other = tmp_path / "other.off"
    write_mesh(other, *read_mesh(hand_dir / "0.off"))
    V, F = read_mesh(other)
    write_mesh(other, V, F[::-1])
    bad = run_cli("metrics", "--source", frames[0], "--target", other, frames[1])
    assert bad.returncode != 0 and "faces differ" in bad.stderr
    (other).write_text(_with_nan(hand_dir / "0.off"))
    bad = run_cli("metrics", "--source", frames[0], "--target", frames[-1], other)
    assert bad.returncode == 1 and "other.off: has non-finite coordinates" in bad.stderr
    bad = run_cli(
        "metrics", "--source", frames[0], "--target", tmp_path / "gone.ply", other
    )
    assert bad.returncode == 1 and "gone.ply: no such file" in bad.stderr
    (tmp_path / "a_file").write_text("")
    bad = run_cli(
        "metrics", "--source", frames[0], "--target", frames[-1], frames[1],
        "--cache", tmp_path / "a_file",
    )  # fmt: skip
    assert bad.returncode == 1 and "--cache: " in bad.stderr
    assert "a_file is a file, not a folder" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_metrics_reorients_inside_out_meshes_and_warns(hand_dir, tmp_path):
    upright, flipped = [], []
    for name in ("0", "1", "2"):
        V, F = read_mesh(hand_dir / f"{name}.off")
        upright.append(tmp_path / f"up{name}.ply")
        flipped.append(tmp_path / f"flip{name}.ply")
        write_mesh(upright[-1], V, F)
        write_mesh(flipped[-1], V, F[:, ::-1])
    runs = [
        run_cli("metrics", "--source", source, "--target", target, frame,
                "--cache", tmp_path / "cache")
        for source, frame, target in (upright, flipped)
    ]  # fmt: skip
    assert all(run.returncode == 0 for run in runs), runs[1].stderr
    up, flip = (json.loads(run.stdout) for run in runs)
    assert flip["unit"] == up["unit"] and flip["V"] == pytest.approx(up["V"])
    assert up["warnings"] == [] and runs[0].stderr == ""
    assert flip["warnings"] == [
        f"{where}: inside-out surface: measured reoriented"
        for where in ("source", "target", "frame 1 (alpha 0.5)")
    ]
    assert runs[1].stderr.splitlines() == [
        f"partmorph: warning: {warning}" for warning in flip["warnings"]
    ]


def test_exports_pictures_and_the_viewer_beside_the_frames(hand_dir, tmp_path):
    from PIL import Image

    from partmorph.io.gltf import read_glb

    db = _copy_hand(hand_dir, tmp_path)
    out = tmp_path / "out"
    result = interpolate(
        db, out, "--parts", 4, "--export", "glb,gif,png,viewer", "--quiet",
        source="0", target="20",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert result.stdout == "" and result.stderr == ""  # --quiet
    frames = np.load(out / "frames.npz")["frames"]
    glb, _ = read_glb(out / "sequence.glb")
    np.testing.assert_allclose(glb, frames, atol=1e-6)
    with Image.open(out / "filmstrip.png") as strip:
        assert strip.width % 5 == 0 and strip.width > strip.height  # five in a row
    with Image.open(out / "sequence.gif") as gif:
        assert gif.n_frames > 5
    assert (out / "viewer" / "index.html").is_file()
    embedded = base64.b64encode((out / "sequence.glb").read_bytes()).decode()
    assert embedded in (out / "viewer" / "sequences.js").read_text()


def test_a_full_disk_names_the_output_file(hand_dir, tmp_path, monkeypatch, capsys):
    import errno
    from pathlib import Path

    from partmorph import cli

    def disk_full(self, data):
        raise OSError(errno.ENOSPC, "No space left on device")  # as write(2)

    db = _copy_hand(hand_dir, tmp_path)
    monkeypatch.setattr(Path, "write_bytes", disk_full)
    out = tmp_path / "out"
    argv = ["interpolate", str(db), "--source", "0", "--target", "20", "--quiet"]
    assert cli.main([*argv, "--frames", "3", "--out", str(out)]) == 1
    error = capsys.readouterr().err
    assert error == (
        f"partmorph: error: {out / 'frame_000.ply'}: No space left on device\n"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["db"]


def test_sigterm_removes_half_written_output(hand_dir, tmp_path, monkeypatch):
    import signal

    from partmorph import cli

    def placeholder(signum, frame):  # not pytest's death if cli installs none
        raise AssertionError("SIGTERM reached the placeholder")

    previous = signal.signal(signal.SIGTERM, placeholder)

    write_sequence = cli.write_sequence

    def killed_while_writing(*args, **kwargs):
        def extras(tmp):
            (tmp / "half.txt").write_text("half")
            signal.raise_signal(signal.SIGTERM)

        return write_sequence(*args, **{**kwargs, "extras": extras})

    monkeypatch.setattr(cli, "write_sequence", killed_while_writing)
    out = tmp_path / "new" / "out"
    argv = ["interpolate", str(hand_dir), "--source", "0", "--target", "20"]
    try:
        assert cli.main([*argv, "--frames", "3", "--out", str(out), "--quiet"]) == 143
        assert list(tmp_path.iterdir()) == []
        assert signal.getsignal(signal.SIGTERM) is placeholder  # put back
    finally:
        signal.signal(signal.SIGTERM, previous)


# `partmorph` whose address space is capped (RLIMIT_AS, what `ulimit -v`
# sets) once the sequence is computed, at what it holds then plus
# HEADROOM_MB; it reports reaching frames.npz and sequence.glb, and what was
# staged for the output by then.
LIMITED_CLI = """
import os, resource, sys
from partmorph import cli
from partmorph.io import export
from partmorph.io import gltf

def reached(write):
    def wrapper(path, *args, **kwargs):
        staged = len(list(path.parent.glob("frame_*.ply")))
        print(f"reached {path.name} in {path.parent} with {staged} frames",
              file=sys.stderr)
        return write(path, *args, **kwargs)
    return wrapper

def capped(write):
    def wrapper(*args, **kwargs):
        with open("/proc/self/status") as status:
            size = next(int(line.split()[1]) for line in status
                        if line.startswith("VmSize:")) * 1024
        limit = size + int(os.environ["HEADROOM_MB"]) * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (limit, resource.RLIM_INFINITY))
        return write(*args, **kwargs)
    return wrapper

cli.write_sequence = capped(cli.write_sequence)
export.save_npz = reached(export.save_npz)
gltf.write_glb = reached(gltf.write_glb)
sys.exit(cli.main(sys.argv[1:]))
"""


@pytest.mark.parametrize(
    "headroom_mb, fails_in",
    # frames.npz streams 16 MB pieces (numpy's write_array); the .glb holds
    # its morph targets and normals, about 4 x the frames' 34 MB.
    [(4, "frames.npz"), (48, "sequence.glb")],
)
def test_running_out_of_memory_while_writing_leaves_nothing(
    tmp_path, headroom_mb, fails_in
):
    import os
    import re

    db = tmp_path / "db"
    result = run_cli("generate", "humanoid", "--shapes", 3, "--out", db, "--quiet")
    assert result.returncode == 0, result.stderr
    out = tmp_path / "out"
    result = subprocess.run(
        [sys.executable, "-c", LIMITED_CLI, "interpolate", str(db), "--source",
         "pose_000", "--target", "pose_001", "--method", "linear", "--parts", "1",
         "--frames", "500", "--export", "glb", "--out", str(out), "--quiet"],
        capture_output=True, text=True,
        env={**os.environ, "HEADROOM_MB": str(headroom_mb)},
    )  # fmt: skip
    assert result.returncode == 1, result.stderr
    assert result.stderr.endswith("partmorph: error: not enough memory\n")
    assert "Traceback" not in result.stderr
    # It ran out partway through the output: every frame was staged.
    staged = re.findall(r"reached (\S+) in (\S+) with (\d+) frames", result.stderr)
    assert staged[-1][0] == fails_in and staged[-1][2] == "500"
    assert Path(staged[-1][1]).parent == tmp_path
    assert Path(staged[-1][1]).name.startswith(".out.")
    # Neither the output nor its staging folder is left.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["db"]


def test_generate_writes_the_synthesize_rules_family(tmp_path):
    from partmorph.cli import main
    from partmorph.io.artifacts import remesh_cache
    from partmorph.io.labels import read_label_file
    from partmorph.synthetic import articulated_family

    out = tmp_path / "family"
    assert main(["generate", "hand", "--shapes", "12", "--seed", "3",
                 "--out", str(out), "--quiet"]) == 0  # fmt: skip
    family = articulated_family("hand", 12, 3, cache=remesh_cache())
    db = ingest(out)
    assert db.names == family.names == tuple(f"pose_{k:03d}" for k in range(12))
    assert np.array_equal(db.X, family.X) and np.array_equal(db.F, family.F)
    labels, names = read_label_file(out / "truth_labels.json", db.vertex_count)
    # The map's parts are in key order (write_json sorts), as the rule's are.
    assert sorted(names) == sorted(family.part_names)
    assert [names[k] for k in labels] == [family.part_names[k] for k in family.labels]
    assert main(["generate", "hand", "--shapes", "1", "--out",
                 str(tmp_path / "one")]) == 1  # fmt: skip
    assert not (tmp_path / "one").exists()


def test_a_negative_axis_is_the_value_of_up_and_view():
    # argparse read "-z" as an option: "--up: expected one argument".
    assert _joined_axes(["d", "--up", "-z", "--view", "y", "--quiet"]) == [
        "d", "--up=-z", "--view", "y", "--quiet"
    ]  # fmt: skip
    # A missing value stays missing, for argparse to name.
    assert _joined_axes(["--up", "--quiet"]) == ["--up", "--quiet"]
    assert _joined_axes(["--view"]) == ["--view"]
    assert _joined_axes(["--", "--up", "-z"]) == ["--", "--up", "-z"]


def test_an_os_error_names_the_file_and_the_reason():
    error = FileNotFoundError(2, "No such file or directory", "/proc/x")
    assert _said(error) == "/proc/x: No such file or directory"
    assert _said(OSError("no name")) == "no name"
    moved = OSError(18, "Invalid cross-device link", "a", None, "b")
    assert _said(moved) == "a -> b: Invalid cross-device link"


def test_an_export_named_twice_is_made_once():
    assert _exports("glb, png,glb,,png") == ["glb", "png"]
