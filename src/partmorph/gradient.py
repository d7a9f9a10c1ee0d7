"""Gradient-domain part-based interpolation: the method `parts`.

The paper moves every vertex of a part on a Bezier curve through its
positions in the part's path shapes (Eq. 3). Where consecutive path shapes
hold a part at different angles, blending positions averages the angles and
the part shrinks. Here each part's *deformation* follows its path instead:

1. every face's map from the source to each shape on its part's path is split
   into a rotation and a stretch (polar decomposition); with the ends'
   stretch (3.), a path shape lends only its part's pose: a face's rotation
   there is the part's best-fit (Kabsch) rotation, times the rest of the
   face's turn to the target by the fraction of the path's steps taken
   (`GradientParts._posed_rotations`);
2. the rotations follow the path: a Bezier curve on the rotation group
   (`rotations.bezier_entries` of the quaternions) through them, at each
   part's time for the one alpha all parts share (`part_times`: by default
   where the part has covered the fraction alpha of its path's length, so
   that parts with differently spaced paths progress alike); consecutive
   path shapes are near, so each step
   turns the short way, and a part that turns by more than pi over the whole
   path, in the database's steps, turns the right way round (a direct step
   beyond pi turns the short way, as ARAP does);
3. the stretch either goes straight from the source's to the target's
   ("ends": the path gives each part's pose, the two ends give every face's
   form, so that a path through other people of a multi-person database
   lends their poses, not their bodies), or its shape follows the path too
   and only its scale goes from end to end ("path", for a database of one
   subject, where the path shapes' stretches are the body's own);
   `database_stretch` chooses from the database (the query's default
   stretch, "auto");
4. one Poisson solve per frame (`poisson.PoissonSolver`: the source's
   Laplacian, factorised once per pair) rebuilds the mesh; the least-squares
   fit glues the parts, so the seams need no translation and no smoothing;
5. the dominant part's centroid follows its Bezier curve, which places the
   frame in the aligned database's coordinates.

A synthesized shape (an augmented database's sample,
`io.database.Database.synthesized`) is the method's own output: a path may
walk through it, but its controls are those of the measured shapes around
it (`GradientParts.controls`), so that the least-squares residuals of one
solve are not fed to the next.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from .align import kabsch
from .bezier import bezier_frames, length_times
from .errors import PartmorphError
from .geometry import face_areas, face_frame_entries, spans_a_plane
from .poisson import MeshOrdering, PoissonSolver, mesh_ordering, place_components
from .query import PROGRESSES
from .rotations import (
    bezier_entries,
    continuous_quaternions,
    inverse_entries,
    multiply_entries,
    polar_rotation_entries,
    quaternion_entries,
    rotation_entries,
    transpose_entries,
)
from .segmentation import face_parts

IDENTITY = np.eye(3).reshape(9)
"""Entry-major identity (`rotations.entries`)."""
IDENTITY_QUATERNION = np.array([0.0, 0.0, 0.0, 1.0])
"""(x, y, z, w) of no rotation."""


UPPER = np.array([0, 1, 2, 4, 5, 8])
"""Entry-major indices of the upper triangle of a 3 x 3 matrix: a symmetric
stretch's six distinct entries."""
SYMMETRIC = (0, 1, 2, 1, 3, 4, 2, 4, 5)
"""For each of the nine entries of a symmetric matrix, its index among its
`UPPER` six."""


FLAT_DETERMINANT = 1e-9
"""A face whose stretch from the source to a shape has a determinant at most
this is (nearly) flat there: its stretch has no shape of determinant 1."""


def _determinant(S: np.ndarray | Sequence[np.ndarray]) -> np.ndarray:
    """(...) determinants of (9, ...) entry-major matrices (or of nine
    arrays (...), as `rotations.multiply_entries` takes them)."""
    return (
        S[0] * (S[4] * S[8] - S[5] * S[7])
        - S[1] * (S[3] * S[8] - S[5] * S[6])
        + S[2] * (S[3] * S[7] - S[4] * S[6])
    )


def _determinant_power(det: np.ndarray, power: float) -> np.ndarray:
    """det ** power of (...) determinants, in place; 1 where det <= 0 (a
    face flat or flipped there keeps its stretch's scale). With power 1/3,
    a stretch's volume scale; with -1/3, what scales it to determinant 1 (one
    power instead of a cube root and a division)."""
    det[~(det > 0)] = 1.0
    return np.power(det, power, out=det)


def _ends_stretch(
    R: np.ndarray, target_stretch: np.ndarray, alphas: np.ndarray, out: np.ndarray
) -> None:
    """Writes R ((1 - t) I + t S_target) of (9, g, T) rotations and (9, g, 1)
    target stretches at the times t = `alphas` into `out` (3, 3, g, T), as
    R + t R (S_target - I), which needs no temporary the size of the maps."""
    multiply_entries(R, target_stretch - IDENTITY[:, None, None], out=out)
    out *= alphas
    out += R.reshape(3, 3, *R.shape[1:])


ONE_SUBJECT_AREA_SPREAD = 0.05
"""`one_subject`'s bound on the spread of the shapes' surface areas
(standard deviation over mean) below which a database holds one subject.
Measured on the shared databases: 0.6 to 2.9 % for the one-subject ones
(Dancer, Horse, SCAPE, Cat), 6.0 % and 8.7 % for the multi-person ones
(Hand, FAUST): `benchmarks/area_spreads.py`."""
AREA_SPREAD_SHAPES = 1000
"""At most this many shapes, evenly spaced, measure the spread."""


def area_spread(X: np.ndarray, F: np.ndarray) -> float:
    """Standard deviation over mean of the surface areas of the shapes X
    (m, n, 3) over F (f, 3) (at most `AREA_SPREAD_SHAPES` of them, evenly
    spaced)."""
    chosen = np.unique(np.linspace(0, len(X) - 1, min(len(X), AREA_SPREAD_SHAPES)))
    areas = np.array([face_areas(X[i], F).sum() for i in chosen.astype(int)])
    return float(areas.std() / areas.mean())


def database_stretch(
    X: np.ndarray, F: np.ndarray, synthesized: np.ndarray | None = None
) -> str:
    """The stretch "auto" stands for: "path" for a database of one subject,
    "ends" for one of several, from its measured shapes (`synthesized`, (m,)
    bool: the shapes to leave out, an augmented database's samples, which
    are in-betweens of the others and narrow the spread; default none).

    A subject's poses bend it nearly isometrically, so its surface area
    barely changes; different people's areas differ. Where every shape is
    one body (area spread below `ONE_SUBJECT_AREA_SPREAD`), the path shapes'
    stretches are that body's own, posed as the path's rotations pose it, and
    the form follows the path; where the area varies, a path walks through
    other bodies, and the form comes from the two ends.
    """
    return "path" if one_subject(X, F, synthesized) else "ends"


def one_subject(
    X: np.ndarray, F: np.ndarray, synthesized: np.ndarray | None = None
) -> bool:
    """Whether the database X (m, n, 3) over F (f, 3) holds one subject: the
    surface areas of its measured shapes (all but the `synthesized`, (m,)
    bool; all of them if every shape is) spread by less than
    `ONE_SUBJECT_AREA_SPREAD`."""
    synthesized = synthesized_mask(synthesized, len(X))
    if synthesized.any() and not synthesized.all():
        X = X[~synthesized]
    return area_spread(X, F) < ONE_SUBJECT_AREA_SPREAD


def synthesized_mask(synthesized: np.ndarray | None, m: int) -> np.ndarray:
    """(m,) bool, the synthesized shapes of a database of m shapes (`None`:
    none), checked.

    Raises
    ------
    PartmorphError : unless it is one bool per shape.
    """
    if synthesized is None:
        return np.zeros(m, dtype=bool)
    mask = np.asarray(synthesized)
    if mask.shape != (m,) or mask.dtype != bool:
        raise PartmorphError(
            f"the synthesized shapes must be a ({m},) bool mask, got {mask.dtype} "
            f"of shape {mask.shape}"
        )
    return mask


@dataclass(frozen=True, eq=False)
class EndMaps:
    """A pair's maps at its two ends (`GradientParts.controls`).

    Attributes
    ----------
    inverse : (9, f) the inverses of the source's face frames (the identity
        for its degenerate faces).
    target_stretch : (9, f) every face's stretch from the source to the target.
    q_target : (4, f) its rotation there, as quaternions.
    """

    inverse: np.ndarray
    target_stretch: np.ndarray
    q_target: np.ndarray


@dataclass(frozen=True, eq=False)
class Pair:
    """What the frames of one query share (`GradientParts.pair`).

    Attributes
    ----------
    paths : K shape-index paths, all from the same source to the same target.
    stretch : "ends" or "path".
    solver : the source's factorised Poisson system.
    ends : the maps of the two ends.
    curves : K arrays, every part's Bezier controls (`GradientParts.controls`).
    flat : (f,) bool, the faces that take the ends' stretch.
    """

    paths: tuple[tuple[int, ...], ...]
    stretch: str
    solver: PoissonSolver
    ends: EndMaps
    curves: tuple[np.ndarray, ...]
    flat: np.ndarray


@dataclass(frozen=True, eq=False)
class GradientParts:
    """A database prepared for gradient-domain part interpolation.

    Attributes
    ----------
    X : (m, n, 3) aligned database.
    F : (f, 3) triangles, sorted by part (the order does not change the
        frames; it makes every part's faces one block).
    labels : (n,) part of every vertex.
    face_part : (f,) part of every face of F (`segmentation.face_parts`).
    dominant : the dominant part, whose centroid places every frame.
    ordering : the connectivity's unknowns, the assembly of its system for F
        and the factorisation every source's system takes in turn
        (`poisson.mesh_ordering`).
    synthesized : (m,) bool, the shapes that are interpolations of the
        others (an augmented database's samples): they route the paths, and
        lend no deformation (`controls`).
    """

    X: np.ndarray
    F: np.ndarray
    labels: np.ndarray
    face_part: np.ndarray
    dominant: int
    ordering: MeshOrdering
    synthesized: np.ndarray

    @classmethod
    def prepare(
        cls,
        X: np.ndarray,
        F: np.ndarray,
        labels: np.ndarray,
        dominant: int,
        ordering: MeshOrdering | None = None,
        synthesized: np.ndarray | None = None,
    ) -> GradientParts:
        """Parameters: X (m, n, 3) aligned database; F (f, 3) triangles;
        labels (n,) part index per vertex; dominant, the dominant part;
        ordering, `poisson.mesh_ordering(F, n)` if at hand (of F in any
        order); synthesized, (m,) bool, the synthesized shapes (default
        none)."""
        F = np.asarray(F, dtype=np.int64)
        part = face_parts(F, labels)
        order = np.argsort(part, kind="stable")
        F = F[order]
        # The solves' assembly is for the faces in this order.
        if ordering is None:
            ordering = mesh_ordering(F, X.shape[1])
        else:
            ordering = ordering.for_faces(F)
        synthesized = synthesized_mask(synthesized, len(X))
        return cls(X, F, labels, part[order], dominant, ordering, synthesized)

    def part_faces(self, K: int) -> list[slice]:
        """The block of F of each of the K parts."""
        bounds = np.searchsorted(self.face_part, np.arange(K + 1))
        return [slice(lo, hi) for lo, hi in zip(bounds[:-1], bounds[1:], strict=True)]

    def controls(
        self,
        paths: Sequence[Sequence[int]],
        stretch: str = "ends",
        faces: np.ndarray | None = None,
    ) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
        """Per part, every face's maps from the source to its path shapes.

        Parameters
        ----------
        paths : K shape-index paths, all from the same source to the same
            target.
        stretch : "ends" or "path" (`frames`).
        faces : the faces that have a map from the source (the source's
            `poisson.PoissonSolver.faces`, its non-degenerate ones); default
            all.

        Returns
        -------
        curves : K arrays (4, f_k, c_k), or (10, f_k, c_k) with stretch
            "path": the Bezier controls of the faces of part k
            (`part_faces`) in the c_k shapes of its path. Entries 0-3 are
            their sign-continuous quaternions, the first the identity (the
            source); of the inner shapes, their polar rotations with stretch
            "path", `_posed_rotations` with stretch "ends". With stretch
            "path", entries 4-9 are the `UPPER` entries of their stretches
            scaled to determinant 1.
        target_stretch : (9, f) every face's stretch from the source to the
            target.
        flat : (f,) bool, with stretch "path" the faces that are (nearly)
            flat in a shape of their path (their stretch's determinant is
            at most `FLAT_DETERMINANT`): they have no shape of determinant 1
            there, and take the ends' stretch instead; else all False.

        Notes
        -----
        A face that is degenerate in the source (not in `faces`) has no map
        from it: it gets the identity here, and no weight in the solve, so
        that its vertices follow their other faces.

        A `synthesized` shape on a path is an interpolation the method made
        itself: its maps carry the least-squares residuals of its own solve,
        and taking them again would compound them, frame after frame of an
        augmented database (generation loss). It keeps its place on the path
        (the path still walks through it), and its rotations still choose
        the signs of the quaternion chain (which way round each face turns),
        but it lends no maps: its controls lie between those of the measured
        shapes before and after it, at its fraction of the path's length
        between them (`path_lengths`). Its vertex positions still count
        where positions do: in the path's lengths (the progress "length")
        and in the dominant part's centroid curve (`_goal`). A synthesized
        source or target is the query's own end, and lends its maps.
        """
        ends = self._end_maps(paths[0][0], paths[0][-1], faces)
        curves, flat = self._controls(paths, stretch, ends)
        return curves, ends.target_stretch, flat

    def _controls(
        self, paths: Sequence[Sequence[int]], stretch: str, ends: EndMaps
    ) -> tuple[list[np.ndarray], np.ndarray]:
        """`controls`' curves and flat faces, from the ends' maps."""
        parts = self.part_faces(len(paths))
        curves, flat = [], np.zeros(len(self.F), dtype=bool)
        for k, path in enumerate(paths):
            C, flat[parts[k]] = self._part_controls(k, path, parts[k], stretch, ends)
            curves.append(C)
        return curves, flat

    def _end_maps(
        self,
        source: int,
        target: int,
        faces: np.ndarray | None,
        inverse: np.ndarray | None = None,
    ) -> EndMaps:
        """The maps of a pair's two ends that every part's controls use
        (`controls`); `inverse`, (9, len(faces)), the inverses of the
        source's frames of `faces` if at hand (`PoissonSolver.inverse_frames`).
        """
        f = len(self.F)
        faces = np.arange(f) if faces is None else np.asarray(faces)
        if inverse is None:
            inverse, _ = inverse_entries(
                face_frame_entries(self.X[source], self.F[faces])
            )
        degenerate = np.ones(f, dtype=bool)
        degenerate[faces] = False
        if degenerate.any():
            every = np.empty((9, f))
            every[:, degenerate] = IDENTITY[:, None]
            every[:, faces] = inverse
            inverse = every
        J = multiply_entries(face_frame_entries(self.X[target], self.F), inverse)
        R = polar_rotation_entries(J)
        target_stretch = multiply_entries(transpose_entries(R), J)
        target_stretch[:, degenerate] = IDENTITY[:, None]
        return EndMaps(inverse, target_stretch, quaternion_entries(R))

    def _part_controls(
        self,
        k: int,
        path: Sequence[int],
        part: slice,
        stretch: str,
        ends: EndMaps,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Part k's controls on its path (`controls`), and which of its faces
        are flat there, (f_k,) bool."""
        count = part.stop - part.start
        with_shapes = stretch == "path"
        # Shapes last, so that a part's Bezier curves are one matrix product.
        C = np.empty((10 if with_shapes else 4, count, len(path)))
        flat = np.zeros(count, dtype=bool)
        q = np.empty((4, len(path), count))
        q[:, 0], q[:, -1] = IDENTITY_QUATERNION[:, None], ends.q_target[:, part]
        if with_shapes:
            S = np.empty((9, len(path), count))
            S[:, 0], S[:, -1] = IDENTITY[:, None], ends.target_stretch[:, part]
        inner = list(path[1:-1])
        if inner and with_shapes:
            Jp = multiply_entries(
                face_frame_entries(self.X[inner], self.F[part]),
                ends.inverse[:, None, part],  # a block: a view
            )
            Rp = polar_rotation_entries(Jp)
            q[:, 1:-1] = quaternion_entries(Rp)
            S[:, 1:-1] = multiply_entries(transpose_entries(Rp), Jp)
        elif inner:
            q[:, 1:-1] = self._posed_rotations(path, k, q[:, -1])
        # Every shape of the path, synthesized or not, sets the signs: the
        # chain's small steps tell which way round each face turns.
        C[:4] = continuous_quaternions(q).transpose(0, 2, 1)
        measured = self._measured_positions(path)
        if with_shapes:
            if len(measured) < len(path):
                S = S[:, measured]
            det = _determinant(S)
            flat[:] = (det <= FLAT_DETERMINANT).any(axis=0)
            unit = S[UPPER] * _determinant_power(det, -1.0 / 3.0)
            C[4:, :, measured] = unit.transpose(0, 2, 1)
        if len(measured) < len(path):
            self._between_measured(C, path, k, measured)
        return C, flat

    def _posed_rotations(
        self, path: Sequence[int], k: int, target: np.ndarray
    ) -> np.ndarray:
        """(4, c - 2, f_k) the rotations of the stretch "ends" in the c - 2
        inner shapes of part k's path: the part's own rigid turn from the
        source to each shape (its best-fit, Kabsch, rotation), times the rest
        of every face's turn to the target (`target`, (4, f_k) quaternions)
        by the fraction of the path's steps taken.

        With the ends' stretch the path lends each part its pose, and the two
        ends give every face its form: the rest of a face's turn goes
        straight from its source's to its target's, as ARAP turns it (at the
        part's time, `part_times`, where the stretch goes at alpha). A path
        shape's own face rotations would also carry its form (another
        person's, or another skinning's), which the ends' stretch does not
        match, and the solve's residual would change the volume. This is the
        near-rigid part of the method's segmentation: a part that holds a
        joint (a coarse segmentation) loses the joint's bending on the way.

        A part whose source vertices span less than a plane has no best-fit
        rotation (it could spin about its line): it keeps the source's pose,
        and all of each face's turn is its rest.
        """
        vertices = np.flatnonzero(self.labels == k)
        P = self.X[np.ix_(list(path), vertices)]
        if spans_a_plane(P[0]):
            # In the shapes after the source: the inner ones and the target.
            R, _ = kabsch(np.broadcast_to(P[0], P[1:].shape), P[1:])
            pose = Rotation.from_matrix(R)
        else:
            pose = Rotation.identity(len(path) - 1)
        # The rest's geodesic, as `arap.ArapMorph` turns a face: a rotation
        # vector, of angle at most pi (the short way round).
        rest = (pose[-1].inv() * Rotation.from_quat(target.T)).as_rotvec()
        steps = np.arange(1, len(path) - 1) / (len(path) - 1)
        return np.stack(
            [
                (pose[i] * Rotation.from_rotvec(u * rest)).as_quat().T
                for i, u in enumerate(steps)
            ],
            axis=1,
        )

    def _measured_positions(self, path: Sequence[int]) -> np.ndarray:
        """Positions on `path` of its ends and its measured (not
        `synthesized`) shapes, in order."""
        keep = ~self.synthesized[list(path)]
        keep[[0, -1]] = True
        return np.flatnonzero(keep)

    def _between_measured(
        self, C: np.ndarray, path: Sequence[int], k: int, measured: np.ndarray
    ) -> None:
        """Fills the controls C (e, f_k, c) of the synthesized shapes of part
        k's path, in place, from those of the measured shapes around each,
        at its fraction of the path's length between them (`controls`).

        The blend is linear in the controls: between two measured shapes a
        face turns from one's quaternion to the other's with the signs the
        whole chain gave them (the long way round, if the synthesized shapes
        in between turned it past pi); it is undefined only where the two
        are opposite, a full turn apart.
        """
        travelled = np.concatenate([[0.0], np.cumsum(self.path_lengths(path, k))])
        between = np.setdiff1d(np.arange(len(path)), measured)
        # The ends are measured: every synthesized position has both.
        index = np.searchsorted(measured, between)
        before, after = measured[index - 1], measured[index]
        gap = travelled[after] - travelled[before]
        # Synthesized copies (a run of no length) go by their count instead.
        w = np.where(
            gap > 0,
            (travelled[between] - travelled[before]) / np.where(gap > 0, gap, 1.0),
            (between - before) / (after - before),
        )
        C[..., between] = (1.0 - w) * C[..., before] + w * C[..., after]

    def path_lengths(self, path: Sequence[int], k: int) -> np.ndarray:
        """(c - 1,) the lengths of the steps of part k's path of c shapes: the
        L2 distance of the part's vertices between consecutive shapes (the
        square root of Eq. 2's weight)."""
        P = self.X[np.ix_(list(path), np.flatnonzero(self.labels == k))]
        steps = P[1:] - P[:-1]
        return np.sqrt(np.einsum("cvx,cvx->c", steps, steps))

    def part_times(
        self, paths: Sequence[Sequence[int]], alphas: np.ndarray, progress: str
    ) -> list[np.ndarray]:
        """Every part's Bezier time at each alpha.

        Parameters
        ----------
        paths : K shape-index paths.
        alphas : (T,) times in (0, 1).
        progress : "index": alpha itself (Eq. 3: every part's curve weighs
            its path shapes by their index); "length": the time at which the
            part has covered the fraction alpha of its path's length
            (`bezier.length_times`), a step's length the L2 distance of the
            part's vertices between the two shapes (the square root of
            Eq. 2's weight), so that all parts progress alike however
            unevenly their paths are spaced.

        Returns
        -------
        K arrays (T,).
        """
        if progress not in PROGRESSES:
            raise PartmorphError(
                f"unknown progress {progress!r}; choose one of {', '.join(PROGRESSES)}"
            )
        if progress == "index":
            return [alphas] * len(paths)
        # The paths of one count of shapes go through `length_times` at once.
        lengths = [self.path_lengths(path, k) for k, path in enumerate(paths)]
        times = [alphas] * len(paths)
        for count in {len(path) for path in paths if len(path) > 2}:
            same = [k for k, path in enumerate(paths) if len(path) == count]
            for k, t in zip(
                same,
                length_times(np.array([lengths[k] for k in same]), alphas),
                strict=True,
            ):
                times[k] = t
        return times

    def frames(
        self,
        paths: Sequence[Sequence[int]],
        alphas: np.ndarray,
        stretch: str = "ends",
        timings_ms: dict[str, float] | None = None,
        progress: str = "index",
        pair: Pair | None = None,
    ) -> np.ndarray:
        """The in-betweens of one query.

        Parameters
        ----------
        paths : K shape-index paths (one per part, `graphs.shortest_part_paths`),
            all from the same source to the same target.
        alphas : (T,) times in [0, 1].
        stretch : where each face's stretch comes from. "ends": straight
            from the source's to the target's (the form of the two ends; a
            path through other people lends only their poses: each part's
            rigid turn, `_posed_rotations`). "path": its
            shape (the stretch scaled to determinant 1) follows the Bezier
            curve of the path shapes', so that it matches the rotations the
            path gives, and only its scale goes straight from end to end;
            for databases of one subject, where every shape has the same form.
            Either way the stretch's scale goes straight, at alpha.
        timings_ms : if given, receives the milliseconds of "setup" (the
            decomposition of every face's maps and the source's
            factorisation) and "frames" (the curves and the solves).
        progress : "index" or "length", how far along its path each part is
            at an alpha (`part_times`). The default here is the paper's
            Bezier time, "index"; a `query.Query` (the command line, the
            workflow) defaults to "length".
        pair : `pair(paths, stretch)`, if already made (the contact routes'
            choice): its set-up is not done again (nor timed).

        Returns
        -------
        (T, n, 3) frames in the aligned database's coordinates; alpha = 0
        and 1 give the source and target exactly.

        Raises
        ------
        PartmorphError : a `pair` of other paths or another stretch.
        """
        alphas = np.asarray(alphas, dtype=np.float64)
        source, target = paths[0][0], paths[0][-1]
        frames = np.empty((len(alphas), *self.X.shape[1:]))
        frames[alphas == 0.0] = self.X[source]
        frames[alphas == 1.0] = self.X[target]
        inner = (alphas > 0.0) & (alphas < 1.0)
        timings = {} if timings_ms is None else timings_ms
        timings["setup"] = timings["frames"] = 0.0
        if not inner.any():  # the ends need no solve
            return frames
        start = time.perf_counter()
        if pair is None:
            pair = self.pair(paths, stretch)
        elif pair.paths != tuple(map(tuple, paths)) or pair.stretch != stretch:
            raise PartmorphError("the prepared pair is of other paths or stretch")
        timings["setup"] = 1e3 * (time.perf_counter() - start)
        start = time.perf_counter()
        frames[inner] = self.solve(pair, alphas[inner], progress)
        timings["frames"] = 1e3 * (time.perf_counter() - start)
        return frames

    def pair(self, paths: Sequence[Sequence[int]], stretch: str = "ends") -> Pair:
        """What every frame of one query shares (`frames`' set-up): the
        source's factorisation and every part's controls on its path
        (`controls`; paths and stretch as `frames` takes them)."""
        # The source is the rest shape: its Laplacian, factorised once for
        # all the frames, weighs the fit by the source's own face areas.
        solver = PoissonSolver.prepare(self.X[paths[0][0]], self.F, self.ordering)
        ends = self._end_maps(
            paths[0][0], paths[0][-1], solver.faces, solver.inverse_frames
        )
        curves, flat = self._controls(paths, stretch, ends)
        paths = tuple(tuple(path) for path in paths)
        return Pair(paths, stretch, solver, ends, tuple(curves), flat)

    def rerouted(self, pair: Pair, k: int, path: Sequence[int]) -> Pair:
        """`pair` with part k on another `path` between the same two shapes:
        only that part's controls are made again (no factorisation)."""
        part = self.part_faces(len(pair.paths))[k]
        C, flat_k = self._part_controls(k, path, part, pair.stretch, pair.ends)
        flat = pair.flat.copy()
        flat[part] = flat_k
        paths = (*pair.paths[:k], tuple(path), *pair.paths[k + 1 :])
        curves = (*pair.curves[:k], C, *pair.curves[k + 1 :])
        return replace(pair, paths=paths, curves=curves, flat=flat)

    def solve(
        self, pair: Pair, alphas: np.ndarray, progress: str = "index"
    ) -> np.ndarray:
        """(T, n, 3) the frames of `pair` at the times `alphas` (T,), all
        strictly between 0 and 1 (`frames` keeps the ends exact)."""
        times = self.part_times(pair.paths, alphas, progress)
        solver = pair.solver
        A = self._maps(
            alphas,
            times,
            pair.curves,
            pair.ends.target_stretch,
            pair.flat,
            solver.faces,
        )
        goal = self._goal(pair.paths, times, solver.components)
        return place_components(solver.solve(A), solver.components, *goal)

    def _maps(self, alphas, times, curves, target_stretch, flat, faces):
        """(3, g, T, 3) every face's map from the source at every time, in
        `poisson.PoissonSolver.solve`'s layout: its rotation (and shape) on
        its part's curve at the part's time (`part_times`), its stretch's
        scale (or the ends' stretch) at alpha."""
        f, T = len(self.F), len(alphas)
        C = np.empty((len(curves[0]), f, T))
        for k, part in enumerate(self.part_faces(len(times))):
            bezier_entries(curves[k], times[k], out=C[:, part])
        every = len(faces) == f
        C = C if every else C[:, faces]
        # The blended quaternions need no normalising: rotation_entries does.
        R = rotation_entries(C[:4])
        targets = np.empty((3, len(faces), T, 3))
        rows = targets.transpose(3, 0, 1, 2)  # rows[c, j]: derivative j of c
        target_stretch = (target_stretch if every else target_stretch[:, faces])[
            ..., None
        ]
        if len(C) == 4:
            _ends_stretch(R, target_stretch, alphas, rows)
            return targets
        # The path's shape at the ends' scale (a Bernstein mean of symmetric
        # positive definite stretches of determinant 1 is one, of determinant
        # >= 1; a face degenerate in a path shape keeps its stretch).
        s = C[4:]
        S = [s[i] for i in SYMMETRIC]  # views: they see s scaled in place
        target_scale = _determinant_power(_determinant(target_stretch), 1.0 / 3.0)
        scale = (1.0 - alphas) + alphas * target_scale
        scale *= _determinant_power(_determinant(S), -1.0 / 3.0)
        s *= scale
        multiply_entries(R, S, out=rows)
        flat = np.flatnonzero(flat if every else flat[faces])
        if len(flat):
            ends = np.empty((3, 3, len(flat), T))
            _ends_stretch(R[:, flat], target_stretch[:, flat], alphas, ends)
            rows[:, :, flat] = ends
        return targets

    def _goal(self, paths, times, components) -> tuple[np.ndarray, np.ndarray]:
        """Anchors and goal positions of `place_components`: the dominant
        part's vertices (and, for the vertices the solve cannot place, every
        vertex) on their parts' Bezier curves (Eq. 3) at the parts' times."""
        anchor = self.labels == self.dominant
        goal = np.zeros((len(times[0]), *self.X.shape[1:]))
        needed = anchor | (components < 0)
        anchored = np.unique(components[anchor & (components >= 0)])
        needed |= (components >= 0) & ~np.isin(components, anchored)
        for k, path in enumerate(paths):
            vertices = np.flatnonzero(needed & (self.labels == k))
            if len(vertices):
                control = self.X[np.ix_(list(path), vertices)]
                goal[:, vertices] = bezier_frames(control, times[k])
        return anchor, goal
