"""Headless pictures of meshes: one fixed camera per database, so that the
frames of a sequence (and the methods side by side) line up.

Rendering is VTK's, offscreen, through pyvista (CPU only); layouts and GIFs
are composed with Pillow.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from ..errors import PartmorphError
from ..geometry import vertex_normals
from ..io.artifacts import atomic_path
from .axes import axis_vector, view_direction

SURFACE = (0.78, 0.72, 0.66)
BACKGROUND = (255, 255, 255)
MAX_HEIGHT = 4096
"""Tallest picture of one shape in pixels (`render.height`)."""
MAX_GIF_STEPS = 100
"""Most GIF pictures per step between frames (`render.gif_steps`): each one
is rendered and held in memory."""


@dataclass(frozen=True)
class Camera:
    """A parallel-projection camera.

    Attributes
    ----------
    center : (3,) the point at the middle of the picture.
    up : (3,) unit direction shown upwards.
    view : (3,) unit direction from the object towards the camera.
    half_height : half the picture's height, in model units.
    aspect : width / height of the picture.
    """

    center: tuple[float, float, float]
    up: tuple[float, float, float]
    view: tuple[float, float, float]
    half_height: float
    aspect: float


def fit_camera(
    X: np.ndarray,
    up: str | Sequence[float] | None = None,
    view: str | Sequence[float] | None = None,
    aspect: float | None = None,
    margin: float = 1.06,
) -> Camera:
    """The camera that shows every vertex of every shape in `X`.

    Parameters
    ----------
    X : (m, n, 3) or (n, 3) positions (all the frames that must fit).
    up : axis name ("y", "-z", ...) or vector; default the direction of
        largest extent of the first shape (its principal axis).
    view : axis or vector towards the camera; default the direction of
        smallest extent of the first shape, made perpendicular to `up`.
    aspect : picture width / height; default that of the shapes' extent
        (within 0.4 .. 2.5).
    margin : room around the shapes (1 = touching the border).
    """
    shapes = np.asarray(X, dtype=np.float64)
    shapes = shapes[None] if shapes.ndim == 2 else shapes
    first, X = shapes[0], shapes.reshape(-1, 3)
    axes = np.linalg.svd(first - first.mean(0), full_matrices=False)[2]
    u = axis_vector(up) if up is not None else axes[0]
    w = view_direction(u, axis_vector(view) if view is not None else axes[2])
    r = np.cross(u, w)
    lo_r, hi_r = (X @ r).min(), (X @ r).max()
    lo_u, hi_u = (X @ u).min(), (X @ u).max()
    center = 0.5 * (lo_r + hi_r) * r + 0.5 * (lo_u + hi_u) * u + (X @ w).mean() * w
    if aspect is None:
        aspect = float(np.clip((hi_r - lo_r) / (hi_u - lo_u), 0.4, 2.5))
    half = 0.5 * margin * max(hi_u - lo_u, (hi_r - lo_r) / aspect)
    return Camera(tuple(center), tuple(u), tuple(w), float(half), float(aspect))


def render_frames(
    frames: np.ndarray,
    F: np.ndarray,
    camera: Camera,
    height: int = 480,
    vertex_colors: np.ndarray | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> np.ndarray:
    """Render every frame with the same camera.

    Parameters
    ----------
    frames : (T, n, 3) positions, or (n, 3) for one picture.
    F : (f, 3) triangles.
    camera : from `fit_camera`.
    height : picture height in pixels (width = aspect x height).
    vertex_colors : (n, 3) RGB in [0, 1] per vertex; default one surface colour.
    progress : called with (frames done, frames in all) after each picture.

    Returns
    -------
    (T, height, width, 3) uint8 pictures.
    """
    if not os.environ.get("DISPLAY"):
        # No screen: straight to an EGL window, not a failed X attempt.
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv  # VTK is slow to import; only rendering needs it

    frames = np.asarray(frames, dtype=np.float64)
    frames = frames[None] if frames.ndim == 2 else frames
    width = int(round(camera.aspect * height))
    plotter = pv.Plotter(off_screen=True, window_size=(width, height))
    plotter.set_background(tuple(c / 255 for c in BACKGROUND))
    faces = np.hstack([np.full((len(F), 1), 3), F]).astype(np.int64).ravel()
    mesh = pv.PolyData(frames[0].copy(), faces)
    mesh.point_data["Normals"] = vertex_normals(frames[0], F)
    mesh.point_data.active_normals_name = "Normals"
    style = {"ambient": 0.25, "diffuse": 0.75, "specular": 0.15}
    if vertex_colors is None:
        actor = plotter.add_mesh(mesh, color=SURFACE, interpolation="gouraud", **style)
    else:
        mesh.point_data["colors"] = (np.clip(vertex_colors, 0, 1) * 255).astype(
            np.uint8
        )
        actor = plotter.add_mesh(
            mesh, scalars="colors", rgb=True, interpolation="gouraud", **style
        )
    shown = actor.mapper.dataset  # what VTK draws (add_mesh may copy `mesh`)
    center = np.array(camera.center)
    plotter.camera.focal_point = center
    plotter.camera.position = center + 10 * camera.half_height * np.array(camera.view)
    plotter.camera.up = camera.up
    plotter.camera.parallel_projection = True
    plotter.camera.parallel_scale = camera.half_height
    plotter.camera.clipping_range = (camera.half_height, 20 * camera.half_height)
    pictures = np.empty((len(frames), height, width, 3), dtype=np.uint8)
    for i, V in enumerate(frames):
        shown.points[:] = V
        shown.point_data["Normals"][:] = vertex_normals(V, F)
        shown.Modified()
        plotter.render()
        pictures[i] = plotter.screenshot(None, return_img=True)[..., :3]
        if progress is not None:
            progress(i + 1, len(frames))
    plotter.close()
    return pictures


def part_colors(labels: np.ndarray) -> np.ndarray:
    """(n, 3) RGB per vertex: one distinct colour per part (tab10, then tab20)."""
    from matplotlib import colormaps

    K = int(labels.max()) + 1
    table = colormaps["tab10" if K <= 10 else "tab20"].colors
    return np.array([table[k % len(table)] for k in range(K)])[labels]


def grid(
    pictures: Sequence[Sequence[np.ndarray]],
    row_labels: Sequence[str] = (),
    column_labels: Sequence[str] = (),
) -> Image.Image:
    """Tile equally sized pictures (rows of columns), with optional labels."""
    rows = [list(r) for r in pictures]
    h, w = rows[0][0].shape[:2]
    font = ImageFont.load_default(size=max(12, h // 24))
    left = 9 * font.size if row_labels else 0
    top = 2 * font.size if column_labels else 0
    sheet = Image.new(
        "RGB", (left + w * max(map(len, rows)), top + h * len(rows)), BACKGROUND
    )
    draw = ImageDraw.Draw(sheet)
    for i, row in enumerate(rows):
        for j, picture in enumerate(row):
            sheet.paste(Image.fromarray(picture), (left + j * w, top + i * h))
        if row_labels:
            draw.text(
                (8, top + i * h + h // 2), row_labels[i], fill=(0, 0, 0), font=font
            )
    for j, label in enumerate(column_labels):
        x = left + j * w + w // 2
        draw.text((x, font.size // 2), label, fill=(0, 0, 0), font=font, anchor="mt")
    return sheet


def frame_labels(alphas: Sequence[float], source: str, target: str) -> list[str]:
    """Column labels of a filmstrip: the source, each alpha, the target."""
    labels = [f"alpha {a:.2f}" for a in alphas]
    labels[0], labels[-1] = f"source {source}", f"target {target}"
    return labels


def in_between_steps(frames: np.ndarray, steps: int) -> np.ndarray:
    """(steps (T - 1) + 1, n, 3): `steps` pictures per step between consecutive
    frames, straight from one to the next, as the `.glb` plays."""
    t = (np.arange(steps) / steps)[:, None, None]
    dense = [(1 - t) * a + t * b for a, b in zip(frames[:-1], frames[1:], strict=True)]
    return np.concatenate([*dense, frames[-1:]])


def filmstrip_and_animation(
    frames: np.ndarray,
    F: np.ndarray,
    camera: Camera,
    alphas: Sequence[float],
    source: str,
    target: str,
    height: int = 360,
    steps: int = 4,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[Image.Image, np.ndarray]:
    """The filmstrip of a sequence and the pictures of its animation.

    Parameters
    ----------
    frames : (T, n, 3) the sequence. F : (f, 3) triangles.
    camera : from `fit_camera`.
    alphas : (T,) the frames' times. source, target : names for the labels.
    height : picture height in pixels.
    steps : animation pictures per step between frames (`in_between_steps`).
    progress : see `render_frames`.

    Returns
    -------
    The filmstrip, and (steps (T - 1) + 1, h, w, 3) animation pictures, of
    which every `steps`-th is a frame's (rendered once for both).
    """
    pictures = render_frames(
        in_between_steps(frames, steps), F, camera, height, progress=progress
    )
    strip = grid(
        [pictures[::steps]], column_labels=frame_labels(alphas, source, target)
    )
    return strip, pictures


def save_png(path: str | os.PathLike, image: Image.Image) -> Path:
    """Write a PNG atomically."""
    with atomic_path(path) as tmp:
        image.save(tmp, format="PNG", optimize=True)
    return Path(path)


def save_gif(
    path: str | os.PathLike, pictures: np.ndarray, duration: float = 2.0
) -> Path:
    """An animated GIF that plays the frames forwards, then backwards, looping.

    Parameters
    ----------
    pictures : (T, h, w, 3) uint8.
    duration : seconds from the first frame to the last.
    """
    if len(pictures) < 2:
        raise PartmorphError("an animation needs at least two frames")
    order = [*range(len(pictures)), *range(len(pictures) - 2, 0, -1)]
    images = [Image.fromarray(pictures[i]) for i in order]
    step = max(20, int(round(1000 * duration / (len(pictures) - 1))))
    with atomic_path(path) as tmp:
        images[0].save(
            tmp,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=step,
            loop=0,
            optimize=True,
        )
    return Path(path)
