"""The run report (thesis 000_1dbc527427ca7ccc ch. 5 metrics): figures and report.md.

The fixture is a hand-made two-pass tour over a 200 m x 60 m field: segment 0 east at y = 15,
a 180 degree left turn of radius 15 m around (200, 30) lifted from 20 m to 32 m over a 25 m mast
just east of the turn, segment 1 west at y = 45. The flight follows it but drifts 6 m south on
part of segment 1, which leaves a strip along the north edge uncovered.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from planner.curves.trajectory import Primitive, Trajectory
from planner.mission import Airframe, CameraSpec, Hole, Mission, Obstacle, PlannerOptions
from planner.result import CoveragePlan, PlannedManeuver, PlannedSegment, SolverInfo
from sim.evaluate import CoverageSettings, Trigger, evaluate_log, evaluate_plan
from sim.log.flightlog import FLOAT_COLUMNS, FlightLog
from sim.report import figures, markdown, run_report, tracks

CAM = CameraSpec(fov_x_rad=math.radians(74.0), fov_y_rad=math.radians(50.0))
H = 20.0
FIELD = ((0.0, 0.0), (200.0, 0.0), (200.0, 60.0), (0.0, 60.0))
MAST = Obstacle(((218.0, 24.0), (228.0, 24.0), (228.0, 36.0), (218.0, 36.0)), 25.0, "mast")
SHED = Obstacle(((-40.0, -30.0), (-20.0, -30.0), (-20.0, -15.0), (-40.0, -15.0)), 8.0, "shed")
AF = Airframe(turn_radius_m=15.0, max_climb_rad=0.25, max_dive_rad=0.25, cruise_airspeed_mps=17.0)
V = 17.0
ARC = math.pi * 15.0
L = 400.0 + ARC  # 447.12 m
RES = 1.0


def make_plan():
    mission = Mission(
        FIELD, AF, 30.0, H, obstacles=(MAST, SHED), options=PlannerOptions(direction=0.0)
    )
    prims = (
        Primitive(0.0, 15.0, 0.0, 200.0, 0.0, "cover", 0),
        Primitive(200.0, 15.0, 0.0, ARC, 1.0 / 15.0, "maneuver", 0),
        Primitive(200.0, 45.0, math.pi, 200.0, 0.0, "cover", 1),
    )
    # climb 12 m at tan(gamma) = 12 / 47 (< tan 0.25) before the turn, hold, descend after it
    traj = Trajectory(
        prims,
        alt_s_m=np.array([0.0, 153.0, 200.0, 200.0 + ARC, 247.0 + ARC, L]),
        alt_z_m=np.array([H, H, 32.0, 32.0, H, H]),
    )
    segs = [
        ((0.0, 15.0, H), (200.0, 15.0, H), False, 0),
        ((200.0, 45.0, H), (0.0, 45.0, H), True, 1),
    ]
    kw = dict(
        mission=mission,
        yaw_rad=0.0,
        spacing_m=30.0,
        trajectory=traj,
        length_m=traj.length_3d_m,
        length_2d_m=traj.length_m,
        cost_m=traj.length_m,
        directions=(),
    )
    return CoveragePlan(
        segments=tuple(PlannedSegment(i, r, a, b, 200.0, 153.0) for a, b, r, i in segs),
        maneuvers=(PlannedManeuver(0, 1, "LSL", ARC, ARC + 1.0, True, 32.0, ARC),),
        solver=SolverInfo("exact", 1, 1, 0.0, 0.0, "solver"),
        **kw,
    )


def make_log(plan) -> FlightLog:
    dt = 0.1
    t = np.arange(0.0, plan.trajectory.length_m / V, dt)
    s = V * t
    smp = plan.trajectory.sample_at(s)
    # 6 m south on segment 1 between s = 300 and 420 (x = 147 .. 27), with smooth ramps
    u = np.clip((s - 300.0) / 20.0, 0.0, 1.0) * np.clip((420.0 - s) / 20.0, 0.0, 1.0)
    dy = -6.0 * np.sin(0.5 * math.pi * u) ** 2
    z = smp.z_m + 0.4 * np.sin(0.7 * t)
    roll_cmd = -np.arctan(V**2 * smp.curvature_1pm / 9.80665)
    n = t.shape[0]
    cols = {c: np.zeros(n) for c in FLOAT_COLUMNS}
    cols.update(
        x_m=smp.x_m,
        y_m=smp.y_m + dy,
        z_m=z,
        alt_agl_m=z,
        roll_rad=np.concatenate([[0.0], roll_cmd[:-1]]),
        pitch_rad=smp.gamma_rad,
        yaw_rad=smp.yaw_rad,
        airspeed_mps=V + 0.5 * np.sin(0.3 * t),
        airspeed_cmd_mps=np.full(n, V),
        groundspeed_mps=np.full(n, V),
        xtrack_m=dy,
        alt_err_m=z - smp.z_m,
        alt_cmd_m=smp.z_m,
        roll_cmd_rad=roll_cmd,
        along_track_m=s,
    )
    cols["t_ns"] = np.round(t * 1e9).astype(np.int64)
    cols["primitive"] = smp.primitive
    return FlightLog.from_columns(cols)


@pytest.fixture(scope="module")
def run():
    plan = make_plan()
    log = make_log(plan)
    cs = CoverageSettings(H, obstacles=plan.mission.obstacles, resolution_m=RES)
    trig = Trigger(distance_m=5.0)
    planned = evaluate_plan(plan.trajectory, V, FIELD, CAM, trig, cs)
    flown = evaluate_log(log, FIELD, CAM, trig, cs)
    return plan, log, planned, flown


METRICS = {
    "planned": {"length_m": 448.04, "coverage": 0.9321, "min_clearance_m": 7.0},
    "flown": {
        "status": "completed",
        "length_m": 449.512,
        "coverage": 0.87654,
        "xtrack_rms_m": 2.71828,
        "xtrack_max_m": 6.0,
        "alt_err_rms_m": 0.28284,
        "min_clearance_m": 6.5,
        "duration_s": 26.3,
        "segments": {"xtrack_rms_m": 3.14159},
        "maneuvers": {"xtrack_rms_m": 0.0},
        "wind_mps": float("nan"),
    },
    "timings_s": {"plan": 0.4321, "fly": 12.0},
    "passed": False,
}


def _png(path: Path) -> np.ndarray:
    from matplotlib.image import imread

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return imread(path)


def _n_colours(img: np.ndarray) -> int:
    return np.unique((img[..., :3] * 255).astype(np.uint8).reshape(-1, 3), axis=0).shape[0]


def _near(img: np.ndarray, rgb, tol=8) -> int:
    px = (img[..., :3] * 255).astype(int)
    return int(np.sum(np.all(np.abs(px - np.asarray(rgb)) <= tol, axis=-1)))


def test_fixture_has_the_gaps_the_figures_must_show(run):
    _, _, planned, flown = run
    # Planned: the climb before the turn and the descent after it leave both segments' east
    # ends unusable; flown, the drift south adds a strip along the north edge.
    assert 0.80 < planned.coverage < 0.97
    assert flown.coverage < planned.coverage - 0.03
    assert flown.gap_area_m2 > planned.gap_area_m2 + 300.0


def test_write_report_files_figures_and_table(run, tmp_path):
    plan, log, planned, flown = run
    md = run_report.write_report(
        tmp_path / "out",
        title="two-pass | demo",
        plan=plan,
        log=log,
        planned_cov=planned,
        flown_cov=flown,
        metrics=METRICS,
        flight_status="completed",
    )
    assert md == tmp_path / "out" / "report.md"
    for name, (hmin, wmin) in {
        "top_view.png": (400, 800),
        "altitude.png": (400, 900),
        "errors.png": (700, 900),
    }.items():
        img = _png(tmp_path / "out" / name)
        assert img.ndim == 3 and img.shape[2] in (3, 4)
        assert img.shape[0] >= hmin and img.shape[1] >= wmin, (name, img.shape)
        assert _n_colours(img) > 50, name
    top = _png(tmp_path / "out" / "top_view.png")
    # the uncovered cells are drawn red: the field is ~600 px wide for 200 m, so the gaps
    # should take ~9 px per m²; ask for a third of that
    assert _near(top, figures.GAP_RGBA[:3]) > 0.3 * flown.gap_area_m2 * (600 / 200) ** 2
    text = md.read_text(encoding="utf-8")
    assert text.startswith("# Run report: two-pass | demo\n")
    assert "**Flight status:** completed" in text
    assert "| metric | planned | flown |" in text
    assert "| length [m] | 448.0 | 449.5 |" in text
    assert "| coverage | 93.21 % | 87.65 % |" in text
    assert "| cross-track error RMS [m] | – | 2.72 |" in text
    assert "| cross-track error RMS [m], segments | – | 3.14 |" in text
    assert "| cross-track error RMS [m], maneuvers | – | 0.00 |" in text
    assert "| cross-track error max [m] | – | 6.00 |" in text
    # metrics.json's overall alt_err_rms_m is the covering segments' (sim.evaluate.metrics)
    assert "| altitude error RMS [m], covering segments only | – | 0.28 |" in text
    assert "| min clearance to obstacles [m] | 7.0 | 6.5 |" in text
    assert "| duration [s] | – | 26.3 |" in text
    assert "| status | – | completed |" in text
    assert "| wind_mps | – | – |" in text  # unknown key by name, NaN as a dash
    # values the metrics leave out come from the coverage results
    assert f"| gap area [m²] | {planned.gap_area_m2:.1f} | {flown.gap_area_m2:.1f} |" in text
    assert f"| usable camera frames | {planned.n_usable_frames} | {flown.n_usable_frames} |" in text
    assert "| plan | 0.43 |" in text and "| fly | 12.00 |" in text
    assert "| passed | no |" in text
    for name in ("top_view.png", "altitude.png", "errors.png"):
        assert f"]({name})" in text
    assert str(tmp_path) not in text
    # the row order: length before coverage before errors
    assert text.index("| length [m]") < text.index("| coverage |") < text.index("| cross-track")


def test_report_is_deterministic(run, tmp_path):
    plan, log, planned, flown = run
    kw = dict(
        title="det",
        plan=plan,
        log=log,
        planned_cov=planned,
        flown_cov=flown,
        metrics=METRICS,
        flight_status="completed",
    )
    a = run_report.write_report(tmp_path / "a", **kw)
    b = run_report.write_report(tmp_path / "b", **kw)
    assert a.read_bytes() == b.read_bytes()
    for name in ("top_view.png", "altitude.png", "errors.png"):
        pa, pb = (tmp_path / d / name for d in ("a", "b"))
        assert pa.read_bytes() == pb.read_bytes(), name
        assert b"Software" not in pa.read_bytes() and b"Creation" not in pa.read_bytes()
    # atomic writes leave no temporary files behind
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == [
        "altitude.png",
        "errors.png",
        "report.md",
        "top_view.png",
    ]


def test_report_without_flown_coverage_or_metrics(run, tmp_path):
    """A flight that saw nothing usable still gets a report; the planned coverage is shown."""
    plan, log, planned, _ = run
    short = FlightLog.from_columns({k: v[:50] for k, v in log.columns().items()})
    md = run_report.write_report(
        tmp_path,
        title="crashed",
        plan=plan,
        log=short,
        planned_cov=planned,
        flown_cov=None,
        metrics={},
        flight_status="crashed",
    )
    text = md.read_text(encoding="utf-8")
    assert "**Flight status:** crashed" in text
    assert f"| coverage | {100 * planned.coverage:.2f} % | – |" in text
    assert "| duration [s] | – | 4.9 |" in text
    assert _n_colours(_png(tmp_path / "top_view.png")) > 50


def test_bad_input_raises_value_error(run, tmp_path):
    plan, log, planned, flown = run
    kw = dict(title="x", plan=plan, log=log, planned_cov=planned, flown_cov=flown)
    with pytest.raises(ValueError, match="metrics must be a dict"):
        run_report.write_report(tmp_path, metrics=[1, 2], flight_status="ok", **kw)
    with pytest.raises(ValueError, match=r"metrics\['flown'\] must be a dict"):
        run_report.write_report(tmp_path, metrics={"flown": 3.0}, flight_status="ok", **kw)
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ValueError, match="not a folder"):
        run_report.write_report(f, metrics={}, flight_status="ok", **kw)


def test_obstacle_top_under_track():
    x = np.array([223.0, 215.0, 212.9, 100.0, -30.0, -17.0, 223.0])
    y = np.array([30.0, 30.0, 30.0, 30.0, -20.0, -20.0, 40.9])
    top = tracks.obstacle_top_under_m(x, y, (MAST, SHED), 5.0)
    # inside the mast; 3 m west of it; 5.1 m west; far; inside the shed; 3 m east of it;
    # 4.9 m north of the mast
    np.testing.assert_array_equal(top, [25.0, 25.0, np.nan, np.nan, 8.0, 8.0, 25.0])
    # overlapping footprints: the higher top wins
    tall = Obstacle(((220.0, 28.0), (222.0, 28.0), (222.0, 32.0), (220.0, 32.0)), 40.0, "pole")
    top = tracks.obstacle_top_under_m(x[:2], y[:2], (MAST, tall), 5.0)
    np.testing.assert_array_equal(top, [40.0, 40.0])
    assert np.all(np.isnan(tracks.obstacle_top_under_m(x, y, (), 5.0)))
    with pytest.raises(ValueError, match="near_m"):
        tracks.obstacle_top_under_m(x, y, (MAST,), -1.0)
    with pytest.raises(ValueError, match="same shape"):
        tracks.obstacle_top_under_m(x, y[:2], (MAST,), 1.0)


def test_altitude_profile_draws_obstacle_tops_under_the_climb(run, tmp_path):
    plan, log, _, _ = run
    smp = plan.trajectory.sample(1.0)
    top = tracks.obstacle_top_under_m(smp.x_m, smp.y_m, plan.mission.obstacles, 5.0)
    near = np.isfinite(top)
    # the mast is near the track only during the turn, where the plan flies 7 m over it
    assert near.any()
    assert np.all((smp.s_m[near] > 200.0) & (smp.s_m[near] < 200.0 + ARC))
    assert np.min(smp.z_m[near] - top[near]) == pytest.approx(7.0)
    figures.plot_altitude_profile(plan, log, tmp_path / "alt.png")
    img = _png(tmp_path / "alt.png")
    assert _n_colours(img) > 50
    assert _near(img, (0x8A, 0x6D, 0x4B), tol=30) > 200  # the obstacle fill is visible
    assert _near(img, (0xE4, 0x1A, 0x1C), tol=20) == 0  # nothing flies below a top
    # the same tour without its climb flies 5 m below the mast's top: marked red
    flat = dataclasses.replace(
        plan,
        trajectory=Trajectory(plan.trajectory.primitives, np.array([0.0, L]), np.array([H, H])),
    )
    figures.plot_altitude_profile(flat, log, tmp_path / "flat.png")
    assert _near(_png(tmp_path / "flat.png"), (0xE4, 0x1A, 0x1C), tol=40) > 100


def test_format_value():
    f = markdown.format_value
    assert f(None) == "–" and f(float("nan")) == "–" and f("") == "–"
    assert f(True) == "yes" and f(np.bool_(False)) == "no"
    assert f(0.98765, "pct") == "98.77 %"
    assert f(1234.5678, 1) == "1234.6"
    assert f(7, "int") == "7" and f(np.int64(12)) == "12"
    assert f(1234.5678) == "1234.6" and f(3.14159) == "3.14" and f(0.0123456) == "0.0123"
    assert f(float("inf")) == "∞"
    assert f("a|b") == "a\\|b"


def test_plot_plan_still_works(run, tmp_path):
    plan = run[0]
    figures.plot_plan(plan, tmp_path / "plan.png")
    assert _n_colours(_png(tmp_path / "plan.png")) > 50


def test_report_on_a_planned_mission(tmp_path):
    from planner.plan import plan as make

    mission = Mission(FIELD, AF, 30.0, H, obstacles=(SHED,))
    p = make(mission)
    log = make_log(dataclasses.replace(make_plan(), trajectory=p.trajectory))
    md = run_report.write_report(
        tmp_path,
        title="planned",
        plan=p,
        log=log,
        planned_cov=None,
        flown_cov=None,
        metrics={},
        flight_status="completed",
    )
    assert f"| length [m] | {p.length_m:.1f} |" in md.read_text(encoding="utf-8")


POND = Hole(((60.0, 22.0), (85.0, 22.0), (85.0, 38.0), (60.0, 38.0)), 0.0, True, "pond")
BARN = Hole(((120.0, 24.0), (132.0, 24.0), (132.0, 36.0), (120.0, 36.0)), 10.0, False, "barn")


def _titles(monkeypatch, draw) -> list[str]:
    """The axes titles and texts of the figure `draw` makes (its saving intercepted)."""
    seen: list[str] = []

    def keep(fig, path):
        for ax in fig.axes:
            seen.append(ax.get_title())
            seen.extend(t.get_text() for t in ax.texts)

    monkeypatch.setattr(figures, "save_png", keep)
    draw()
    return seen


def test_holes_and_barns_are_drawn_and_labelled(run, tmp_path, monkeypatch):
    plan, log, _, flown = run
    mission = dataclasses.replace(plan.mission, obstacles=(), holes=(POND, BARN))
    holed = dataclasses.replace(plan, mission=mission)
    assert tracks.drawn_obstacles(mission) == (Obstacle(BARN.polygon_xy, 10.0, "barn"),)
    assert tracks.keep_out_holes(mission) == (POND,)
    figures.plot_plan(holed, tmp_path / "plan.png")
    figures.plot_top_view(holed, log, flown, tmp_path / "top.png")
    for name in ("plan.png", "top.png"):
        img = _png(tmp_path / name)
        assert _near(img, (0xCF, 0xE3, 0xF5), tol=6) > 150, name  # the pond's fill
        assert _near(img, (0x8A, 0x6D, 0x4B), tol=30) > 100, name  # the barn's
    texts = _titles(monkeypatch, lambda: figures.plot_plan(holed, tmp_path / "p.png"))
    assert "pond" in texts and "barn 10 m" in texts
    texts = _titles(monkeypatch, lambda: figures.plot_top_view(holed, log, flown, tmp_path / "t"))
    assert "pond" in texts and "barn 10 m" in texts


def test_altitude_title_names_climbs_only_over_obstacles(run, tmp_path, monkeypatch):
    plan, log, _, _ = run
    titles = _titles(monkeypatch, lambda: figures.plot_altitude_profile(plan, log, tmp_path / "a"))
    assert titles[0].startswith("altitude profile: climbs over the obstacles")
    bare = dataclasses.replace(plan, mission=dataclasses.replace(plan.mission, obstacles=()))
    titles = _titles(monkeypatch, lambda: figures.plot_altitude_profile(bare, log, tmp_path / "b"))
    assert titles[0] == "altitude profile"
    # a barn in the field is an obstacle the tour climbs over
    barn = dataclasses.replace(bare, mission=dataclasses.replace(bare.mission, holes=(BARN,)))
    titles = _titles(monkeypatch, lambda: figures.plot_altitude_profile(barn, log, tmp_path / "c"))
    assert "climbs over the obstacles" in titles[0]


def test_altitude_over_terrain_is_height_above_the_ground(tmp_path, monkeypatch):
    from sim.log.flightlog import FLOAT_COLUMNS, FlightLog
    from sim.pipeline import make_plan
    from sim.scenario import load_scenario

    plan = make_plan(load_scenario("scenarios/terrain/hill25-calm.yaml"))
    cols = {c: np.zeros(0) for c in FLOAT_COLUMNS}
    cols["t_ns"] = np.zeros(0, dtype=np.int64)
    cols["primitive"] = np.zeros(0, dtype=np.int64)
    seen = {}

    def keep(fig, path):
        seen["labels"] = [ax.get_ylabel() for ax in fig.axes]
        seen["title"] = fig.axes[0].get_title()
        seen["lines"] = {ln.get_label(): ln.get_ydata() for ln in fig.axes[0].get_lines()}

    monkeypatch.setattr(figures, "save_png", keep)
    figures.plot_altitude_profile(plan, FlightLog.from_columns(cols), tmp_path / "a.png")
    assert seen["labels"] == [
        "height above the ground under the track [m]",
        "ground under the track [m above the origin]",
    ]
    assert seen["title"].endswith("(over terrain: heights above the ground)")
    # the passes fly 20 m above the ground: the planned curve sits on the coverage altitude
    # over the hill (up to 28 m above the origin there), not 20 m above the datum
    planned = np.asarray(seen["lines"]["planned z(s)"])
    assert np.median(planned) == pytest.approx(20.0, abs=0.5)
