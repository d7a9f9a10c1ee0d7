import os
from pathlib import Path

from snakemake.persistence.file import FilePersistence

from partmorph.workflow.provenance import write_manifest
from partmorph.workflow.resume import (
    Settled,
    manifest_outputs,
    marked_incomplete,
    settle_interrupted,
    snakemake_runs_here,
)


def _job(folder: Path, finished: bool) -> list[Path]:
    """A stage's outputs, a folder among them, and, if `finished`, its
    manifest, written last."""
    (folder / "viewer").mkdir(parents=True)
    outputs = [folder / "scores.json", folder / "viewer" / "index.html"]
    for path in outputs:
        path.write_text(path.name)
    manifest = folder / "manifest.json"
    if finished:
        write_manifest(manifest, "evaluate", "v1", [], outputs, {}, "now", folder)
    return [outputs[0], folder / "viewer", manifest]


def test_a_finished_job_loses_its_marks_and_a_cut_off_one_its_outputs(
    tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)  # Snakemake's keys are the rules' paths
    results = Path("results/db/evaluate/v1")
    finished = _job(results / "a", finished=True)
    # A path whose base64 is longer than a file name may be: a nested mark.
    cut_off = _job(results / ("b" * 100) / ("c" * 100) / "d", finished=False)
    elsewhere = Path("mine.txt")  # not the workflow's: left alone
    elsewhere.write_text("a user's file")
    snakemake = FilePersistence(path=tmp_path / ".snakemake", nolock=True)
    marks = [*finished, *cut_off, elsewhere]
    for path in marks:
        snakemake._mark_incomplete(str(path), None)
    # Another spelling of one path: marked twice.
    snakemake._mark_incomplete(str(tmp_path / finished[0]), None)
    marked = marked_incomplete(tmp_path / ".snakemake")
    assert set(marked) == {str(tmp_path / p) for p in marks}
    assert len(marked[str(tmp_path / finished[0])]) == 2
    assert str(tmp_path / results / "a" / "viewer") in manifest_outputs([results])

    settled = settle_interrupted(tmp_path / ".snakemake", [results, "results/absent"])
    assert settled == Settled(
        tuple(sorted(str(tmp_path / p) for p in finished)),
        tuple(sorted(str(tmp_path / p) for p in cut_off)),
    )
    assert all(p.exists() for p in finished) and elsewhere.exists()
    assert not any(os.path.lexists(p) for p in cut_off)
    # Snakemake, reading its marks afresh, has only the one outside.
    snakemake = FilePersistence(path=tmp_path / ".snakemake", nolock=True)
    keys = [str(p) for p in marks] + [str(tmp_path / finished[0])]
    assert snakemake._filter_incomplete_keys(keys) == {str(elsewhere)}
    assert settle_interrupted(tmp_path / ".snakemake", [results]) == Settled((), ())


def test_no_marks_read_no_manifest_and_a_lock_is_seen(tmp_path):
    assert marked_incomplete(tmp_path / ".snakemake") == {}
    unreadable = tmp_path / "v1" / "manifest.json"
    unreadable.parent.mkdir()
    unreadable.write_text("{")
    assert manifest_outputs([tmp_path / "v1"]) == set()
    assert settle_interrupted(tmp_path / ".snakemake", [tmp_path / "v1"]) == Settled(
        (), ()
    )
    assert not snakemake_runs_here(tmp_path / ".snakemake")
    FilePersistence(path=tmp_path / ".snakemake", nolock=True)
    assert not snakemake_runs_here(tmp_path / ".snakemake")  # made, not held
    # A running Snakemake's lock files, as `FilePersistence.lock` names them.
    (tmp_path / ".snakemake" / "locks" / "0.input.lock").write_text("")
    assert snakemake_runs_here(tmp_path / ".snakemake")
