"""The as-rigid-as-possible morphing baseline (the paper's M5).

Alexa, Cohen-Or and Levin (2000), as extended to triangle surfaces: every
face's source-to-target affine map is split into a rotation and a stretch
(polar decomposition); in-betweens interpolate the rotation along its
geodesic (the matrix logarithm, as a rotation vector) and the stretch
linearly, and the vertices follow by least squares (a Poisson system,
factorised once per pair, so each frame is one back-substitution).

Known failure: a rotation vector's angle is at most pi, so a part that turns
by more than pi between source and target turns the short way round; faces on
either side of that limit then disagree and the surface folds.
"""

from __future__ import annotations

from dataclasses import dataclass

import igl
import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu
from scipy.spatial.transform import Rotation

from .geometry import deformation_gradients, face_areas, polar


@dataclass(frozen=True, eq=False)
class ArapMorph:
    """One prepared source-target pair.

    Attributes
    ----------
    source, target : (n, 3) vertex positions.
    F : (f, 3) triangles.
    rotvec : (f, 3) rotation vector of each face's source-to-target rotation.
    stretch : (f, 3, 3) symmetric stretch of each face.
    tangent : (f, 3, 3) projector onto each source face's plane.
    divergence : (n, 3f) ``G.T @ diag(area)``, G the source's (3f, n)
        gradient operator.
    solver : factorised Poisson matrix with vertex 0 eliminated.
    """

    source: np.ndarray
    target: np.ndarray
    F: np.ndarray
    rotvec: np.ndarray
    stretch: np.ndarray
    tangent: np.ndarray
    divergence: sp.csr_matrix
    solver: object

    @classmethod
    def prepare(
        cls, source: np.ndarray, target: np.ndarray, F: np.ndarray
    ) -> ArapMorph:
        """Decompose the faces' maps and factorise the Poisson system once.

        Parameters
        ----------
        source, target : (n, 3) vertex positions of the two shapes.
        F : (f, 3) shared triangles.
        """
        R, S = polar(deformation_gradients(source, target, F))
        rotvec = Rotation.from_matrix(R).as_rotvec()
        e1 = source[F[:, 1]] - source[F[:, 0]]
        normal = np.cross(e1, source[F[:, 2]] - source[F[:, 0]])
        normal /= np.linalg.norm(normal, axis=1, keepdims=True) + 1e-300
        tangent = np.eye(3) - normal[:, :, None] * normal[:, None, :]
        G = igl.grad(source, F).tocsr()
        area = np.tile(face_areas(source, F), 3)
        divergence = (G.T @ sp.diags(area)).tocsr()
        L = (divergence @ G).tocsc()
        solver = splu(L[1:, 1:].tocsc())
        return cls(source, target, F, rotvec, S, tangent, divergence, solver)

    def frames(self, alphas: np.ndarray) -> np.ndarray:
        """In-betweens at the times `alphas`.

        Parameters
        ----------
        alphas : (T,) times in [0, 1].

        Returns
        -------
        (T, n, 3) vertex positions; the centroid moves linearly from the
        source's to the target's. At alpha = 0 and 1 the solve reproduces the
        source and target up to rounding; those frames are the source and
        target exactly.
        """
        alphas = np.asarray(alphas, dtype=np.float64)
        f = len(self.F)
        eye = np.eye(3)
        rhs = []
        for alpha in alphas:
            R = Rotation.from_rotvec(alpha * self.rotvec).as_matrix()
            A = R @ ((1.0 - alpha) * eye + alpha * self.stretch)
            # Gradient of coordinate c on face f: the tangent part of row c.
            grads = np.einsum("fij,fcj->fci", self.tangent, A)  # (f, c, 3)
            g = grads.transpose(2, 0, 1).reshape(3 * f, 3)  # rows: x-, y-, z-parts
            rhs.append(self.divergence @ g)
        B = np.concatenate(rhs, axis=1)  # (n, 3T)
        X = np.zeros_like(B)
        X[1:] = self.solver.solve(np.ascontiguousarray(B[1:]))  # vertex 0 at 0
        frames = X.reshape(-1, len(alphas), 3).transpose(1, 0, 2)
        a = alphas[:, None]
        centroid = (1.0 - a) * self.source.mean(axis=0) + a * self.target.mean(axis=0)
        frames = frames - frames.mean(axis=1, keepdims=True) + centroid[:, None, :]
        frames[alphas == 0.0] = self.source
        frames[alphas == 1.0] = self.target
        return frames
