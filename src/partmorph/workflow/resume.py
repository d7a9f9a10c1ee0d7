"""What an interrupted run leaves behind, settled before the next run.

Snakemake marks a job's outputs incomplete when the job starts and unmarks
them when it registers the job's end; an interrupt (Ctrl-C, SIGTERM) in
between leaves the marks, on whatever outputs the job had written. The next
run (the profiles' ``rerun-incomplete``) forces the job, and Snakemake 9.27
then never visits the jobs downstream of a forced one whose inputs from it
are ancient and exist (ours all are, `rules/common.smk`'s ``settled``):
their own missing outputs, and every job they lead to, are left out, and the
run ends "done" with work undone (snakemake/snakemake#4166 reports the same
skip).

A stage writes its manifest last, listing every other output with its
sha256 (`workflow.stage.stage`). `settle_interrupted`, run at parse once
the manifests are verified (`provenance.verify_outputs`), removes the marks
of every output a manifest lists (that job finished), and removes the other
marked outputs with their marks (that job was cut off, and Snakemake would
remove them before running it again): either way no marked output is left
to force a job.
"""

from __future__ import annotations

import binascii
import os
import shutil
from base64 import urlsafe_b64decode
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from .provenance import manifests


def marked_incomplete(persistence: str | os.PathLike) -> dict[str, list[Path]]:
    """The outputs Snakemake has marked incomplete.

    Parameters
    ----------
    persistence : Snakemake's folder (``.snakemake`` in the working
        directory).

    Returns
    -------
    Real path (`os.path.realpath`) of every marked output -> its marker
    files under ``incomplete/`` (one per spelling of the path it was marked
    under). A marker names its output in URL-safe base64, split into nested
    folders of at most the file system's name length, each folder's name led
    by "@" (Snakemake's `FilePersistence`).
    """
    root = Path(persistence) / "incomplete"
    marked: dict[str, list[Path]] = {}
    for folder, _, names in os.walk(root):
        chunks = [part.lstrip("@") for part in Path(folder).relative_to(root).parts]
        for name in names:
            try:
                key = urlsafe_b64decode("".join([*chunks, name])).decode()
            except (binascii.Error, UnicodeDecodeError):
                continue  # not a marker ("migration_underway")
            marked.setdefault(os.path.realpath(key), []).append(Path(folder) / name)
    return marked


def manifest_outputs(directories: Iterable[str | os.PathLike]) -> set[str]:
    """Real paths of every readable `manifest.json` under `directories` (the
    version folders; missing ones are skipped), of the outputs each one
    lists, and of the folders between those and the manifest's (an output
    that is a folder, such as the viewer's, is listed file by file)."""
    finished = set()
    for manifest, outputs in manifests(directories):
        if outputs is None:
            continue  # `provenance.verify_outputs` names it
        here = Path(os.path.realpath(manifest.parent))
        finished.add(str(here / manifest.name))
        for name in outputs:
            path = Path(os.path.realpath(name))
            finished.add(str(path))
            for folder in path.parents:  # those below the manifest's
                if folder == here or here not in folder.parents:
                    break
                finished.add(str(folder))
    return finished


@dataclass(frozen=True)
class Settled:
    """What `settle_interrupted` did (real paths, sorted).

    Attributes
    ----------
    finished : marked outputs of finished jobs, whose marks it removed.
    removed : marked outputs of jobs cut off before their manifest, which it
        removed with their marks.
    """

    finished: tuple[str, ...]
    removed: tuple[str, ...]


def settle_interrupted(
    persistence: str | os.PathLike, directories: Iterable[str | os.PathLike]
) -> Settled:
    """Settle Snakemake's incomplete marks on the outputs in `directories`.

    Parameters
    ----------
    persistence : Snakemake's folder (``.snakemake``).
    directories : the version folders whose manifests the parse has verified
        (`provenance.verify_outputs`): a manifest there is a finished job's.
        Marked outputs outside them are left as they are.

    Returns
    -------
    The `Settled` outputs.

    Notes
    -----
    Call it only when no other Snakemake runs in the working directory (its
    lock, ``.snakemake/locks``, is free): a running job's outputs are marked
    until it ends.
    """
    marked = marked_incomplete(persistence)
    if not marked:  # the usual case: no manifest is read
        return Settled((), ())
    inside = [os.path.realpath(d) + os.sep for d in directories]
    ours = [path for path in marked if any(path.startswith(d) for d in inside)]
    finished = manifest_outputs(directories)
    root = Path(persistence) / "incomplete"
    for path in ours:
        if path not in finished and os.path.lexists(path):
            if os.path.isdir(path) and not os.path.islink(path):
                shutil.rmtree(path)
            else:
                os.unlink(path)
        for marker in marked[path]:
            _unmark(marker, root)
    return Settled(
        tuple(sorted(p for p in ours if p in finished)),
        tuple(sorted(p for p in ours if p not in finished)),
    )


def _unmark(marker: Path, root: Path) -> None:
    """Remove one marker file, and the nested folders of a long name that
    it leaves empty."""
    marker.unlink(missing_ok=True)
    for folder in marker.parents:
        if folder == root:
            break
        try:
            folder.rmdir()
        except OSError:  # another mark's folder too
            break


def snakemake_runs_here(persistence: str | os.PathLike) -> bool:
    """Whether a Snakemake holds the working directory's lock (or one that
    was killed left it: ``snakemake --unlock`` frees it)."""
    locks = Path(persistence) / "locks"
    return locks.is_dir() and any(locks.iterdir())
