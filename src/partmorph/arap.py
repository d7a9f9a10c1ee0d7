"""The as-rigid-as-possible morphing baseline (the paper's M5).

Alexa, Cohen-Or and Levin (2000), as extended to triangle surfaces: every
face's source-to-target affine map is split into a rotation and a stretch
(polar decomposition); in-betweens interpolate the rotation along its
geodesic (the matrix logarithm, as a rotation vector) and the stretch
linearly, and the vertices follow by least squares (a Poisson system,
factorised once per pair, so each frame is one back-substitution:
`poisson.PoissonSolver`).

Known failure: a rotation vector's angle is at most pi, so a part that turns
by more than pi between source and target turns the short way round; faces on
either side of that limit then disagree and the surface folds.

Faces that are degenerate (zero area) in the source get no weight, and a
vertex on no other face (or on none: unreferenced) moves straight from its
source to its target position.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .geometry import deformation_gradients, polar
from .poisson import MeshOrdering, PoissonSolver, place_components, target_gradients


@dataclass(frozen=True, eq=False)
class ArapMorph:
    """One prepared source-target pair.

    Attributes
    ----------
    source, target : (n, 3) vertex positions.
    F : (f, 3) triangles.
    rotvec : (g, 3) rotation vector of each face's source-to-target rotation,
        on the solver's faces (the source's non-degenerate ones).
    stretch : (g, 3, 3) symmetric stretch of each of those faces.
    solver : the source's factorised Poisson system.
    """

    source: np.ndarray
    target: np.ndarray
    F: np.ndarray
    rotvec: np.ndarray
    stretch: np.ndarray
    solver: PoissonSolver

    @classmethod
    def prepare(
        cls,
        source: np.ndarray,
        target: np.ndarray,
        F: np.ndarray,
        ordering: MeshOrdering | None = None,
    ) -> ArapMorph:
        """Decompose the faces' maps and factorise the Poisson system once.

        Parameters
        ----------
        source, target : (n, 3) vertex positions of the two shapes.
        F : (f, 3) shared triangles.
        ordering : `poisson.mesh_ordering(F, n)`, when at hand (it depends on
            the connectivity only).
        """
        solver = PoissonSolver.prepare(source, F, ordering)
        g = np.asarray(F)[solver.faces]
        R, S = polar(deformation_gradients(source, target, g))
        rotvec = Rotation.from_matrix(R).as_rotvec()
        return cls(source, target, F, rotvec, S, solver)

    def frames(self, alphas: np.ndarray) -> np.ndarray:
        """In-betweens at the times `alphas`.

        Parameters
        ----------
        alphas : (T,) times in [0, 1].

        Returns
        -------
        (T, n, 3) vertex positions; every connected component's centroid
        moves linearly from the source's to the target's. At alpha = 0 and 1
        the solve reproduces the source and target up to rounding; those
        frames are the source and target exactly.
        """
        alphas = np.asarray(alphas, dtype=np.float64)
        frames = np.empty((len(alphas), *self.source.shape))
        frames[alphas == 0.0] = self.source
        frames[alphas == 1.0] = self.target
        inner = (alphas > 0.0) & (alphas < 1.0)  # the ends need no solve
        if not inner.any():
            return frames
        A = np.stack(
            [
                Rotation.from_rotvec(alpha * self.rotvec).as_matrix()
                @ ((1.0 - alpha) * np.eye(3) + alpha * self.stretch)
                for alpha in alphas[inner]
            ]
        )
        a = alphas[inner, None, None]
        straight = (1.0 - a) * self.source + a * self.target
        anchor = np.ones(len(self.source), dtype=bool)
        solved = self.solver.solve(target_gradients(A))
        frames[inner] = place_components(
            solved, self.solver.components, anchor, straight
        )
        return frames
