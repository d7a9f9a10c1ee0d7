"""End to end: the Snakemake workflow in temporary directories."""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import trimesh
import yaml
from conftest import ROOT, real_database
from PIL import Image
from snakemake.persistence.file import FilePersistence

from partmorph.augment import MAX_PAIRS, sample_measure
from partmorph.gradient import one_subject
from partmorph.graphs import (
    DEFAULT_NEIGHBOURS,
    DENSE_MAX_SHAPES,
    MAX_DENSE_SHAPES,
    MAX_NEIGHBOURS,
)
from partmorph.interpolate import MAX_FRAMES
from partmorph.io.database import MAX_SEED, Database, ingest
from partmorph.io.export import MESH_FORMATS
from partmorph.io.labels import read_label_file
from partmorph.io.meshes import write_mesh
from partmorph.metrics import VOLUME_METHODS
from partmorph.present.render import MAX_GIF_STEPS, MAX_HEIGHT
from partmorph.query import (
    MAX_BLEND_WIDTH,
    MAX_CONTACT_ROUTES,
    MAX_SEAM_WIDTH,
    MAX_TAUBIN_PASSES,
    METHODS,
)
from partmorph.segmentation import MAX_PARTS, MAX_SEGMENTATION_SHAPES, label_agreement
from partmorph.synthetic import MAX_SHAPES
from partmorph.workflow.provenance import sha256_file

SNAKEFILE = ROOT / "Snakefile"


def snakemake_command(workdir: Path, *args: str, cores: int = 2) -> list[str]:
    return [
        *(sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE)),
        *("--directory", str(workdir), "--cores", str(cores), *args),
    ]


def snakemake(
    workdir: Path, *args: str, check: bool = True
) -> subprocess.CompletedProcess:
    result = subprocess.run(
        snakemake_command(workdir, *args), capture_output=True, text=True
    )
    if check:
        assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return result


def override(workdir: Path, name: str, values: dict) -> str:
    """A config file with `values`, merged over the default by --configfile."""
    path = workdir.parent / f"{workdir.name}-{name}.yaml"
    path.write_text(yaml.safe_dump(values))
    return str(path)


def sphere_database(directory: Path, count: int = 3) -> tuple[Path, trimesh.Trimesh]:
    """A database folder of `count` scaled icospheres (42 vertices), "0.ply"
    ...; and the sphere."""
    directory.mkdir()
    sphere = trimesh.creation.icosphere(subdivisions=1)
    for i in range(count):
        write_mesh(directory / f"{i}.ply", sphere.vertices * (1 + i / 10), sphere.faces)
    return directory, sphere


def small_config(db: Path, **sections: dict) -> dict:
    """A config on the database folder `db`: one pair, 0 -> 1, one evaluation
    pair, no augmentation; `sections` added."""
    return {
        "database": {"name": "s", "path": str(db)},
        "interpolate": {"pairs": [["0", "1"]], "random_pairs": 0},
        "evaluate": {"pairs": 1, "parts": []},
        "augment": {"pairs": 0},
        **sections,
    }


def data_artifacts(workdir: Path) -> dict[str, str]:
    """The sha256 of every result file except manifests, measured timings, logs
    and `latest` links (digests: a failed comparison shows the files, fast)."""
    root = workdir / "results"
    return {
        str(p.relative_to(root)): sha256_file(p)
        for p in sorted(root.rglob("*"))
        if p.is_file()
        and p.name
        not in (
            *("manifest.json", "timings.json", "timings.png", "provenance.json"),
            *("table1.csv", "table1.md"),
        )
        and "logs" not in p.relative_to(root).parts
        and "latest" not in p.relative_to(root).parts
    }


def versions(workdir: Path, stage: str) -> list[str]:
    stage_dir = workdir / "results" / "humanoid" / stage
    return sorted(p.name for p in stage_dir.iterdir() if p.name != "latest")


@pytest.fixture(scope="module")
def default_run(tmp_path_factory) -> Path:
    workdir = tmp_path_factory.mktemp("default")
    snakemake(workdir)
    return workdir


STAGES = (
    *(
        "synthesize",
        "ingest",
        "segment",
        "align",
        "graphs",
        "intersections",
        "interpolate",
        "export",
    ),
    *("render", "evaluate", "tables"),
)


def test_default_run_produces_every_stage(default_run):
    results = default_run / "results" / "humanoid"
    for stage in STAGES:
        assert len(versions(default_run, stage)) == 1, stage
        assert (results / stage / "latest").resolve().parent == results / stage
    aligned = Database.load(results / "align" / "latest" / "aligned.npz")
    for method in METHODS:
        seq = results / "interpolate" / "latest" / method / "pose_001" / "pose_007"
        frames = np.load(seq / "frames.npz")["frames"]
        assert frames.shape == (7, aligned.vertex_count, 3)
        assert np.array_equal(frames[0], aligned.X[1])
        assert np.array_equal(frames[-1], aligned.X[7])
        summary = json.loads((seq / "summary.json").read_text())
        assert summary["source"] == "pose_001" and summary["method"] == method
        exported = (
            results / "export" / "latest" / method / "pose_001" / "pose_007" / "frames"
        )
        assert sorted(p.name for p in exported.glob("*.ply")) == [
            f"frame_{i:03d}.ply" for i in range(7)
        ]
    # Three evaluation pairs, each scored for the five methods.
    scores = list((results / "evaluate" / "latest").glob("*/*/scores.json"))
    assert len(scores) == 3
    for path in scores:
        methods = json.loads(path.read_text())
        assert set(methods) == set(METHODS)
        assert methods["parts"]["V"] < methods["linear"]["V"]
        assert methods["parts"]["V_lerp"] <= methods["parts"]["V"] * 10
        # Every frame says how its volume was measured.
        for scores in methods.values():
            assert {f["volume_method"] for f in scores["frames"]} <= set(VOLUME_METHODS)
    # Each evaluation job's own measurement (Snakemake's benchmark:).
    benchmarks = list((results / "logs" / "evaluate").rglob("*.benchmark.tsv"))
    assert len(benchmarks) == 3
    # One interpolate job per pair wrote every method's sequence.
    latest = results / "interpolate" / "latest"
    pairs = {
        p.parent.relative_to(latest).parts[1:] for p in latest.glob("*/*/*/frames.npz")
    }
    jobs = list((results / "logs" / "interpolate").rglob("*.benchmark.tsv"))
    assert len(jobs) == len(pairs) >= 3
    for source, target in pairs:
        assert (latest / "pairs" / source / target / "manifest.json").exists()
        for method in METHODS:
            assert (latest / method / source / target / "frames.npz").exists()
    # Every rule measures its jobs; stage_times sums them per stage.
    summed = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "stage_times.py")]
        + ["--benchmarks", str(results / "logs")],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    stages = json.loads(summed.stdout)
    assert stages["evaluate"]["jobs"] == 3
    assert stages["interpolate"]["jobs"] == len(pairs)
    assert {"ingest", "segment", "align", "graphs", "tables"} <= set(stages)
    assert all(s["job_seconds"] > 0 for s in stages.values())
    table2 = (results / "tables" / "latest" / "table2.csv").read_text().splitlines()
    assert table2[0] == (
        "database,parts,method,V,V_lerp,P,pairs,signed_frames,warned_frames"
    )
    names = ["Ours", "Paper", "M1", "M2", "M5"]
    assert [row.split(",")[2] for row in table2[1:]] == names
    table1 = (results / "tables" / "latest" / "table1.csv").read_text().splitlines()
    assert table1[0] == (
        "database,parts,method,edge_weights_ms,paths_ms,bezier_ms,setup_ms,frame_ms"
    )
    # Every part of Ours keeps off the shapes in which it self-intersects,
    # found once for the database.
    hit = np.load(results / "intersections" / "latest" / "intersections.npz")
    ours = results / "interpolate" / "latest" / "parts" / "pose_001" / "pose_007"
    summary = json.loads((ours / "summary.json").read_text())
    assert summary["avoided_self_intersecting"]
    for k, path in enumerate(summary["paths"]):
        inner = [aligned.index(name) for name in path["shapes"][1:-1]]
        assert not hit["self_intersecting"][k, inner].any()


def test_default_run_draws_its_default_pair(default_run):
    results = default_run / "results" / "humanoid"
    pair = results / "render" / "latest" / "pose_001" / "pose_007"
    pictures = {}
    for name in ("filmstrip.png", "methods.png", "paths.png", "sequence.gif"):
        with Image.open(pair / name) as image:
            pictures[name] = np.asarray(image.convert("RGB"))
    # The methods' sheet: four rows of the filmstrip's height; frames differ.
    strip, sheet = pictures["filmstrip.png"], pictures["methods.png"]
    assert sheet.shape[0] > 3.5 * strip.shape[0]
    with Image.open(pair / "sequence.gif") as gif:
        assert gif.n_frames == 2 * (4 * 6 + 1) - 2  # forwards and back
    with Image.open(
        results / "render" / "latest" / "segmentation" / "segmentation.png"
    ):
        pass
    assert (pair / "viewer" / "index.html").is_file()
    for method in ("parts", "whole", "linear", "arap"):
        glb = results / "export" / "latest" / method / "pose_001" / "pose_007"
        assert (glb / "sequence.glb").stat().st_size > 0


def assert_the_command_line_gives_the_workflows_sequences(
    results: Path, reference: str, methods: tuple[str, ...], out: Path
) -> None:
    """`partmorph interpolate` on the workflow's meshes, parts, query and
    `reference` writes the frames and paths of its pose_001 -> pose_007."""
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    for method in methods:
        subprocess.run(
            [sys.executable, "-m", "partmorph.cli", "interpolate",
             str(results / "synthesize" / "latest" / "meshes"),
             "--source", "pose_001", "--target", "pose_007", "--reference",
             reference, "--parts", str(config["segment"]["parts"]),
             "--frames", str(config["interpolate"]["frames"]), "--method", method,
             "--out", str(out / method), "--quiet"],
            check=True,
        )  # fmt: skip
        ours = results / "interpolate" / "latest" / method / "pose_001" / "pose_007"
        assert np.array_equal(
            np.load(out / method / "frames.npz")["frames"],
            np.load(ours / "frames.npz")["frames"],
        ), method
        paths = json.loads((out / method / "summary.json").read_text())["paths"]
        assert paths == json.loads((ours / "summary.json").read_text())["paths"]


def test_the_command_line_gives_the_workflow_frames_for_the_same_reference(
    default_run, tmp_path
):
    # The workflow's reference is shape 0 unless align.reference names one:
    # the command line takes it when asked, and so runs the same pipeline.
    results = default_run / "results" / "humanoid"
    assert_the_command_line_gives_the_workflows_sequences(
        results, "pose_000", METHODS, tmp_path
    )


def test_a_named_reference_is_the_command_lines_too(default_run, tmp_path):
    # align.reference names the shape the segmentation's dominant part and the
    # alignment come from, as --reference does: the same frames.
    workdir = tmp_path / "w"
    subprocess.run(["cp", "-a", str(default_run), str(workdir)], check=True)
    named = override(workdir, "reference", {"align": {"reference": "pose_005"}})
    snakemake(workdir, "--configfile", named, "--until", "interpolate")
    assert len(versions(workdir, "segment")) == 2
    assert_the_command_line_gives_the_workflows_sequences(
        workdir / "results" / "humanoid", "pose_005", ("parts", "paper"), tmp_path
    )


def test_generated_database_is_watertight_and_its_parts_are_recovered(default_run):
    results = default_run / "results" / "humanoid"
    meshes = sorted((results / "synthesize" / "latest" / "meshes").glob("*.ply"))
    assert len(meshes) == 24
    faces = None
    for path in meshes:
        mesh = trimesh.load(path, process=False)
        assert mesh.is_watertight and mesh.volume > 0, path.name
        faces = mesh.faces if faces is None else faces
        assert np.array_equal(mesh.faces, faces)
    truth, _ = read_label_file(
        results / "synthesize" / "latest" / "truth_labels.json", len(mesh.vertices)
    )
    report = json.loads((results / "segment" / "latest" / "parts.json").read_text())
    found = np.load(results / "segment" / "latest" / "segmentation.npz")["labels"]
    agreement = report["agreement_with_truth"]
    assert agreement["found_in_true"] == pytest.approx(label_agreement(found, truth))
    assert agreement["found_in_true"] > 0.9 and agreement["true_in_found"] > 0.9


def test_manifests_hash_their_inputs_and_outputs(default_run):
    manifests = list((default_run / "results").rglob("manifest.json"))
    assert len(manifests) >= len(STAGES)
    for path in manifests:
        manifest = json.loads(path.read_text())
        # Only generated data reads no file.
        assert manifest["inputs"] or manifest["stage"] == "synthesize"
        # The outputs named from the manifest's folder: the results can move.
        assert manifest["relative_to"] == "manifest"
        for name, digest in manifest["outputs"].items():
            assert sha256_file(path.parent / name) == digest, (path, name)
        for name, digest in manifest["inputs"].items():
            assert sha256_file(default_run / name) == digest, (path, name)
        assert {"packages", "git_commit", "started", "finished", "params"} <= set(
            manifest
        )


def test_a_moved_results_folder_is_kept_whole(default_run, tmp_path):
    # The manifests name their files from their own folders: a copy of the
    # results, elsewhere and renamed, is the same finished run.
    moved = tmp_path / "elsewhere" / "kept"
    shutil.copytree(default_run / "results", moved, symlinks=True)
    config = override(tmp_path, "moved", {"results": str(moved)})
    result = snakemake(tmp_path, "--configfile", config, "-n")
    # Only the run's provenance, versioned by the config, which changed.
    planned = re.findall(r"^(?:local)?rule (\w+):", result.stdout, re.MULTILINE)
    assert sorted(planned) == ["all", "provenance"], result.stdout


def test_rerun_does_no_work(default_run):
    before = {
        p: p.stat().st_mtime_ns
        for p in (default_run / "results").rglob("*")
        if p.is_file()
    }
    result = snakemake(default_run)
    assert "Nothing to be done" in result.stdout + result.stderr
    after = {
        p: p.stat().st_mtime_ns
        for p in (default_run / "results").rglob("*")
        if p.is_file()
    }
    assert after == before


def test_newer_files_upstream_rerun_nothing_in_place(default_run, tmp_path):
    workdir = tmp_path / "w"
    subprocess.run(["cp", "-a", str(default_run), str(workdir)], check=True)
    # Rewritten with the same bytes: newer than everything downstream.
    for path in sorted((workdir / "results").rglob("*")):
        if path.is_file() and not path.is_symlink() and "logs" not in path.parts:
            path.write_bytes(path.read_bytes())
    result = snakemake(workdir, "-n")
    assert "Nothing to be done" in result.stdout + result.stderr


def test_a_corrupt_artifact_is_named_and_nothing_downstream_is_lost(
    default_run, tmp_path
):
    workdir = tmp_path / "w"
    subprocess.run(["cp", "-a", str(default_run), str(workdir)], check=True)
    before = data_artifacts(workdir)
    align = (workdir / "results/humanoid/align/latest").resolve()
    aligned = align / "aligned.npz"
    original = aligned.read_bytes()
    aligned.write_bytes(original[:-100] + bytes(100))  # same size, other bytes
    result = snakemake(workdir, check=False)
    assert result.returncode != 0
    relative = str(aligned.relative_to(workdir))
    assert f"{relative}: corrupt" in result.stderr
    assert data_artifacts(workdir) == {
        **before,
        str(aligned.relative_to(workdir / "results")): sha256_file(aligned),
    }
    # Removed, the corrupt version is made again alone, to the same bytes.
    downstream = {
        p: p.stat().st_mtime_ns
        for p in (workdir / "results").rglob("*")
        if p.is_file() and align not in p.parents and "logs" not in p.parts
    }
    subprocess.run(["rm", "-r", str(align)], check=True)
    assert "Nothing to be done" in snakemake(workdir).stderr  # nothing needs it
    snakemake(workdir, relative)
    assert aligned.read_bytes() == original
    assert data_artifacts(workdir) == before
    assert all(p.stat().st_mtime_ns == t for p, t in downstream.items())


def test_changed_code_is_a_new_version_beside_the_old(tmp_path):
    checkout = tmp_path / "checkout"
    for part in (
        "Snakefile",
        "rules",
        "scripts",
        "src",
        "config",
        "profiles",
        "envs",
        "report",
    ):
        source = ROOT / part
        if source.is_dir():
            shutil.copytree(
                source, checkout / part, ignore=shutil.ignore_patterns("__pycache__")
            )
        else:
            (checkout / part).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, checkout / part)
    workdir = tmp_path / "w"
    command = [
        *(sys.executable, "-m", "snakemake", "-s", str(checkout / "Snakefile")),
        *("--directory", str(workdir), "--cores", "2"),
    ]
    subprocess.run([*command, "--until", "graphs"], check=True, capture_output=True)
    old = versions(workdir, "graphs")
    segment = versions(workdir, "segment")
    script = checkout / "scripts" / "graphs.py"
    script.write_text(script.read_text() + "# a comment\n")
    result = subprocess.run(
        [*command, "--until", "graphs", "-n"],
        check=True,
        capture_output=True,
        text=True,
    )
    planned = re.findall(r"graphs/([0-9a-f]{10})/graphs.npz", result.stdout)
    assert planned and set(planned).isdisjoint(old)  # a new version, not a rerun
    assert (
        versions(workdir, "graphs") == old and versions(workdir, "segment") == segment
    )
    assert "rule segment:" not in result.stdout and "rule align:" not in result.stdout


def test_two_fresh_runs_give_byte_identical_artifacts(default_run, tmp_path):
    snakemake(tmp_path)
    assert data_artifacts(tmp_path) == data_artifacts(default_run)


def test_a_changed_parameter_versions_its_stage_and_downstream(default_run, tmp_path):
    workdir = tmp_path / "w"
    workdir.mkdir()
    snakemake(workdir)
    old = data_artifacts(workdir)
    nine = override(workdir, "nine", {"segment": {"parts": 9}})
    snakemake(workdir, "--configfile", nine)
    for stage in ("synthesize", "ingest"):
        assert len(versions(workdir, stage)) == 1, stage
    for stage in (
        "segment",
        "align",
        "graphs",
        "interpolate",
        "export",
        "evaluate",
        "tables",
    ):
        assert len(versions(workdir, stage)) == 2, stage
    new = data_artifacts(workdir)
    assert all(new[key] == value for key, value in old.items())  # old kept intact
    seam = override(
        workdir, "seam", {"segment": {"parts": 9}, "interpolate": {"seam_width": 1}}
    )
    snakemake(workdir, "--configfile", seam)
    assert len(versions(workdir, "segment")) == 2
    assert len(versions(workdir, "interpolate")) == 3


def test_avoided_shapes_version_the_query_and_stay_off_the_paths(default_run, tmp_path):
    pair = default_run / "results/humanoid/interpolate/latest/parts/pose_001/pose_007"
    summary = json.loads((pair / "summary.json").read_text())
    used = {s for p in summary["paths"] for s in p["shapes"][1:-1]}
    assert used
    workdir = tmp_path / "w"
    subprocess.run(["cp", "-a", str(default_run), str(workdir)], check=True)
    avoid = override(workdir, "avoid", {"interpolate": {"avoid": sorted(used)}})
    snakemake(workdir, "--configfile", avoid, "--until", "interpolate")
    assert len(versions(workdir, "graphs")) == 1
    assert len(versions(workdir, "interpolate")) == 2
    pair = workdir / "results/humanoid/interpolate/latest/parts/pose_001/pose_007"
    summary = json.loads((pair / "summary.json").read_text())
    assert not {s for p in summary["paths"] for s in p["shapes"][1:-1]} & used


def _start_run(tmp_path: Path) -> tuple[Path, subprocess.Popen]:
    """The default workflow started on one core in a new folder."""
    workdir = tmp_path / "k"
    workdir.mkdir()
    proc = subprocess.Popen(
        snakemake_command(workdir, cores=1),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    return workdir, proc


def test_a_killed_job_resumes_to_the_same_artifacts(default_run, tmp_path):
    workdir, proc = _start_run(tmp_path)
    killed = _kill_job(proc, "segment.py")
    proc.wait(timeout=120)
    assert killed, "never saw the segment job running"
    assert proc.returncode != 0
    assert not list(
        (workdir / "results" / "humanoid" / "segment").glob("*/segmentation.npz")
    )
    snakemake(workdir)
    assert data_artifacts(workdir) == data_artifacts(default_run)


def test_after_a_hard_kill_unlock_and_resume(default_run, tmp_path):
    workdir, proc = _start_run(tmp_path)
    assert _kill_job(proc, "align.py"), "never saw the align job running"
    proc.kill()  # Snakemake itself, as kill -9 or a crash would
    proc.wait(timeout=120)
    result = snakemake(workdir, check=False)
    assert result.returncode != 0 and "--unlock" in result.stderr  # its hint
    snakemake(workdir, "--unlock")
    snakemake(workdir)
    assert data_artifacts(workdir) == data_artifacts(default_run)


@pytest.mark.parametrize("cut_off", [False, True])
def test_a_run_interrupted_within_a_job_resumes_whole(default_run, tmp_path, cut_off):
    """An interrupt between a job's first write and Snakemake's record of its
    end leaves the outputs it wrote marked incomplete (Snakemake's own marks,
    made here by its `FilePersistence`): after its last write (its manifest),
    or, `cut_off`, before it. One more run must finish the whole workflow:
    Snakemake 9.27 alone reruns the marked job and skips the jobs downstream
    of it, and what they lead to (`workflow.resume`)."""
    workdir = tmp_path / "w"
    subprocess.run(["cp", "-a", str(default_run), str(workdir)], check=True)
    evaluate = workdir / "results/humanoid/evaluate/latest"
    pairs = sorted(p.parent for p in evaluate.resolve().glob("*/*/scores.json"))
    assert len(pairs) >= 2
    # The tables and one pair's scores never ran; another pair's job wrote
    # its scores and, unless cut off, its manifest.
    shutil.rmtree((workdir / "results/humanoid/tables/latest").resolve())
    shutil.rmtree(pairs[0])
    if cut_off:
        (pairs[1] / "manifest.json").unlink()
    marks = FilePersistence(path=workdir / ".snakemake", nolock=True)
    for name in ("scores.json", "manifest.json"):
        marks._mark_incomplete(str((pairs[1] / name).relative_to(workdir)), None)
    before = (pairs[1] / "scores.json").stat().st_mtime_ns
    snakemake(workdir)
    assert snakemake(workdir, "-n").stdout.count("Nothing to be done") == 1
    assert data_artifacts(workdir) == data_artifacts(default_run)
    redone = (pairs[1] / "scores.json").stat().st_mtime_ns != before
    assert redone == cut_off


def _descends_from(pid: int, ancestor: int) -> bool:
    """Whether process `pid` is a descendant of `ancestor` (not another run's)."""
    while pid > 1:
        try:
            stat = Path(f"/proc/{pid}/stat").read_text()
        except OSError:
            return False
        pid = int(stat.rsplit(")", 1)[1].split()[1])  # the parent, after the name
        if pid == ancestor:
            return True
    return False


def _kill_job(proc: subprocess.Popen, script: str) -> bool:
    """SIGKILL the job of `proc`'s run that runs `script`, once it is seen."""
    deadline = time.time() + 120
    while proc.poll() is None and time.time() < deadline:
        for pid in os.listdir("/proc"):
            if not pid.isdigit():
                continue
            try:
                cmdline = (
                    Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")
                )
            except OSError:
                continue
            if (
                script in cmdline
                and "python" in cmdline
                and _descends_from(int(pid), proc.pid)
            ):
                time.sleep(0.3)  # let it get into the stage's work
                os.kill(int(pid), signal.SIGKILL)
                return True
        time.sleep(0.01)
    return False


def test_a_config_violating_the_schema_fails_before_any_job(tmp_path):
    bad = override(tmp_path, "frames", {"interpolate": {"frames": 1}})
    result = snakemake(tmp_path, "--configfile", bad, check=False)
    assert result.returncode != 0
    assert "frames" in result.stderr and "minimum" in result.stderr
    assert not (tmp_path / "results").exists()
    result = snakemake(
        tmp_path, "--config", "interpolate={pairs: [[pose_001, nobody]]}", check=False
    )
    assert result.returncode != 0 and "unknown shape name 'nobody'" in result.stderr
    result = snakemake(
        tmp_path, "--config", "interpolate={avoid: [nobody]}", check=False
    )
    assert result.returncode != 0 and "unknown shape names 'nobody'" in result.stderr
    bad = override(tmp_path, "inf", {"interpolate": {"prune_factor": float("inf")}})
    result = snakemake(tmp_path, "--configfile", bad, check=False)
    assert result.returncode != 0
    assert "interpolate.prune_factor must be a positive finite number" in result.stderr
    assert not (tmp_path / "results").exists()


def test_a_list_of_synthesized_shapes_is_part_of_the_ingest_version(tmp_path):
    db, _ = sphere_database(tmp_path / "db")
    config = small_config(db)
    config = override(tmp_path, "db", config)

    def planned():
        result = snakemake(tmp_path, "--configfile", config, "-n")
        return set(re.findall(r"ingest/([0-9a-f]{10})/database.npz", result.stdout))

    measured = planned()
    (db / "synthesized.txt").write_text("2\n")
    marked = planned()
    assert len(measured) == len(marked) == 1 and measured != marked


@pytest.mark.parametrize(
    "values, message",
    [({"render": {"up": "y", "view": "-y"}},
      "config: render.up / render.view: the view direction must not be parallel to up"),
     ({"render": {"view": [0, 0, 0]}},
      "config: render.up / render.view: an axis must be a non-zero 3-vector"),
     ({"interpolate": {"frames": 2}}, "config: interpolate.frames: 2 is less than"),
     ({"results": ""}, "config: results: '' should be non-empty"),
     # A file where a folder goes (the cache failed in the first evaluate job).
     ({"results": str(SNAKEFILE)},
      f"config: results: {SNAKEFILE} is a file, not a folder"),
     ({"evaluate": {"cache": f"{SNAKEFILE}/tetwild"}},
      f"config: evaluate.cache: {SNAKEFILE} is a file, not a folder"),
     ({"interpolate": {"random_pairs": 1000}},
      "config: interpolate.random_pairs: cannot draw 1000 distinct ordered pairs "
      "from 24 shapes (at most 552)"),
     ({"augment": {"pairs": 1}},
      "config: augment: cannot admit 44 samples (the paper's growth, 71 -> 200, of "
      "24 shapes): 10 were scored (1 augment.pairs x 10 augment.samples); admit "
      "fewer (augment.admit_count or augment.admit_fraction) or score more"),
     ({"augment": {"pairs": 276, "samples": 1}},
      "config: augment.pairs: 276 is every pair of the 24 shapes")],
)  # fmt: skip
def test_a_config_that_would_fail_in_a_job_is_named_at_parse(tmp_path, values, message):
    bad = override(tmp_path, "late", values)
    result = snakemake(tmp_path, "--configfile", bad, "-n", check=False)
    assert result.returncode != 0
    assert message in result.stdout + result.stderr
    assert "Traceback" not in result.stderr


def test_an_augmented_database_never_shares_another_databases_folder(tmp_path):
    """The default config augments humanoid into humanoid-A: a humanoid-A
    folder ingested from elsewhere is refused at parse, one the augmentation
    made (even in a results folder since moved) is not."""
    manifest = tmp_path / "results/humanoid-A/ingest/0123456789/manifest.json"
    manifest.parent.mkdir(parents=True)
    own = "moved/humanoid/augment/abcdef0123/database/meshes/pose_001.ply"
    for inputs, refused in (({own: "0"}, False), ({own: "0", "db/0.ply": "0"}, True)):
        manifest.write_text(json.dumps({"inputs": inputs}))
        result = snakemake(tmp_path, "-n", check=False)
        assert (result.returncode != 0) == refused, result.stderr[-2000:]
    assert (
        "config: augment.name: results/humanoid-A holds another database's results "
        "(its ingest read db/0.ply)" in result.stdout + result.stderr
    )
    assert "Traceback" not in result.stderr


def test_a_null_generate_is_none(tmp_path):
    db, _ = sphere_database(tmp_path / "db")
    config = small_config(db)
    config["database"]["generate"] = None
    snakemake(tmp_path, "--configfile", override(tmp_path, "path", config), "-n")
    config["database"] = {"name": "s", "generate": None}
    result = snakemake(
        tmp_path, "--configfile", override(tmp_path, "none", config), "-n", check=False
    )
    assert result.returncode != 0 and "'generate' is a required property" in (
        result.stdout + result.stderr
    )


def test_a_label_file_is_the_one_segmentation_and_its_parts_count(tmp_path):
    db, sphere = sphere_database(tmp_path / "db")
    labels = tmp_path / "labels.json"
    half = len(sphere.vertices) // 2
    n = len(sphere.vertices)
    labels.write_text(json.dumps({"top": list(range(half)),
                                  "bottom": list(range(half, n))}))  # fmt: skip
    base = small_config(db, segment={"labels": str(labels), "parts": 4})

    def planned(name, values):
        config = override(tmp_path, name, values)
        return snakemake(tmp_path, "--configfile", config, "-n", check=False)

    def segment_versions(result):
        return set(re.findall(r"segment/([0-9a-f]{10})/", result.stdout))

    four = planned("four", base)
    assert four.returncode == 0, four.stdout + four.stderr
    # segment.parts, which the label file overrides, names no version.
    seven = planned("seven", {**base, "segment": {**base["segment"], "parts": 7}})
    assert segment_versions(four) == segment_versions(seven) and segment_versions(four)
    result = planned("eval", {**base, "evaluate": {"pairs": 1, "parts": [3]}})
    assert result.returncode != 0
    assert "config: evaluate.parts: a label file (segment.labels) is the one" in (
        result.stdout + result.stderr
    )
    result = planned("dom", {**base, "segment": {**base["segment"], "dominant": "x"}})
    assert result.returncode != 0
    message = (
        "config: segment.dominant: 'x' is not a part of every segmentation; "
        "their parts are top, bottom"
    )
    assert message in result.stdout + result.stderr
    # The tables count the file's two parts (they said segment.parts' 4).
    snakemake(tmp_path, "--configfile", override(tmp_path, "four", base))
    table = (tmp_path / "results/s/tables/latest/table2.md").read_text()
    rows = [line.split(" | ")[:2] for line in table.splitlines()[2:]]
    assert rows and all(row == ["| s", "2"] for row in rows), table


def test_settings_that_no_method_of_the_config_uses_are_named(tmp_path):
    values = {
        "interpolate": {"methods": ["parts", "linear"], "seam_width": 5,
                        "contact_routes": 3},
        "evaluate": {"methods": ["linear", "arap"]},
        "augment": {"pairs": 0},
    }  # fmt: skip
    result = snakemake(tmp_path, "--configfile", override(tmp_path, "u", values), "-n")
    warnings = [line for line in result.stderr.splitlines() if "warning" in line]
    # contact_routes is the method parts'; seam_width the method paper's.
    assert warnings == [
        "partmorph: warning: interpolate.seam_width applies only to the method "
        "paper, which this config does not run"
    ]
    values = {"interpolate": {"methods": ["linear"], "avoid": ["pose_002"]},
              "evaluate": {"methods": ["arap"]}, "augment": {"pairs": 0}}  # fmt: skip
    result = snakemake(tmp_path, "--configfile", override(tmp_path, "a", values), "-n")
    assert (
        "partmorph: warning: interpolate.avoid applies only to the methods parts, "
        "paper, whole, none of which this config runs"
    ) in result.stderr


def test_the_provenance_records_the_database_the_run_used(default_run, tmp_path):
    generated = default_run / "results/humanoid/provenance/latest/provenance.json"
    assert "path" not in json.loads(generated.read_text())["config"]["database"]
    db, _ = sphere_database(tmp_path / "db")
    config = override(tmp_path, "db", small_config(db))
    snakemake(tmp_path, "provenance", "--configfile", config)
    record = tmp_path / "results/s/provenance/latest/provenance.json"
    # Not the default config's generated family, which it did not use.
    assert json.loads(record.read_text())["config"]["database"] == {
        "name": "s", "path": str(db)
    }  # fmt: skip


def test_a_cluster_jobs_parse_reads_one_header(tmp_path):
    """A cluster job parses the workflow too (Snakemake's remote mode): the
    main process checked every header, the job reads one, which still
    checks the label file's vertices."""
    db, sphere = sphere_database(tmp_path / "db")
    labels = tmp_path / "labels.json"
    n = len(sphere.vertices)
    labels.write_text(json.dumps({"top": list(range(n // 2)),
                                  "bottom": list(range(n // 2, n + 3))}))  # fmt: skip
    finer = trimesh.creation.icosphere(subdivisions=2)
    write_mesh(db / "3.ply", finer.vertices, finer.faces)
    config = override(tmp_path, "job", small_config(db))
    main = snakemake(tmp_path, "--configfile", config, "-n", check=False)
    assert (
        main.returncode != 0 and "3.ply: has 162 vertices" in main.stdout + main.stderr
    )
    job = snakemake(tmp_path, "--configfile", config, "-n", "--mode", "remote")
    assert "has 162 vertices" not in job.stdout + job.stderr
    (db / "3.ply").unlink()
    config = override(
        tmp_path, "labels", small_config(db, segment={"labels": str(labels)})
    )
    for mode in ("default", "remote"):
        job = snakemake(
            tmp_path, "--configfile", config, "-n", "--mode", mode, check=False
        )
        assert job.returncode != 0
        assert "part 'bottom' has vertex indices outside 0..41" in (
            job.stdout + job.stderr
        )


def test_a_database_of_mismatched_or_damaged_meshes_is_named(tmp_path):
    db, sphere = sphere_database(tmp_path / "db")
    config = override(tmp_path, "db", small_config(db))
    # What the headers show: before any job, naming the file.
    finer = trimesh.creation.icosphere(subdivisions=2)
    write_mesh(db / "3.ply", finer.vertices, finer.faces)
    result = snakemake(tmp_path, "--configfile", config, check=False)
    assert result.returncode != 0
    assert (
        f"config: database.path: {db / '3.ply'}: has 162 vertices but the other "
        "3 shapes (0.ply, 1.ply, 2.ply) have 42"
    ) in result.stderr
    (db / "3.ply").write_bytes(b"ply\nformat ascii 1.0\nnonsense")
    result = snakemake(tmp_path, "--configfile", config, check=False)
    assert result.returncode != 0
    assert f"config: database.path: {db / '3.ply'}: cannot read the mesh" in (
        result.stderr
    )
    assert not (tmp_path / "results").exists()
    # What only reading the vertices finds: the ingest job fails, and its
    # log, which names the file and the vertex, is on the terminal.
    lines = ["OFF", "42 80 0", "nan 0 0", *(" ".join(map(str, v))
             for v in sphere.vertices[1:]), *(f"3 {a} {b} {c}" for a, b, c
             in sphere.faces)]  # fmt: skip
    (db / "3.ply").unlink()
    (db / "3.off").write_text("\n".join(lines) + "\n")
    result = snakemake(tmp_path, "--configfile", config, check=False)
    assert result.returncode != 0
    said = re.escape(
        f"{db / '3.off'}: has non-finite coordinates (NaN or inf) at vertex 0"
    )
    assert re.search(
        rf"ERROR ingest \w+ failed: {said}\n", result.stdout + result.stderr
    )
    assert "Traceback" not in result.stdout + result.stderr
    # No artifact of the run at all: no database and no provenance record.
    written = [p for p in (tmp_path / "results" / "s").rglob("*") if p.is_file()]
    assert written and all("logs" in p.parts for p in written), written


def test_what_would_fail_late_fails_before_any_job(tmp_path):
    hand = real_database("hand")
    db = tmp_path / "db"
    db.mkdir()
    for name in ("0", "1", "2"):
        shutil.copy(hand / f"{name}.off", db / f"{name}.off")
    config = {
        "database": {"name": "hand", "path": str(db)},
        "interpolate": {"pairs": [["0", "1"]], "random_pairs": 0},
        "evaluate": {"pairs": 1, "parts": []},
    }
    # More parts than vertices (within the schema's cap).
    small, _ = sphere_database(tmp_path / "small")
    parts = override(
        tmp_path,
        "parts",
        {
            **config,
            "database": {"name": "s", "path": str(small)},
            "segment": {"parts": 50},
        },
    )
    result = snakemake(tmp_path, "--configfile", parts, check=False)
    assert result.returncode != 0
    assert "50 parts for meshes of 42 vertices" in result.stderr
    # A bad label file: refused at parse, naming it and the key.
    labels = tmp_path / "labels.json"
    labels.write_text('{"a": [1, [2, 3]]}')
    bad = override(tmp_path, "labels", {**config, "segment": {"labels": str(labels)}})
    result = snakemake(tmp_path, "--configfile", bad, check=False)
    assert result.returncode != 0
    assert f"config: segment.labels: {labels}: part 'a' needs" in result.stderr
    # Braces in a shape name would be wildcards in the workflow's patterns.
    shutil.move(db / "2.off", db / "a{2}.off")
    result = snakemake(
        tmp_path, "--configfile", override(tmp_path, "c", config), check=False
    )
    assert result.returncode != 0 and "WildcardError" not in result.stderr
    assert f"shape names with {{ or }}: {db / 'a{2}.off'}" in result.stderr
    assert not (tmp_path / "results").exists()
    # No viewer script: the DAG says so, no job runs.
    result = subprocess.run(
        snakemake_command(tmp_path / "w"),
        capture_output=True,
        text=True,
        env={**os.environ, "PARTMORPH_VIEWER_JS": str(tmp_path / "absent.js")},
    )
    assert result.returncode != 0
    assert f"the viewer script {tmp_path / 'absent.js'} is missing" in result.stderr
    assert not (tmp_path / "w" / "results").exists()


def _integer_keys(node, path=""):
    """(dotted key, schema) of every integer key of a schema; "[]" for items."""
    if "integer" in np.atleast_1d(node.get("type", [])):
        yield path, node
    for key, child in node.get("properties", {}).items():
        yield from _integer_keys(child, f"{path}.{key}".lstrip("."))
    if isinstance(node.get("items"), dict):
        yield from _integer_keys(node["items"], f"{path}[]")


def _enums(node, path=""):
    """(dotted key, enum) of every enumerated key of a schema."""
    if "enum" in node:
        yield path, node["enum"]
    for key, child in node.get("properties", {}).items():
        yield from _enums(child, f"{path}.{key}".lstrip("."))
    for child in (node.get("items"), *node.get("oneOf", []), *node.get("anyOf", [])):
        if isinstance(child, dict):
            yield from _enums(child, path)


def test_the_schemas_names_are_the_librarys():
    schema = yaml.safe_load((ROOT / "config" / "schema.yaml").read_text())
    enums = dict(_enums(schema))
    # An unquoted off is YAML's False: a format that no config could name.
    assert all(isinstance(v, str) for e in enums.values() for v in e), enums
    assert enums["export.format"] == list(MESH_FORMATS)


def test_every_integer_key_is_capped_as_the_library_caps_it():
    schema = yaml.safe_load((ROOT / "config" / "schema.yaml").read_text())
    maxima = {key: node.get("maximum") for key, node in _integer_keys(schema)}
    assert None not in maxima.values(), maxima
    library = {
        "database.generate.seed": MAX_SEED,
        "database.generate.shapes": MAX_SHAPES,
        "segment.parts": MAX_PARTS,
        "segment.max_shapes": MAX_SEGMENTATION_SHAPES,
        "graphs.neighbours": MAX_NEIGHBOURS,
        "graphs.dense_max_shapes": MAX_DENSE_SHAPES,
        "interpolate.random_pairs": MAX_PAIRS,
        "interpolate.pairs_seed": MAX_SEED,
        "interpolate.frames": MAX_FRAMES,
        "interpolate.seam_width": MAX_SEAM_WIDTH,
        "interpolate.blend_width": MAX_BLEND_WIDTH,
        "interpolate.taubin_passes": MAX_TAUBIN_PASSES,
        "interpolate.contact_routes": MAX_CONTACT_ROUTES,
        "evaluate.parts[]": MAX_PARTS,
        "evaluate.pairs": MAX_PAIRS,
        "evaluate.seed": MAX_SEED,
        "augment.pairs": MAX_PAIRS,
        "augment.seed": MAX_SEED,
        "augment.samples": MAX_FRAMES,
        "augment.admit_count": MAX_PAIRS * MAX_FRAMES,  # all the samples there are
        "render.pairs": MAX_PAIRS,
        "render.height": MAX_HEIGHT,
        "render.gif_steps": MAX_GIF_STEPS,
    }
    assert {key: maxima[key] for key in library} == library
    # The generated family's own ranges (`synthetic.articulated_family`).
    assert set(maxima) - set(library) == {"database.generate.resolution"}
    # The graphs' defaults are the library's too (`graphs.part_graphs`).
    graphs = schema["properties"]["graphs"]["properties"]
    assert graphs["neighbours"]["default"] == DEFAULT_NEIGHBOURS
    assert graphs["dense_max_shapes"]["default"] == DENSE_MAX_SHAPES
    # What used to pass and end in a 3.31 TiB MemoryError.
    config = {"database": {"name": "x", "path": "x"}, "interpolate": {"frames": 10**8}}
    with pytest.raises(jsonschema.ValidationError, match="is greater than the maximum"):
        jsonschema.validate(config, schema)


@pytest.mark.parametrize(
    "values, message",
    [({"interpolat": {"frames": 5}},
      "config: Additional properties are not allowed ('interpolat' was unexpected)"),
     ({"interpolate": {"methods": ["parts", "prats"]}},
      "config: interpolate.methods[1]: 'prats' is not one of"),
     ({"render": {"up": "w"}},
      "config: render.up: 'w' is not one of ['x', 'y', 'z', '-x', '-y', '-z']"),
     ({"render": {"up": 5}},
      "config: render.up: 5 is not of type 'null'; 5 is not of type 'string'"),
     ({"export": {"format": False}},
      "config: export.format: False is not of type 'string' (YAML reads an "
      "unquoted off, on, no or yes as a boolean: quote it)"),
     ({"render": {"up": False}}, "(YAML reads an unquoted off, on, no or yes"),
     # No string would do: no hint.
     ({"interpolate": {"frames": True}},
      "config: interpolate.frames: True is not of type 'integer'\n")],
)  # fmt: skip
def test_a_config_typo_is_named_without_the_schema(tmp_path, values, message):
    # Snakemake's own message follows the error with the whole schema and
    # config (1,300 lines for a top-level typo).
    bad = override(tmp_path, "typo", values)
    result = snakemake(tmp_path, "--configfile", bad, "-n", check=False)
    output = result.stdout + result.stderr
    assert result.returncode != 0
    assert message in output
    assert "description" not in output and len(output.splitlines()) < 20


@pytest.mark.parametrize(
    "values, key",
    [({"interpolate": {"frames": 7.0}}, "interpolate.frames: 7.0"),
     ({"evaluate": {"parts": [6, 8.0]}}, "evaluate.parts[1]: 8.0")],
)  # fmt: skip
def test_a_float_where_the_schema_wants_an_integer_is_refused(tmp_path, values, key):
    # JSON Schema's "integer" admits 7.0 and 8.0; range() and numpy do not.
    bad = override(tmp_path, "float", values)
    result = snakemake(tmp_path, "--configfile", bad, "-n", check=False)
    output = result.stdout + result.stderr  # a dry run logs to stdout
    assert result.returncode != 0
    assert f"config: {key} is not of type 'integer'" in output
    assert "Traceback" not in output


def test_report_gathers_the_tables_and_plot(default_run):
    # A zip: the viewer is a folder, which a single-file report cannot hold.
    snakemake(default_run, "--report", "report.zip")
    with zipfile.ZipFile(default_run / "report.zip") as report:
        names = report.namelist()
        html = report.read(next(n for n in names if n.endswith("report.html")))
        html = html.decode(errors="replace")
    # The viewer's folder, whole: its page beside its scripts.
    pages = [n for n in names if n.endswith("/index.html")]
    assert len(pages) == 1
    folder = pages[0].rsplit("/", 1)[0]
    assert {f"{folder}/viewer.js", f"{folder}/sequences.js"} <= set(names)
    assert "table1.csv" in html and "table2.csv" in html and "frames.png" in html
    assert "Table 2: mean V" in html  # the caption
    for name in (
        *("filmstrip.png", "methods.png", "paths.png", "sequence.gif"),
        *("segmentation.png", "timings.png", "provenance.json", "viewer"),
    ):
        assert name in html, name


def test_lint_is_clean():
    result = subprocess.run(
        [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "--lint"],
        capture_output=True, text=True, cwd=ROOT,
    )  # fmt: skip
    assert "Congratulations" in result.stdout + result.stderr, (
        result.stdout + result.stderr
    )


def test_hand_experiment_config(tmp_path):
    hand = real_database("hand")
    # The experiment as shipped, pointed at the data, with a small evaluation.
    here = override(
        tmp_path,
        "hand",
        {
            "database": {"name": "hand", "path": str(hand)},
            "evaluate": {"parts": [], "pairs": 2},
        },
    )
    snakemake(
        tmp_path, "--configfile", str(ROOT / "config/experiments/hand.yaml"), here
    )  # fmt: skip
    results = tmp_path / "results" / "hand"
    report = json.loads((results / "segment" / "latest" / "parts.json").read_text())
    assert len(report["parts"]) == 11
    sequences = list(
        (results / "interpolate" / "latest").glob("parts/*/*/summary.json")
    )
    assert len(sequences) == 3 + 2  # three random pairs and two evaluation pairs
    for path in sequences:
        summary = json.loads(path.read_text())
        assert len(summary["paths"]) == 11
    table2 = (results / "tables" / "latest" / "table2.csv").read_text().splitlines()
    assert len(table2) == 1 + 5 and all(",11," in row for row in table2[1:])


AUGMENT = {
    "augment": {"pairs": 6, "seed": 0, "samples": 3, "admit_count": 8},
    "evaluate": {"pairs": 2},
    "interpolate": {"random_pairs": 0},
}


@pytest.fixture(scope="module")
def augmented_run(tmp_path_factory) -> Path:
    workdir = tmp_path_factory.mktemp("augmented")
    snakemake(
        workdir, "augmentation", "--configfile", override(workdir, "augment", AUGMENT)
    )
    return workdir


def test_augmentation_admits_samples_that_trace_back_to_their_pair(augmented_run):
    results = augmented_run / "results"
    augment = results / "humanoid" / "augment" / "latest"
    pairs = json.loads((augment / "pairs" / "pairs.json").read_text())["pairs"]
    assert len({frozenset(p.values()) for p in pairs}) == 6  # distinct, unordered
    shapes = json.loads((augment / "database" / "shapes.json").read_text())
    assert len(shapes["original_shapes"]) == 24 and len(shapes["added"]) == 8
    # The mesh directory re-ingests (normal validation) into 24 + 8 shapes.
    db = ingest(augment / "database" / "meshes")
    assert db.shape_count == 32 and set(shapes["original_shapes"]) < set(db.names)
    # It knows its samples from its measured shapes (`Database.synthesized`).
    assert sorted(db.synthesized) == sorted(a["name"] for a in shapes["added"])
    aligned = Database.load(results / "humanoid" / "align" / "latest" / "aligned.npz")
    for name in shapes["original_shapes"]:
        assert np.array_equal(db.X[db.index(name)], aligned.X[aligned.index(name)])
    # augment.rank's default, auto: V for one subject, else V_lerp.
    admitted = json.loads((augment / "admitted" / "admitted.json").read_text())
    measure = admitted["measure"]
    assert admitted["rank"] == "auto"
    assert measure == sample_measure("auto", one_subject(aligned.X, aligned.F))
    changes = []
    for added in shapes["added"]:
        pair = augment / "samples" / added["source"] / added["target"]
        samples = np.load(pair / "samples.npz")
        i = int(np.flatnonzero(samples["alphas"] == added["alpha"])[0])
        assert 0 < added["alpha"] < 1
        assert np.array_equal(db.X[db.index(added["name"])], samples["frames"][i])
        scores = json.loads(
            (
                augment / "scores" / added["source"] / added["target"] / "scores.json"
            ).read_text()
        )
        sample = scores["samples"][i]
        assert (sample["V"], sample["V_lerp"]) == (added["V"], added["V_lerp"])
        ends = scores["source_volume"], scores["target_volume"]
        mean, line = (
            np.mean(ends),
            (1 - added["alpha"]) * ends[0] + added["alpha"] * ends[1],
        )
        unit = scores["unit"]
        assert added["V"] == pytest.approx(abs(mean - sample["volume"]) / unit)
        assert added["V_lerp"] == pytest.approx(abs(line - sample["volume"]) / unit)
        assert added["change"] == added[measure] * unit
        changes.append(added["change"])
    # The admitted are the smallest volume changes of all 6 x 3 samples.
    every = [
        s[measure] * scores["unit"]
        for path in (augment / "scores").glob("*/*/scores.json")
        for scores in [json.loads(path.read_text())]
        for s in scores["samples"]
    ]
    assert len(every) == 18 and changes == sorted(every)[:8]
    # The mesh directory is a database for the CLI like any other.
    out = augmented_run / "cli"
    command = [sys.executable, "-m", "partmorph.cli", "interpolate"]
    command += [str(augment / "database" / "meshes"), "--parts", "4", "--frames", "3"]
    command += ["--source", "pose_000", "--target", shapes["added"][0]["name"]]
    result = subprocess.run(
        [*command, "--out", str(out)], capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    assert len(list(out.glob("frame_*.ply"))) == 3


def test_the_augmented_database_runs_the_whole_chain(augmented_run):
    results = augmented_run / "results"
    augmented = results / "humanoid-A"
    for stage in ("ingest", "segment", "align", "graphs", "interpolate", "evaluate"):
        assert (augmented / stage / "latest").is_dir(), stage
    assert (
        Database.load(augmented / "ingest" / "latest" / "database.npz").shape_count
        == 32
    )
    # The chain's aligned database still knows its 8 synthesized shapes.
    aligned = Database.load(augmented / "align" / "latest" / "aligned.npz")
    assert len(aligned.synthesized) == 8
    original = np.load(results / "humanoid" / "segment" / "latest" / "segmentation.npz")
    inherited = np.load(augmented / "segment" / "latest" / "segmentation.npz")
    assert np.array_equal(original["labels"], inherited["labels"])
    table2 = (augmented / "tables" / "latest" / "table2.csv").read_text().splitlines()
    assert [r.split(",")[:3] for r in table2[1:]] == [
        ["humanoid-A", "10", m] for m in ("Ours", "Paper", "M1", "M2", "M5")
    ]
    comparison = (augmented / "comparison" / "latest" / "comparison.csv").read_text()
    rows = [r.split(",") for r in comparison.splitlines()[1:]]
    assert [r[:3] for r in rows] == [
        [db, "10", m]
        for db in ("humanoid", "humanoid-A")
        for m in ("Ours", "Paper", "M1")
    ]
    # Never evaluated on an augmentation pair, either way round.
    pairs = json.loads(
        (
            results / "humanoid" / "augment" / "latest" / "pairs" / "pairs.json"
        ).read_text()
    )["pairs"]
    used = {frozenset(p.values()) for p in pairs}
    evaluated = list((augmented / "evaluate" / "latest").glob("*/*/scores.json"))
    assert len(evaluated) == 2
    assert all(frozenset(p.parts[-3:-1]) not in used for p in evaluated)


def test_augmentation_repeats_exactly_and_a_new_seed_is_a_new_version(
    augmented_run, tmp_path
):
    augment = augmented_run / "results" / "humanoid" / "augment"
    first = sorted(p.name for p in augment.iterdir() if p.name != "latest")
    meshes = f"results/humanoid/augment/{first[0]}/database/meshes"
    # A fresh directory and an empty fTetWild cache: as on another machine.
    fresh = {
        **AUGMENT,
        "evaluate": {**AUGMENT["evaluate"], "cache": str(tmp_path / "c")},
    }
    snakemake(tmp_path, meshes, "--configfile", override(tmp_path, "augment", fresh))
    again, before = ingest(tmp_path / meshes), ingest(augmented_run / meshes)
    assert again.names == before.names and np.array_equal(again.X, before.X)

    old = {p: p.read_bytes() for p in augment.rglob("*") if p.is_file()}
    reseeded = {**AUGMENT, "augment": {**AUGMENT["augment"], "seed": 1}}
    snakemake(
        augmented_run, "augmentation",
        "--configfile", override(augmented_run, "seed1", reseeded),
        "--until", "augment_database",
    )  # fmt: skip
    assert len([p for p in augment.iterdir() if p.name != "latest"]) == 2
    assert all(path.read_bytes() == data for path, data in old.items())


SPARSE = {
    "graphs": {"dense_max_shapes": 12, "neighbours": 1},
    "augment": {"pairs": 3, "seed": 0, "samples": 2, "admit_count": 4},
    "evaluate": {"pairs": 1},
    "interpolate": {"random_pairs": 0},
    "render": {"pairs": 0},
}


def test_sparse_graphs_run_the_default_targets_and_the_augmentation(tmp_path):
    # 24 and 24 + 4 shapes, beyond graphs.dense_max_shapes: k-NN graphs of
    # one neighbour, which the queries across their components widen.
    sparse = override(tmp_path, "sparse", SPARSE)
    snakemake(tmp_path, "all", "augmentation", "--configfile", sparse)
    results = tmp_path / "results"
    widened = []
    for db, shapes in (("humanoid", 24), ("humanoid-A", 28)):
        graphs = results / db / "graphs" / "latest"
        summary = json.loads((graphs / "summary.json").read_text())
        assert (summary["kind"], summary["neighbours"]) == ("knn", 1)
        assert summary["shapes"] == shapes
        manifest = json.loads((graphs / "manifest.json").read_text())
        assert manifest["params"] == {"graphs": SPARSE["graphs"]}
        latest = results / db / "interpolate" / "latest"
        for method in METHODS:
            sequences = list(latest.glob(f"{method}/*/*/summary.json"))
            assert sequences, (db, method)
            for path in sequences:
                assert (path.parent / "frames.npz").is_file()
                paths = json.loads(path.read_text())["paths"]
                widened += [p["widened_neighbours"] for p in paths
                            if "widened_neighbours" in p]  # fmt: skip
        assert list((results / db / "evaluate" / "latest").glob("*/*/scores.json"))
        assert (results / db / "tables" / "latest" / "table2.csv").is_file()
    assert widened and set(widened) <= {2, 4, 8, 16, 23, 27}  # 2^i k or m - 1
    assert (
        results / "humanoid-A" / "comparison" / "latest" / "comparison.md"
    ).is_file()
    # Another k is another graphs version (and the stages downstream).
    other = override(
        tmp_path, "k2", {**SPARSE, "graphs": {**SPARSE["graphs"], "neighbours": 2}}
    )
    result = snakemake(tmp_path, "--configfile", other, "-n")
    planned = set(re.findall(r"graphs/([0-9a-f]{10})/graphs.npz", result.stdout))
    assert planned and planned.isdisjoint(versions(tmp_path, "graphs"))


def test_the_slurm_profile_spreads_every_pair_as_its_own_job(tmp_path):
    result = snakemake(
        tmp_path,
        "augmentation",
        "-n",
        "--workflow-profile",
        str(ROOT / "profiles/slurm"),
    )
    stats = dict(
        line.split()[:2]
        for line in result.stdout.splitlines()
        if line.startswith(("augment_sample ", "augment_score ", "evaluate "))
    )
    assert stats == {"augment_sample": "20", "augment_score": "20", "evaluate": "6"}


def test_the_parse_loads_no_mesh_geometry_or_graph_library():
    # Every Snakemake run, and every cluster job, parses rules/ first: what
    # the rule files import at top level is paid each time (a generated
    # database's parse reads no mesh and builds none).
    text = "".join(p.read_text() for p in sorted((ROOT / "rules").glob("*.smk")))
    modules = re.findall(r"^from (partmorph[\w.]*) import", text, re.MULTILINE)
    assert "partmorph.families" in modules
    heavy = (
        "trimesh", "pymeshlab", "igl", "pytetwild", "pyvista", "vtk", "matplotlib",
        "scipy", "faiss",
    )  # fmt: skip
    code = "; ".join(
        ["import sys", *(f"import {m}" for m in modules),
         f"print([m for m in {heavy!r} if m in sys.modules])"]
    )  # fmt: skip
    result = subprocess.run(
        [sys.executable, "-c", code],
        env={**os.environ, "PYTHONPATH": str(ROOT / "src")},
        capture_output=True,
        text=True,
        check=True,
    )
    assert result.stdout.strip() == "[]"
