"""Procedural articulated shape families: the embedded default database.

:func:`articulated_family` builds, without any file I/O or download, a seeded
family of triangle meshes that are all poses of one articulated character,
in one-to-one vertex correspondence (same vertex count, identical face
array), with ground-truth part labels.

Construction
------------
1. The rest-pose character is an implicit surface: the soft minimum
   (log-sum-exp with smoothing length ``blend``) of the exact signed
   distances of a few primitives (round cones, spheres, rounded boxes)
   attached to the parts of a skeleton.
2. It is sampled on a regular grid and polygonised by marching cubes
   (:func:`igl.marching_cubes`); the largest component is kept and the mesh
   is remeshed isotropically (``pymeshlab``'s
   ``meshing_isotropic_explicit_remeshing``) into well-shaped triangles.  The
   result is checked to be a closed, consistently outward-oriented,
   connected genus-0 manifold without degenerate triangles.
3. Linear-blend-skinning weights come from the signed distances ``d_b`` of a
   vertex to the parts: ``w_b ~ phi((d_b - min_c d_c) / sigma)`` with a
   smooth ``phi`` that is 1 at 0 and vanishes beyond 1, normalised to sum
   to 1.  A vertex whose closest part is closer by more than ``sigma`` than
   every other part therefore has weight exactly 1 (it moves rigidly with
   its part); only a band of width ~``sigma`` around each joint is blended.
   The ground-truth label of a vertex is its largest-weight part.
4. Each posed shape draws seeded random joint rotations within joint limits
   (composed by forward kinematics about the rest-pose joint centres) and a
   uniformly random global rotation plus a Gaussian translation.  Shape 0 is
   the rest pose, with its vertex centroid at the origin.

Conventions: y is up, the character faces +z, its left side is at +x.
The humanoid is ~1.8 units tall, in T-pose at rest; the hand is ~0.25 units
long, flat with spread fingers along +y at rest, palm facing +z.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import igl
import numpy as np
import pymeshlab

from .caching import Cache
from .families import shape_names
from .geometry import face_areas, half_edges, signed_volume, vertex_components

__all__ = ["KINDS", "SyntheticFamily", "articulated_family"]

#: The shape kinds understood by :func:`articulated_family`.
KINDS: tuple[str, ...] = ("humanoid", "hand")

#: Default ``resolution`` per kind (~3000 vertices each).
DEFAULT_RESOLUTIONS: dict[str, int] = {"humanoid": 72, "hand": 56}

MAX_SHAPES = 100_000
"""Most shapes of a generated family (`partmorph generate --shapes`,
`database.generate.shapes`)."""

MIN_RESOLUTION = 24
"""Coarsest mesh density of a generated family (`--resolution`)."""
MAX_RESOLUTION = 400
"""Finest mesh density of a generated family."""

Vec3 = tuple[float, float, float]


@dataclass(frozen=True, eq=False)
class SyntheticFamily:
    """A family of posed meshes in vertex correspondence, with part labels.

    All arrays are read-only (copy them to modify).

    Attributes
    ----------
    X : ndarray of float64, shape (m, n, 3)
        Vertex positions of the ``m`` shapes.  ``X[0]`` is the rest pose,
        with its vertex centroid at the origin.
    F : ndarray of int64, shape (f, 3)
        Triangle faces shared by all shapes.  Every shape is a closed,
        connected, genus-0 manifold oriented with outward normals (positive
        signed volume).
    labels : ndarray of int64, shape (n,)
        Ground-truth part of each vertex, in ``0 .. K-1``: the part with the
        largest skinning weight.  Each part's vertex set is non-empty and
        connected over mesh edges.
    part_names : tuple of str, length K
        Name of each part (``part_names[labels[v]]``), e.g. ``"torso"``,
        ``"upper_arm_l"``, ``"index_distal"``.
    parent : tuple of int, length K
        Skeleton parent of each part, ``-1`` for the root, which is part 0
        (the torso of the humanoid, the palm of the hand).  Parents precede
        their children.
    names : tuple of str, length m
        Shape names ``"pose_000"``, ``"pose_001"``, ... (`shape_names`).
    weights : ndarray of float64, shape (n, K)
        Linear-blend-skinning weights, in [0, 1] with rows summing to 1;
        exactly 1 in the interior of each part, away from its joints.
    transforms : ndarray of float64, shape (m, K, 4, 4)
        Ground-truth rigid motion of each part from the rest pose to shape
        ``k`` (homogeneous matrices; ``transforms[0]`` is the identity), so
        that ``X[k, v] = sum_b weights[v, b] * (transforms[k, b] @ [*X[0, v], 1])[:3]``.
    joints : ndarray of float64, shape (K, 3)
        Rest-pose centre of the joint of each part with its parent (for the
        root, the centroid of its vertices).
    """

    X: np.ndarray
    F: np.ndarray
    labels: np.ndarray
    part_names: tuple[str, ...]
    parent: tuple[int, ...]
    names: tuple[str, ...]
    weights: np.ndarray
    transforms: np.ndarray
    joints: np.ndarray

    @property
    def face_labels(self) -> np.ndarray:
        """Ground-truth part of each face.

        Returns
        -------
        ndarray of int64, shape (f,)
            The part with the largest summed skinning weight over the three
            vertices of the face.
        """
        return self.weights[self.F].sum(axis=1).argmax(axis=1).astype(np.int64)


# --------------------------------------------------------------------------
# Character description
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class _Prim:
    """An implicit primitive.

    A round cone from ``a`` (radius ``ra``) to ``b`` (radius ``rb``), a sphere
    of centre ``a`` and radius ``ra`` when ``b`` is None, or, when ``box`` is
    given, an axis-aligned box of centre ``a`` and half extents ``box`` with
    edges rounded by ``ra``.
    """

    a: Vec3
    b: Vec3 | None = None
    ra: float = 0.0
    rb: float = 0.0
    box: Vec3 | None = None


@dataclass(frozen=True)
class _Dof:
    """Rotation about ``axis`` (rest-pose frame, through the joint) by an
    angle drawn uniformly in [lo, hi] degrees."""

    axis: Vec3
    lo: float
    hi: float


@dataclass(frozen=True)
class _Part:
    """A part: its primitives, its parent and its joint (None for the root).

    The local rotation of a part is the product of its dofs' rotations, in
    order (the last one is applied first)."""

    name: str
    parent: str | None
    joint: Vec3 | None
    prims: tuple[_Prim, ...]
    dofs: tuple[_Dof, ...] = ()


@dataclass(frozen=True)
class _Character:
    """Parts (root first, parents before children), soft-union smoothing
    length, skinning blend width, and std of the global translation."""

    parts: tuple[_Part, ...]
    blend: float
    sigma: float
    translation: float


def _mirror(v: Vec3) -> Vec3:
    return (-v[0], v[1], v[2])


def _mirrored(p: _Part) -> _Part:
    """The right-side (x < 0) mirror image of a left-side part.

    Under the reflection ``S = diag(-1, 1, 1)`` a rotation by ``t`` about
    ``u`` becomes a rotation by ``t`` about ``-S u``.
    """
    prims = tuple(
        _Prim(_mirror(q.a), None if q.b is None else _mirror(q.b), q.ra, q.rb, q.box)
        for q in p.prims
    )
    dofs = tuple(_Dof((d.axis[0], -d.axis[1], -d.axis[2]), d.lo, d.hi) for d in p.dofs)
    parent = p.parent
    if parent is not None and parent.endswith("_l"):
        parent = parent.removesuffix("_l") + "_r"
    joint = None if p.joint is None else _mirror(p.joint)
    return _Part(p.name.removesuffix("_l") + "_r", parent, joint, prims, dofs)


_X: Vec3 = (1.0, 0.0, 0.0)
_Y: Vec3 = (0.0, 1.0, 0.0)
_Z: Vec3 = (0.0, 0.0, 1.0)
_NEG_X: Vec3 = (-1.0, 0.0, 0.0)
_NEG_Y: Vec3 = (0.0, -1.0, 0.0)


def _humanoid() -> _Character:
    """Stylised humanoid, ~1.8 tall, T-pose, feet at y ~ 0.

    Elbow, knee and shoulder joint centres are offset from the bone axes
    towards the side that folds, which limits the skin interpenetration of
    linear blend skinning in bent joints.
    """
    torso = _Part(
        "torso",
        None,
        None,
        (_Prim((0.0, 1.17, 0.0), box=(0.155, 0.26, 0.09), ra=0.08),),
    )
    head = _Part(
        "head",
        "torso",
        (0.0, 1.45, 0.0),
        (
            _Prim((0.0, 1.38, 0.0), (0.0, 1.56, 0.01), 0.055, 0.05),
            _Prim((0.0, 1.66, 0.02), ra=0.105),
        ),
        (_Dof(_Y, -50, 50), _Dof(_X, -25, 25), _Dof(_Z, -20, 20)),
    )
    upper_arm = _Part(
        "upper_arm_l",
        "torso",
        (0.205, 1.36, 0.015),
        (_Prim((0.185, 1.36, 0.0), (0.47, 1.36, 0.0), 0.056, 0.045),),
        (_Dof(_NEG_Y, -30, 75), _Dof(_Z, -40, 45), _Dof(_X, -40, 40)),
    )
    lower_arm = _Part(
        "lower_arm_l",
        "upper_arm_l",
        (0.47, 1.36, 0.018),
        (
            _Prim((0.47, 1.36, 0.0), (0.73, 1.36, 0.0), 0.043, 0.033),
            _Prim((0.76, 1.36, 0.0), (0.85, 1.36, 0.0), 0.04, 0.03),
        ),
        (_Dof(_NEG_Y, 0, 100),),
    )
    upper_leg = _Part(
        "upper_leg_l",
        "torso",
        (0.105, 0.93, 0.0),
        (_Prim((0.105, 0.93, 0.0), (0.105, 0.5, 0.0), 0.075, 0.055),),
        (_Dof(_NEG_X, -20, 75), _Dof(_Z, -5, 35), _Dof(_Y, -15, 10)),
    )
    lower_leg = _Part(
        "lower_leg_l",
        "upper_leg_l",
        (0.105, 0.5, -0.02),
        (
            _Prim((0.105, 0.5, 0.0), (0.105, 0.09, 0.0), 0.053, 0.037),
            _Prim((0.105, 0.06, -0.01), (0.105, 0.035, 0.15), 0.042, 0.032),
        ),
        (_Dof(_X, 0, 90),),
    )
    parts = [torso, head]
    for p in (upper_arm, lower_arm, upper_leg, lower_leg):
        parts += [p, _mirrored(p)]
    return _Character(tuple(parts), blend=0.012, sigma=0.045, translation=0.5)


def _unit(v) -> np.ndarray:
    """``v`` as a float unit vector."""
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _hand() -> _Character:
    """Stylised hand, ~0.25 long, fingers along +y, palm facing +z."""
    palm = _Part(
        "palm",
        None,
        None,
        (
            _Prim((0.0, 0.042, 0.0), box=(0.047, 0.044, 0.0135), ra=0.011),
            _Prim((0.0, -0.01, 0.0), box=(0.032, 0.022, 0.012), ra=0.011),
            _Prim((0.024, 0.012, 0.0), (0.066, 0.046, 0.006), 0.015, 0.0115),
        ),
    )
    parts = [palm]
    # name, MCP x, splay (deg, + towards +x), phalanx lengths
    fingers = (
        ("index", 0.0375, 14.0, (0.045, 0.028, 0.022)),
        ("middle", 0.0125, 4.0, (0.050, 0.031, 0.024)),
        ("ring", -0.0125, -6.0, (0.046, 0.029, 0.022)),
        ("pinky", -0.0375, -16.0, (0.036, 0.023, 0.020)),
    )
    seg = ("proximal", "middle", "distal")
    # joint centres are moved towards the flexor (palm, +z) side of the
    # fingers, which reduces the skin interpenetration in bent joints
    flexor = np.array([0.0, 0.0, 0.55])
    radii = (0.0095, 0.0088, 0.0081, 0.0074)
    for name, x0, splay, lengths in fingers:
        s = np.deg2rad(splay)
        d = np.array([np.sin(s), np.cos(s), 0.0])
        axis = tuple(np.cross(d, [0.0, 0.0, 1.0]))
        p = np.array([x0, 0.09, 0.0])
        parent = "palm"
        for i, length in enumerate(lengths):
            q = p + length * d
            dofs = [_Dof(axis, 0, (80, 90, 70)[i])]
            if i == 0:
                dofs.append(_Dof(_Z, -4, 4))
            pn = f"{name}_{seg[i]}"
            parts.append(
                _Part(
                    pn,
                    parent,
                    tuple(p + flexor * radii[i]),
                    (_Prim(tuple(p), tuple(q), radii[i], radii[i + 1]),),
                    tuple(dofs),
                )
            )
            parent, p = pn, q
    d = _unit([0.6, 0.75, 0.2])
    axis = tuple(_unit(np.cross(d, [0.0, 0.0, 1.0])))
    p = np.array([0.066, 0.046, 0.006])
    parent = "palm"
    for i, length in enumerate((0.036, 0.03)):
        q = p + length * d
        dofs = [_Dof(axis, 0, (60, 80)[i])]
        if i == 0:
            dofs.append(_Dof(_Z, -20, 15))
        pn = f"thumb_{('proximal', 'distal')[i]}"
        r0, r1 = (0.0108, 0.0098, 0.0086)[i : i + 2]
        parts.insert(
            1 + i,
            _Part(
                pn,
                parent,
                tuple(p + flexor * r0),
                (_Prim(tuple(p), tuple(q), r0, r1),),
                tuple(dofs),
            ),
        )
        parent, p = pn, q
    return _Character(tuple(parts), blend=0.0015, sigma=0.0035, translation=0.05)


# ---------------------------------------------------------------- SDFs


def _sdf_round_cone(
    P: np.ndarray, a: Vec3, b: Vec3, r1: float, r2: float
) -> np.ndarray:
    """(n,) exact signed distance of points P (n, 3) to a round cone (the
    convex hull of the spheres (a, r1) and (b, r2)), after Inigo Quilez."""
    a = np.asarray(a, dtype=float)
    ba = np.asarray(b, dtype=float) - a
    l2 = ba @ ba
    rr = r1 - r2
    a2 = l2 - rr * rr
    il2 = 1.0 / l2
    pa = P - a
    y = pa @ ba
    z = y - l2
    x2 = np.einsum("ij,ij->i", pa * l2 - y[:, None] * ba, pa * l2 - y[:, None] * ba)
    y2 = y * y * l2
    z2 = z * z * l2
    k = np.sign(rr) * rr * rr * x2
    d = (np.sqrt(x2 * a2 * il2) + y * rr) * il2 - r1
    d = np.where(np.sign(y) * a2 * y2 < k, np.sqrt(x2 + y2) * il2 - r1, d)
    d = np.where(np.sign(z) * a2 * z2 > k, np.sqrt(x2 + z2) * il2 - r2, d)
    return d


def _sdf_prim(P: np.ndarray, q: _Prim) -> np.ndarray:
    """(n,) signed distance of points P (n, 3) to a primitive."""
    if q.box is not None:
        h = np.asarray(q.box) - q.ra
        d = np.abs(P - np.asarray(q.a)) - h
        out = np.linalg.norm(np.maximum(d, 0.0), axis=1)
        return out + np.minimum(d.max(axis=1), 0.0) - q.ra
    if q.b is None or np.allclose(q.a, q.b):
        return np.linalg.norm(P - np.asarray(q.a), axis=1) - q.ra
    return _sdf_round_cone(P, q.a, q.b, q.ra, q.rb)


def _prim_bounds(q: _Prim) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounding box (lo (3,), hi (3,)) of a primitive."""
    a = np.asarray(q.a, dtype=float)
    if q.box is not None:
        h = np.asarray(q.box, dtype=float)
        return a - h, a + h
    b = a if q.b is None else np.asarray(q.b, dtype=float)
    r = max(q.ra, q.rb)
    return np.minimum(a, b) - r, np.maximum(a, b) + r


def _part_distances(P: np.ndarray, ch: _Character) -> np.ndarray:
    """(n, K) signed distance of points P (n, 3) to each part."""
    return np.stack(
        [np.min([_sdf_prim(P, q) for q in p.prims], axis=0) for p in ch.parts],
        axis=1,
    )


def _polygonize(ch: _Character, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Marching cubes of the soft union of all primitives on a grid of step h."""
    prims = [q for p in ch.parts for q in p.prims]
    bounds = np.array([_prim_bounds(q) for q in prims])  # (P, 2, 3)
    lo = bounds[:, 0].min(axis=0) - 3 * h
    hi = bounds[:, 1].max(axis=0) + 3 * h
    n = np.ceil((hi - lo) / h).astype(np.int64) + 1
    axes = [lo[i] + h * np.arange(n[i]) for i in range(3)]
    # Soft-min: -blend * log(sum_p exp(-d_p / blend)), each primitive only
    # evaluated within `margin` of its bounding box (elsewhere d_p >= margin
    # and its term is negligible).
    margin = 12.0 * ch.blend + 2.0 * h
    acc = np.full(tuple(n[::-1]), np.exp(-margin / ch.blend))  # (nz, ny, nx)
    for q, (blo, bhi) in zip(prims, bounds, strict=True):
        i0 = np.clip(np.floor((blo - margin - lo) / h).astype(np.int64), 0, n)
        i1 = np.clip(np.ceil((bhi + margin - lo) / h).astype(np.int64) + 1, 0, n)
        zz, yy, xx = np.meshgrid(
            axes[2][i0[2] : i1[2]],
            axes[1][i0[1] : i1[1]],
            axes[0][i0[0] : i1[0]],
            indexing="ij",
        )
        P = np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()])
        d = np.minimum(_sdf_prim(P, q), margin)
        acc[i0[2] : i1[2], i0[1] : i1[1], i0[0] : i1[0]] += np.exp(
            -d / ch.blend
        ).reshape(zz.shape)
    S = -ch.blend * np.log(acc.ravel())
    zz, yy, xx = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    GV = np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()])
    V, F, _ = igl.marching_cubes(S, GV, int(n[0]), int(n[1]), int(n[2]), 0.0)
    return V, F


_REMESH_SETTINGS = {"iterations": 6, "featuredeg": 180.0}
"""pymeshlab's isotropic remeshing settings (the implicit surface is smooth:
no feature (crease) edges to preserve)."""


def _remesh(V: np.ndarray, F: np.ndarray, target: float, cache: Cache | None):
    """Isotropic remeshing to edge length ``target`` (pymeshlab), in `cache`.

    pymeshlab's remeshing depends on the order of its elements' addresses,
    that is on what the process allocated before: in workflow jobs one input
    gave 2973, 2979 or 2981 vertices with the job's working directory. With
    a cache (the CLI and the workflow pass `io.artifacts.DiskCache` of the
    user's ``remesh`` folder), the first result for an input is kept, keyed
    by its content, and every later family built with that cache is built
    on it; without one, this process's own result.
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)

    def remesh() -> dict[str, np.ndarray]:
        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(vertex_matrix=V, face_matrix=F))
        ms.meshing_isotropic_explicit_remeshing(
            targetlen=pymeshlab.PureValue(target), **_REMESH_SETTINGS
        )
        m = ms.current_mesh()
        return {"V": m.vertex_matrix(), "F": m.face_matrix()}

    inputs = [V, F, np.float64(target)]
    try:
        data = (
            remesh()
            if cache is None
            else cache(inputs, _REMESH_SETTINGS, remesh, "remesh cache")
        )
    except OSError:  # no writable cache: this process's own result
        data = remesh()
    return data["V"].astype(np.float64), data["F"].astype(np.int64)


def _falloff(x: np.ndarray) -> np.ndarray:
    """Smooth (C1) decreasing map with value 1 at x <= 0 and 0 at x >= 1."""
    x = np.clip(x, 0.0, 1.0)
    return (1.0 - x) ** 2 * (1.0 + 2.0 * x)


def _skin_weights(V: np.ndarray, ch: _Character) -> np.ndarray:
    """(n, K) skinning weights of the points V (n, 3)."""
    D = _part_distances(V, ch)
    W = _falloff((D - D.min(axis=1, keepdims=True)) / ch.sigma)
    return W / W.sum(axis=1, keepdims=True)


# --------------------------------------------------------------------------
# Poses
# --------------------------------------------------------------------------


def _rotation(axis, angle: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` radians about ``axis`` (Rodrigues)."""
    u = _unit(axis)
    K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    """(3, 3) uniformly distributed random rotation (normalised Gaussian
    quaternion)."""
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _poses(
    ch: _Character,
    joints: np.ndarray,
    parent: tuple[int, ...],
    m: int,
    rng: np.random.Generator,
    global_motion: bool,
) -> np.ndarray:
    """(m, K, 4, 4) per-part rigid transforms; shape 0 is the identity.

    The random numbers are drawn shape after shape, so the first shapes do
    not depend on ``m``, and the joint angles do not depend on
    ``global_motion``.
    """
    K = len(ch.parts)
    T = np.tile(np.eye(4), (m, K, 1, 1))
    for k in range(1, m):
        R0 = _random_rotation(rng)
        t0 = rng.normal(scale=ch.translation, size=3)
        if global_motion:
            T[k, 0, :3, :3] = R0
            T[k, 0, :3, 3] = t0
        for b in range(1, K):
            R = np.eye(3)
            for dof in ch.parts[b].dofs:
                R = R @ _rotation(dof.axis, np.deg2rad(rng.uniform(dof.lo, dof.hi)))
            L = np.eye(4)
            L[:3, :3] = R
            L[:3, 3] = joints[b] - R @ joints[b]
            T[k, b] = T[k, parent[b]] @ L
    return T


# --------------------------------------------------------------------------
# Mesh utilities
# --------------------------------------------------------------------------


def _largest_component(V: np.ndarray, F: np.ndarray):
    """Keep the largest connected component; drop unreferenced vertices."""
    _, cc = vertex_components(half_edges(F), len(V))
    cf = cc[F[:, 0]]
    F = F[cf == np.bincount(cf).argmax()]
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    return V[used], (np.cumsum(used) - 1)[F]


def _is_closed_sphere(V: np.ndarray, F: np.ndarray) -> bool:
    """Whether (V, F) is a closed, consistently oriented, connected genus-0
    edge-manifold using every vertex, without degenerate triangles."""
    n = len(V)
    E = half_edges(F)
    key = E[:, 0] * n + E[:, 1]
    if len(np.unique(key)) != len(key):
        return False
    if not np.isin(E[:, 1] * n + E[:, 0], key).all():
        return False
    if len(np.unique(F)) != n or vertex_components(E, n)[0] != 1:
        return False
    if n - len(E) // 2 + len(F) != 2:
        return False
    area = face_areas(V, F)
    return bool(area.min() > 1e-8 * area.mean())


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class _RestModel:
    ch: _Character
    V: np.ndarray
    F: np.ndarray
    W: np.ndarray
    labels: np.ndarray
    part_names: tuple[str, ...]
    parent: tuple[int, ...]
    joints: np.ndarray


@functools.lru_cache(maxsize=8)
def _rest_model(kind: str, resolution: int, cache: Cache | None) -> _RestModel:
    """Rest mesh, skinning weights and labels of a kind (cached)."""
    ch = _CHARACTERS[kind]()
    bounds = np.array([_prim_bounds(q) for p in ch.parts for q in p.prims])
    h = (bounds[:, 1].max(axis=0) - bounds[:, 0].min(axis=0)).max() / resolution
    V, F = _polygonize(ch, 0.5 * h)
    V, F = _largest_component(V, F.astype(np.int64))
    V, F = _remesh(V, F, h, cache)
    V, F = _largest_component(V, F)
    if signed_volume(V, F) < 0:
        F = np.ascontiguousarray(F[:, ::-1])
    if not _is_closed_sphere(V, F):
        msg = f"resolution={resolution} is too low to mesh the {kind!r} shape"
        raise ValueError(msg)
    W = _skin_weights(V, ch)
    labels = W.argmax(axis=1).astype(np.int64)
    E = half_edges(F)
    _, cc = vertex_components(E[labels[E[:, 0]] == labels[E[:, 1]]], len(V))
    for b in range(len(ch.parts)):
        if len(np.unique(cc[labels == b])) != 1:
            msg = f"resolution={resolution} is too low to label the {kind!r} parts"
            raise ValueError(msg)
    names = tuple(p.name for p in ch.parts)
    parent = tuple(-1 if p.parent is None else names.index(p.parent) for p in ch.parts)
    joints = np.array(
        [V[labels == 0].mean(axis=0) if p.joint is None else p.joint for p in ch.parts]
    )
    c = V.mean(axis=0)
    return _RestModel(
        ch=ch,
        V=_readonly(V - c),
        F=_readonly(F.astype(np.int64)),
        W=_readonly(W),
        labels=_readonly(labels),
        part_names=names,
        parent=parent,
        joints=_readonly(joints - c),
    )


def _check_int(name: str, value, lo: int, hi: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        msg = f"{name} must be an integer, got {value!r}"
        raise ValueError(msg)
    if value < lo or (hi is not None and value > hi):
        bounds = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        msg = f"{name} must be {bounds}, got {value}"
        raise ValueError(msg)
    return int(value)


# --------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------


def articulated_family(
    kind: str = "humanoid",
    shapes: int = 24,
    seed: int = 0,
    resolution: int | None = None,
    *,
    global_motion: bool = True,
    cache: Cache | None = None,
) -> SyntheticFamily:
    """Generate a seeded family of poses of an articulated character.

    Parameters
    ----------
    kind : {"humanoid", "hand"}
        ``"humanoid"``: 10 parts, ``torso`` (root), ``head``,
        ``upper_arm_{l,r}``, ``lower_arm_{l,r}`` (with the hand),
        ``upper_leg_{l,r}``, ``lower_leg_{l,r}`` (with the foot).
        ``"hand"``: 15 parts, ``palm`` (root, with the wrist and the thumb
        metacarpal), ``thumb_{proximal,distal}`` and
        ``{index,middle,ring,pinky}_{proximal,middle,distal}``.
    shapes : int, default 24
        Number ``m`` of shapes, in [2, `MAX_SHAPES`]; shape 0 is the rest
        pose.  The first shapes of a family do not depend on ``shapes``.
    seed : int, default 0
        Non-negative seed of :func:`numpy.random.default_rng`; it changes the
        poses, never the rest mesh, ``F`` or ``labels``.
    resolution : int, optional
        Mesh density: the remeshing target edge length is the longest side of
        the character's rest bounding box divided by ``resolution`` (marching
        cubes uses half that grid step).  In [24, 400]; defaults to
        ``DEFAULT_RESOLUTIONS[kind]`` (72 for the humanoid, 56 for the hand,
        ~3000 vertices each).  The vertex count grows like
        ``resolution ** 2``.
    global_motion : bool, default True
        Apply a uniformly random rotation (about the rest centroid) and a
        Gaussian translation (std 0.5 for the humanoid, 0.05 for the hand,
        per axis) to every shape but the rest pose.  The joint angles do not
        depend on this flag.
    cache : where the rest mesh's remeshing is kept (`_remesh`); the CLI and
        the workflow pass `io.artifacts.remesh_cache()`,
        so that their families agree vertex for vertex.

    Returns
    -------
    SyntheticFamily
        ``X`` (m, n, 3), ``F`` (f, 3), ``labels`` (n,), ``part_names`` and
        ``parent`` (K,), ``names`` (m,), ``weights`` (n, K), ``transforms``
        (m, K, 4, 4) and ``joints`` (K, 3); see :class:`SyntheticFamily`.

    Raises
    ------
    ValueError
        For an unknown ``kind``, ``shapes < 2``, a negative ``seed``, a
        ``resolution`` out of range or any non-integer count.

    Notes
    -----
    Joint limits (degrees, uniform): humanoid neck yaw +-50, pitch +-25,
    roll +-20; shoulder forward swing -30..75, elevation -40..45, twist
    +-40; elbow flexion 0..100; hip flexion -20..75, abduction -5..35,
    twist -15..10; knee flexion 0..90.  Hand: finger MCP flexion 0..80 and
    abduction +-4, PIP 0..90, DIP 0..70; thumb base flexion 0..60 and
    abduction -20..15, thumb IP 0..80.

    The rest mesh is cached per ``(kind, resolution)``; a family is
    bit-identical for identical arguments.

    Examples
    --------
    >>> fam = articulated_family("hand", shapes=4, seed=1)
    >>> fam.X.shape[0], fam.F.shape[1], len(fam.part_names)
    (4, 3, 15)
    """
    if not isinstance(kind, str) or kind not in _CHARACTERS:
        msg = f"unknown kind {kind!r}; expected one of {KINDS}"
        raise ValueError(msg)
    shapes = _check_int("shapes", shapes, 2, MAX_SHAPES)
    seed = _check_int("seed", seed, 0)
    if resolution is None:
        resolution = DEFAULT_RESOLUTIONS[kind]
    resolution = _check_int("resolution", resolution, MIN_RESOLUTION, MAX_RESOLUTION)

    rest = _rest_model(kind, resolution, cache)
    rng = np.random.default_rng(seed)
    T = _poses(rest.ch, rest.joints, rest.parent, shapes, rng, bool(global_motion))
    X = np.empty((shapes, *rest.V.shape))
    step = 64  # the blended (3, 4) motions of a chunk, (step, n, 3, 4)
    for lo in range(0, shapes, step):
        M = np.einsum("nb,mbij->mnij", rest.W, T[lo : lo + step, :, :3, :])
        X[lo : lo + step] = np.einsum("mnij,nj->mni", M[..., :3], rest.V) + M[..., 3]
    X[0] = rest.V
    return SyntheticFamily(
        X=_readonly(X),
        F=rest.F,
        labels=rest.labels,
        part_names=rest.part_names,
        parent=rest.parent,
        names=shape_names(shapes),
        weights=rest.W,
        transforms=_readonly(T),
        joints=rest.joints,
    )


_CHARACTERS = {"humanoid": _humanoid, "hand": _hand}


def truth_labels(family: SyntheticFamily) -> dict[str, list[int]]:
    """The family's ground-truth parts as a label map, part name -> vertex
    indices (`io.labels.read_label_file`'s JSON format)."""
    return {
        name: [int(v) for v in np.flatnonzero(family.labels == k)]
        for k, name in enumerate(family.part_names)
    }


def vertex_count(
    kind: str, resolution: int | None = None, cache: Cache | None = None
) -> int:
    """Number of vertices of the `kind` family's meshes at `resolution`
    (default the kind's own), remeshed with `cache` (`articulated_family`)."""
    if kind not in _CHARACTERS:
        msg = f"unknown kind {kind!r}; expected one of {KINDS}"
        raise ValueError(msg)
    if resolution is None:
        resolution = DEFAULT_RESOLUTIONS[kind]
    return len(_rest_model(kind, resolution, cache).V)
