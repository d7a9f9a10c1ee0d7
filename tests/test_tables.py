import math

from partmorph import query
from partmorph.present.paper import METHOD_NAMES, method_code
from partmorph.present.tables import (
    TABLE1_COLUMNS,
    TABLE2_COLUMNS,
    csv_text,
    table1_markdown,
    table1_rows,
    table2_markdown,
    table2_rows,
)


def _pair(v_parts, v_paper, v_linear):
    return {
        "parts": {"V": v_parts, "V_lerp": 0.5 * v_parts, "P": 0.1, "frame_count": 7,
                  "timings_ms": {"paths": 1.0, "setup": 3.0, "frames": 3.0}},
        "paper": {"V": v_paper, "V_lerp": v_paper, "P": 0.2, "frame_count": 7,
                  "timings_ms": {"paths": 1.0, "bezier": 2.0, "merge": 4.0}},
        "linear": {"V": v_linear, "V_lerp": v_linear, "P": 0.5, "frame_count": 7,
                   "timings_ms": {"paths": 0.0, "bezier": 0.7, "merge": 0.0}},
    }  # fmt: skip


METHODS = ["parts", "paper", "linear"]


def test_table2_averages_over_the_pairs_and_prints_the_paper_beside_its_method():
    scores = {9: [_pair(4.0, 8.0, 200.0), _pair(6.0, 10.0, 300.0)]}
    rows = table2_rows("scape", scores, METHODS)
    assert [(r["method"], r["V"], r["V_lerp"], r["P"], r["pairs"]) for r in rows] == [
        ("Ours", 5.0, 2.5, 0.1, 2),
        ("Paper", 9.0, 9.0, 0.2, 2),
        ("M2", 250.0, 250.0, 0.5, 2),
    ]
    assert TABLE2_COLUMNS == (
        "database",
        "parts",
        "method",
        "V",
        "V_lerp",
        "P",
        "pairs",
        "signed_frames",
        "warned_frames",
    )
    assert (
        csv_text(rows, TABLE2_COLUMNS).splitlines()[1] == "scape,9,Ours,5,2.5,0.1,2,0,0"
    )
    markdown = table2_markdown(rows)
    # The paper's own figures stand beside the paper's method, not beside ours.
    assert "| scape | 9 | Ours | 5 | 2.5 | 0.1 | 2 |" in markdown
    assert "| scape | 9 | Paper | 9 (9) | 9 | 0.2 (0.4) | 2 |" in markdown
    assert "| scape | 9 | M2 | 250 (248) | 250 | 0.5 (0.9) | 2 |" in markdown


def test_table2_counts_the_frames_measured_by_their_signed_volume():
    pairs = [_pair(4.0, 8.0, 200.0), _pair(6.0, 10.0, 300.0)]
    frames = [{"volume_method": m} for m in ("surface", "signed", "local", "signed")]
    pairs[1]["parts"] = {**pairs[1]["parts"], "frames": frames}
    rows = table2_rows("scape", {9: pairs}, METHODS)
    assert [r["signed_frames"] for r in rows] == [2, 0, 0]
    markdown = table2_markdown(rows)
    assert "signed-volume frames" in markdown.splitlines()[0]
    assert "| scape | 9 | Ours | 5 | 2.5 | 0.1 | 2 | 2 |" in markdown
    # Without such frames, the column stays out.
    assert "signed" not in table2_markdown(
        table2_rows("scape", {9: pairs[:1]}, METHODS)
    )


def test_table2_counts_the_frames_measured_with_warnings():
    pairs = [_pair(4.0, 8.0, 200.0), _pair(6.0, 10.0, 300.0)]
    inside_out = ["inside-out surface: measured reoriented"]
    frames = [{"volume_method": "local", "warnings": w} for w in ([], inside_out)]
    pairs[0]["paper"] = {**pairs[0]["paper"], "frames": frames}
    pairs[1]["paper"] = {**pairs[1]["paper"], "frames": frames[::-1]}
    rows = table2_rows("scape", {9: pairs}, METHODS)
    assert [(r["warned_frames"], r["signed_frames"]) for r in rows] == [
        (0, 0),
        (2, 0),
        (0, 0),
    ]
    header, _, _, paper, _ = table2_markdown(rows).splitlines()
    assert header.endswith("| pairs | frames with warnings |")
    assert paper == "| scape | 9 | Paper | 9 (9) | 9 | 0.2 (0.4) | 2 | 2 |"
    # With signed-volume frames too, both columns, in the CSV's order.
    signed = [{"volume_method": "signed", "warnings": ["CGAL refused"]}]
    pairs[0]["parts"] = {**pairs[0]["parts"], "frames": signed}
    header, _, ours, _, _ = table2_markdown(
        table2_rows("scape", {9: pairs}, METHODS)
    ).splitlines()
    assert header.endswith("| signed-volume frames | frames with warnings |")
    assert ours == "| scape | 9 | Ours | 5 | 2.5 | 0.1 | 2 | 1 | 1 |"


def test_table1_takes_medians_and_per_frame_times():
    scores = {9: [_pair(4.0, 8.0, 200.0)] * 3}
    rows = table1_rows("scape", scores, {9: 12.5}, METHODS)
    ours, paper, linear = rows
    assert ours["edge_weights_ms"] == 12.5 and ours["paths_ms"] == 1.0
    assert math.isnan(ours["bezier_ms"]) and ours["setup_ms"] == 3.0
    assert ours["frame_ms"] == 1.0  # (1 + 3 + 3) ms over 7 frames
    assert paper["bezier_ms"] == 2.0 and math.isnan(paper["setup_ms"])
    assert linear["parts"] == 1 and math.isnan(linear["paths_ms"])
    assert math.isclose(linear["frame_ms"], 0.1)
    assert csv_text(rows, TABLE1_COLUMNS).splitlines()[3] == "scape,1,M2,,,,,0.1"
    markdown = table1_markdown(rows)
    assert (
        "| scape | 9 | Paper | 12.5 (2126) | 1 (470.7) | 2 (36.7) | - | 1 |" in markdown
    )
    assert "| scape | 9 | Ours | 12.5 | 1 | - | 3 | 1 |" in markdown


def test_a_table_name_reads_back_as_its_method():
    every = query.METHODS
    assert [method_code(METHOD_NAMES[m]) for m in every] == list(every)
    assert method_code("M9") == "M9"  # no method's name: as it is
