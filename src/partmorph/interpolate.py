"""One query: from a source to a target shape through the database."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .arap import ArapMorph
from .bezier import bezier_frames
from .errors import PartmorphError
from .graphs import PartPath, shortest_part_paths
from .merge import (
    SeamBlend,
    SeamSmoother,
    interface_centroids,
    merge_parts,
    seam_blend,
    seam_smoother,
)
from .segmentation import Segmentation, segmentation_from_labels

METHODS = ("parts", "whole", "linear", "arap")
"""parts: the paper's method; whole: M1 (one part); linear: M2 (Eq. 1);
arap: M5 (as-rigid-as-possible morphing)."""
PATH_METHODS = ("parts", "whole")
"""The methods that walk a shortest path through the database (the others
go straight from source to target)."""


@dataclass(frozen=True, eq=False)
class Sequence:
    """An interpolated sequence.

    Attributes
    ----------
    frames : (T, n, 3) vertex positions, in the aligned database's frame.
    alphas : (T,) times.
    paths : one `PartPath` per part (a single one for whole / linear).
    method : one of `METHODS`.
    timings_ms : milliseconds spent in "paths", "bezier" and "merge" (for
        "arap": "setup", the decomposition and factorisation, and "frames").
    """

    frames: np.ndarray
    alphas: np.ndarray
    paths: list[PartPath]
    method: str
    timings_ms: dict[str, float] = field(default_factory=dict)

    def summary(self, names: tuple[str, ...], part_names: tuple[str, ...]) -> dict:
        """JSON-ready description: per part the path as shape names.

        Timings are left out (they differ from run to run); they are in
        `timings_ms`.

        Parameters
        ----------
        names : the database's shape names.
        part_names : the segmentation's part names (ignored for the
            single-part methods, whose one part is called "whole").
        """
        parts = part_names if len(self.paths) > 1 else ("whole",)
        return {
            "method": self.method,
            "source": names[self.paths[0].shapes[0]],
            "target": names[self.paths[0].shapes[-1]],
            "alphas": self.alphas.tolist(),
            "paths": [
                {"part": part, "shapes": [names[i] for i in path.shapes]}
                # Linear and ARAP go straight: no graph, no pruning.
                | (
                    {}
                    if self.method not in PATH_METHODS
                    else {"prune_factor": path.prune_factor, "fallback": path.fallback}
                )
                for part, path in zip(parts, self.paths, strict=True)
            ],
        }


@dataclass(frozen=True, eq=False)
class Interpolator:
    """What a query needs, prepared once per database and segmentation.

    Attributes
    ----------
    X : (m, n, 3) aligned database.
    F : (f, 3) triangles.
    segmentation : the parts.
    W : (K, m, m) part weights (`graphs.edge_weights`).
    smoother : seam smoothing of the segmentation.
    """

    X: np.ndarray
    F: np.ndarray
    segmentation: Segmentation
    W: np.ndarray
    smoother: SeamSmoother
    blend: SeamBlend | None = None

    @classmethod
    def prepare(
        cls,
        X: np.ndarray,
        F: np.ndarray,
        segmentation: Segmentation,
        W: np.ndarray,
        seam_width: int = 2,
        blend_width: int = 3,
    ) -> Interpolator:
        """Prepare the seam operators for a database and its segmentation.

        Parameters
        ----------
        X : (m, n, 3) aligned database.
        F : (f, 3) triangles.
        segmentation : the parts.
        W : (K, m, m) part weights.
        seam_width : vertex rings smoothed on each side of a seam.
        blend_width : rings on each side of a seam that blend the two parts'
            motions (`merge.seam_blend`); 0 is the paper's merge.
        """
        if W.shape != (segmentation.part_count, len(X), len(X)):
            raise PartmorphError(
                f"graph weights of shape {W.shape} do not match "
                f"{segmentation.part_count} parts and {len(X)} shapes"
            )
        if seam_width < 0:
            raise PartmorphError(f"seam width must be >= 0, got {seam_width}")
        if blend_width < 0:
            raise PartmorphError(f"blend width must be >= 0, got {blend_width}")
        smoother = seam_smoother(X[0], F, segmentation.labels, seam_width)
        blend = seam_blend(F, segmentation.labels, blend_width) if blend_width else None
        return cls(X, F, segmentation, W, smoother, blend)

    @cached_property
    def part_vertices(self) -> list[np.ndarray]:
        """Vertex indices of each part."""
        labels = self.segmentation.labels
        order = np.argsort(labels, kind="stable")
        bounds = np.searchsorted(labels[order], np.arange(self.W.shape[0] + 1))
        return [order[lo:hi] for lo, hi in zip(bounds[:-1], bounds[1:], strict=True)]

    @cached_property
    def centroids(self) -> np.ndarray:
        """(P, m, 3) interface centroids of every shape."""
        return interface_centroids(self.X, self.segmentation)

    @cached_property
    def whole(self) -> Interpolator:
        """The same database as a single part (the M1 and M2 baselines)."""
        labels = np.zeros(len(self.segmentation.labels), dtype=np.int64)
        one = segmentation_from_labels(labels, self.X[0], self.F, ("whole",))
        return Interpolator(
            self.X,
            self.F,
            one,
            self.W.sum(axis=0, keepdims=True),
            seam_smoother(self.X[0], self.F, labels, 0),
        )

    def interpolate(
        self,
        source: int,
        target: int,
        alphas: np.ndarray,
        method: str = "parts",
        prune_factor: float = 1.5,
        taubin_passes: int = 20,
        avoid: np.ndarray | None = None,
    ) -> Sequence:
        """Interpolate from shape `source` to shape `target`.

        Parameters
        ----------
        source, target : shape indices into X.
        alphas : (T,) times in [0, 1]; 0 gives the source, 1 the target.
        method : "parts", "whole" (M1), "linear" (M2) or "arap" (M5).
        prune_factor : graph pruning factor (the paper: 1.5).
        taubin_passes : at most this many seam smoothing passes.
        avoid : (m,) or (K, m) bool, shapes the paths must not pass through
            (`graphs.shortest_part_paths`); for "whole" a shape is avoided
            when any of its parts is.

        Returns
        -------
        The `Sequence`.
        """
        if method not in METHODS:
            raise PartmorphError(
                f"unknown method {method!r}; choose one of {', '.join(METHODS)}"
            )
        alphas = np.asarray(alphas, dtype=np.float64).reshape(-1)
        if alphas.size == 0 or not np.all((alphas >= 0) & (alphas <= 1)):
            raise PartmorphError("times alpha must be a non-empty list within [0, 1]")
        if method != "parts":
            if avoid is not None and np.ndim(avoid) == 2:
                avoid = np.any(avoid, axis=0)
            return self.whole._run(
                source, target, alphas, method, prune_factor, taubin_passes, avoid
            )
        return self._run(
            source, target, alphas, method, prune_factor, taubin_passes, avoid
        )

    def _run(self, source, target, alphas, method, prune_factor, taubin_passes, avoid):
        m = len(self.X)
        for name, index in (("source", source), ("target", target)):
            if not 0 <= index < m:
                raise PartmorphError(f"{name} index {index} outside 0..{m - 1}")
        timings = {}
        start = time.perf_counter()
        if method == "arap":
            morph = ArapMorph.prepare(self.X[source], self.X[target], self.F)
            timings["setup"] = 1e3 * (time.perf_counter() - start)
            start = time.perf_counter()
            frames = morph.frames(alphas)
            timings["frames"] = 1e3 * (time.perf_counter() - start)
            direct = PartPath((source, target), prune_factor, False)
            return Sequence(frames, alphas, [direct], method, timings)
        if method == "linear":
            paths = [PartPath((source, target), prune_factor, False)]
        else:
            paths = shortest_part_paths(self.W, source, target, prune_factor, avoid)
        timings["paths"] = 1e3 * (time.perf_counter() - start)

        start = time.perf_counter()
        frames = np.empty((len(alphas), *self.X.shape[1:]))
        for path, vertices in zip(paths, self.part_vertices, strict=True):
            control = self.X[np.ix_(path.shapes, vertices)]
            frames[:, vertices] = bezier_frames(control, alphas)
        timings["bezier"] = 1e3 * (time.perf_counter() - start)

        start = time.perf_counter()
        if len(paths) > 1:
            frames = merge_parts(
                frames,
                self.X,
                [p.shapes for p in paths],
                alphas,
                self.segmentation,
                self.smoother,
                taubin_passes,
                self.centroids,
                self.blend,
            )
        timings["merge"] = 1e3 * (time.perf_counter() - start)
        return Sequence(frames, alphas, paths, method, timings)
