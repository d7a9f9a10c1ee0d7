"""One query: from a source to a target shape through the database."""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from .arap import ArapMorph
from .bezier import bezier_frames
from .errors import PartmorphError, check_index, real_dtype
from .geometry import self_intersecting_faces
from .gradient import GradientParts, Pair, database_stretch, synthesized_mask
from .graphs import (
    KnnGraphs,
    PartPath,
    avoid_mask,
    part_neighbours,
    self_intersecting_parts,
    shortest_part_paths,
    shortest_part_tree,
)
from .merge import (
    SeamBlend,
    SeamSmoother,
    interface_centroids,
    merge_parts,
    seam_blend,
    seam_smoother,
)
from .poisson import MeshOrdering, mesh_ordering
from .query import PART_METHODS, PATH_METHODS, Query
from .segmentation import Segmentation, segmentation_from_labels, vertices_by_part

MAX_FRAMES = 10_000
"""Most frames of a sequence (`--frames`, `interpolate.frames`); also the
most samples per augmentation pair (`augment.samples`)."""


ROUTE_TIE = 1e-6
"""`Interpolator.part_routes` measures every route whose length in the path
trees is within this fraction (of the count-th's plus the shortest's) of the
count-th's: the trees' sums of Eq. 2 steps round unlike the vertex lengths
the routes are ranked by."""


@dataclass(frozen=True, eq=False)
class InterpolatedSequence:
    """An interpolated sequence.

    Attributes
    ----------
    frames : (T, n, 3) vertex positions, in the aligned database's frame.
    alphas : (T,) times.
    paths : one `PartPath` per part (a single one for whole / linear).
    method : one of `query.METHODS`.
    avoided_self_intersecting : the paths kept off the database shapes in
        which their part self-intersects.
    stretch : the method "parts"'s source of stretch (None for the others).
    progress : the method "parts"'s progress along the paths (None for the
        others).
    contact_routes : the method "parts"'s `query.Query.contact_routes` when
        the query asked for routes (None otherwise).
    timings_ms : milliseconds per step: "paths" (the path methods), then
        "bezier" and "merge" (paper, whole, linear), or "setup" (the
        per-pair decomposition; arap also factorises) and "frames" (parts,
        arap), and "contacts" (parts with `contact_routes`: the routes'
        tries).
    """

    frames: np.ndarray
    alphas: np.ndarray
    paths: list[PartPath]
    method: str
    timings_ms: dict[str, float] = field(default_factory=dict)
    avoided_self_intersecting: bool = False
    stretch: str | None = None
    progress: str | None = None
    contact_routes: int | None = None

    def summary(self, names: tuple[str, ...], part_names: tuple[str, ...]) -> dict:
        """JSON-ready description: per part the path as shape names and, for
        the path methods, the pruning factor used, whether it was the
        fallback, and `widened_neighbours` (the k) when a k-nearest-neighbour
        graph was widened to connect the pair (`graphs.PartPath`).

        Timings are left out (they differ from run to run); they are in
        `timings_ms`.

        Parameters
        ----------
        names : the database's shape names.
        part_names : the segmentation's part names (ignored for the
            methods that treat the shape as one, whose one part is called
            "whole"; a segmentation of one part keeps its name).
        """
        parts = part_names if self.method in PART_METHODS else ("whole",)
        return {
            "method": self.method,
            "source": names[self.paths[0].shapes[0]],
            "target": names[self.paths[0].shapes[-1]],
            "alphas": self.alphas.tolist(),
            "avoided_self_intersecting": self.avoided_self_intersecting,
            **({"stretch": self.stretch} if self.stretch else {}),
            **({"progress": self.progress} if self.progress else {}),
            **({"contact_routes": self.contact_routes} if self.contact_routes else {}),
            "paths": [
                {"part": part, "shapes": [names[i] for i in path.shapes]}
                # Linear and ARAP go straight: no graph, no pruning.
                | (
                    {}
                    if self.method not in PATH_METHODS
                    else {"prune_factor": path.prune_factor, "fallback": path.fallback}
                )
                # A sparse graph widened to connect the pair (graphs.PartPath).
                | (
                    {}
                    if path.neighbours is None
                    else {"widened_neighbours": path.neighbours}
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
    W : (K, m, m) part weights (`graphs.edge_weights`) or their
        `graphs.KnnGraphs`; None: no graphs, for the methods that take no
        path (linear and arap) only.
    self_intersecting : (K, m) bool, the parts of the shapes that
        self-intersect (`graphs.self_intersecting_parts`), if known; else
        found when first needed.
    whole_W : the whole shape's graph, (1, m, m) or one `graphs.KnnGraphs`;
        None: the sum of the complete part graphs `W`.
    synthesized : (m,) bool, the shapes that are interpolations of the
        others (`io.database.Database.synthesized`); None: none.
    """

    X: np.ndarray
    F: np.ndarray
    segmentation: Segmentation
    W: np.ndarray | KnnGraphs | None
    self_intersecting: np.ndarray | None = None
    whole_W: np.ndarray | KnnGraphs | None = None
    synthesized: np.ndarray | None = None

    @classmethod
    def prepare(
        cls,
        X: np.ndarray,
        F: np.ndarray,
        segmentation: Segmentation,
        W: np.ndarray | KnnGraphs | None,
        self_intersecting: np.ndarray | None = None,
        whole_W: np.ndarray | KnnGraphs | None = None,
        synthesized: np.ndarray | None = None,
    ) -> Interpolator:
        """Check a database, its segmentation and graphs for queries.

        Parameters
        ----------
        X : (m, n, 3) aligned database.
        F : (f, 3) triangles.
        segmentation : the parts.
        W : (K, m, m) part weights, or their `graphs.KnnGraphs`; None: no
            graphs, and only the methods that take no path can be asked.
        self_intersecting : (K, m) bool `graphs.self_intersecting_parts` of
            the database, when already at hand (the workflow's artifact).
        whole_W : the whole shape's graph (`graphs.PartGraphs.whole_graph`);
            needed beside `graphs.KnnGraphs`.
        synthesized : (m,) bool, the synthesized shapes, if any.
        """
        m = len(X)
        for graph, parts in ((W, segmentation.part_count), (whole_W, 1)):
            if graph is not None and graph.shape != (parts, m, m):
                raise PartmorphError(
                    f"graph weights of shape {graph.shape} do not match "
                    f"{parts} parts and {m} shapes"
                )
        if isinstance(W, KnnGraphs) and whole_W is None:
            raise PartmorphError("sparse part graphs need the whole shape's graph")
        K = segmentation.part_count
        if self_intersecting is not None and np.shape(self_intersecting) != (K, m):
            raise PartmorphError(
                f"self-intersection mask of shape {np.shape(self_intersecting)} does "
                f"not match {K} parts and {m} shapes"
            )
        if synthesized is not None:
            synthesized = synthesized_mask(synthesized, m)
        return cls(X, F, segmentation, W, self_intersecting, whole_W, synthesized)

    @cached_property
    def _seams(self) -> dict[tuple[int, int], tuple[SeamSmoother, SeamBlend | None]]:
        """(seam width, blend width) -> `seam_operators`, as made."""
        return {}

    def seam_operators(
        self, seam_width: int, blend_width: int
    ) -> tuple[SeamSmoother, SeamBlend | None]:
        """The seam smoothing and blending of the method "paper" (made once
        per pair of widths).

        Parameters
        ----------
        seam_width : vertex rings smoothed on each side of a seam.
        blend_width : rings on each side of a seam that blend the two parts'
            motions (`merge.seam_blend`); 0 is the paper's merge.

        Returns
        -------
        The `merge.SeamSmoother` and the `merge.SeamBlend` (None for a blend
        width of 0).
        """
        key = (seam_width, blend_width)
        if key not in self._seams:
            labels = self.segmentation.labels
            self._seams[key] = (
                seam_smoother(self.X[0], self.F, labels, seam_width),
                seam_blend(self.F, labels, blend_width) if blend_width else None,
            )
        return self._seams[key]

    @cached_property
    def part_vertices(self) -> list[np.ndarray]:
        """Vertex indices of each part."""
        seg = self.segmentation
        order, bounds = vertices_by_part(seg.labels, seg.part_count)
        return [order[lo:hi] for lo, hi in zip(bounds[:-1], bounds[1:], strict=True)]

    @cached_property
    def centroids(self) -> np.ndarray:
        """(P, m, 3) interface centroids of every shape."""
        return interface_centroids(self.X, self.segmentation)

    @cached_property
    def ordering(self) -> MeshOrdering:
        """The connectivity's unknowns, assembly and shared factorisation, for
        every Poisson solve (`poisson.mesh_ordering`)."""
        return mesh_ordering(self.F, self.X.shape[1])

    @cached_property
    def gradient(self) -> GradientParts:
        """The method "parts" of this database."""
        seg = self.segmentation
        return GradientParts.prepare(
            self.X, self.F, seg.labels, seg.dominant, self.ordering, self.synthesized
        )

    @cached_property
    def intersecting_parts(self) -> np.ndarray:
        """(K, m) bool: where part k of shape i self-intersects (the shapes
        `_paths` already tested are not tested again)."""
        if self.self_intersecting is not None:
            return np.asarray(self.self_intersecting, dtype=bool)
        tested = self._tested_shapes
        hit = np.zeros((self.segmentation.part_count, len(self.X)), dtype=bool)
        for shape in range(len(self.X)):
            if shape not in tested:
                tested[shape] = self._self_intersecting(shape)
            hit[:, shape] = tested[shape]
        return hit

    @cached_property
    def single_part(self) -> Interpolator:
        """The same database as one part: the methods whole (M1) and linear
        (M2) run on it."""
        labels = np.zeros(len(self.segmentation.labels), dtype=np.int64)
        one = segmentation_from_labels(labels, self.X[0], self.F, ("whole",))
        whole = self.whole_W
        if whole is None and self.W is not None:
            whole = self.W.sum(axis=0, keepdims=True)
        return Interpolator(self.X, self.F, one, whole)

    @cached_property
    def _tested_shapes(self) -> dict[int, np.ndarray]:
        """Shape index -> (K,) bool, its parts that self-intersect, for the
        shapes tested one by one (`_paths`)."""
        return {}

    def _self_intersecting(self, shape: int) -> np.ndarray:
        """(K,) bool, the parts of one shape that self-intersect."""
        return self_intersecting_parts(
            self.X[shape : shape + 1],
            self.F,
            self.segmentation.labels,
            self.segmentation.part_count,
        )[:, 0]

    def _paths(
        self,
        source: int,
        target: int,
        factor: float,
        avoid: np.ndarray | None,
        avoid_intersecting: bool,
    ) -> list[PartPath]:
        """`graphs.shortest_part_paths`, and with `avoid_intersecting` every
        part also off the shapes in which it self-intersects, testing only
        the shapes the paths pass through.

        Notes
        -----
        Dijkstra runs again whenever a part's path passes through a shape
        whose part turns out to self-intersect, with that shape avoided. The
        shapes avoided so far are among those the full test would avoid, so
        no path found is longer than the fully avoiding one, and the last
        path, whose shapes are all clean, is one of those: the same paths
        (up to ties) as `intersecting_parts` would give, and the same
        fallback factors and widenings, at a few tests instead of m.
        """
        if not avoid_intersecting:
            return shortest_part_paths(
                self.W, source, target, factor, avoid, self._widen
            )
        blocked = self._blocked(avoid)
        tested = self._tested_shapes
        while True:
            paths = shortest_part_paths(
                self.W, source, target, factor, blocked, self._widen
            )
            again = False
            for k, path in enumerate(paths):
                for shape in path.shapes[1:-1]:
                    if shape not in tested:
                        tested[shape] = self._self_intersecting(shape)
                    blocked[:, shape] |= tested[shape]
                    again |= bool(tested[shape][k])
            if not again:
                return paths

    def _fewest_contacts(
        self,
        source: int,
        target: int,
        alphas: np.ndarray,
        query: Query,
        stretch: str,
        paths: list[PartPath],
        avoid: np.ndarray | None,
        avoid_intersecting: bool,
    ) -> tuple[list[PartPath], Pair | None]:
        """The method "parts"'s paths with `Query.contact_routes`: every part,
        the dominant one too, in turn, tries at most that many other routes
        and keeps the one whose in-betweens have the fewest self-intersecting
        triangles (`geometry.self_intersecting_faces`, counted over all the
        frames at `alphas` strictly between 0 and 1, the other parts on their
        paths so far); its own path unless a route has strictly fewer.

        A route of part k goes through one other shape j: its shortest path
        to j and on from j (by Eq. 2's weights, pruned as its own path is),
        with the query's avoidance (a shape part k avoids is no j); the
        routes of the shortest vertex steps are tried first (`part_routes`).
        Each try solves the frames once and tests them for self-intersection:
        seconds per query, not milliseconds (and, when the query avoids
        self-intersecting shapes and the database's test is not at hand,
        every shape's test once, `intersecting_parts`).

        Parameters
        ----------
        source, target : the query's shapes. alphas : (T,) its times.
        query : the query (`Query.contact_routes`, `prune_factor`,
            `progress`). stretch : its stretch, "auto" resolved.
        paths : the K shortest paths (`_paths`), with the query's avoidance:
            `avoid` ((m,) or (K, m) bool, or None) and, if
            `avoid_intersecting`, the shapes each part self-intersects in.

        Returns
        -------
        The K paths, and their `gradient.Pair` when any route was tried
        (else None), which the frames take as it is.
        """
        inner = alphas[(alphas > 0.0) & (alphas < 1.0)]
        if not len(inner):
            return paths, None
        blocked = self._blocked(avoid)
        if avoid_intersecting:  # every shape tested, once for the database
            blocked |= self.intersecting_parts

        gradient = self.gradient

        def contacts(pair: Pair) -> int:
            frames = gradient.solve(pair, inner, query.progress)
            return sum(len(self_intersecting_faces(V, self.F)) for V in frames)

        paths = list(paths)
        # A part's routes depend on its own path only, which no other part's
        # turn changes: all are known before the first solve.
        routes = {
            k: self.part_routes(
                k, paths[k], blocked, query.contact_routes, query.prune_factor
            )
            for k in range(self.segmentation.part_count)
        }
        if not any(routes.values()):
            return paths, None
        # One factorisation for every try: a try makes one part's controls.
        pair = gradient.pair([p.shapes for p in paths], stretch)
        fewest = contacts(pair)
        for k, tries in routes.items():
            for route in tries:
                trial = gradient.rerouted(pair, k, route.shapes)
                count = contacts(trial)
                if count < fewest:
                    paths[k], pair, fewest = route, trial, count
        return paths, pair

    def _blocked(self, avoid: np.ndarray | None) -> np.ndarray:
        """(K, m) bool, the shapes each part must not pass through: `avoid`
        ((m,) or (K, m), or None) spread over the parts."""
        blocked = np.zeros((self.segmentation.part_count, len(self.X)), dtype=bool)
        if avoid is not None:
            blocked |= np.asarray(avoid, dtype=bool)
        return blocked

    def part_routes(
        self,
        k: int,
        own: PartPath,
        blocked: np.ndarray,
        count: int,
        prune_factor: float,
    ) -> list[PartPath]:
        """Part k's `count` shortest routes through one other shape.

        A route through shape j (neither end, not `blocked` for part k) is
        part k's shortest path from the source to j and on from j to the
        target, each leg the path `graphs.shortest_part_paths` finds between
        its two shapes at `prune_factor` (its fallback where the pruning
        cuts j off), off the shapes `blocked` ((K, m) bool). Two path trees
        (`graphs.shortest_part_tree`, from the source and from the target)
        give the legs of every j, so a database of thousands of shapes costs
        a few searches, not two per shape. Where part k's own path `own`
        needed a widened k-nearest-neighbour graph, the legs are found in
        that graph (and the routes say so, `PartPath.neighbours`); where it
        did not, a shape whose leg would need one has no route.

        Routes are ranked by the length of the part's vertex steps
        (`GradientParts.path_lengths`; exact ties in shape order), found
        from the trees' lengths (`graphs.PartTree.lengths`, `ROUTE_TIE`);
        `own`, repeats, and routes that pass through a shape twice (a leg
        through the other end, or two legs that meet before j) are left out,
        so fewer than `count` may remain.
        """
        source, target = own.shapes[0], own.shapes[-1]
        widen = self._widen
        if own.neighbours is not None:  # one widened graph for both trees
            widened = self._widen(k, own.neighbours)
            widen = lambda part, neighbours: widened  # noqa: E731
        trees = [
            shortest_part_tree(
                self.W, k, root, prune_factor, blocked[k], own.neighbours, widen
            )
            for root in (source, target)
        ]
        length = trees[0].lengths() + trees[1].lengths()
        length[[source, target]] = np.inf
        candidates = np.flatnonzero(np.isfinite(length))  # blocked ones are inf
        order = candidates[np.argsort(length[candidates], kind="stable")]
        # The trees' sums of Eq. 2 steps round unlike the vertices' lengths,
        # and exact ties (copies of a shape) fall either way: every route
        # within a hair of the count-th is measured, and ranked as measured,
        # ties in shape order.
        found, seen, last = [], {own.shapes}, np.inf
        for shape in order.tolist():
            if len(found) >= count and length[shape] > last:
                break
            there, back = (tree.path(shape) for tree in trees)
            shapes = there + back[-2::-1]
            if shapes in seen or len(set(shapes)) < len(shapes):
                continue
            seen.add(shapes)
            found.append((shape, shapes))
            if len(found) == count:
                last = length[shape] + ROUTE_TIE * (length[shape] + length[order[0]])
        measured = [self.gradient.path_lengths(shapes, k).sum() for _, shapes in found]
        ranked = np.lexsort(([shape for shape, _ in found], measured))[:count]
        routes = []
        for shape, shapes in (found[i] for i in ranked):
            factor = max(tree.prune_factor[shape] for tree in trees)
            fallback = any(tree.fallback[shape] for tree in trees)
            routes.append(
                PartPath(shapes, float(factor), bool(fallback), own.neighbours)
            )
        return routes

    def _widen(self, part: int, neighbours: int) -> tuple[np.ndarray, np.ndarray]:
        """Part `part`'s k-nearest-neighbour graph with more neighbours, for a
        sparse graph that cannot connect a pair (`graphs.shortest_part_paths`)."""
        return part_neighbours(self.X, self.segmentation.labels, part, neighbours)

    def interpolate(
        self,
        source: int,
        target: int,
        alphas: np.ndarray,
        query: Query | None = None,
        avoid: np.ndarray | None = None,
    ) -> InterpolatedSequence:
        """Interpolate from shape `source` to shape `target`.

        Parameters
        ----------
        source, target : shape indices into X.
        alphas : (T,) times in [0, 1]; 0 gives the source, 1 the target.
        query : the method and its parameters (default: `query.Query()`);
            with `Query.avoids_self_intersecting`, every part's path also
            avoids the shapes in which that part self-intersects
            (`intersecting_parts`).
        avoid : (m,) or (K, m) bool, shapes the paths must not pass through
            (`graphs.shortest_part_paths`); for "whole" a shape is avoided
            when any of its parts is.

        Returns
        -------
        The `InterpolatedSequence`.
        """
        query = Query() if query is None else query
        given = np.asarray(alphas)
        if (
            given.ndim != 1
            or given.size == 0
            or not real_dtype(given.dtype)
            or not np.all((given >= 0) & (given <= 1))
        ):
            raise PartmorphError(
                "times alpha must be a non-empty (T,) list of numbers within "
                f"[0, 1], got {given.dtype} of shape {given.shape}"
            )
        alphas = given.astype(np.float64)
        check_index("source", source, len(self.X))
        check_index("target", target, len(self.X))
        if avoid is not None:  # checked for every method, used by the path ones
            avoid = avoid_mask(avoid, len(self.X), self.segmentation.part_count)
        if self.W is None and query.method in PATH_METHODS:
            raise PartmorphError(
                f"the method {query.method!r} walks the graphs, and this "
                "interpolator was made without them (W=None)"
            )
        avoid_self_intersecting = query.avoids_self_intersecting
        # Known for every shape (the workflow's artifact, or computed once):
        # avoided like any shape. Else only the shapes a path passes through
        # are tested (`_paths`), which gives the same paths.
        known = self.self_intersecting is not None or "intersecting_parts" in vars(self)
        if avoid_self_intersecting and known:
            hit = self.intersecting_parts
            avoid = hit if avoid is None else np.broadcast_to(avoid, hit.shape) | hit
        lazy = avoid_self_intersecting and not known
        if query.method == "arap":
            sequence = self._arap(source, target, alphas, query.prune_factor)
        elif query.method not in PART_METHODS:
            if avoid is not None and np.ndim(avoid) == 2:
                avoid = np.any(avoid, axis=0)
            sequence = self.single_part._run(source, target, alphas, query, avoid, lazy)
        else:
            sequence = self._run(source, target, alphas, query, avoid, lazy)
        return replace(
            sequence,
            avoided_self_intersecting=avoid_self_intersecting,
            stretch=self._stretch(query) if query.method == "parts" else None,
            progress=query.progress if query.method == "parts" else None,
            contact_routes=(
                query.contact_routes
                if query.method == "parts" and query.contact_routes
                else None
            ),
        )

    @cached_property
    def database_stretch(self) -> str:
        """What the stretch "auto" stands for here (`gradient.database_stretch`,
        from the measured shapes: the synthesized ones must not make a
        database of several subjects one of a single subject)."""
        return database_stretch(self.X, self.F, self.synthesized)

    def _stretch(self, query: Query) -> str:
        """The query's stretch, "auto" resolved."""
        return self.database_stretch if query.stretch == "auto" else query.stretch

    def _arap(
        self, source: int, target: int, alphas: np.ndarray, prune_factor: float
    ) -> InterpolatedSequence:
        """The method "arap": straight from source to target, no graph and no
        parts (the mesh ordering is the one the method "parts" uses)."""
        start = time.perf_counter()
        morph = ArapMorph.prepare(self.X[source], self.X[target], self.F, self.ordering)
        timings = {"setup": 1e3 * (time.perf_counter() - start)}
        start = time.perf_counter()
        frames = morph.frames(alphas)
        timings["frames"] = 1e3 * (time.perf_counter() - start)
        direct = PartPath((source, target), prune_factor, False)
        return InterpolatedSequence(frames, alphas, [direct], "arap", timings)

    def _run(self, source, target, alphas, query, avoid, avoid_intersecting):
        """The methods "parts" and "paper" (on the parts), and "whole" and
        "linear" (on `single_part`)."""
        method, prune_factor = query.method, query.prune_factor
        timings = {}
        start = time.perf_counter()
        if method == "linear":
            paths = [PartPath((source, target), prune_factor, False)]
        else:
            paths = self._paths(source, target, prune_factor, avoid, avoid_intersecting)
        timings["paths"] = 1e3 * (time.perf_counter() - start)
        if method == "parts":
            stretch, pair = self._stretch(query), None
            if query.contact_routes:
                start = time.perf_counter()
                paths, pair = self._fewest_contacts(
                    source, target, alphas, query, stretch, paths, avoid,
                    avoid_intersecting,
                )  # fmt: skip
                timings["contacts"] = 1e3 * (time.perf_counter() - start)
            frames = self.gradient.frames(
                [p.shapes for p in paths], alphas, stretch, timings, query.progress,
                pair,
            )  # fmt: skip
            return InterpolatedSequence(frames, alphas, paths, method, timings)

        start = time.perf_counter()
        frames = np.empty((len(alphas), *self.X.shape[1:]))
        for path, vertices in zip(paths, self.part_vertices, strict=True):
            control = self.X[np.ix_(path.shapes, vertices)]
            frames[:, vertices] = bezier_frames(control, alphas)
        timings["bezier"] = 1e3 * (time.perf_counter() - start)

        if len(paths) > 1:  # made once, outside the timing (as the graphs are)
            smoother, blend = self.seam_operators(query.seam_width, query.blend_width)
        start = time.perf_counter()
        if len(paths) > 1:
            frames = merge_parts(
                frames,
                self.X,
                [p.shapes for p in paths],
                alphas,
                self.segmentation,
                smoother,
                query.taubin_passes,
                self.centroids,
                blend,
            )
        timings["merge"] = 1e3 * (time.perf_counter() - start)
        return InterpolatedSequence(frames, alphas, paths, method, timings)
