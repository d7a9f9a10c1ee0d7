"""Tables 1 and 2 from per-pair scores, with the paper's figures beside ours."""

from __future__ import annotations

import math
import statistics
from collections.abc import Mapping, Sequence

from ..query import PART_METHODS, PATH_METHODS
from .paper import (
    METHOD_NAMES,
    TABLE1_FRAME,
    TABLE1_STEP_METHODS,
    TABLE1_STEPS,
    TABLE2,
    method_code,
)

TABLE1_COLUMNS = ("database", "parts", "method")
TABLE1_COLUMNS += ("edge_weights_ms", "paths_ms", "bezier_ms", "setup_ms", "frame_ms")
TABLE2_COLUMNS = ("database", "parts", "method", "V", "V_lerp", "P", "pairs")
TABLE2_COLUMNS += ("signed_frames", "warned_frames")


def table2_rows(
    database: str, scores: Mapping[int, Sequence[Mapping]], methods: Sequence[str]
) -> list[dict]:
    """Mean V, V_lerp and P over the pairs, per part count and method.

    Parameters
    ----------
    database : database name.
    scores : part count -> per-pair score dicts (method -> {"V", "V_lerp",
        "P", ...}).
    methods : methods in table order.

    Each row also counts its frames whose volume is the signed volume
    because CGAL refused the self-union (`metrics`, "volume_method"), a
    different measure from the other frames', and its frames measured with
    warnings (an inside-out surface, large holes, the signed volume:
    `metrics.measure_frame`).
    """
    rows = []
    for parts, pairs in scores.items():
        for method in methods:
            frames = [f for p in pairs for f in p[method].get("frames", ())]
            signed = sum(f.get("volume_method") == "signed" for f in frames)
            warned = sum(bool(f.get("warnings")) for f in frames)
            rows.append(
                {
                    "database": database,
                    "parts": parts,
                    "method": METHOD_NAMES.get(method, method),
                    "V": statistics.fmean(p[method]["V"] for p in pairs),
                    "V_lerp": statistics.fmean(p[method]["V_lerp"] for p in pairs),
                    "P": statistics.fmean(p[method]["P"] for p in pairs),
                    "pairs": len(pairs),
                    "signed_frames": signed,
                    "warned_frames": warned,
                }
            )
    return rows


def _median(values: list[float]) -> float:
    return statistics.median(values) if values else math.nan


def table1_rows(
    database: str,
    scores: Mapping[int, Sequence[Mapping]],
    edge_weights_ms: Mapping[int, float],
    methods: Sequence[str],
) -> list[dict]:
    """Median step and per-frame timings over the pairs, per part count and method.

    Parameters
    ----------
    database : database name.
    scores : part count -> per-pair score dicts with ``[method]["timings_ms"]``
        and ``[method]["frame_count"]``.
    edge_weights_ms : part count -> time of the graphs stage's edge weights.
    methods : methods in table order.
    """
    rows = []
    for parts, pairs in scores.items():
        for method in methods:
            timings = [p[method]["timings_ms"] for p in pairs]
            per_frame = [
                sum(t.values()) / p[method]["frame_count"]
                for t, p in zip(timings, pairs, strict=True)
            ]
            graph = method in PATH_METHODS
            rows.append(
                {
                    "database": database,
                    "parts": parts if method in PART_METHODS else 1,
                    "method": METHOD_NAMES.get(method, method),
                    "edge_weights_ms": edge_weights_ms[parts] if graph else math.nan,
                    # Linear blending takes no path: its Bezier is Eq. 1.
                    **{
                        f"{step}_ms": _median([t[step] for t in timings if step in t])
                        if graph or step == "setup"
                        else math.nan
                        for step in ("paths", "bezier", "setup")
                    },
                    "frame_ms": _median(per_frame),
                }
            )
    # M1, M2, M5 do not depend on the part count: keep one row each.
    seen, unique = set(), []
    for row in rows:
        key = (row["method"], row["parts"])
        if key not in seen:
            seen.add(key)
            unique.append(row)
    return unique


def csv_text(rows: Sequence[Mapping], columns: Sequence[str]) -> str:
    lines = [",".join(columns)]
    for row in rows:
        lines.append(",".join(_format(row[c]) for c in columns))
    return "\n".join(lines) + "\n"


def _format(value) -> str:
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.6g}"
    return str(value)


def table1_markdown(rows: Sequence[Mapping]) -> str:
    """Table 1 with the paper's figures in brackets."""
    lines = [
        "| database | parts | method | edge weights ms (paper) | paths ms (paper) "
        "| Bezier ms (paper) | per-pair setup ms | per frame ms (paper) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        db, parts, code = row["database"], row["parts"], method_code(row["method"])
        # The paper's step timings are of its own method and of M1.
        steps = TABLE1_STEPS.get((db, parts)) if code in TABLE1_STEP_METHODS else None
        paper_frame = TABLE1_FRAME.get(db, {}).get(code)
        cells = []
        for i, key in enumerate(("edge_weights_ms", "paths_ms", "bezier_ms")):
            ours = row[key]
            paper = steps[i] if steps and not math.isnan(ours) else None
            cells.append(_with_paper(ours, paper))
        cells.append(_with_paper(row["setup_ms"], None))
        cells.append(_with_paper(row["frame_ms"], paper_frame))
        lines.append(
            f"| {db} | {parts} | {row['method']} | " + " | ".join(cells) + " |"
        )
    return "\n".join(lines) + "\n"


def table2_markdown(rows: Sequence[Mapping]) -> str:
    """Table 2 with the paper's figures in brackets; last columns count the
    frames measured by their signed volume and those measured with warnings,
    each when there are any."""
    counts = [
        (key, title)
        for key, title in (
            ("signed_frames", "signed-volume frames"),
            ("warned_frames", "frames with warnings"),
        )
        if any(row.get(key) for row in rows)
    ]
    lines = [
        "| database | parts | method | V (paper) | V_lerp | P % (paper) | pairs |"
        + "".join(f" {title} |" for _, title in counts),
        "|---|---|---|---|---|---|---|" + "---|" * len(counts),
    ]
    for row in rows:
        paper = TABLE2.get(row["database"], {}).get(method_code(row["method"]))
        cells = [
            _with_paper(row["V"], paper[0] if paper else None),
            _with_paper(row["V_lerp"], None),
            _with_paper(row["P"], paper[1] if paper else None),
        ]
        lines.append(
            f"| {row['database']} | {row['parts']} | {row['method']} | "
            + " | ".join(cells)
            + f" | {row['pairs']} |"
            + "".join(f" {row[key]} |" for key, _ in counts)
        )
    return "\n".join(lines) + "\n"


def _with_paper(ours: float, paper: float | None) -> str:
    text = "-" if math.isnan(ours) else f"{ours:.3g}"
    return f"{text} ({paper:g})" if paper is not None else text
