"""Deterministic, atomic writing of the library's artifacts.

Every artifact is written to a temporary sibling and renamed into place, so an
interrupted run never leaves a half-written file that looks complete; `.npz`
archives carry a fixed timestamp, so the same arrays give the same bytes.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import secrets
import shutil
import signal
import stat
import threading
import zipfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Protocol, TypeVar

import numpy as np

from ..errors import PartmorphError

StoredT = TypeVar("StoredT", bound="Stored")

_EPOCH = (1980, 1, 1, 0, 0, 0)


class Terminated(BaseException):
    """SIGTERM (kill, timeout, a batch scheduler) raised like Ctrl-C, so that
    what is being written is removed on the way out."""


_RECEIVED: list[int] = []
"""The signals `sigterm_raises` has raised in its block: one that a library
swallowed (trimesh imports scipy under ``except BaseException``) is raised
again before any output is committed (`_signals_held`)."""
_SIGNALS = (signal.SIGTERM, signal.SIGINT)


def _raise_signal(signum, frame):
    _RECEIVED.append(signum)
    raise_received()


def raise_received() -> None:
    """Raise the first signal `sigterm_raises` has raised in its block again
    (`Terminated` or `KeyboardInterrupt`), if there was one: for the end of
    work whose output is no file (a report on stdout)."""
    if _RECEIVED:
        raise Terminated if _RECEIVED[0] == signal.SIGTERM else KeyboardInterrupt


def _set_handlers(handlers: Mapping[int, Any]) -> None:
    """Install signal number -> handler; None (a handler installed outside
    Python, which cannot be put back) becomes the default."""
    for signum, handler in handlers.items():
        signal.signal(signum, signal.SIG_DFL if handler is None else handler)


@contextlib.contextmanager
def sigterm_raises() -> Iterator[None]:
    """Within the block, SIGTERM raises `Terminated` and Ctrl-C (SIGINT)
    `KeyboardInterrupt`, and either stops every commit of an output after
    it, even if the code it interrupted swallowed the exception.

    Only in the main thread (where signal handlers live) and for each signal
    unless it is ignored on purpose (or SIGINT has a handler of its own); the
    previous handlers are put back afterwards, and a block within another
    keeps what the outer one received. A signal that arrives during a long
    native computation is handled when it returns.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {signum: signal.getsignal(signum) for signum in _SIGNALS}
    ours = {
        signum: handler
        for signum, handler in previous.items()
        if handler is not signal.SIG_IGN
        and (signum == signal.SIGTERM or handler is signal.default_int_handler)
    }
    outer = list(_RECEIVED)
    _set_handlers(dict.fromkeys(ours, _raise_signal))
    try:
        yield
    finally:
        try:
            _set_handlers(ours)
        finally:
            _RECEIVED[:] = outer


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """SIGTERM and SIGINT wait until the block is done (the commit of a
    write), then take their course; one that `sigterm_raises` raised before
    and a library swallowed is raised instead of the block.

    The handlers only note a signal meanwhile: blocking it in this thread
    would not do, as the kernel may hand it to another (a BLAS thread) and
    Python runs the handler here all the same.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    raise_received()
    noted: list[int] = []
    previous = {
        signum: handler
        for signum, handler in ((s, signal.getsignal(s)) for s in _SIGNALS)
        if handler is not signal.SIG_IGN
    }
    _set_handlers(dict.fromkeys(previous, lambda signum, frame: noted.append(signum)))
    try:
        yield
    finally:
        _set_handlers(previous)
        if noted:
            signal.raise_signal(noted[0])


def absolute_path(path: str | os.PathLike) -> Path:
    """`path` made absolute with its folder resolved (symbolic links, ".."),
    its own name kept; "." and ".." are resolved whole."""
    path = Path(path)
    if path.name in ("", ".", ".."):
        return path.resolve()
    return path.parent.resolve() / path.name


def ensure_folder(path: str | os.PathLike) -> None:
    """Refuse `path` as a folder to write in when it is a file, lies under
    one, or would have to be made in a folder that is not writable.

    Checked before any work, like `ensure_writable_location`; a folder that
    exists is taken as it is (a finished run writes nothing in it).

    Parameters
    ----------
    path : the folder (a results or cache folder), existing or to be made.

    Raises
    ------
    PartmorphError : "<path or a parent> is a file, not a folder", or
        "cannot create <path>: <parent> is not writable".
    """
    path = absolute_path(path)
    existing = next(p for p in (path, *path.parents) if os.path.lexists(p))
    if not existing.is_dir():
        raise PartmorphError(f"{existing} is a file, not a folder")
    if existing != path and not os.access(existing, os.W_OK | os.X_OK):
        raise PartmorphError(f"cannot create {path}: {existing} is not writable")


def ensure_writable_location(path: str | os.PathLike) -> None:
    """Refuse to write `path` when its folder cannot be made or written to.

    Checked before any work, so that a bad output location fails at once.
    """
    path = absolute_path(path)
    ancestor = next(p for p in path.parents if os.path.lexists(p))
    if not ancestor.is_dir():
        raise PartmorphError(f"cannot create {path}: {ancestor} is not a directory")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise PartmorphError(f"cannot create {path}: {ancestor} is not writable")


def _make_staging_directory(parent: Path, name: str) -> Path:
    """A new hidden directory in `parent`, with the permissions the umask gives
    (the output itself, unlike `tempfile.mkdtemp`'s private 0700)."""
    for _ in range(100):
        tmp = parent / f".{name}.{secrets.token_hex(4)}"
        try:
            tmp.mkdir(0o777)
            return tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name for {parent / name}")


@contextlib.contextmanager
def _staging(parent: Path, name: str) -> Iterator[Path]:
    """A temporary directory in `parent`, which is created if missing.

    The temporary directory is always removed; on an exception, so are the
    folders created for it, if they are still empty.
    """
    created = [p for p in (parent, *parent.parents) if not os.path.lexists(p)]
    tmp = None
    try:
        try:
            parent.mkdir(parents=True, exist_ok=True)
            tmp = _make_staging_directory(parent, name)
        except OSError as error:
            # Name the output, not the hidden temporary folder.
            raise OSError(error.errno, error.strerror, str(parent / name)) from None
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
def _named_as(staged: Path, final: Path) -> Iterator[None]:
    """An `OSError` in the block names the output, `final`, where it names
    what is staged for it (or something inside) or nothing at all (a full
    disk's ENOSPC comes from write(2) without a name): a user looks for the
    output, not for its hidden temporary."""
    try:
        yield
    except OSError as error:
        name = error.filename
        if name is None:
            named = final
        elif isinstance(name, str | os.PathLike) and Path(name).is_relative_to(staged):
            named = final / Path(name).relative_to(staged)
        else:
            raise
        # OSError(errno, ...) gives the errno's subclass (FileExistsError, ...).
        raise OSError(error.errno, error.strerror, str(named)) from None


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside `path`; rename it onto `path` on success.

    On an exception the temporary file or directory is removed and `path` is
    left untouched; an `OSError` names `path`, not the temporary.
    """
    path = absolute_path(path)
    with _staging(path.parent, path.name) as tmp:
        target = tmp / path.name
        with _named_as(target, path):
            yield target
            with _signals_held():
                os.replace(target, path)


def ensure_new_directory(path: str | os.PathLike) -> None:
    """Refuse an output directory that exists and is not empty, or cannot be made.

    Also refused: a symbolic link (its target would be replaced by a folder)
    and the current directory (the shell would be left in a deleted folder).
    """
    path = Path(path)
    if os.path.islink(path):
        raise PartmorphError(
            f"{path} is a symbolic link; name a folder (new or empty) instead"
        )
    if path.exists() and not path.is_dir():
        raise PartmorphError(
            f"{path} is a file, not a directory; name a folder (new or empty) "
            "for the output (nothing is overwritten)"
        )
    if path.exists() and any(path.iterdir()):
        raise PartmorphError(
            f"{path} already exists and is not empty; choose a new output "
            "directory (nothing is overwritten)"
        )
    if path.exists() and os.path.samestat(path.stat(), os.stat(".")):
        raise PartmorphError(
            f"{path} is the current directory; name a new folder for the output"
        )
    ensure_writable_location(path)


@contextlib.contextmanager
def atomic_directory(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary directory that is renamed onto `path` on success.

    `path` must not exist, or be an empty directory: nothing is overwritten.
    On an exception the temporary directory is removed; an `OSError` names
    the file in `path`, not in the temporary. A replaced empty directory's
    permission bits are kept; a new one gets the umask's.
    """
    path = absolute_path(path)
    ensure_new_directory(path)
    with _staging(path.parent, path.name) as tmp, _named_as(tmp, path):
        yield tmp
        mode = stat.S_IMODE(path.stat().st_mode) if path.exists() else None
        with _signals_held():  # never the empty folder gone and the output not there
            try:
                if mode is not None:
                    path.rmdir()
                os.rename(tmp, path)
            except OSError as error:
                if error.errno not in (errno.ENOTEMPTY, errno.EEXIST):
                    raise
                raise PartmorphError(
                    f"{path}: another run wrote it while this one worked (it was "
                    "new or empty when this one began); nothing of this run is kept"
                ) from None
        if mode is not None:
            with contextlib.suppress(OSError):  # the output is complete anyway
                os.chmod(path, mode)


def save_npz(path: str | os.PathLike, arrays: Mapping[str, Any]) -> None:
    """Write `arrays` to an uncompressed `.npz` with reproducible bytes.

    Each array is streamed into the archive (no copy of it in memory).
    """
    with atomic_path(path) as tmp, zipfile.ZipFile(tmp, "w") as archive:
        for key in sorted(arrays):
            info = zipfile.ZipInfo(f"{key}.npy", date_time=_EPOCH)
            info.external_attr = 0o644 << 16
            with archive.open(info, "w", force_zip64=True) as entry:
                np.lib.format.write_array(
                    entry, np.asarray(arrays[key]), allow_pickle=False
                )


def load_npz(path: str | os.PathLike, kind: str) -> dict[str, np.ndarray]:
    """Read an `.npz` artifact, naming `kind` (e.g. "database") in errors."""
    try:
        with np.load(path, allow_pickle=False) as data:
            return {key: data[key] for key in data.files}
    except (OSError, ValueError, zipfile.BadZipFile) as error:
        raise PartmorphError(
            f"cannot read the {kind} artifact {path}: {error}"
        ) from None


class Stored(Protocol):
    """What `save_artifact` writes and `load_artifact` reads: a stage's result
    as named arrays (`segmentation.Segmentation`, `graphs.PartGraphs`,
    `graphs.SelfIntersections`), so that the maths never touches a file."""

    ARTIFACT: ClassVar[str]

    def arrays(self) -> Mapping[str, Any]: ...

    @classmethod
    def from_arrays(cls, data: Mapping[str, np.ndarray], source: object) -> Any: ...


def save_artifact(path: str | os.PathLike, result: Stored) -> None:
    """Write a stage's result to an `.npz` artifact (`save_npz`)."""
    save_npz(path, result.arrays())


def load_artifact(path: str | os.PathLike, kind: type[StoredT]) -> StoredT:
    """Read the `kind` artifact at `path`; a wrong file is named."""
    return kind.from_arrays(load_npz(path, kind.ARTIFACT), path)


def write_json(path: str | os.PathLike, obj: Any) -> None:
    """Write `obj` as indented, key-sorted JSON (atomically)."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(obj, indent=2, sort_keys=True) + "\n")


def user_cache(name: str) -> Path:
    """A cache folder of this user's: ``$XDG_CACHE_HOME/partmorph/<name>``
    (``~/.cache`` by default)."""
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "partmorph" / name


def tetwild_folder() -> Path:
    """Where tetrahedralizations are kept unless told otherwise
    (`metrics.tetwild_volume`): ``$XDG_CACHE_HOME/partmorph/tetwild``."""
    return user_cache("tetwild")


def remesh_cache() -> DiskCache:
    """Where the generated families' remeshing is kept
    (`synthetic.articulated_family`): ``$XDG_CACHE_HOME/partmorph/remesh``."""
    return DiskCache(user_cache("remesh"))


def cached(
    folder: str | os.PathLike,
    inputs: Sequence[np.ndarray],
    settings: Mapping[str, Any],
    compute: Callable[[], Mapping[str, Any]],
    kind: str,
) -> dict[str, np.ndarray]:
    """`compute()`'s arrays, cached in `folder` by the content of `inputs`
    and `settings`; the first result cached for them is the one returned.

    For results that differ from run to run (fTetWild, pymeshlab's
    remeshing): processes computing one at the same time each get their own,
    and the first to finish wins (a hard link, which fails if another
    process linked first), so every job of a run, and every later run, uses
    the first result. `kind` names the cache in errors.
    """
    key = hashlib.sha256(
        b"".join(np.ascontiguousarray(a).tobytes() for a in inputs)
        + repr(sorted(settings.items())).encode()
    ).hexdigest()
    path = Path(folder) / f"{key}.npz"
    if path.exists():
        return load_npz(path, kind)
    arrays = compute()
    path.parent.mkdir(parents=True, exist_ok=True)
    staged = path.with_name(f".{path.stem}.{os.getpid()}.{secrets.token_hex(4)}.npz")
    try:
        save_npz(staged, arrays)
        try:
            os.link(staged, path)
        except FileExistsError:
            return load_npz(path, kind)
    finally:
        staged.unlink(missing_ok=True)
    return {name: np.asarray(value) for name, value in arrays.items()}


@dataclass(frozen=True)
class DiskCache:
    """`cached` in one folder, in the form the maths takes a cache
    (`metrics.tetwild_volume`, `synthetic.articulated_family`): called with
    (inputs, settings, compute, kind), so that only this module touches the
    files. Equal folders give equal caches."""

    folder: Path

    def __call__(
        self,
        inputs: Sequence[np.ndarray],
        settings: Mapping[str, Any],
        compute: Callable[[], Mapping[str, Any]],
        kind: str,
    ) -> dict[str, np.ndarray]:
        return cached(self.folder, inputs, settings, compute, kind)
