"""A database of meshes in one-to-one vertex correspondence."""

from __future__ import annotations

import hashlib
import os
import re
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import PartmorphError, indices_outside
from .artifacts import atomic_directory, load_npz, save_npz
from .meshes import (
    MESH_SUFFIXES,
    coordinate_problem,
    mesh_counts,
    read_mesh,
    write_meshes,
)

SYNTHESIZED_FILE = "synthesized.txt"
"""In a database directory, the names of its synthesized shapes, one per
line (`Database.synthesized`); `write_database` writes it, `ingest` reads it."""
MAX_SEED = 2**32 - 1
"""Largest seed of a config (`database.generate.seed`, `interpolate.pairs_seed`,
`evaluate.seed`, `augment.seed`): NumPy's classic seed range."""


@dataclass(frozen=True, eq=False)
class Database:
    """Shapes with shared connectivity.

    Attributes
    ----------
    X : (m, n, 3) float64 vertex positions of the m shapes.
    F : (f, 3) int64 triangles shared by every shape.
    names : the m shape names, in the order of `X`.
    synthesized : the names of the shapes that are interpolations of the
        others (an augmented database's admitted samples), not measured
        shapes; the method "parts" lets them route its paths but takes no
        deformation from them (`gradient.GradientParts.controls`).
    """

    X: np.ndarray
    F: np.ndarray
    names: tuple[str, ...]
    synthesized: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        validate_database(self.X, self.F, self.names)
        problem = _synthesized_problem(self.synthesized, self.names)
        if problem:
            raise PartmorphError(f"synthesized shapes: {problem}")

    @property
    def synthesized_mask(self) -> np.ndarray:
        """(m,) bool: which shapes are `synthesized`."""
        return np.isin(np.array(self.names), np.array(self.synthesized, dtype=str))

    @property
    def shape_count(self) -> int:
        return len(self.names)

    @property
    def vertex_count(self) -> int:
        return self.X.shape[1]

    def reference(self, name: str | None) -> int:
        """Position of the reference shape called `name`; shape 0 if None
        (`align.reference`, which the segmentation's dominant part and the
        alignment share)."""
        return 0 if name is None else self.index(name)

    def index(self, name: str) -> int:
        """Position of the shape called `name`."""
        try:
            return self.names.index(name)
        except ValueError:
            shown = _first(self.names, most=8)
            raise PartmorphError(
                f"unknown shape name {name!r}; the database has {len(self.names)} "
                f"shapes: {shown}"
            ) from None

    def save(self, path: str | os.PathLike) -> None:
        save_npz(
            path,
            {
                "X": self.X,
                "F": self.F,
                "names": np.array(self.names),
                "synthesized": np.array(self.synthesized, dtype=str),
            },
        )

    @classmethod
    def load(cls, path: str | os.PathLike) -> Database:
        data = load_npz(path, "database")
        try:
            names = tuple(str(s) for s in data["names"])
            synthesized = tuple(str(s) for s in data.get("synthesized", ()))
            return cls(data["X"], data["F"], names, synthesized)
        except KeyError as key:
            raise PartmorphError(
                f"{path}: not a database artifact (no {key})"
            ) from None
        except PartmorphError as error:
            raise PartmorphError(f"{path}: {error}") from None


def validate_database(X: np.ndarray, F: np.ndarray, names: tuple[str, ...]) -> None:
    """Raise `PartmorphError` unless X, F and names form a consistent database."""
    if X.ndim != 3 or X.shape[2] != 3:
        raise PartmorphError(f"database vertices must be (m, n, 3), got {X.shape}")
    if F.ndim != 2 or F.shape[1] != 3:
        raise PartmorphError(f"database faces must be (f, 3), got {F.shape}")
    if len(names) != X.shape[0]:
        raise PartmorphError(f"{len(names)} names for {X.shape[0]} shapes")
    if len(set(names)) != len(names):
        raise PartmorphError("shape names must be unique")
    if X.shape[0] < 2:
        raise PartmorphError("a database needs at least two shapes")
    if indices_outside(F, X.shape[1]):
        raise PartmorphError(
            f"face indices must lie in [0, {X.shape[1] - 1}], "
            f"found [{F.min()}, {F.max()}]"
        )
    problem = coordinate_problem(X)
    if problem is not None:
        (shape, _), what = problem
        raise PartmorphError(f"shape {names[shape]!r} has {what}")


def _natural_key(name: str) -> list:
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def shape_name(path: Path) -> str:
    """File name without its mesh suffixes ("0.obj.off" -> "0")."""
    name = path.name
    while Path(name).suffix.lower() in MESH_SUFFIXES:
        name = name[: -len(Path(name).suffix)]
    return name


def mesh_files(directory: str | os.PathLike) -> list[Path]:
    """The mesh files of a database directory, in natural name order; hidden
    files (names that begin with a dot, such as the "._0.off" that macOS
    leaves beside "0.off" on other file systems) are not shapes."""
    directory = Path(directory)
    if not directory.is_dir():
        raise PartmorphError(f"{directory}: not a directory of mesh files")
    candidates = [
        p
        for p in directory.iterdir()
        if p.suffix.lower() in MESH_SUFFIXES and not p.name.startswith(".")
    ]
    # is_file() is False for a dangling or looping link: not to be skipped.
    broken = sorted(p.name for p in candidates if p.is_symlink() and not p.exists())
    if broken:
        raise PartmorphError(
            f"{directory}: broken symbolic links (dangling or looping) among the "
            f"mesh files: {', '.join(broken)}; fix or remove them"
        )
    files = [p for p in candidates if p.is_file()]
    if len(files) < 2:
        raise PartmorphError(
            f"{directory}: needs at least two mesh files "
            f"({', '.join(MESH_SUFFIXES)}), found {len(files)}"
        )
    return sorted(files, key=lambda p: _natural_key(shape_name(p)))


def _first(items: list[str] | tuple[str, ...], most: int = 5) -> str:
    """Up to `most` of the items, comma-separated, then "..." if there are more."""
    return ", ".join(items[:most]) + (", ..." if len(items) > most else "")


def _shown(paths: list[Path], full: bool = False, most: int = 5) -> str:
    """Up to `most` of the paths (their names unless `full`), then "..."."""
    return _first([str(p) if full else p.name for p in paths], most)


def _disagreement(
    directory: Path, files: list[Path], keys: list, vertex_counts: bool
) -> PartmorphError:
    """The error for shapes whose vertex counts (`keys`, when `vertex_counts`)
    or face hashes differ.

    It names the files that differ from the majority, and how many shapes
    agree; with no majority (two files, groups of equal size) every group.
    """
    groups: dict = {}
    for path, key in zip(files, keys, strict=True):
        groups.setdefault(key, []).append(path)
    ranked = sorted(groups.items(), key=lambda item: len(item[1]), reverse=True)
    if vertex_counts:
        what, rule = "vertex count", "be in one-to-one vertex correspondence"
    else:
        what, rule = "face array", "share the same face array"
    if len(ranked[0][1]) == len(ranked[1][1]):
        listed = " | ".join(
            f"{key} vertices: {_shown(group)}" if vertex_counts else _shown(group)
            for key, group in ranked
        )
        prefix = "" if vertex_counts else "same faces: "
        return PartmorphError(
            f"{directory}: no {what} is shared by most shapes ({prefix}{listed}); "
            f"all shapes must {rule}"
        )
    key, majority = ranked[0]
    usual = set(majority)
    odd = [p for p in files if p not in usual]
    others = f"the other {len(majority)} shapes ({_shown(majority)})"
    if vertex_counts:
        found = ", ".join(str(k) for k in sorted(set(keys) - {key}))
        verb = "has" if len(odd) == 1 else "have"
        problem = f"{verb} {found} vertices but {others} have {key}"
    else:
        whose = "its" if len(odd) == 1 else "their"
        problem = f"{whose} faces differ from those of {others}"
    return PartmorphError(
        f"{_shown(odd, full=True)}: {problem}; all shapes must {rule}"
    )


def _unique_names(files: list[Path]) -> list[str]:
    """The shape names of mesh files, refusing two files of one name."""
    names = [shape_name(p) for p in files]
    seen: dict[str, Path] = {}
    for name, path in zip(names, files, strict=True):
        if name in seen:
            raise PartmorphError(
                f"{path} and {seen[name]} both give the shape name {name!r}"
            )
        seen[name] = path
    return names


def announced_vertex_count(
    directory: str | os.PathLike, files: Sequence[str | os.PathLike] | None = None
) -> int:
    """The vertex count of a directory's meshes, from their headers: what
    `ingest` refuses that no vertex needs to be read for (two files of one
    name, a file that is no mesh or whose header is damaged, vertex counts
    that differ), at the cost of reading the files' headers, not parsing
    their vertices.

    Parameters
    ----------
    directory : folder of OFF/OBJ/PLY files, as `ingest` takes it.
    files : its `mesh_files`, when already listed.

    Returns
    -------
    n, the vertex count every file announces. Only `ingest` finds
    non-finite coordinates, bad face indices and differing faces.
    """
    directory = Path(directory)
    files = mesh_files(directory) if files is None else [Path(p) for p in files]
    _unique_names(files)
    counts = [mesh_counts(path)[0] for path in files]
    if len(set(counts)) > 1:
        raise _disagreement(directory, files, counts, vertex_counts=True)
    return counts[0]


def ingest(directory: str | os.PathLike) -> Database:
    """Read and validate a directory of meshes in one-to-one correspondence.

    Parameters
    ----------
    directory : folder of OFF/OBJ/PLY files (any mix), and optionally
        `SYNTHESIZED_FILE`, the names of its synthesized shapes; other
        files are ignored.

    Returns
    -------
    Database with shapes in natural name order ("2" before "10").

    Notes
    -----
    Every file is read before the shapes are compared, so that the files
    named in an error are those that differ from most of the others (not
    every file but the first when the first is the odd one). Only the
    vertices are kept, and a hash of each face array.
    """
    directory = Path(directory)
    files = mesh_files(directory)
    names = _unique_names(files)
    synthesized = _synthesized(directory, names)
    X = F0 = None
    counts, faces = [], []
    for i, path in enumerate(files):
        V, F = read_mesh(path)
        if X is None:
            X, F0 = np.empty((len(files), *V.shape)), F
        if len(V) == X.shape[1]:
            X[i] = V
        counts.append(len(V))
        faces.append(hashlib.blake2b(F.tobytes(), digest_size=16).digest())
    if len(set(counts)) > 1:
        raise _disagreement(directory, files, counts, vertex_counts=True)
    if len(set(faces)) > 1:
        raise _disagreement(directory, files, faces, vertex_counts=False)
    return Database(X, F0, tuple(names), synthesized)


def _synthesized_problem(synthesized: tuple[str, ...], names) -> str | None:
    """What is wrong with a list of synthesized shape names, if anything:
    names that are no shape, or names given twice."""
    known, counts = set(names), Counter(synthesized)
    unknown = list(dict.fromkeys(n for n in synthesized if n not in known))
    twice = sorted(name for name, count in counts.items() if count > 1)
    for found, what in ((unknown, "not among the shapes"), (twice, "listed twice")):
        if found:
            shown = _first([repr(name) for name in found])
            return f"{shown} {'is' if len(found) == 1 else 'are'} {what}"
    return None


def _synthesized(directory: Path, names: list[str]) -> tuple[str, ...]:
    """The shape names listed in the directory's `SYNTHESIZED_FILE`, one per
    line (a shape's name is its file name without the mesh suffix), if any."""
    path = directory / SYNTHESIZED_FILE
    if not path.exists():
        return ()
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark is no name
    except OSError as error:
        raise PartmorphError(f"cannot read {path}: {error}") from None
    except UnicodeDecodeError as error:
        raise PartmorphError(
            f"{path}: not UTF-8 text (byte {error.start}); expected shape names, "
            "one per line"
        ) from None
    # Only the line ends go: a name may begin or end with a space.
    lines = (line.removesuffix("\r") for line in text.split("\n"))
    listed = tuple(line for line in lines if line)
    problem = _synthesized_problem(listed, names)
    if problem:
        raise PartmorphError(f"{path}: {problem}")
    return listed


def write_database(
    db: Database,
    directory: str | os.PathLike,
    progress: Callable[[int, int], None] | None = None,
    extras: Callable[[Path], None] | None = None,
) -> Path:
    """Write every shape as `<name>.ply` (binary float64) into a new directory,
    and the names of its synthesized shapes, if any, as `SYNTHESIZED_FILE`.

    The directory reads back through `ingest` with the same names,
    coordinates and synthesized shapes, the shapes in natural name order
    (which need not be the order of `db`).

    Parameters
    ----------
    db : the shapes.
    directory : new (or empty) output directory, which appears complete or
        not at all.
    progress : optional callable(done, total) after each shape.
    extras : optional callable(tmp) that writes more files into the
        directory's temporary stand-in before it is renamed into place.
    """
    with atomic_directory(directory) as tmp:
        write_meshes(tmp, [f"{name}.ply" for name in db.names], db.X, db.F, progress)
        if db.synthesized:
            listed = "".join(f"{name}\n" for name in db.synthesized)
            (tmp / SYNTHESIZED_FILE).write_text(listed, encoding="utf-8")
        if extras is not None:
            extras(tmp)
    return Path(directory)
