"""Versions and manifests of workflow artifacts.

A stage's version is a short hash of everything that determines its output:
its parameters, the versions of the stages it reads, and the hashes of the
input files. Changing any of them gives a new version directory, so older
results are never overwritten.
"""

from __future__ import annotations

import ast
import contextlib
import functools
import hashlib
import json
import os
import platform
import subprocess
from collections.abc import Iterable, Iterator, Mapping
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

from .. import __version__
from ..io.artifacts import write_json

PACKAGES = (
    "partmorph",
    "numpy",
    "scipy",
    "qdldl",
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


PACKAGE = Path(__file__).resolve().parents[1]


def _module_file(name: str) -> Path | None:
    """The source file of the partmorph module `name` ("partmorph.x.y")."""
    parts = name.split(".")
    if parts[0] != "partmorph":
        return None
    base = PACKAGE.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _imported_modules(path: Path) -> tuple[Path, ...]:
    """The partmorph source files that the Python file `path` imports,
    anywhere in it (imports inside functions too)."""
    info = path.stat()
    return _imports_of(path, info.st_size, info.st_mtime_ns)


@functools.cache
def _imports_of(path: Path, size: int, mtime_ns: int) -> tuple[Path, ...]:
    """`_imported_modules` of one state of the file (size and mtime)."""
    module = None
    if path.is_relative_to(PACKAGE):
        relative = path.relative_to(PACKAGE.parent).with_suffix("")
        module = ".".join(
            relative.parts[:-1] if path.name == "__init__.py" else relative.parts
        )
    found = []
    for node in ast.walk(ast.parse(path.read_bytes(), filename=str(path))):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                if module is None:
                    continue
                package = module.split(".")
                package = package[
                    : len(package) - node.level + (path.name == "__init__.py")
                ]
                base = ".".join([*package, *([base] if base else [])])
            # `from partmorph import x` may name a module x or an attribute.
            names = [base, *(f"{base}.{alias.name}" for alias in node.names)]
        else:
            continue
        for name in names:
            # Importing a module imports the packages that hold it.
            prefixes = name.split(".")
            for end in range(1, len(prefixes) + 1):
                file = _module_file(".".join(prefixes[:end]))
                if file is not None:
                    found.append(file)
    return tuple(dict.fromkeys(found))


def source_digest(scripts: Iterable[str | os.PathLike]) -> str:
    """sha256 of the code a stage runs: its rule scripts and every partmorph
    module they import, directly or through each other.

    Part of a stage's version, so that changed code makes a new version
    instead of rerunning a finished one in place. Only the files' bytes
    count, not where the checkout is.
    """
    todo = [Path(s).resolve() for s in scripts]
    seen: dict[Path, None] = {}
    while todo:
        path = todo.pop()
        if path not in seen:
            seen[path] = None
            todo += _imported_modules(path)
    digest = hashlib.sha256()
    # Scripts by name, library modules by their path in the package.
    for name, path in sorted(
        (str(p.relative_to(PACKAGE)) if p.is_relative_to(PACKAGE) else p.name, p)
        for p in seen
    ):
        digest.update(f"{name}\0{sha256_file(path)}\0".encode())
    return digest.hexdigest()


def stage_version(
    stage: str,
    params: Mapping[str, Any],
    upstream: Iterable[str] = (),
    inputs: Mapping[str, str] | None = None,
    code: str = "",
) -> str:
    """A 10-character version for a stage from what determines its output.

    Parameters
    ----------
    stage : stage name.
    params : the stage's parameters (JSON-serialisable).
    upstream : versions of the artifacts the stage reads.
    inputs : sha256 of input files that are not artifacts (name -> hash).
    code : digest of the code that makes it (`source_digest`).
    """
    key = {
        "stage": stage,
        "params": params,
        "upstream": list(upstream),
        "inputs": dict(inputs or {}),
        "partmorph": __version__,
        "code": code,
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
    inputs, outputs : files read and written (hashed now); the outputs,
        which lie in the manifest's version folder, are named from the
        manifest's folder, so that a results folder can be moved or renamed
        (the inputs as given: from the working directory, or absolute).
    params : the stage's parameters.
    started : start time (`now()` when the stage began).
    repository : a directory inside the project's git checkout.
    """
    here = os.path.abspath(Path(path).parent)
    write_json(
        path,
        {
            "stage": stage,
            "version": version,
            "relative_to": "manifest",
            "inputs": {str(p): sha256_file(p) for p in inputs},
            "outputs": {
                os.path.relpath(os.path.abspath(p), here): sha256_file(p)
                for p in outputs
            },
            "params": dict(params),
            "packages": package_versions(),
            "git_commit": git_commit(repository),
            "started": started,
            "finished": now(),
        },
    )


def manifests(
    directories: Iterable[str | os.PathLike],
) -> Iterator[tuple[Path, dict[str, str] | None]]:
    """Every `manifest.json` under `directories` (version folders; missing
    ones are skipped), with the outputs it lists.

    Yields
    ------
    manifest : its path.
    outputs : output path -> recorded sha256, the paths as the manifest
        names them from its folder (older manifests: from the working
        directory); None for a manifest that cannot be read.
    """
    for directory in map(Path, directories):
        if not directory.is_dir():
            continue
        for manifest in sorted(directory.rglob("manifest.json")):
            try:
                data = json.loads(manifest.read_text())
                outputs = data["outputs"]
                if not isinstance(outputs, dict):
                    raise TypeError("outputs")
            except (OSError, ValueError, KeyError, TypeError):
                yield manifest, None
                continue
            # Older manifests name their files from the working directory.
            base = manifest.parent if data.get("relative_to") == "manifest" else None
            yield (
                manifest,
                {
                    named if base is None else os.path.normpath(base / named): recorded
                    for named, recorded in outputs.items()
                },
            )


def verify_outputs(
    directories: Iterable[str | os.PathLike], cache: str | os.PathLike | None = None
) -> list[str]:
    """Check finished artifacts against their manifests.

    Every output that a `manifest.json` under `directories` lists must still
    exist with the sha256 the manifest records. A file whose size and mtime
    are those of its last check is not read again (`cache`, a JSON file of
    path -> [size, mtime_ns, sha256], kept up to date when writable).

    Parameters
    ----------
    directories : version directories (missing ones are skipped).
    cache : the check's cache file; None reads every file.

    Returns
    -------
    One line per missing or changed file, naming it and its manifest.
    """
    known: dict[str, list] = {}
    if cache is not None:
        with contextlib.suppress(OSError, ValueError):
            known = json.loads(Path(cache).read_text())
    checked: dict[str, list] = {}
    problems = []
    for manifest, outputs in manifests(directories):
        if outputs is None:
            problems.append(f"{manifest}: not a readable manifest")
            continue
        for name, recorded in outputs.items():
            try:
                info = os.stat(name)
            except OSError:
                problems.append(f"{name}: missing, though {manifest} lists it")
                continue
            entry = known.get(name)
            if entry is None or entry[:2] != [info.st_size, info.st_mtime_ns]:
                entry = [info.st_size, info.st_mtime_ns, sha256_file(name)]
            checked[name] = entry
            if entry[2] != recorded:
                problems.append(
                    f"{name}: corrupt (its sha256 is not the one {manifest} records)"
                )
    if cache is not None and checked != known:
        with contextlib.suppress(OSError):  # a read-only results folder
            write_json(cache, checked)
    return problems


AUGMENTED_MESHES = "database/meshes"
"""Where in its augment version folder an augmented database's meshes go
(`rules/augment.smk`), which its ingest reads."""


def augmented_database_of(path: str | os.PathLike) -> str | None:
    """The database whose augmentation made the input file `path`, or None.

    An augmented database's ingest reads
    ``<results>/<database>/augment/<version>/database/meshes/<file>``
    (`AUGMENTED_MESHES`); the results folder may have moved since, so only
    the path's last six parts count.
    """
    parts = Path(path).parts
    meshes = tuple(AUGMENTED_MESHES.split("/"))
    if len(parts) >= 6 and parts[-5] == "augment" and parts[-3:-1] == meshes:
        return parts[-6]
    return None


def foreign_ingest_input(
    database_dir: str | os.PathLike, augmented_from: str
) -> str | None:
    """An input that a finished ingest version of the results folder
    `database_dir` read and that the augmentation of the database
    `augmented_from` did not make (`augmented_database_of`), or None: a folder
    the augmented database would share with another database (from the
    ingest manifests; unreadable ones say nothing).
    """
    for manifest in sorted(Path(database_dir, "ingest").glob("*/manifest.json")):
        try:
            inputs = json.loads(manifest.read_text())["inputs"]
        except (OSError, ValueError, KeyError, TypeError):
            continue
        for name in inputs:
            if augmented_database_of(name) != augmented_from:
                return str(name)
    return None


def point_latest(version_dir: str | os.PathLike) -> None:
    """Make `<stage>/latest` a symlink to the version directory just written."""
    version_dir = Path(version_dir)
    link = version_dir.parent / "latest"
    tmp = version_dir.parent / f".latest.{os.getpid()}"
    if tmp.is_symlink() or tmp.exists():
        tmp.unlink()
    tmp.symlink_to(version_dir.name)
    os.replace(tmp, link)
