import math

from partmorph.tables import (
    TABLE1_COLUMNS,
    TABLE2_COLUMNS,
    csv_text,
    table1_markdown,
    table1_rows,
    table2_markdown,
    table2_rows,
)


def _pair(v_parts, v_linear):
    return {
        "parts": {"V": v_parts, "P": 0.1, "frame_count": 7,
                  "timings_ms": {"paths": 1.0, "bezier": 2.0, "merge": 4.0}},
        "linear": {"V": v_linear, "P": 0.5, "frame_count": 7,
                   "timings_ms": {"paths": 0.0, "bezier": 0.7, "merge": 0.0}},
    }  # fmt: skip


def test_table2_averages_over_the_pairs_and_prints_the_paper_beside():
    scores = {9: [_pair(8.0, 200.0), _pair(10.0, 300.0)]}
    rows = table2_rows("scape", scores, ["parts", "linear"])
    assert [(r["method"], r["V"], r["P"], r["pairs"]) for r in rows] == [
        ("Ours", 9.0, 0.1, 2),
        ("M2", 250.0, 0.5, 2),
    ]
    assert csv_text(rows, TABLE2_COLUMNS).splitlines()[1] == "scape,9,Ours,9,0.1,2"
    markdown = table2_markdown(rows)
    assert "| scape | 9 | Ours | 9 (9) | 0.1 (0.4) | 2 |" in markdown
    assert "| scape | 9 | M2 | 250 (248) | 0.5 (0.9) | 2 |" in markdown


def test_table1_takes_medians_and_per_frame_times():
    scores = {9: [_pair(8.0, 200.0)] * 3}
    rows = table1_rows("scape", scores, {9: 12.5}, ["parts", "linear"])
    ours, linear = rows
    assert ours["edge_weights_ms"] == 12.5 and ours["paths_ms"] == 1.0
    assert ours["frame_ms"] == 1.0  # (1 + 2 + 4) ms over 7 frames
    assert linear["parts"] == 1 and math.isnan(linear["paths_ms"])
    assert math.isclose(linear["frame_ms"], 0.1)
    assert csv_text(rows, TABLE1_COLUMNS).splitlines()[2] == "scape,1,M2,,,,0.1"
    assert "12.5 (2126)" in table1_markdown(rows)
