"""Database augmentation (the paper's Section 5.3.2): admit the database's own
interpolations of smallest volume change as new shapes.

Pairs are drawn, each pair's part-based sequence is sampled strictly inside
(0, 1), every sample is scored (V, V_lerp, P), and the samples of smallest
volume change join the original shapes: against the mean of the pair's two
volumes (V, the paper's) in a database of one subject, against the straight
line between them (V_lerp) in one of several (`sample_measure`). V's unit
`a` comes from an fTetWild tetrahedralization, which varies from run to run
(and from job to job when several tetrahedralize the same mesh at once), so
samples are ranked by the measure times its unit: the absolute volume
change |vol*_i - vol_i|, which with the fast (exact) volume backend is the
same on every run. A common unit would not change that order.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .errors import PartmorphError

MAX_PAIRS = 10_000
"""Most pairs a config draws or renders (`interpolate.random_pairs`,
`evaluate.pairs`, `augment.pairs`, `render.pairs`): every pair is jobs of
its own."""
PAPER_GROWTH = 200 / 71
"""SCAPE grew from 71 to 200 shapes (SCAPE-A)."""
MEASURES = ("V_lerp", "V")
"""The volume changes a sample can be ranked by: V_lerp, from the straight
line between its pair's two volumes, and V, from their mean (the paper's)."""
RANKS = ("auto", *MEASURES)
"""`augment.rank`: a measure of `MEASURES`, or auto (the default): V for a
database of one subject, V_lerp for one of several (`sample_measure`)."""


def sample_measure(rank: str, one_subject: bool) -> str:
    """The measure of `MEASURES` that the rank `rank` (one of `RANKS`) ranks
    the samples of a database by; `one_subject`: whether the database holds
    one subject (`gradient.one_subject`), which "auto" follows.

    The two ends of a pair of one subject are one body, whose volume barely
    changes with its pose, so their mean is the volume to keep. Those of a
    pair of two people are two bodies: against their mean, a sample scores
    its pair's difference in volume times |alpha - 1/2|, which is no fault
    of its own (on Hand, V admits mostly samples near alpha = 1/2 of pairs
    of like volume), and the straight line between them is the reference.
    """
    if rank not in RANKS:
        raise PartmorphError(f"unknown rank {rank!r}; choose one of {', '.join(RANKS)}")
    if rank == "auto":
        return "V" if one_subject else "V_lerp"
    return rank


def random_pairs(
    m: int, count: int, seed: int, exclude: Iterable[tuple[int, int]] = ()
) -> list[tuple[int, int]]:
    """Distinct (source, target) index pairs with source != target, seeded.

    Parameters
    ----------
    m : number of shapes.
    count : number of pairs, at most m (m - 1) minus the excluded ones.
    seed : random seed; the same arguments give the same pairs.
    exclude : ordered pairs never to draw. Drawn pairs that are excluded are
        replaced by further draws, so pairs that were not excluded stay put.
    """
    total = m * (m - 1)
    excluded = {(s, t) for s, t in exclude if 0 <= s < m and 0 <= t < m and s != t}
    if m < 2 or not 0 < count <= total - len(excluded):
        raise PartmorphError(
            f"cannot draw {count} distinct ordered pairs from {m} shapes "
            f"(at most {total - len(excluded)})"
        )

    def pair(flat: int) -> tuple[int, int]:
        source, offset = divmod(int(flat), m - 1)
        return source, offset + (offset >= source)

    rng = np.random.default_rng(seed)
    drawn = [pair(f) for f in rng.choice(total, size=count, replace=False)]
    kept = [p for p in drawn if p not in excluded]
    if len(kept) < count:
        taken = set(drawn)
        rest = [p for p in map(pair, rng.permutation(total)) if p not in taken]
        kept += [p for p in rest if p not in excluded][: count - len(kept)]
    return kept


def augmentation_pairs(m: int, count: int, seed: int) -> list[tuple[int, int]]:
    """Distinct unordered pairs of shapes (source < target), seeded.

    A pair and its reverse give the same samples (at 1 - alpha), so only one
    of them is ever drawn.

    Parameters
    ----------
    m : number of shapes.
    count : number of pairs, at most m (m - 1) / 2.
    seed : random seed.
    """
    total = m * (m - 1) // 2
    if m < 2 or not 0 < count <= total:
        raise PartmorphError(
            f"cannot draw {count} distinct pairs from {m} shapes (at most {total})"
        )
    source, target = np.triu_indices(m, k=1)
    chosen = np.random.default_rng(seed).choice(total, size=count, replace=False)
    return [(int(source[i]), int(target[i])) for i in chosen]


def evaluation_pairs(
    m: int, count: int, seed: int, augmentation: Sequence[tuple[int, int]] = ()
) -> list[tuple[int, int]]:
    """The evaluation's seeded ordered pairs: never an augmentation pair.

    Parameters
    ----------
    m : number of shapes.
    count : number of pairs, capped at all the ordered pairs there are.
    seed : random seed.
    augmentation : the augmentation's pairs (`augmentation_pairs`), excluded
        either way round, so that no evaluated sequence can walk through
        samples of its own interpolation.
    """
    exclude = [pair for s, t in augmentation for pair in ((s, t), (t, s))]
    return random_pairs(m, min(count, m * (m - 1) - len(exclude)), seed, exclude)


def sample_alphas(count: int) -> np.ndarray:
    """`count` evenly spaced times strictly inside (0, 1): i / (count + 1)."""
    if count < 1:
        raise PartmorphError(f"need at least one sample per pair, got {count}")
    return np.arange(1, count + 1) / (count + 1)


class TooFewSamples(PartmorphError):
    """More samples to admit than were scored (`admission_count`)."""


def admission_count(
    shapes: int,
    candidates: int,
    count: int | None = None,
    fraction: float | None = None,
) -> int:
    """How many samples join a database of `shapes` shapes.

    Parameters
    ----------
    shapes : size of the original database.
    candidates : number of scored samples.
    count : admit exactly this many.
    fraction : admit this fraction of the candidates (rounded).
    Neither: grow the database by the paper's ratio (71 -> 200).

    Raises
    ------
    TooFewSamples : more to admit than `candidates`.
    PartmorphError : both a count and a fraction, a fraction outside (0, 1],
        or none admitted.
    """
    if count is not None and fraction is not None:
        raise PartmorphError(
            "admit either a count or a fraction of the samples, not both"
        )
    if fraction is not None:
        if not 0 < fraction <= 1:
            raise PartmorphError(f"admitted fraction must be in (0, 1], got {fraction}")
        admitted = round(fraction * candidates)
    elif count is not None:
        admitted = count
    else:
        admitted = round(shapes * (PAPER_GROWTH - 1))
    if admitted < 1:
        raise PartmorphError(
            f"admits no sample: {count if fraction is None else fraction} of the "
            f"{candidates} scored rounds to {admitted}"
        )
    if admitted > candidates:
        chosen = (
            "" if count is not None or fraction is not None
            else f" (the paper's growth, 71 -> 200, of {shapes} shapes)"
        )  # fmt: skip
        raise TooFewSamples(
            f"cannot admit {admitted} samples{chosen}: {candidates} were scored"
        )
    return admitted


@dataclass(frozen=True)
class Sample:
    """One scored in-between of an augmentation pair."""

    source: str
    target: str
    alpha: float
    V: float
    V_lerp: float
    P: float
    change: float
    """|vol*_i - vol_i|, what the samples are ranked by: V or V_lerp (the
    measure, `sample_measure`) times its unit."""

    @property
    def name(self) -> str:
        """Its shape name in the augmented database: pair and alpha."""
        return sample_name(self.source, self.target, self.alpha)


def scored_samples(pair: Mapping, measure: str) -> list[Sample]:
    """One augmentation pair's scored samples (its `scores.json`), each to be
    ranked by `measure`, one of `MEASURES`, times the pair's unit."""
    if measure not in MEASURES:
        raise PartmorphError(
            f"unknown measure {measure!r}; choose one of {', '.join(MEASURES)}"
        )
    return [
        Sample(
            pair["source"], pair["target"], s["alpha"], s["V"], s["V_lerp"], s["P"],
            change=s[measure] * pair["unit"],
        )
        for s in pair["samples"]
    ]  # fmt: skip


def sample_name(source: str, target: str, alpha: float) -> str:
    """`<source>+<target>+a<alpha in ten-thousandths>`, e.g. `3+17+a0909`."""
    return f"{source}+{target}+a{round(alpha * 1e4):04d}"


def lowest_volume_change(samples: Sequence[Sample], count: int) -> list[Sample]:
    """The `count` samples of smallest volume change (ties: pair, then alpha)."""
    if any(not math.isfinite(s.change) for s in samples):
        raise PartmorphError("a sample has a non-finite volume change")
    ranked = sorted(samples, key=lambda s: (s.change, s.source, s.target, s.alpha))
    return ranked[:count]


def augmented_shapes(
    X: np.ndarray,
    names: tuple[str, ...],
    admitted: Sequence[Sample],
    sample_frames: Mapping[tuple[str, str], tuple[np.ndarray, np.ndarray]],
    synthesized: Sequence[str] = (),
) -> tuple[np.ndarray, tuple[str, ...], tuple[str, ...]]:
    """The original shapes followed by the admitted samples.

    Parameters
    ----------
    X : (m, n, 3) the (aligned) database the samples were interpolated in.
    names : its m shape names.
    admitted : samples to add (`lowest_volume_change`).
    sample_frames : (source, target) -> ((k,) alphas, (k, n, 3) samples).
    synthesized : the names of the database's own synthesized shapes, if any
        (`io.database.Database.synthesized`).

    Returns
    -------
    X : (m + len(admitted), n, 3) shapes.
    names : their names, unique.
    synthesized : the synthesized among them: the database's own, then the
        admitted samples.
    """
    added = []
    for sample in admitted:
        alphas, frames = sample_frames[(sample.source, sample.target)]
        hit = np.flatnonzero(np.isclose(alphas, sample.alpha, rtol=0, atol=1e-12))
        if len(hit) != 1:
            raise PartmorphError(
                f"no sample at alpha {sample.alpha} "
                f"for {sample.source} -> {sample.target}"
            )
        added.append(frames[hit[0]])
    added_names = tuple(s.name for s in admitted)
    names = tuple(names) + added_names
    if len(set(names)) != len(names):
        raise PartmorphError("augmented shape names collide with the database's")
    X = np.concatenate([X, np.asarray(added).reshape(-1, *X.shape[1:])])
    return X, names, tuple(synthesized) + added_names
