"""Seeded random damage to real files: every reader succeeds or refuses.

Each case mutates one real input (a hand mesh as OFF, OBJ, binary and ASCII
PLY; a labelling as integer text, JSON and YAML; a folder of three hand
meshes) and runs its reader in a worker process under a time limit. A case
passes when the reader returns finite output of the right shapes or raises a
one-line `PartmorphError` that names the file; any other exception, a hang
or a wrong shape fails it. The cases run two at a time before the first test
that needs them, and each case is a test named by reader, mutation and seed.

A few workflow configs with one hostile value each are dry-run too: they
must parse, or fail naming the key and without a traceback.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import re
import resource
import shutil
import signal
import struct
import subprocess
import sys
import time
import traceback
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT, real_database

from partmorph.errors import PartmorphError
from partmorph.io.database import ingest
from partmorph.io.labels import read_label_file
from partmorph.io.meshes import read_mesh, write_mesh

SEEDS = 16
CASE_SECONDS = 10
DEADLINE_SECONDS = 300
MEMORY_BYTES = 3 << 30  # a reader that believes a huge header fails, not the host
PARTS = 5  # the base labelling: vertex index % PARTS

MESH_READERS = ("off", "obj", "ply", "ascii.ply")
LABEL_READERS = ("txt", "json", "yaml")
READERS = (*MESH_READERS, *LABEL_READERS, "ingest")
MUTATIONS = ("truncate", "bytes", "nan", "inf", "huge", "flip", "header", "delete",
             "duplicate")  # fmt: skip
HEADERLESS = ("obj", *LABEL_READERS)  # nothing counts their items

TOKENS = {
    "nan": (b"nan", b"NaN", b"-nan", b"nan(0x1)"),
    "inf": (b"inf", b"-inf", b"Infinity", b"1e999", b"-1e400"),
    "huge": (b"1e308", b"-1.7976931348623157e308", b"1e300", b"12345678901234567890",
             b"-99999999999999999999", b"1" + b"0" * 400),
}  # fmt: skip
HUGE_COUNTS = (10**12, 2**63, 2**31, 2**32 + 3, 0, -1)


def cases() -> list[tuple[str, str, int]]:
    return [
        (reader, mutation, seed)
        for reader in READERS
        for mutation in MUTATIONS
        if not (mutation == "header" and reader in HEADERLESS)
        for seed in range(SEEDS)
    ]


# Mutations: (rng, the file's bytes, its reader) -> damaged bytes.


def _truncate(rng, data, reader):
    return data[: int(rng.integers(0, len(data)))]


def _bytes(rng, data, reader):
    damaged = bytearray(data)
    for i in rng.integers(0, len(data), size=int(rng.integers(1, 9))):
        damaged[i] = int(rng.integers(0, 256))
    return bytes(damaged)


_NUMBER = re.compile(rb"-?\d+(\.\d*)?([eE][-+]?\d+)?")


def _token(rng, data, reader, kind):
    """A random number of the file replaced by a NaN, inf or huge token (a
    double or a face index in the body of a binary PLY)."""
    if reader == "ply":
        return _binary_value(rng, data, kind)
    numbers = list(_NUMBER.finditer(data))
    value = TOKENS[kind][int(rng.integers(len(TOKENS[kind])))]
    damaged = data
    for _ in range(int(rng.integers(1, 4))):
        hit = numbers[int(rng.integers(len(numbers)))]
        damaged = damaged[: hit.start()] + value + damaged[hit.end() :]
        numbers = list(_NUMBER.finditer(damaged))
    return damaged


def _lines(data):
    return data.split(b"\n")


def _flip(rng, data, reader):
    """A face turned over (two of its indices swapped); for label files, two
    labels swapped."""
    if reader == "ply":
        header, n, f, body = _ply_parts(data)
        faces = np.frombuffer(body[24 * n :], dtype=[("c", "u1"), ("i", "<i4", (3,))])
        faces = faces.copy()
        k = int(rng.integers(f))
        faces["i"][k] = faces["i"][k][::-1]
        return header + body[: 24 * n] + faces.tobytes()
    lines = _lines(data)
    if reader in LABEL_READERS:
        a, b = rng.integers(0, len(lines), size=2)
        lines[a], lines[b] = lines[b], lines[a]
        return b"\n".join(lines)
    face = re.compile(rb"^(f|3) ")  # no coordinate of the hand is exactly 3
    rows = [i for i, line in enumerate(lines) if face.match(line)]
    for i in rng.choice(rows, size=int(rng.integers(1, 4))):
        words = lines[i].split()
        words[1], words[2] = words[2], words[1]
        lines[i] = b" ".join(words)
    return b"\n".join(lines)


def _header(rng, data, reader):
    """The header's counts swapped, or one of them made huge, zero or negative."""
    if reader == "off":
        lines = _lines(data)
        words = lines[1].split()
    else:
        header_end = data.index(b"end_header\n")
        counts = re.findall(rb"element (vertex|face) (\d+)", data[:header_end])
        words = [count for _, count in counts]
    if rng.random() < 0.4:
        words[0], words[1] = words[1], words[0]
    else:
        words[int(rng.integers(2))] = str(rng.choice(HUGE_COUNTS)).encode()
    if reader == "off":
        lines[1] = b" ".join(words)
        return b"\n".join(lines)
    header = re.sub(rb"element vertex \d+", b"element vertex " + words[0],
                    data[:header_end], count=1)  # fmt: skip
    header = re.sub(rb"element face \d+", b"element face " + words[1], header, count=1)
    return header + data[header_end:]


def _delete(rng, data, reader):
    lines = _lines(data)
    rows = _editable_rows(lines, data, reader)
    gone = set(rng.choice(rows, size=min(len(rows), int(rng.integers(1, 4)))))
    return b"\n".join(line for i, line in enumerate(lines) if i not in gone)


def _duplicate(rng, data, reader):
    lines = _lines(data)
    rows = _editable_rows(lines, data, reader)
    for i in sorted(rng.choice(rows, size=int(rng.integers(1, 4))), reverse=True):
        lines.insert(i, lines[i])
    return b"\n".join(lines)


def _editable_rows(lines, data, reader):
    """Lines that may be deleted or repeated: a binary PLY's header lines only."""
    if reader == "ply":
        return list(range(_lines(data).index(b"end_header") + 1))
    return list(range(len(lines)))


def _ply_parts(data):
    """A binary PLY's header, vertex and face counts and body."""
    end = data.index(b"end_header\n") + len(b"end_header\n")
    n = int(re.search(rb"element vertex (\d+)", data[:end]).group(1))
    f = int(re.search(rb"element face (\d+)", data[:end]).group(1))
    return data[:end], n, f, data[end:]


def _binary_value(rng, data, kind):
    header, n, f, body = _ply_parts(data)
    body = bytearray(body)
    values = {"nan": (float("nan"), -float("nan")), "inf": (float("inf"), -np.inf),
              "huge": (1e308, -1e300, 1.7976931348623157e308)}[kind]  # fmt: skip
    if kind == "huge" and rng.random() < 0.5:  # a face index or count instead
        k = int(rng.integers(f))
        at = 24 * n + 13 * k + (0 if rng.random() < 0.3 else 1 + 4 * rng.integers(3))
        if at == 24 * n + 13 * k:
            body[at] = int(rng.choice([0, 4, 255]))
        else:
            body[at : at + 4] = struct.pack(
                "<i", int(rng.choice([2**31 - 1, -(2**31)]))
            )
    else:
        at = 8 * int(rng.integers(3 * n))
        body[at : at + 8] = struct.pack("<d", values[int(rng.integers(len(values)))])
    return header + bytes(body)


MUTATE = {
    "truncate": _truncate,
    "bytes": _bytes,
    "nan": lambda rng, data, reader: _token(rng, data, reader, "nan"),
    "inf": lambda rng, data, reader: _token(rng, data, reader, "inf"),
    "huge": lambda rng, data, reader: _token(rng, data, reader, "huge"),
    "flip": _flip,
    "header": _header,
    "delete": _delete,
    "duplicate": _duplicate,
}


# The base files, and running one case.


def _ascii_ply(V, F):
    header = (
        f"ply\nformat ascii 1.0\nelement vertex {len(V)}\nproperty double x\n"
        f"property double y\nproperty double z\nelement face {len(F)}\n"
        "property list uchar int vertex_indices\nend_header\n"
    )
    vertices = "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in V.tolist())
    faces = "".join(f"3 {a} {b} {c}\n" for a, b, c in F.tolist())
    return (header + vertices + faces).encode()


def write_bases(hand: Path, folder: Path) -> dict[str, list[Path]]:
    """The unmutated inputs of each reader, written into `folder`."""
    V, F = read_mesh(hand / "0.off")
    bases = {"off": [hand / "0.off"], "ingest": [hand / f"{i}.off" for i in range(3)]}
    for reader in ("obj", "ply"):
        write_mesh(folder / f"base.{reader}", V, F)
        bases[reader] = [folder / f"base.{reader}"]
    (folder / "base.ascii.ply").write_bytes(_ascii_ply(V, F))
    bases["ascii.ply"] = [folder / "base.ascii.ply"]
    labels = np.arange(len(V)) % PARTS
    parts = {f"part{k}": np.flatnonzero(labels == k).tolist() for k in range(PARTS)}
    (folder / "base.txt").write_text("\n".join(map(str, labels)) + "\n")
    (folder / "base.json").write_text(json.dumps(parts, indent=1))
    (folder / "base.yaml").write_text(yaml.safe_dump(parts, sort_keys=False))
    for reader in LABEL_READERS:
        bases[reader] = [folder / f"base.{reader}"]
    return bases


class CaseTimeout(BaseException):
    """A case ran out of time (a BaseException: readers catch Exception)."""


def _time_out(signum, frame):
    raise CaseTimeout


def _limit_worker():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_BYTES, MEMORY_BYTES))
    signal.signal(signal.SIGALRM, _time_out)


def _check_mesh(V, F, n=None):
    assert V.dtype == np.float64 and V.ndim == 2 and V.shape[1] == 3 and len(V)
    assert n is None or len(V) == n
    assert np.isfinite(V).all()
    assert F.ndim == 2 and F.shape[1] == 3 and len(F)
    assert np.issubdtype(F.dtype, np.integer)
    assert F.min() >= 0 and F.max() < len(V)


def _read(reader, paths, n, cut_short=False):
    """Run the reader on the input and check what it returns; `cut_short`:
    the file lost the end of its data, which must be refused."""
    if reader in MESH_READERS:
        _check_mesh(*read_mesh(paths[0]))
        assert not cut_short, "a truncated file was read as a whole mesh"
    elif reader in LABEL_READERS:
        labels, names = read_label_file(paths[0], n)
        assert labels.shape == (n,) and labels.dtype == np.int64
        assert np.array_equal(np.unique(labels), np.arange(len(names)))
    else:
        db = ingest(paths[0].parent)
        assert db.X.shape[0] == len(paths) and db.names == ("0", "1", "2")
        for V in db.X:
            _check_mesh(V, db.F)


def run_case(case: tuple[str, str, int], bases: dict, root: Path, n: int) -> str:
    """'' when the case passes, else what went wrong."""
    reader, mutation, seed = case
    rng = np.random.default_rng(
        [seed, READERS.index(reader), MUTATIONS.index(mutation)]
    )
    folder = root / f"{reader}-{mutation}-{seed}"
    folder.mkdir()
    # ingest: some of the three files damaged (at least one).
    damaged = [True] if reader != "ingest" else rng.random(3) < 0.5
    if reader == "ingest" and not any(damaged):
        damaged[int(rng.integers(3))] = True
    paths = []
    for base, hurt in zip(bases[reader], damaged, strict=True):
        data = original = base.read_bytes()
        if hurt:
            data = MUTATE[mutation](rng, data, "off" if reader == "ingest" else reader)
        paths.append(folder / base.name.replace("base", "damaged"))
        paths[-1].write_bytes(data)
    # OFF and PLY announce their counts, so a file that lost the end of its
    # data cannot pass for whole (an OBJ cut at a line's end can).
    cut_short = (
        reader in ("off", "ply", "ascii.ply")
        and original.startswith(data)
        and original[len(data) :].strip() != b""
    )
    signal.alarm(CASE_SECONDS)
    try:
        _read(reader, paths, n, cut_short)
        return ""
    except PartmorphError as error:
        message = str(error)
        if not any(p.name in message for p in paths) or "\n" in message:
            return f"a PartmorphError not naming the file on one line: {message}"
        return ""
    except CaseTimeout:
        return f"no answer within {CASE_SECONDS} s"
    except Exception:
        return traceback.format_exc()
    finally:
        signal.alarm(0)
        shutil.rmtree(folder)


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory) -> dict[tuple[str, str, int], str]:
    """Every case's outcome, run two at a time in forked workers.

    SIGALRM ends a case stuck in Python; one stuck in native code holds its
    worker until the overall deadline, when the workers are killed and the
    cases still out fail.
    """
    hand = real_database("hand")
    root = tmp_path_factory.mktemp("fuzz")
    bases = write_bases(hand, root)
    n = len(read_mesh(hand / "0.off")[0])
    context = multiprocessing.get_context("fork")
    pool = context.Pool(min(2, os.cpu_count() or 1), initializer=_limit_worker)
    try:
        pending = {case: pool.apply_async(run_case, (case, bases, root, n))
                   for case in cases()}  # fmt: skip
        deadline = time.monotonic() + DEADLINE_SECONDS
        found = {}
        for case, result in pending.items():
            try:
                found[case] = result.get(max(0.0, deadline - time.monotonic()))
            except multiprocessing.TimeoutError:
                found[case] = f"not answered within the {DEADLINE_SECONDS} s of all"
        return found
    finally:
        pool.terminate()
        pool.join()


@pytest.mark.parametrize("reader", READERS)
def test_the_unmutated_inputs_are_read(tmp_path, reader):
    hand = real_database("hand")
    bases = write_bases(hand, tmp_path)
    copies = tmp_path / "copies"
    copies.mkdir()
    for path in bases[reader]:
        shutil.copy(path, copies / path.name.replace("base", "whole"))
    _read(reader, sorted(copies.iterdir()), len(read_mesh(hand / "0.off")[0]))


@pytest.mark.parametrize("case", cases(), ids=lambda case: "-".join(map(str, case)))
def test_damaged_input_is_read_or_refused(outcomes, case):
    assert outcomes[case] == "", outcomes[case]


# Workflow configs: one hostile value over the default experiment, dry-run.

CONFIG_CASES = 14
CONFIG_SECONDS = 120
HOSTILE = (-1, 0, 7.5, 1e308, 10**20, 2**63, float("nan"), float("inf"), "", "nope",
           None, True, [], {}, ["nope"], [[1, 2]], "../../x")  # fmt: skip


def _config_keys(schema: dict, key: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    """Every key of the config schema, and one unknown key per section."""
    properties = schema.get("properties", {})
    if not properties:
        return [key]
    keys = [(*key, "bogus")]
    for name, below in properties.items():
        keys += _config_keys(below, (*key, name))
    return keys


def config_cases() -> list[tuple[int, tuple[str, ...], object]]:
    keys = _config_keys(yaml.safe_load((ROOT / "config/schema.yaml").read_text()))
    rng = np.random.default_rng(0)
    picked = rng.choice(len(keys), size=CONFIG_CASES, replace=False)
    return [(seed, keys[k], HOSTILE[int(rng.integers(len(HOSTILE)))])
            for seed, k in enumerate(picked)]  # fmt: skip


def _dry_run(case, folder: Path) -> str:
    """'' when the config parses or is refused naming its key, else why not."""
    _, key, value = case
    folder.mkdir()
    override = value
    for name in reversed(key):
        override = {name: override}
    (folder / "config.yaml").write_text(yaml.safe_dump(override))
    command = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"),
               "--directory", str(folder / "run"), "--cores", "1", "-n",
               "--configfile", str(folder / "config.yaml")]  # fmt: skip
    try:
        result = subprocess.run(
            command, capture_output=True, text=True, timeout=CONFIG_SECONDS
        )
    except subprocess.TimeoutExpired:
        return f"no answer within {CONFIG_SECONDS} s"
    output = result.stdout + result.stderr  # a dry run logs to stdout
    if result.returncode == 0:
        return ""
    if "Traceback" in output or "src/partmorph/" in output or key[-1] not in output:
        return f"a refusal with a traceback or not naming {key[-1]}:\n{output}"
    return ""


@pytest.fixture(scope="module")
def config_outcomes(tmp_path_factory) -> dict:
    root = tmp_path_factory.mktemp("configs")
    with ThreadPoolExecutor(min(2, os.cpu_count() or 1)) as pool:
        found = pool.map(
            lambda case: _dry_run(case, root / str(case[0])), config_cases()
        )
        return dict(zip(map(str, config_cases()), found, strict=True))


@pytest.mark.parametrize(
    "case",
    config_cases(),
    ids=lambda case: f"{case[0]}-{'.'.join(case[1])}={case[2]!r}",
)
def test_a_hostile_config_value_parses_or_is_refused_by_name(config_outcomes, case):
    assert config_outcomes[str(case)] == "", config_outcomes[str(case)]
