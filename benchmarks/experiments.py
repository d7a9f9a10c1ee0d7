"""The real databases' experiment settings, for the benchmarks.

A database's part count and pairs are decided once, in its experiment
config (`config/experiments/<name>.yaml`); the benchmarks read them here.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]
DATABASES = ("scape", "hand", "faust", "cat", "horse", "dancer")
"""The real databases that have an experiment config."""


def experiment(name: str) -> dict[str, Any]:
    """The experiment config of database `name`."""
    return yaml.safe_load(
        (ROOT / "config" / "experiments" / f"{name}.yaml").read_text()
    )


def experiment_parts(name: str) -> int:
    """The main part count (``segment.parts``) of database `name`'s experiment."""
    return experiment(name)["segment"]["parts"]
