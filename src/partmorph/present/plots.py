"""Plots of the evaluation (matplotlib, no display needed)."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ..io.artifacts import atomic_path
from ..metrics import volume_changes
from ..query import PATH_METHODS
from .paper import METHOD_NAMES, TABLE1_STEP_METHODS, TABLE1_STEPS, method_code


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: str | os.PathLike) -> None:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    _pyplot().close(fig)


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
    plt = _pyplot()
    fig, (ax_v, ax_p) = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    for method in methods:
        per_frame_v, per_frame_p = [], []
        for pair in scores:
            s = pair[method]
            volumes = [f["volume"] for f in s["frames"]]
            per_frame_v.append(
                volume_changes(
                    volumes, s["source_volume"], s["target_volume"], s["unit"]
                )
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
    _save(fig, path)


GRAM_MAX_SHAPES = 2000
"""Up to this many shapes the map comes from the (m, m) Gram matrix; beyond,
from an iterative SVD of the coordinates (a 10,000-shape Gram matrix would
take 800 MB and a cubic eigendecomposition)."""


def shape_map(X: np.ndarray, dims: int = 2) -> np.ndarray:
    """(m, dims) points whose distances best match the whole-shape Eq. 2
    distances of the shapes X (m, n, 3) (the root of the sum over all
    vertices of squared distances).

    Classical scaling (Torgerson) of Euclidean distances is the principal
    component analysis of the points: the top components' scores of the
    centred, flattened coordinates, found without the (m, m) distances. Each
    axis is signed so that its largest coordinate is positive.
    """
    Y = X.reshape(len(X), -1)
    Y = Y - Y.mean(axis=0)
    if len(Y) <= GRAM_MAX_SHAPES or min(Y.shape) <= dims + 1:
        values, vectors = np.linalg.eigh(Y @ Y.T)
        top = np.argsort(values)[::-1][:dims]
        xy = vectors[:, top] * np.sqrt(np.maximum(values[top], 0.0))
    else:
        from scipy.sparse.linalg import svds

        # A fixed start vector: ARPACK's default is random.
        U, S, _ = svds(Y, k=dims, v0=np.ones(min(Y.shape)) / min(Y.shape) ** 0.5)
        order = np.argsort(S)[::-1]
        xy = U[:, order] * S[order]
    signs = np.sign(xy[np.abs(xy).argmax(axis=0), np.arange(xy.shape[1])])
    return xy * np.where(signs == 0, 1.0, signs)


def path_map_plot(
    path: str | os.PathLike,
    X: np.ndarray,
    names: Sequence[str],
    part_paths: Mapping[str, Sequence[int]],
    title: str,
) -> None:
    """The database in 2-D (`shape_map`: classical scaling of the whole-shape
    Eq. 2 distances) with each part's shortest path drawn over it (the
    paper's Fig. 2).

    Parameters
    ----------
    path : output PNG.
    X : (m, n, 3) the aligned shapes.
    names : the m shape names.
    part_paths : part name -> shape indices from source to target.
    title : figure title.
    """
    plt = _pyplot()
    xy = shape_map(X)
    fig, ax = plt.subplots(figsize=(7, 6), constrained_layout=True)
    ax.scatter(xy[:, 0], xy[:, 1], s=14, color="0.6", zorder=1)
    colours = plt.get_cmap("tab10" if len(part_paths) <= 10 else "tab20").colors
    spread = 0.006 * np.ptp(xy, axis=0).max()
    for i, (part, shapes) in enumerate(part_paths.items()):
        offset = spread * (i - (len(part_paths) - 1) / 2)  # keep shared legs apart
        pts = xy[list(shapes)] + offset
        ax.plot(*pts.T, "-o", ms=3, lw=1.6, color=colours[i % len(colours)], label=part)
    first = next(iter(part_paths.values()))
    for index, role in ((first[0], "source"), (first[-1], "target")):
        ax.scatter(*xy[index], s=90, facecolors="none", edgecolors="k", zorder=3)
        ax.annotate(f"{role}: {names[index]}", xy[index], xytext=(6, 6),
                    textcoords="offset points")  # fmt: skip
    ax.set(title=title, xticks=[], yticks=[])
    ax.legend(fontsize=7, ncol=2, loc="best", title="part paths")
    _save(fig, path)


def path_map_paths(
    summaries: Mapping[str, Mapping],
    main: str,
    index: Callable[[str], int],
) -> dict[str, list[int]]:
    """The paths a pair's path map draws (`path_map_plot`): each part's path
    of the main method, and M1's path of the whole shape.

    Parameters
    ----------
    summaries : method -> its sequence's summary
        (`interpolate.InterpolatedSequence.summary`), for the methods that
        were run.
    main : the method whose parts are shown (its paths may differ from
        Paper's: Ours avoids self-intersecting shapes).
    index : shape name -> its index in the database (`Database.index`).

    Returns
    -------
    label -> shape indices from source to target: the part names, and
    "whole (M1)"; empty when neither method has paths.
    """
    paths = {}
    for method in dict.fromkeys([main, "whole"]):
        if method in summaries and method in PATH_METHODS:
            for path in summaries[method]["paths"]:
                label = "whole (M1)" if method == "whole" else path["part"]
                paths[label] = [index(name) for name in path["shapes"]]
    return paths


def timings_plot(path: str | os.PathLike, rows: Sequence[Mapping], title: str) -> None:
    """Table 1 as bars: our step timings beside the paper's, log scale.

    Parameters
    ----------
    path : output PNG.
    rows : `tables.table1_rows` output.
    title : figure title.
    """
    plt = _pyplot()
    steps = ("edge_weights_ms", "paths_ms", "bezier_ms")
    bars = []
    for row in rows:
        code = method_code(row["method"])
        if code not in PATH_METHODS:
            continue
        # The paper's steps are its own method's (and M1's); ours has no Bezier.
        paper = TABLE1_STEPS.get((row["database"], row["parts"]))
        if code not in TABLE1_STEP_METHODS:
            paper = None
        for i, step in enumerate(steps):
            label = f"{row['method']} {row['parts']}p: {step[:-3].replace('_', ' ')}"
            bars.append((label, row[step], paper[i] if paper else np.nan))
    fig, ax = plt.subplots(figsize=(8, 0.35 * len(bars) + 1.2), constrained_layout=True)
    y = np.arange(len(bars))
    ax.barh(y + 0.2, [b[1] for b in bars], height=0.4, label="ours")
    ax.barh(y - 0.2, [b[2] for b in bars], height=0.4, label="paper", color="0.7")
    ax.set(yticks=y, yticklabels=[b[0] for b in bars], xscale="log", xlabel="ms",
           title=title)  # fmt: skip
    ax.invert_yaxis()
    ax.legend()
    _save(fig, path)
