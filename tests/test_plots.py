import matplotlib.image as mpimg
import numpy as np

from partmorph.plots import frame_metrics_plot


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
