"""Thesis 5.5 figures and table (sim.report, the reference-comparison block) on made-up rows."""

from __future__ import annotations

import pytest

from sim.report.reference import plot_reference_coverage, reference_summary_markdown


def _rows(obstacles: bool) -> list[dict]:
    rows = []
    for a in (500, 400, 300):
        for m, cp, cf in (
            ("thesis", 0.99, 0.97),
            ("reference", 0.75, 0.66),
            ("reference_loops", 0.75, 0.8),
        ):
            rows.append(
                {
                    "run_id": f"{m}{a}",
                    "status": "ok",
                    "$a": a,
                    "planner.method": m,
                    "planned.coverage": cp - (0.001 * a / 100 if m == "thesis" else 0.0),
                    "flown.coverage": cf if a != 300 or m != "thesis" else 0.5,
                    "planned.length_m": 1000.0,
                    "flown.length_m": 1100.0,
                    "flown.status": "completed",
                    "flown.xtrack_rms_m": 2.0,
                    "flown.xtrack_max_m": 40.0 if m == "reference" else 5.0,
                    "flown.min_clearance_m": (1.0 if m == "reference" else -0.5)
                    if obstacles
                    else None,
                }
            )
    rows.append({"run_id": "x", "status": "failed", "$a": 200, "planner.method": "thesis"})
    return rows


def test_summary_table_counts_wins_and_means():
    text = reference_summary_markdown({"open": _rows(False), "obstacles": _rows(True)})
    lines = text.splitlines()
    assert lines[0].startswith("| setting | method | runs ok |")
    row = next(x for x in lines if x.startswith("| obstacles | reference |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[2] == "3" and cells[3] == "0"
    assert cells[4] == "75.00" and cells[5] == "66.00" and cells[6] == "9.00 (9.00)"
    assert cells[10] == "40.0" and cells[11] == "1.0"
    assert "| open | thesis | 3 | 0 |" in text and text.count("| open |") == 3
    # thesis flown 0.97, 0.97, 0.5 against reference_loops' 0.8: it wins 2 of 3
    assert "open, flown: the proposed method covers more than reference_loops in 2 of 3" in text
    assert "obstacles, planned: the proposed method covers more than reference in 3 of 3" in text


def test_coverage_figure_is_written(tmp_path):
    p = plot_reference_coverage(
        {"open": _rows(False), "obstacles": _rows(True)}, tmp_path / "f.png"
    )
    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert p.stat().st_size > 20_000


def test_summary_of_nothing_is_just_the_header():
    assert reference_summary_markdown({"open": []}).count("\n") == 3
    with pytest.raises(KeyError):
        reference_summary_markdown({"open": [{"status": "ok", "planner.method": "thesis"}]})
