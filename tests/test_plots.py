import matplotlib.image as mpimg
import numpy as np

from partmorph.present import plots
from partmorph.present.plots import frame_metrics_plot


def test_frame_plot_is_written_and_not_blank(tmp_path):
    def score(scale):
        return {
            "unit": 1.0, "source_volume": 10.0, "target_volume": 10.0,
            "frames": [{"volume": 10.0 - scale * i, "P": 0.1 * i} for i in range(5)],
        }  # fmt: skip

    scores = [{"parts": score(0.1), "linear": score(1.0)}] * 2
    frame_metrics_plot(tmp_path / "f.png", scores, ["parts", "linear"], "test")
    image = mpimg.imread(tmp_path / "f.png")
    assert image.shape[0] > 100 and image.shape[1] > 300
    assert np.std(image[..., :3]) > 0.05  # lines and text, not an empty canvas


def test_the_shape_map_is_classical_scaling_of_the_whole_shape_distances(monkeypatch):
    rng = np.random.default_rng(3)
    X = rng.normal(size=(30, 40, 3)) * np.linspace(1, 3, 40)[None, :, None]
    D2 = ((X[:, None] - X[None, :]) ** 2).sum(axis=(2, 3))  # Eq. 2, all vertices
    J = np.eye(30) - 1 / 30
    values, vectors = np.linalg.eigh(-0.5 * J @ D2 @ J)  # Torgerson's oracle
    oracle = vectors[:, ::-1][:, :2] * np.sqrt(values[::-1][:2])
    xy = plots.shape_map(X)
    assert np.allclose(np.abs(xy), np.abs(oracle), atol=1e-9)
    assert all(xy[np.abs(xy[:, i]).argmax(), i] > 0 for i in range(2))
    # The iterative SVD for large databases gives the same map.
    monkeypatch.setattr(plots, "GRAM_MAX_SHAPES", 10)
    assert np.allclose(plots.shape_map(X), xy, atol=1e-8)


def test_the_path_map_shows_the_main_methods_parts_and_m1s_whole_path():
    names = ["a", "b", "c", "d"]

    def summary(*paths):
        return {"paths": [{"part": p, "shapes": shapes} for p, shapes in paths]}

    summaries = {
        "parts": summary(("torso", ["a", "c", "d"]), ("arm", ["a", "b", "d"])),
        "paper": summary(("torso", ["a", "d"]), ("arm", ["a", "d"])),
        "whole": summary(("whole", ["a", "b", "d"])),
        "linear": summary(("whole", ["a", "d"])),
    }
    expected = {"torso": [0, 2, 3], "arm": [0, 1, 3], "whole (M1)": [0, 1, 3]}
    paths = plots.path_map_paths(summaries, "parts", names.index)
    assert paths == expected and list(paths) == list(expected)  # in this order
    assert plots.path_map_paths(summaries, "paper", names.index) == {
        "torso": [0, 3], "arm": [0, 3], "whole (M1)": [0, 1, 3],
    }  # fmt: skip
    # A main method without paths shows M1's alone; M1 as main, once.
    assert plots.path_map_paths(summaries, "linear", names.index) == {
        "whole (M1)": [0, 1, 3]
    }
    assert plots.path_map_paths(summaries, "whole", names.index) == {
        "whole (M1)": [0, 1, 3]
    }
    # Methods that were not run are not shown: no paths, no map.
    assert (
        plots.path_map_paths({"linear": summaries["linear"]}, "linear", names.index)
        == {}
    )
