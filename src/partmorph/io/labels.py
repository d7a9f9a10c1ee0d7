"""User part-label files: one integer per vertex, or a JSON/YAML map part
name -> vertex indices (`read_label_file`).

Every malformed file is refused with one line that names it: text that is
not UTF-8, integers beyond int64, ragged, float or boolean index lists,
repeated part names, YAML aliases, nesting too deep to parse.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import yaml

from ..errors import PartmorphError, indices_outside


class _Refused(ValueError):
    """A label file's structure refused while it is parsed (the message says why)."""


def _unique_names(pairs: list[tuple[object, object]]) -> dict[str, object]:
    """A mapping's (key, value) pairs as a dict keyed by str(key), refusing
    keys that name nothing (null, empty or blank) and repeated names (JSON
    and YAML would keep only the last, YAML keys ``1`` and ``'1'`` would both
    be part "1")."""
    mapping: dict[str, object] = {}
    for key, value in pairs:
        # YAML's "~:" or "null:" is no name, and would become part "None".
        if key is None or not str(key).strip():
            raise _Refused(f"a part has no name ({key!r}); name every part")
        name = str(key)
        if name in mapping:
            raise _Refused(f"two parts are named {name!r}; part names must be unique")
        mapping[name] = value
    return mapping


class _LabelLoader(yaml.SafeLoader):
    """Safe YAML without aliases and with unique keys.

    An alias repeats a node, and nested aliases let a file of a few hundred
    bytes stand for billions of indices; a label file has no use for them.
    """

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            mark = self.peek_event().start_mark
            raise _Refused(
                f"line {mark.line + 1}: YAML aliases (*name) are not allowed in "
                "label files; write the indices out"
            )
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            self.flatten_mapping(node)  # "<<" merge keys, as SafeLoader does
        return _unique_names(self.construct_pairs(node, deep=True))


def _parse_part_map(path: Path, text: str) -> dict[str, object]:
    """The JSON or YAML map part name -> vertex indices of a label file."""
    try:
        if path.suffix.lower() == ".json":
            parts = json.loads(text, object_pairs_hook=_unique_names)
        else:
            parts = yaml.load(text, Loader=_LabelLoader)
    except _Refused as error:
        raise PartmorphError(f"{path}: {error}") from None
    except (ValueError, yaml.YAMLError) as error:
        # YAML's messages span lines; the CLI prints one.
        problem = " ".join(str(error).split())
        raise PartmorphError(f"{path}: not valid JSON/YAML ({problem})") from None
    except RecursionError:
        raise PartmorphError(f"{path}: nested too deeply for a label file") from None
    if not isinstance(parts, dict) or not parts:
        raise PartmorphError(f"{path}: expected a map part name -> vertex indices")
    return parts


def read_label_file(
    path: str | os.PathLike, n: int
) -> tuple[np.ndarray, tuple[str, ...]]:
    """Read user part labels for a mesh of `n` vertices.

    Two formats: a UTF-8 text file with one integer per vertex (whitespace
    separated), or a JSON/YAML map part name -> list of vertex indices that
    covers every vertex exactly once. Part names are the keys as text and
    must differ; YAML aliases are refused.

    Returns
    -------
    labels : (n,) int64 labels 0..K-1 (integer labels are renumbered in
        increasing order).
    part_names : K names ("part<original label>" for integer files).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise PartmorphError(f"cannot read the label file {path}: {error}") from None
    except UnicodeDecodeError as error:
        raise PartmorphError(
            f"{path}: not UTF-8 text (byte {error.start}); expected a label file"
        ) from None
    if path.suffix.lower() in (".json", ".yaml", ".yml"):
        parts = _parse_part_map(path, text)
        labels = np.full(n, -1, dtype=np.int64)
        for k, (name, indices) in enumerate(parts.items()):
            # type() is int: not bool (an int in Python), float or a nested list.
            if (
                not isinstance(indices, list)
                or not indices
                or not all(type(i) is int for i in indices)
            ):
                raise PartmorphError(
                    f"{path}: part {name!r} needs a non-empty list of integer "
                    "vertex indices"
                )
            if indices_outside(indices, n):
                raise PartmorphError(
                    f"{path}: part {name!r} has vertex indices outside 0..{n - 1}"
                )
            idx = np.array(indices, dtype=np.int64)
            if (labels[idx] >= 0).any():
                raise PartmorphError(
                    f"{path}: part {name!r} repeats vertices of another part"
                )
            unique, counts = np.unique(idx, return_counts=True)
            if (counts > 1).any():
                raise PartmorphError(
                    f"{path}: part {name!r} lists vertex "
                    f"{int(unique[np.argmax(counts > 1)])} more than once"
                )
            labels[idx] = k
        if (labels < 0).any():
            raise PartmorphError(
                f"{path}: {(labels < 0).sum()} vertices belong to no part "
                f"(first: {int(np.argmax(labels < 0))})"
            )
        return labels, tuple(parts)
    try:
        raw = np.array(text.split(), dtype=np.int64)
    except (ValueError, OverflowError):  # OverflowError: beyond int64
        raise PartmorphError(
            f"{path}: expected one integer label per vertex "
            f"(each at most {np.iinfo(np.int64).max})"
        ) from None
    if raw.size != n:
        raise PartmorphError(
            f"{path}: has {raw.size} labels but the meshes have {n} vertices"
        )
    if raw.min() < 0:
        raise PartmorphError(f"{path}: labels must be non-negative integers")
    values, labels = np.unique(raw, return_inverse=True)
    return labels.astype(np.int64), tuple(f"part{v}" for v in values)
