import errno
import os
import signal
import stat
from pathlib import Path

import pytest

from partmorph.errors import PartmorphError
from partmorph.io.artifacts import (
    Terminated,
    _signals_held,
    atomic_directory,
    atomic_path,
    ensure_folder,
    ensure_new_directory,
    sigterm_raises,
)


def test_a_failed_write_leaves_no_trace_not_even_its_new_folders(tmp_path):
    out = tmp_path / "new" / "deeper" / "out"
    with pytest.raises(RuntimeError), atomic_directory(out) as tmp:
        (tmp / "half.txt").write_text("half")
        raise RuntimeError("stop")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(RuntimeError), atomic_path(out / "file.txt") as tmp:
        tmp.write_text("half")
        raise RuntimeError("stop")
    assert list(tmp_path.iterdir()) == []


def test_a_name_too_long_for_the_file_system_leaves_no_folders(tmp_path):
    too_long = tmp_path / "new" / ("x" * 250)
    with pytest.raises(OSError, match=too_long.name):  # the output's name, not .x.*
        with atomic_directory(too_long):
            pass
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_keeps_folders_that_were_there(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    with pytest.raises(RuntimeError), atomic_directory(mine / "a" / "out"):
        raise RuntimeError("stop")
    assert [p.name for p in tmp_path.iterdir()] == ["mine"]
    assert list(mine.iterdir()) == []


def test_a_finished_write_appears_whole(tmp_path):
    out = tmp_path / "a" / "out"
    with atomic_directory(out) as tmp:
        (tmp / "x.txt").write_text("x")
    assert (out / "x.txt").read_text() == "x"
    assert [p.name for p in (tmp_path / "a").iterdir()] == ["out"]
    with atomic_path(tmp_path / "a" / "y.txt") as tmp:
        tmp.write_text("y")
    assert (tmp_path / "a" / "y.txt").read_text() == "y"
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["out", "y.txt"]


def test_nothing_is_overwritten(tmp_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "mine.txt").write_text("precious")
    with pytest.raises(PartmorphError, match="already exists and is not empty"):
        ensure_new_directory(tmp_path / "out")
    with pytest.raises(PartmorphError, match="already exists"):
        with atomic_directory(tmp_path / "out"):
            pass
    assert (tmp_path / "out" / "mine.txt").read_text() == "precious"
    ensure_new_directory(tmp_path / "empty")  # missing or empty is fine


def test_a_file_given_as_the_output_folder_is_called_a_file(tmp_path):
    (tmp_path / "out").write_text("mine")
    with pytest.raises(PartmorphError, match="out is a file, not a directory"):
        ensure_new_directory(tmp_path / "out")
    assert (tmp_path / "out").read_text() == "mine"


def _disk_full(self, data):
    raise OSError(errno.ENOSPC, "No space left on device")  # as write(2): no name


def test_errors_while_writing_name_the_output_not_its_temporary(tmp_path, monkeypatch):
    monkeypatch.setattr(Path, "write_bytes", _disk_full)
    out = tmp_path / "out"
    with pytest.raises(OSError) as info, atomic_path(out / "a.ply") as tmp:
        tmp.write_bytes(b"x")
    assert info.value.errno == errno.ENOSPC
    assert info.value.filename == str(out / "a.ply")
    with pytest.raises(OSError) as info, atomic_directory(out) as tmp:
        with atomic_path(tmp / "b.ply") as inner:
            inner.write_bytes(b"x")
    assert info.value.filename == str(out / "b.ply")
    with pytest.raises(PermissionError) as info, atomic_directory(out) as tmp:
        raise PermissionError(errno.EACCES, "Permission denied", str(tmp / "c.txt"))
    assert info.value.filename == str(out / "c.txt")
    assert list(tmp_path.iterdir()) == []


def test_an_output_under_a_file_is_refused_before_any_work(tmp_path):
    (tmp_path / "afile").write_text("mine")
    with pytest.raises(PartmorphError, match="afile is not a directory"):
        ensure_new_directory(tmp_path / "afile" / "sub" / "out")
    assert (tmp_path / "afile").read_text() == "mine"


def test_the_current_directory_is_refused_as_the_output(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(PartmorphError, match="is the current directory"):
        with atomic_directory("."):
            pass
    assert tmp_path.is_dir() and list(tmp_path.iterdir()) == []
    with atomic_directory("out/../new") as tmp:  # a path with no plain name
        (tmp / "x.txt").write_text("x")
    assert (tmp_path / "new" / "x.txt").read_text() == "x"


def test_output_folders_get_the_umask_or_the_replaced_folder_s_mode(tmp_path):
    mask = os.umask(0o027)
    try:
        with atomic_directory(tmp_path / "new"):
            pass
    finally:
        os.umask(mask)
    assert stat.S_IMODE((tmp_path / "new").stat().st_mode) == 0o750
    (tmp_path / "empty").mkdir()
    os.chmod(tmp_path / "empty", 0o711)
    with atomic_directory(tmp_path / "empty"):
        pass
    assert stat.S_IMODE((tmp_path / "empty").stat().st_mode) == 0o711


@pytest.fixture
def sigterm_placeholder():
    """A Python SIGTERM handler for the test, so that a handler that was not
    installed fails the test instead of killing pytest."""

    def placeholder(signum, frame):
        raise AssertionError("SIGTERM reached the placeholder")

    previous = signal.signal(signal.SIGTERM, placeholder)
    yield placeholder
    signal.signal(signal.SIGTERM, previous)


def test_sigterm_while_writing_leaves_nothing(tmp_path, sigterm_placeholder):
    with pytest.raises(Terminated), sigterm_raises():
        with atomic_directory(tmp_path / "new" / "out") as tmp:
            (tmp / "half.txt").write_text("half")
            signal.raise_signal(signal.SIGTERM)
    assert list(tmp_path.iterdir()) == []
    assert signal.getsignal(signal.SIGTERM) is sigterm_placeholder  # put back


@pytest.fixture
def sigint_raises():
    """Python's own Ctrl-C handler for the test: a run in the background
    (CI's) starts with SIGINT ignored, which `sigterm_raises` respects."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.mark.parametrize(
    "signum, raised", [(signal.SIGINT, KeyboardInterrupt), (signal.SIGTERM, Terminated)]
)
def test_a_signal_a_library_swallowed_stops_the_commit(
    tmp_path, sigterm_placeholder, sigint_raises, signum, raised
):
    # trimesh imports scipy under `except BaseException`: a Ctrl-C there was
    # lost, and the run went on to write its whole output and exit 0.
    with pytest.raises(raised), sigterm_raises():
        with atomic_directory(tmp_path / "out") as tmp:
            (tmp / "frames.txt").write_text("all of them")
            try:
                signal.raise_signal(signum)
            except BaseException:
                pass
    assert list(tmp_path.iterdir()) == []
    # The block's end forgets it; outside, SIGINT is Python's own again.
    with atomic_directory(tmp_path / "later"):
        pass
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_an_inner_block_keeps_what_the_outer_one_received(
    tmp_path, sigterm_placeholder, sigint_raises
):
    with pytest.raises(KeyboardInterrupt), sigterm_raises():
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            pass  # swallowed
        with sigterm_raises():
            pass
        with atomic_path(tmp_path / "y.txt") as tmp:
            tmp.write_text("after the Ctrl-C")
    assert list(tmp_path.iterdir()) == []


def test_a_signal_during_a_commit_waits_for_its_end(sigint_raises):
    done = []
    with pytest.raises(KeyboardInterrupt):
        with _signals_held():
            signal.raise_signal(signal.SIGINT)  # from whichever thread
            done.append("committed")
    assert done == ["committed"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


@pytest.mark.parametrize("empty_first", [False, True])
def test_an_output_another_run_wrote_meanwhile_is_named_and_kept(tmp_path, empty_first):
    out = tmp_path / "out"
    if empty_first:
        out.mkdir()
    with pytest.raises(PartmorphError, match="out: another run wrote it while"):
        with atomic_directory(out) as tmp:
            (tmp / "mine.txt").write_text("this run's")
            out.mkdir(exist_ok=True)  # the other run, done first
            (out / "theirs.txt").write_text("the other run's")
    assert [p.name for p in tmp_path.iterdir()] == ["out"]
    assert [p.name for p in out.iterdir()] == ["theirs.txt"]


def test_symbolic_links_and_unwritable_folders_are_refused(tmp_path, monkeypatch):
    (tmp_path / "empty").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "empty")
    (tmp_path / "dangling").symlink_to(tmp_path / "gone")
    for name in ("link", "dangling"):
        with pytest.raises(PartmorphError, match="is a symbolic link"):
            ensure_new_directory(tmp_path / name)
    (tmp_path / "afile").write_text("")
    (tmp_path / "to_file").symlink_to(tmp_path / "afile")
    with pytest.raises(PartmorphError, match="afile is not a directory"):
        ensure_new_directory(tmp_path / "to_file" / "out")
    # Tests may run as root, for whom every folder is writable.
    monkeypatch.setattr(os, "access", lambda path, mode: False)
    with pytest.raises(PartmorphError, match="is not writable"):
        ensure_new_directory(tmp_path / "new" / "out")
    names = ["afile", "dangling", "empty", "link", "to_file"]
    assert sorted(p.name for p in tmp_path.iterdir()) == names


def test_a_folder_to_write_in_is_a_folder_or_can_be_made(tmp_path, monkeypatch):
    (tmp_path / "afile").write_text("")
    for path in (tmp_path / "afile", tmp_path / "afile" / "sub" / "cache"):
        with pytest.raises(PartmorphError, match="afile is a file, not a folder"):
            ensure_folder(path)
    (tmp_path / "kept").mkdir()
    # Tests may run as root, for whom every folder is writable.
    monkeypatch.setattr(os, "access", lambda path, mode: False)
    ensure_folder(tmp_path / "kept")  # an existing folder is taken as it is
    with pytest.raises(PartmorphError, match=f"cannot create .*new: {tmp_path} is"):
        ensure_folder(tmp_path / "new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "kept"]
