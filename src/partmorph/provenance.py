"""Versions and manifests of workflow artifacts.

A stage's version is a short hash of everything that determines its output:
its parameters, the versions of the stages it reads, and the hashes of the
input files. Changing any of them gives a new version directory, so older
results are never overwritten.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
from collections.abc import Iterable, Mapping
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

from . import __version__
from .artifacts import write_json

PACKAGES = (
    "partmorph",
    "numpy",
    "scipy",
    "trimesh",
    "pymeshlab",
    "libigl",
    "PyYAML",
    "pytetwild",
    "pyvista",
    "vtk",
    "matplotlib",
    "pillow",
    "pygltflib",
    "snakemake",
)


def sha256_file(path: str | os.PathLike) -> str:
    """Hex sha256 of one file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def files_digest(paths: Iterable[str | os.PathLike]) -> dict[str, str]:
    """sha256 of each file, keyed by its name."""
    return {Path(p).name: sha256_file(p) for p in sorted(paths, key=str)}


def stage_version(
    stage: str,
    params: Mapping[str, Any],
    upstream: Iterable[str] = (),
    inputs: Mapping[str, str] | None = None,
) -> str:
    """A 10-character version for a stage from what determines its output.

    Parameters
    ----------
    stage : stage name.
    params : the stage's parameters (JSON-serialisable).
    upstream : versions of the artifacts the stage reads.
    inputs : sha256 of input files that are not artifacts (name -> hash).
    """
    key = {
        "stage": stage,
        "params": params,
        "upstream": list(upstream),
        "inputs": dict(inputs or {}),
        "partmorph": __version__,
    }
    text = json.dumps(key, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:10]


def package_versions() -> dict[str, str]:
    versions = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def git_commit(directory: str | os.PathLike) -> str:
    """The commit of the repository holding `directory` ("unknown" outside git)."""
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=directory,
            capture_output=True,
            text=True,
            check=True,
        )
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=directory,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        return out.stdout.strip() + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds")


def write_manifest(
    path: str | os.PathLike,
    stage: str,
    version: str,
    inputs: Iterable[str | os.PathLike],
    outputs: Iterable[str | os.PathLike],
    params: Mapping[str, Any],
    started: str,
    repository: str | os.PathLike,
) -> None:
    """Write `manifest.json`: what went in (with sha256), what came out, how.

    Parameters
    ----------
    path : where the manifest goes (beside the artifact).
    stage, version : the stage and its version.
    inputs, outputs : files read and written (hashed now).
    params : the stage's parameters.
    started : start time (`now()` when the stage began).
    repository : a directory inside the project's git checkout.
    """
    write_json(
        path,
        {
            "stage": stage,
            "version": version,
            "inputs": {str(p): sha256_file(p) for p in inputs},
            "outputs": {str(p): sha256_file(p) for p in outputs},
            "params": dict(params),
            "packages": package_versions(),
            "git_commit": git_commit(repository),
            "started": started,
            "finished": now(),
        },
    )


def point_latest(version_dir: str | os.PathLike) -> None:
    """Make `<stage>/latest` a symlink to the version directory just written."""
    version_dir = Path(version_dir)
    link = version_dir.parent / "latest"
    tmp = version_dir.parent / f".latest.{os.getpid()}"
    if tmp.is_symlink() or tmp.exists():
        tmp.unlink()
    tmp.symlink_to(version_dir.name)
    os.replace(tmp, link)
