from pathlib import Path

from snakemake.persistence.file import FilePersistence

from partmorph.workflow.provenance import write_manifest
from partmorph.workflow.resume import (
    manifest_outputs,
    marked_incomplete,
    settle_finished,
)


def _finished_job(folder: Path) -> list[Path]:
    """A stage's outputs, a folder among them, and its manifest, last."""
    (folder / "viewer").mkdir(parents=True)
    outputs = [folder / "scores.json", folder / "viewer" / "index.html"]
    for path in outputs:
        path.write_text(path.name)
    manifest = folder / "manifest.json"
    write_manifest(manifest, "evaluate", "v1", [], outputs, {}, "now", folder)
    return [*outputs, folder / "viewer", manifest]


def test_the_marks_of_a_finished_job_go_and_a_cut_off_jobs_stay(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # Snakemake's keys are the rules' paths
    results = Path("results/db/evaluate/v1")
    finished = _finished_job(results / "a")
    # A path whose base64 is longer than a file name may be: a nested mark.
    deep = results / ("b" * 100) / ("c" * 100) / ("d" * 100) / "scores.json"
    deep.parent.mkdir(parents=True)
    deep.write_text("cut off before its manifest")
    snakemake = FilePersistence(path=tmp_path / ".snakemake", nolock=True)
    for path in [*finished, deep]:
        snakemake._mark_incomplete(str(path), None)
    marked = marked_incomplete(tmp_path / ".snakemake")
    assert set(marked) == {str(tmp_path / p) for p in [*finished, deep]}
    assert str(tmp_path / results / "a" / "viewer") in manifest_outputs([results])

    settled = settle_finished(tmp_path / ".snakemake", [results, "results/absent"])
    assert settled == sorted(str(tmp_path / p) for p in finished)
    # Snakemake, reading its marks afresh, sees the cut-off job only.
    snakemake = FilePersistence(path=tmp_path / ".snakemake", nolock=True)
    keys = [str(p) for p in [*finished, deep]]
    assert snakemake._filter_incomplete_keys(keys) == {str(deep)}
    assert settle_finished(tmp_path / ".snakemake", [results]) == []


def test_no_marks_read_no_manifest(tmp_path):
    assert marked_incomplete(tmp_path / ".snakemake") == {}
    unreadable = tmp_path / "v1" / "manifest.json"
    unreadable.parent.mkdir()
    unreadable.write_text("{")
    assert manifest_outputs([tmp_path / "v1"]) == set()
    assert settle_finished(tmp_path / ".snakemake", [tmp_path / "v1"]) == []
