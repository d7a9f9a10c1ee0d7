"""Shared fixtures: the real databases in ../shared/data and small toy databases."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("PARTMORPH_DATA", ROOT.parent / "shared" / "data"))


def real_database(name: str) -> Path:
    """Path of a real database; fails under CI when it is missing, else skips."""
    return required_tool(SHARED_DATA / name, "../shared/data or PARTMORPH_DATA")


def required_tool(path: Path, install: str) -> Path:
    """A file the tests need; fails under CI when it is missing, else skips."""
    required(path.exists(), f"{path} is missing ({install})")
    return path


def required(present: bool, message: str) -> None:
    """Something the tests need; fails under CI when it is absent, else skips."""
    if not present:
        if os.environ.get("CI"):
            pytest.fail(message + "; CI must have it")
        pytest.skip(message)


LONGEST_FILES = ("test_workflow.py", "test_slurm.py")
"""The files of the workflow's end-to-end runs, minutes each: collected first
(`--dist=loadfile --no-loadscope-reorder` hands out files in collection
order), so that they start at once, one to each of two workers, and the
shorter files fill in around them instead of waiting for them at the end."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    items.sort(key=lambda item: item.path.name not in LONGEST_FILES)  # stable


@pytest.fixture
def hand_dir() -> Path:
    return real_database("hand")


@pytest.fixture
def scape_dir() -> Path:
    return real_database("scape")


def random_rotations(rng: np.random.Generator, count: int) -> np.ndarray:
    """(count, 3, 3) uniformly random proper rotations (QR of Gaussians)."""
    Q, R = np.linalg.qr(rng.normal(size=(count, 3, 3)))
    Q *= np.sign(np.diagonal(R, axis1=1, axis2=2))[:, None, :]
    Q[np.linalg.det(Q) < 0, :, 0] *= -1
    return Q


def tube(rings: int = 24, sections: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """An open tube along z in [0, 3]: V (rings * sections, 3), F (f, 3)."""
    theta = 2 * np.pi * np.arange(sections) / sections
    z = np.linspace(0.0, 3.0, rings)
    V = np.stack(
        [
            np.tile(0.3 * np.cos(theta), rings),
            np.tile(0.3 * np.sin(theta), rings),
            np.repeat(z, sections),
        ],
        axis=1,
    )
    r, s = np.meshgrid(np.arange(rings - 1), np.arange(sections), indexing="ij")
    a = r * sections + s
    b = r * sections + (s + 1) % sections
    c, d = a + sections, b + sections
    F = np.concatenate([np.stack([a, b, d], -1), np.stack([a, d, c], -1)]).reshape(
        -1, 3
    )
    return V, F


def bent_tubes(
    m: int = 8, seed: int = 0, angles: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A three-segment tube bent rigidly at two joints in m poses.

    The joint angles are random in [-1.2, 1.2] unless `angles` (m, 2) gives
    them. Returns X (m, n, 3), F (f, 3) and the ground-truth labels (n,).
    """
    rng = np.random.default_rng(seed)
    if angles is None:
        angles = rng.uniform(-1.2, 1.2, size=(m, 2))
    m = len(angles)
    V, F = tube()
    labels = np.digitize(V[:, 2], [1.0 + 1e-9, 2.0 + 1e-9])
    X = np.empty((m, *V.shape))
    for i in range(m):
        P = V.copy()
        for joint, part in ((2.0, 2), (1.0, 1)):  # distal joint first
            c, s = np.cos(angles[i, part - 1]), np.sin(angles[i, part - 1])
            R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
            pivot = np.array([0.0, 0.0, joint])
            moving = labels >= part
            P[moving] = (P[moving] - pivot) @ R.T + pivot
        X[i] = P
    return X, F, labels


def twisting_tubes(turn: float = 1.5 * np.pi, m: int = 7):
    """A tube whose distal two thirds twist about its axis, in m poses.

    Pose k twists by ``turn * k / (m - 1)`` at the far end, the twist growing
    linearly from the joint at z = 1 (like a forearm), so that a twist beyond
    pi is not the same shape as its short-way counterpart and the database
    holds every pose in between. Returns X (m, n, 3), F (f, 3) and the labels
    (n,): part 0 below the joint, part 1 the twisting part.
    """
    V, F = tube(rings=31, sections=12)
    labels = (V[:, 2] > 1.0 + 1e-9).astype(np.int64)
    share = np.clip((V[:, 2] - 1.0) / 2.0, 0.0, 1.0)
    X = np.empty((m, *V.shape))
    for k in range(m):
        angle = turn * k / (m - 1) * share
        c, s = np.cos(angle), np.sin(angle)
        X[k] = np.stack(
            [c * V[:, 0] - s * V[:, 1], s * V[:, 0] + c * V[:, 1], V[:, 2]], axis=1
        )
    return X, F, labels
