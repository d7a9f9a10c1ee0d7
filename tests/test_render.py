import numpy as np
import pytest
from conftest import bent_tubes
from PIL import Image

from partmorph.errors import PartmorphError
from partmorph.present.render import (
    fit_camera,
    grid,
    part_colors,
    render_frames,
    save_gif,
    save_png,
)


def silhouette(picture: np.ndarray) -> np.ndarray:
    return (picture < 250).any(axis=2)


def test_renders_are_not_blank_and_follow_the_frames():
    X, F, labels = bent_tubes(m=3, angles=np.array([[0.0, 0.0], [1.2, -1.2], [0, 0]]))
    camera = fit_camera(X, up="z", view="x")
    pictures = render_frames(X[:2], F, camera, height=160)
    assert pictures.shape == (2, 160, round(camera.aspect * 160), 3)
    masks = [silhouette(p) for p in pictures]
    assert all(0.02 < m.mean() < 0.9 for m in masks)  # something, not everything
    assert (masks[0] ^ masks[1]).mean() > 0.01  # the bend changed the outline
    # The first frame alone renders the same picture: nothing lingers.
    again = render_frames(X[0], F, camera, height=160)[0]
    assert np.array_equal(silhouette(again), masks[0])


def test_the_camera_fits_every_frame():
    X, F, _ = bent_tubes(m=4, seed=3)
    camera = fit_camera(X, up="z", view="x")
    for picture in render_frames(X, F, camera, height=120):
        mask = silhouette(picture)
        # Nothing touches the border: the shapes are whole in the picture.
        assert not (
            mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any()
        )
    with pytest.raises(PartmorphError, match="parallel"):
        fit_camera(X, up="z", view="z")
    with pytest.raises(PartmorphError, match="unknown axis"):
        fit_camera(X, up="w")


def test_parts_get_distinct_colours_and_layouts_compose(tmp_path):
    X, F, labels = bent_tubes(m=2, seed=1)
    colors = part_colors(labels)
    assert len({tuple(c) for c in colors}) == labels.max() + 1
    camera = fit_camera(X, up="z", view="x")
    pictures = render_frames(X, F, camera, height=100, vertex_colors=colors)
    sheet = grid([list(pictures)], ["row"], ["a", "b"])
    path = save_png(tmp_path / "grid.png", sheet)
    with Image.open(path) as image:
        assert image.width > 2 * pictures.shape[2] and image.height > 100
    gif = save_gif(tmp_path / "s.gif", pictures)
    with Image.open(gif) as image:
        assert image.n_frames == 2 and image.info["loop"] == 0
