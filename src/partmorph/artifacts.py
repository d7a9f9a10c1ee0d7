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
import signal
import stat
import tempfile
import threading
import zipfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .errors import PartmorphError

_EPOCH = (1980, 1, 1, 0, 0, 0)


class Terminated(BaseException):
    """SIGTERM (kill, timeout, a batch scheduler) raised like Ctrl-C, so that
    what is being written is removed on the way out."""


def _terminate(signum, frame):
    raise Terminated


@contextlib.contextmanager
def sigterm_raises() -> Iterator[None]:
    """Within the block, SIGTERM raises `Terminated` (main thread only, where
    signal handlers live); the previous handler is put back afterwards."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def writable_location(path: Path) -> None:
    """Refuse to stage `path` when its parent cannot be made or written to.

    Checked before any work, so that a bad output location fails at once.
    """
    parent = path.parent
    ancestor = next(p for p in (parent, *parent.parents) if p.exists())
    if not ancestor.is_dir():
        raise PartmorphError(f"cannot create {path}: {ancestor} is not a directory")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise PartmorphError(f"cannot create {path}: {ancestor} is not writable")


@contextlib.contextmanager
def _staging(parent: Path, name: str) -> Iterator[Path]:
    """A temporary directory in `parent`, which is created if missing.

    The temporary directory is always removed; on an exception, so are the
    folders created for it, if they are still empty.
    """
    created = [p for p in (parent, *parent.parents) if not p.exists()]
    tmp = None
    try:
        try:
            parent.mkdir(parents=True, exist_ok=True)
            tmp = Path(tempfile.mkdtemp(prefix=f".{name}.", dir=parent))
        except OSError as error:
            raise PartmorphError(
                f"cannot write {parent / name}: {error.strerror}"
            ) from None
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
    path = Path(os.path.abspath(path))  # a name to stage under, even for "x/.."
    with _staging(path.parent, path.name) as tmp:
        target = tmp / path.name
        yield target
        os.replace(target, path)


def ensure_new_directory(path: str | os.PathLike) -> None:
    """Refuse an output directory that exists and is not empty, or cannot be made."""
    path = Path(path)
    if path.exists() and (not path.is_dir() or any(path.iterdir())):
        raise PartmorphError(
            f"{path} already exists and is not empty; choose a new output "
            "directory (nothing is overwritten)"
        )
    if path.exists() and path.samefile(os.getcwd()):
        # The output replaces the empty folder, which would leave the shell
        # in a deleted directory.
        raise PartmorphError(
            f"{path} is the current directory; name a new folder for the output"
        )
    writable_location(Path(os.path.abspath(path)))


@contextlib.contextmanager
def atomic_directory(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary directory that is renamed onto `path` on success.

    `path` must not exist, or be an empty directory: nothing is overwritten.
    On an exception the temporary directory is removed. The directory gets
    the permissions of the empty one it replaces, else those the umask gives
    (not the temporary directory's private 0700).
    """
    path = Path(os.path.abspath(path))
    ensure_new_directory(path)
    with _staging(path.parent, path.name) as tmp:
        yield tmp
        if path.exists():
            os.chmod(tmp, stat.S_IMODE(path.stat().st_mode))
            path.rmdir()
        else:
            os.chmod(tmp, 0o777 & ~_umask())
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
