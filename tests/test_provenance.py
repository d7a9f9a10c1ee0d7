"""Stage versions from code, and finished artifacts checked against manifests."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from conftest import ROOT

from partmorph.io.artifacts import write_json
from partmorph.workflow import provenance
from partmorph.workflow.provenance import (
    PACKAGE,
    _imported_modules,
    augmented_database_of,
    foreign_ingest_input,
    now,
    source_digest,
    stage_version,
    verify_outputs,
    write_manifest,
)


def closure(script):
    todo, seen = [script.resolve()], set()
    while todo:
        path = todo.pop()
        if path not in seen:
            seen.add(path)
            todo += _imported_modules(path)
    return {str(p.relative_to(PACKAGE)) for p in seen if p.is_relative_to(PACKAGE)}


def test_a_script_depends_on_what_it_imports_and_their_imports():
    found = closure(ROOT / "scripts" / "graphs.py")
    # graphs.py imports partmorph.workflow.pipeline, which imports
    # partmorph.interpolate, which imports partmorph.merge...; and each
    # package's __init__ counts.
    assert {
        "__init__.py", "workflow/__init__.py", "workflow/pipeline.py",
        "graphs.py", "merge.py",
    } <= found  # fmt: skip
    assert "present/render.py" not in found and "cli.py" not in found


def test_imports_inside_functions_and_relative_imports_count(tmp_path):
    script = tmp_path / "stage.py"
    script.write_text("def main():\n    from partmorph import metrics\n")
    found = closure(script)
    assert {"__init__.py", "metrics.py", "selfunion.py", "geometry.py"} <= found


def test_a_changed_script_changes_the_digest_and_the_version(tmp_path):
    script = tmp_path / "stage.py"
    script.write_text("from partmorph.bezier import bezier_frames\n")
    before = source_digest([script])
    assert source_digest([script]) == before
    script.write_text(script.read_text() + "# a comment\n")
    after = source_digest([script])
    assert after != before
    assert stage_version("s", {}, code=before) != stage_version("s", {}, code=after)


def write_stage(directory, files):
    directory.mkdir(parents=True)
    outputs = {}
    for name, data in files.items():
        (directory / name).write_bytes(data)
        outputs[str(directory / name)] = provenance.sha256_file(directory / name)
    (directory / "manifest.json").write_text(json.dumps({"outputs": outputs}))


def test_verify_outputs_names_corrupt_and_missing_files(tmp_path):
    stage = tmp_path / "align" / "v1"
    write_stage(stage, {"a.npz": b"aaaa", "b.json": b"{}", "c.npz": b"cc"})
    assert verify_outputs([stage, tmp_path / "absent"]) == []
    (stage / "a.npz").write_bytes(b"aaab")
    (stage / "b.json").unlink()
    (stage / "c.npz").write_bytes(b"cc")  # rewritten, same bytes: fine
    problems = verify_outputs([stage])
    assert len(problems) == 2
    assert problems[0].startswith(f"{stage / 'a.npz'}: corrupt")
    assert problems[1].startswith(f"{stage / 'b.json'}: missing")


def test_unchanged_files_are_not_read_again(tmp_path, monkeypatch):
    stage = tmp_path / "graphs" / "v1"
    write_stage(stage, {"g.npz": b"g" * 1000})
    cache = tmp_path / "state" / "verified.json"
    assert verify_outputs([stage], cache) == []
    reads = []
    real = provenance.sha256_file
    monkeypatch.setattr(provenance, "sha256_file", lambda p: reads.append(p) or real(p))
    assert verify_outputs([stage], cache) == []
    assert reads == []
    # A new mtime is read again, and caught.
    (stage / "g.npz").write_bytes(b"h" * 1000)
    os.utime(stage / "g.npz", ns=(1, 1))
    assert len(verify_outputs([stage], cache)) == 1
    assert reads == [str(stage / "g.npz")]


@pytest.mark.parametrize("absolute", [False, True])
def test_a_moved_results_folder_still_verifies(tmp_path, monkeypatch, absolute):
    monkeypatch.chdir(tmp_path)
    stage = Path("results/db/align/v1")
    stage = tmp_path / stage if absolute else stage
    stage.mkdir(parents=True)
    (stage / "a.npz").write_bytes(b"aaaa")
    (stage / "pairs").mkdir()
    manifest = stage / "pairs" / "manifest.json"
    write_manifest(manifest, "align", "v1", [], [stage / "a.npz"], {}, now(), tmp_path)
    # Named from the manifest's folder, not from the working directory.
    assert json.loads(manifest.read_text())["outputs"] == {
        "../a.npz": provenance.sha256_file(stage / "a.npz")
    }
    Path("results").rename("moved")
    moved = Path("moved/db/align/v1")
    moved = tmp_path / moved if absolute else moved
    assert verify_outputs([moved]) == []
    (moved / "a.npz").write_bytes(b"aaab")
    assert verify_outputs([moved]) == [
        f"{moved / 'a.npz'}: corrupt (its sha256 is not the one "
        f"{moved / 'pairs' / 'manifest.json'} records)"
    ]


def test_a_manifest_without_a_map_of_outputs_is_named(tmp_path):
    stage = tmp_path / "align" / "v1"
    stage.mkdir(parents=True)
    (stage / "manifest.json").write_text('{"outputs": []}')
    assert verify_outputs([stage]) == [
        f"{stage / 'manifest.json'}: not a readable manifest"
    ]


def test_augmented_database_of_name_the_database_augmented():
    meshes = "augment/0a1b2c3d4e/database/meshes"
    assert augmented_database_of(f"results/scape/{meshes}/mesh000.ply") == "scape"
    assert augmented_database_of(f"/moved/elsewhere/hand/{meshes}/0.ply") == "hand"
    assert augmented_database_of("../shared/data/scape/mesh000.off") is None
    assert augmented_database_of(f"scape/{meshes}") is None  # the folder, no file
    assert augmented_database_of("results/scape/augment/v/other/meshes/a.ply") is None


def test_foreign_ingest_input_is_the_first_input_another_database_made(tmp_path):
    ingest = tmp_path / "scape-A" / "ingest"
    assert foreign_ingest_input(tmp_path / "scape-A", "scape") is None  # no folder
    own = "results/scape/augment/0a1b2c3d4e/database/meshes/mesh000.ply"
    for version, inputs in (("a", {own: "0"}), ("b", {own: "0", "x/0.off": "0"})):
        (ingest / version).mkdir(parents=True)
        write_json(ingest / version / "manifest.json", {"inputs": inputs})
    (ingest / "c").mkdir()
    (ingest / "c" / "manifest.json").write_text("{not json")  # says nothing
    assert foreign_ingest_input(tmp_path / "scape-A", "scape") == "x/0.off"
    assert foreign_ingest_input(tmp_path / "scape-A", "hand") == own
    (ingest / "b" / "manifest.json").unlink()
    assert foreign_ingest_input(tmp_path / "scape-A", "scape") is None
