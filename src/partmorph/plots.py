"""Plots of the evaluation (matplotlib, no display needed)."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import numpy as np

from .artifacts import atomic_path
from .paper import METHOD_NAMES


def frame_metrics_plot(
    path: str | os.PathLike,
    scores: Sequence[Mapping],
    methods: Sequence[str],
    title: str,
) -> None:
    """V and P per in-between frame, averaged over pairs, one line per method.

    Parameters
    ----------
    path : output PNG.
    scores : per-pair score dicts (method -> {"unit", "source_volume",
        "target_volume", "frames": [{"volume", "P"}, ...]}).
    methods : methods to draw.
    title : figure title.

    Notes
    -----
    A frame's V is its own term of Eq. 4, ``|vol* - vol_i| / a``; the mean of
    a sequence's frame values is its V.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_v, ax_p) = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    for method in methods:
        per_frame_v, per_frame_p = [], []
        for pair in scores:
            s = pair[method]
            reference = 0.5 * (s["source_volume"] + s["target_volume"])
            per_frame_v.append(
                [abs(reference - f["volume"]) / s["unit"] for f in s["frames"]]
            )
            per_frame_p.append([f["P"] for f in s["frames"]])
        v, p = np.mean(per_frame_v, axis=0), np.mean(per_frame_p, axis=0)
        x = np.arange(1, len(v) + 1) / (len(v) + 1)  # alpha of each in-between
        label = METHOD_NAMES.get(method, method)
        ax_v.plot(x, v, marker="o", label=label)
        ax_p.plot(x, p, marker="o", label=label)
    ax_v.set(xlabel="alpha", ylabel="|vol* - vol_i| / a", title="volume change V")
    ax_p.set(xlabel="alpha", ylabel="% self-intersecting triangles", title="P")
    ax_v.legend()
    fig.suptitle(title)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
