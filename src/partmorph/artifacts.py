"""Deterministic, atomic writing of the library's artifacts.

Every artifact is written to a temporary sibling and renamed into place, so an
interrupted run never leaves a half-written file that looks complete; `.npz`
archives carry a fixed timestamp, so the same arrays give the same bytes.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import tempfile
import zipfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .errors import PartmorphError

_EPOCH = (1980, 1, 1, 0, 0, 0)


@contextlib.contextmanager
def _staging(parent: Path, name: str) -> Iterator[Path]:
    """A temporary directory in `parent`, which is created if missing.

    The temporary directory is always removed; on an exception, so are the
    folders created for it, if they are still empty.
    """
    created = [p for p in (parent, *parent.parents) if not p.exists()]
    tmp = None
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{name}.", dir=parent))
        yield tmp
    except BaseException:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        for folder in created:  # deepest first
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside `path`; rename it onto `path` on success.

    On an exception the temporary file or directory is removed and `path` is
    left untouched.
    """
    path = Path(path)
    with _staging(path.parent, path.name) as tmp:
        target = tmp / path.name
        yield target
        os.replace(target, path)


def ensure_new_directory(path: str | os.PathLike) -> None:
    """Refuse an output directory that exists and is not empty."""
    path = Path(path)
    if path.exists() and (not path.is_dir() or any(path.iterdir())):
        raise PartmorphError(
            f"{path} already exists and is not empty; choose a new output "
            "directory (nothing is overwritten)"
        )


@contextlib.contextmanager
def atomic_directory(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary directory that is renamed onto `path` on success.

    `path` must not exist, or be an empty directory: nothing is overwritten.
    On an exception the temporary directory is removed.
    """
    path = Path(path)
    ensure_new_directory(path)
    with _staging(path.parent, path.name) as tmp:
        yield tmp
        if path.exists():
            path.rmdir()
        os.rename(tmp, path)


def save_npz(path: str | os.PathLike, arrays: Mapping[str, Any]) -> None:
    """Write `arrays` to an uncompressed `.npz` with reproducible bytes."""
    with atomic_path(path) as tmp, zipfile.ZipFile(tmp, "w") as archive:
        for key in sorted(arrays):
            buffer = io.BytesIO()
            np.lib.format.write_array(
                buffer, np.asarray(arrays[key]), allow_pickle=False
            )
            info = zipfile.ZipInfo(f"{key}.npy", date_time=_EPOCH)
            info.external_attr = 0o644 << 16
            archive.writestr(info, buffer.getvalue())


def load_npz(path: str | os.PathLike, kind: str) -> dict[str, np.ndarray]:
    """Read an `.npz` artifact, naming `kind` (e.g. "database") in errors."""
    try:
        with np.load(path, allow_pickle=False) as data:
            return {key: data[key] for key in data.files}
    except (OSError, ValueError, zipfile.BadZipFile) as error:
        raise PartmorphError(
            f"cannot read the {kind} artifact {path}: {error}"
        ) from None


def write_json(path: str | os.PathLike, obj: Any) -> None:
    """Write `obj` as indented, key-sorted JSON (atomically)."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(obj, indent=2, sort_keys=True) + "\n")
