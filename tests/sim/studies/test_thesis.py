"""Tests of the thesis chapter 5 sweeps (sim.studies.thesis, scenarios/thesis/): the sweep files
expand
to the runs of sections 5.1 to 5.4, and cheap runs match the hand-computed lost coverage of
section 4.4 (climb (h + c_v - z0) / tan 30 deg before each blocked end, less the 5 m gap)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import Polygon

from sim.studies import thesis, thesis_figures
from sim.studies.catalog import sweep_handlers
from sim.studies.sweep import load_sweep

HANDLERS = sweep_handlers()

SWEEPS = Path(thesis.SWEEP_DIR)
TAN30 = math.tan(math.radians(30.0))


@pytest.fixture(scope="module")
def specs(tmp_path_factory):
    out = tmp_path_factory.mktemp("thesis")
    return {
        n: load_sweep(SWEEPS / f"{n}.yaml", output=out / n, handlers=HANDLERS)
        for n in ("5.1-shape", "5.2-radius", "5.3-height", "5.4-penalty")
    }


@pytest.mark.parametrize("name", sorted(thesis.GENERATED))
def test_generated_sweep_files_are_current(name):
    assert (SWEEPS / name).read_text(encoding="utf-8") == thesis.GENERATED[name]()


def test_hooks_and_mode_registered():
    for n in ("thesis_5_1", "thesis_5_2", "thesis_5_3", "thesis_5_4"):
        assert callable(HANDLERS.figures_hook(n))
    assert HANDLERS.mode_work("thesis") is thesis.thesis_work


def test_shape_sweep_400_variants_of_fixed_area(specs):
    runs = specs["5.1-shape"].runs
    assert len(runs) == 800
    for half, variant in ((runs[:400], "beside"), (runs[400:], "across")):
        a = []
        for r in half:
            m = r.scenario.mission
            field = Polygon(m.field_xy)
            assert field.area == pytest.approx(thesis.AREA_M2, rel=1e-6)
            x0, y0, x1, y1 = field.bounds
            a.append(x1 - x0)
            assert [o.name.split("-")[0] for o in m.obstacles] == [variant, variant]
            for o in m.obstacles:
                ob = Polygon(o.polygon_xy)
                assert field.distance(ob) == pytest.approx(5.0)
                ox0, oy0, ox1, oy1 = ob.bounds
                # as long as the side it faces
                side = (y1 - y0) if variant == "beside" else (x1 - x0)
                assert max(ox1 - ox0, oy1 - oy0) == pytest.approx(side)
                assert o.height_m == 20.0
            assert m.options.direction == pytest.approx(math.pi / 2)
            assert m.options.clearance_h_m == 0.0 and m.options.clearance_v_m == 5.0
        assert a == pytest.approx(list(range(500, 100, -1)))


def test_radius_sweep(specs):
    runs = specs["5.2-radius"].runs
    assert len(runs) == 162
    radii = [r.scenario.mission.airframe.turn_radius_m for r in runs]
    assert radii == [float(x) for x in range(20, 101)] * 2
    assert {o.name for o in runs[0].scenario.mission.obstacles} == {"beside-west", "beside-east"}
    assert {o.name for o in runs[-1].scenario.mission.obstacles} == {"across-south", "across-north"}
    assert runs[0].scenario.mission.airframe.max_climb_rad == pytest.approx(math.radians(30))


def test_height_sweep(specs):
    runs = specs["5.3-height"].runs
    assert len(runs) == 162
    got = [
        (
            r.scenario.mission.options.clearance_h_m,
            max((o.height_m for o in r.scenario.mission.obstacles), default=0.0),
        )
        for r in runs
    ]
    assert got == [(c, float(h)) for c in (0.0, 5.0) for h in range(0, 401, 5)]
    assert runs[0].scenario.mission.obstacles == ()
    assert Polygon(runs[1].scenario.mission.field_xy).area == pytest.approx(475 * 500)


def test_penalty_sweep(specs):
    runs = specs["5.4-penalty"].runs
    assert len(runs) == 2 * 2 * 41
    areas = sorted({round(Polygon(r.scenario.mission.field_xy).area) for r in runs})
    assert areas == [451250, 500000]  # table 5.3: 0.45125 and 0.5 km^2
    assert all(r.scenario.mission.options.direction == "edges" for r in runs)
    ks = [r.scenario.mission.options.penalty_k for r in runs[:41]]
    assert ks == [float(k) for k in range(41)]


def test_lost_per_end_closed_form():
    # 100 m obstacle, c_v 5, z0 20: climb 85 m at 30 deg = 147.22 m, less the 5 m gap
    assert thesis.lost_per_end_m(100.0) == pytest.approx(85 / TAN30 - 5)
    assert thesis.lost_per_end_m(100.0, clearance_h_m=5.0) == pytest.approx(85 / TAN30)
    # the climb fits in the gap: nothing lost (top + c_v <= z0 + 5 tan 30)
    assert thesis.lost_per_end_m(17.0) == 0.0
    f2 = thesis.covered_fraction_model(np.array([0.0, 100.0, 400.0]), 500.0)
    assert f2 == pytest.approx([1.0, 1 - 2 * (85 / TAN30 - 5) / 500, 0.0])
    f1 = thesis.covered_fraction_model(100.0, 500.0, ends=1)
    assert f1 == pytest.approx(1 - (85 / TAN30 - 5) / 500)
    with pytest.raises(ValueError, match="ends"):
        thesis.covered_fraction_model(1.0, 500.0, ends=3)


@pytest.mark.parametrize(("clearance_h_m", "height_m"), [(0.0, 100.0), (5.0, 60.0)])
def test_height_run_matches_hand_computation(specs, clearance_h_m, height_m):
    """16 passes of 500 m; each loses the climb before its exit and the descent after its
    entry: 2 ((h + 5 - 20) / tan 30 - (5 - c_h)), to within 1.5 m per pass."""
    run = next(
        r
        for r in specs["5.3-height"].runs
        if r.scenario.mission.options.clearance_h_m == clearance_h_m
        and r.scenario.mission.obstacles
        and r.scenario.mission.obstacles[0].height_m == height_m
    )
    run.folder.mkdir(parents=True, exist_ok=True)
    row = thesis.thesis_work(run)
    assert row["n_segments"] == 16 and row["variant"] == "across"
    assert row["direction_deg"] == pytest.approx(90.0)
    lost = 2 * ((height_m + 5 - 20) / TAN30 - (5 - clearance_h_m))
    # the planner is conservative by its profile sampling: a requirement is dilated by one
    # 0.5 m sample, so each end may lose up to about 0.6 m more, never less
    assert row["covered_fraction"] <= 1 - lost / 500 + 1e-9
    assert row["covered_fraction"] == pytest.approx(1 - lost / 500, abs=1.5 / 500)
    assert row["segments_length_m"] == pytest.approx(16 * 500)


def test_height_figure_hook_writes_csv_and_png(tmp_path):
    rows = [
        {
            "run_id": f"r{h}",
            "status": "ok",
            "variant": "across",
            "obstacle_height_m": float(h),
            "clearance_h_m": 0.0,
            "clearance_v_m": 5.0,
            "covered_fraction": float(f),
            "a_m": 475.0,
            "b_m": 500.0,
            "length_m": 1e4,
            "n_segments": 16,
        }
        for h, f in ((0, 1.0), (100, 0.43), (200, 0.0))
    ] + [{"run_id": "bad", "status": "failed"}]
    paths = thesis_figures.figures_5_3(rows, tmp_path)
    assert paths == [tmp_path / "5.3-height.csv", tmp_path / "5.3-height.png"]
    with open(paths[0], newline="") as f:
        got = list(csv.DictReader(f))
    assert [r["run_id"] for r in got] == ["r0", "r100", "r200"]
    assert float(got[1]["covered_fraction"]) == 0.43
    assert paths[1].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
