"""What an interrupted run leaves behind, settled before the next run.

Snakemake marks a job's outputs incomplete when the job starts and unmarks
them when it registers the job's end. An interrupt (Ctrl-C, SIGTERM) that
lands between a stage's last write and that registration leaves finished
outputs marked. The next run (the profiles' ``rerun-incomplete``) forces
those jobs, and Snakemake 9.27 then never visits the jobs downstream of a
forced one whose inputs from it are ancient and exist (ours are all ancient,
`rules/common.smk`'s ``settled``): their own missing outputs, and every job
they lead to, are left out, and the run ends "done" with the work undone
(snakemake/snakemake#4166 reports the same skip).

A stage writes its manifest last, listing every other output with its
sha256 (`workflow.stage.stage`); once the parse has verified the manifests
(`provenance.verify_outputs`), a job whose outputs a manifest lists has
finished, and its marks are stale. `settle_finished` removes them, so that
the next run sees those jobs as done.
"""

from __future__ import annotations

import binascii
import json
import os
from base64 import urlsafe_b64decode
from collections.abc import Iterable
from pathlib import Path


def marked_incomplete(persistence: str | os.PathLike) -> dict[str, Path]:
    """The outputs Snakemake has marked incomplete, by absolute path.

    Parameters
    ----------
    persistence : Snakemake's folder (``.snakemake`` in the working
        directory).

    Returns
    -------
    Absolute path of every marked output -> its marker file under
    ``incomplete/``. A marker names its output in URL-safe base64, split into
    nested folders of at most the file system's name length, each folder's
    name led by "@" (Snakemake's `FilePersistence`).
    """
    root = Path(persistence) / "incomplete"
    marked = {}
    for folder, _, names in os.walk(root):
        chunks = [part.lstrip("@") for part in Path(folder).relative_to(root).parts]
        for name in names:
            try:
                key = urlsafe_b64decode("".join([*chunks, name])).decode()
            except (binascii.Error, UnicodeDecodeError):
                continue  # not a marker ("migration_underway")
            marked[os.path.abspath(key)] = Path(folder) / name
    return marked


def manifest_outputs(directories: Iterable[str | os.PathLike]) -> set[str]:
    """Absolute paths of every `manifest.json` under `directories` (the
    version folders; missing ones are skipped), of the outputs each one
    lists, and of the folders between those and the manifest's (an output
    that is a folder, such as the viewer's, is listed file by file).
    Unreadable manifests are left out (`provenance.verify_outputs` names
    them)."""
    finished = set()
    for directory in map(Path, directories):
        if not directory.is_dir():
            continue
        for manifest in directory.rglob("manifest.json"):
            try:
                data = json.loads(manifest.read_text())
                outputs = list(data["outputs"])
            except (OSError, ValueError, KeyError, TypeError):
                continue
            # Older manifests name their files from the working directory.
            base = manifest.parent if data.get("relative_to") == "manifest" else None
            here = Path(os.path.abspath(manifest.parent))
            finished.add(str(here / manifest.name))
            for name in outputs:
                path = Path(os.path.abspath(name if base is None else base / name))
                finished.add(str(path))
                # The folders between it and the manifest's.
                for folder in path.parents:
                    if folder == here or here not in folder.parents:
                        break
                    finished.add(str(folder))
    return finished


def settle_finished(
    persistence: str | os.PathLike, directories: Iterable[str | os.PathLike]
) -> list[str]:
    """Remove Snakemake's incomplete marks of the outputs of finished jobs.

    Parameters
    ----------
    persistence : Snakemake's folder (``.snakemake``).
    directories : the version folders whose manifests the parse has verified
        (`provenance.verify_outputs`): a manifest there is a finished job's.

    Returns
    -------
    The absolute paths whose marks were removed, sorted. Marks of outputs
    no manifest lists (a job that was cut off) stay: that job runs again.
    """
    marked = marked_incomplete(persistence)
    if not marked:  # the usual case: no manifest is read
        return []
    root = Path(persistence) / "incomplete"
    settled = sorted(set(marked) & manifest_outputs(directories))
    for path in settled:
        marker = marked[path]
        marker.unlink(missing_ok=True)
        # Long names are nested folders: remove the ones left empty.
        for folder in marker.parents:
            if folder == root:
                break
            try:
                folder.rmdir()
            except OSError:  # another mark's folder too
                break
    return settled
