"""Tests of the strict scenario loader (sim.scenario): every malformed fixture gives a one-line
ScenarioError naming line and key; the demo becomes the thesis's table 5.1 Mission."""

from __future__ import annotations

import math
import os
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import MultiPoint, Polygon

from planner.mission import Mission
from sim.errors import ScenarioError, UserError
from sim.paths import AIRCRAFT_ROOT
from sim.scenario import (
    GeoOrigin,
    Scenario,
    SimSpec,
    WindSpec,
    load_scenario,
    parse_scenario,
    strict_yaml,
)
from sim.scenario import keys as schema
from sim.scenario.geometry import calipers
from sim.scenario.limits import LIMIT_KEYS

REPO = Path(__file__).resolve().parents[3]
BAD = Path(__file__).resolve().parents[1] / "bad_scenarios"

X8_LIMITS = """\
cruise_airspeed_mps: 17
min_turn_radius_m: 30
max_climb_deg: 30
max_dive_deg: 30
bank_max_deg: 45
stall_speed_mps: 10.8
"""

MINIMAL = """\
aircraft:
  turn_radius_m: 40
  max_climb_deg: 30
  max_dive_deg: 30
area:
  polygon: [[0, 0], [500, 0], [500, 500], [0, 500]]
coverage_altitude_m: 20
camera:
  swath_m: 30
"""


@pytest.fixture(scope="module")
def aircraft_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("aircraft")
    (root / "x8").mkdir()
    (root / "x8" / "limits.yaml").write_text(X8_LIMITS)
    return root


# file -> (line, key path or None, a fragment of the problem). Lines count the "# bad:" comment.
BAD_TABLE: dict[str, tuple[int, str | None, str]] = {
    "unknown_key_typo.yaml": (7, "area.polygn", "unknown key (did you mean 'polygon'?)"),
    "unknown_top_key.yaml": (9, "camra", "unknown key (did you mean 'camera'?)"),
    "unknown_key_no_match.yaml": (12, "wind.gustiness", "expected one of: speed_mps, from_deg"),
    "quoted_number.yaml": (3, "aircraft.turn_radius_m", "quoted string '40' (remove the quotes)"),
    "word_for_number.yaml": (8, "coverage_altitude_m", "expected a number, got the string 'high'"),
    "bool_for_number.yaml": (10, "camera.swath_m", "expected a number, got the boolean true"),
    "float_for_int.yaml": (12, "planner.runs", "expected an integer, got the number 2.5"),
    "missing_altitude.yaml": (2, "coverage_altitude_m", "missing (required)"),
    "missing_turn_radius.yaml": (2, "aircraft.turn_radius_m", "missing (required)"),
    "missing_camera.yaml": (2, "camera.swath_m", "give camera.swath_m or camera.fov_deg"),
    "missing_obstacle_height.yaml": (12, "obstacles[0].height_m", "missing (required)"),
    "nan_value.yaml": (10, "camera.swath_m", "must be a finite number"),
    "inf_value.yaml": (12, "wind.speed_mps", "must be a finite number"),
    "nan_plain_word.yaml": (12, "origin.lat_deg", "must be a finite number"),
    "duplicate_key.yaml": (11, "camera.swath_m", "duplicate key (first given at line 10)"),
    "duplicate_section.yaml": (11, "camera", "duplicate key (first given at line 9)"),
    "yaml_syntax.yaml": (8, None, "YAML syntax error: "),  # libyaml and PyYAML word it apart
    "yaml_bad_indent.yaml": (11, None, "YAML syntax error: mapping values are not allowed"),
    "multiple_documents.yaml": (11, None, "YAML syntax error"),
    "empty.yaml": (1, None, "empty file"),
    "comments_only.yaml": (1, None, "empty file"),
    "binary.yaml": (3, None, "not a text file"),
    "not_utf8.yaml": (11, None, "not UTF-8 text (byte 0xe9"),
    "top_level_list.yaml": (2, None, "top level must be a mapping"),
    "top_level_scalar.yaml": (2, None, "top level must be a mapping"),
    "section_not_mapping.yaml": (11, "wind", "must be a mapping, got the number 5"),
    "non_string_key.yaml": (12, "planner.1", "keys must be plain names"),
    "vertex_not_pair.yaml": (7, "area.polygon[2]", "expected a point [x, y]"),
    "too_few_vertices.yaml": (7, "area.polygon", "at least 3 vertices, got 2"),
    "too_many_vertices.yaml": (7, "area.polygon", "5001 vertices is more than the limit of 5000"),
    "repeated_vertex.yaml": (7, "area.polygon[2]", "repeats the previous vertex area.polygon[1]"),
    "closing_vertex.yaml": (7, "area.polygon[4]", "the last vertex repeats the first"),
    "zero_area.yaml": (7, "area.polygon", "zero area"),
    "self_intersecting.yaml": (8, "area.polygon", "crosses or touches itself near (142.857"),
    "hole_outside_field.yaml": (
        15,
        "area.holes[0]",
        "hole 'pond' is not inside the field (holes must lie within its outer ring",
    ),
    "absurd_field.yaml": (7, "area.polygon", "84.8528 km across, more than the limit of 50 km"),
    "far_from_origin.yaml": (7, "area.polygon[2]", "km from the origin"),
    "negative_turn_radius.yaml": (3, "aircraft.turn_radius_m", "greater than 0 m, got -40"),
    "zero_swath.yaml": (10, "camera.swath_m", "greater than 0 m, got 0"),
    "negative_altitude.yaml": (8, "coverage_altitude_m", "greater than 0 m, got -20"),
    "swath_wider_than_field.yaml": (
        10,
        "camera.swath_m",
        "the swath 30 m is wider than the field's minimum width 20 m",
    ),
    "overlap_out_of_range.yaml": (11, "camera.side_overlap", "must be less than 1, got 1"),
    "fov_out_of_range.yaml": (10, "camera.fov_deg", "must be less than 180 deg"),
    "swath_and_fov.yaml": (11, "camera.fov_deg", "either camera.swath_m or camera.fov_deg"),
    "both_triggers.yaml": (12, "camera.trigger_distance_m", "not both"),
    "tilt_to_horizon.yaml": (11, "camera.tilt_roll_deg", "reaches the horizon"),
    "climb_out_of_range.yaml": (4, "aircraft.max_climb_deg", "less than 90 deg, got 90"),
    "dive_zero.yaml": (5, "aircraft.max_dive_deg", "greater than 0 deg, got 0"),
    "wind_too_strong.yaml": (12, "wind.speed_mps", "at or above the cruise airspeed 17 m/s"),
    "bad_turbulence.yaml": (13, "wind.turbulence", "did you mean 'moderate'?"),
    "bad_direction.yaml": (12, "planner.direction", "must be one of auto, edges, got 'diagonal'"),
    "bad_solver.yaml": (12, "planner.solver", "must be one of auto, lkh, ortools"),
    "home_not_point.yaml": (12, "planner.home", "expected a point [x, y] in metres"),
    "rate_too_low.yaml": (12, "sim.rate_hz", "at least 100, got 50"),
    "guidance_not_divisor.yaml": (13, "sim.guidance_rate_hz", "70 Hz must divide"),
    "expect_out_of_range.yaml": (12, "expect.min_flown_coverage", "at most 1, got 1.5"),
    "latitude_out_of_range.yaml": (12, "origin.lat_deg", "at most 90 deg, got 95"),
    "obstacle_bad_key.yaml": (15, "obstacles[1].hieght_m", "did you mean 'height_m'?"),
    "obstacles_not_list.yaml": (12, "obstacles", "expected a list of obstacles"),
    "model_below_min_radius.yaml": (
        4,
        "aircraft.turn_radius_m",
        "25 m is below the x8 model's min_turn_radius_m 30 m",
    ),
    "model_climb_too_steep.yaml": (
        4,
        "aircraft.max_climb_deg",
        "35 deg is above the x8 model's max_climb_deg 30 deg",
    ),
    "model_path_escape.yaml": (3, "aircraft.model", "not a plain folder name"),
    "model_unknown.yaml": (3, "aircraft.model", "no aircraft folder 'x9'"),
}


def test_every_fixture_is_in_the_table() -> None:
    assert sorted(p.name for p in BAD.iterdir()) == sorted(BAD_TABLE)


@pytest.fixture(params=["libyaml", "pure-python"])
def loader(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Run with the libyaml parser (the default when PyYAML has it) and with the fallback."""
    if request.param == "pure-python":
        monkeypatch.setattr(strict_yaml, "LOADER", yaml.SafeLoader)
    elif not hasattr(yaml, "CSafeLoader"):
        pytest.skip("PyYAML without libyaml")
    return str(request.param)


@pytest.mark.parametrize("fname", sorted(BAD_TABLE))
def test_bad_fixture_gives_one_line_error_with_line_and_key(
    fname: str, aircraft_root: Path, loader: str
) -> None:
    line, key, fragment = BAD_TABLE[fname]
    path = BAD / fname
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, aircraft_root=aircraft_root)
    err = info.value
    msg = str(err)
    assert "\n" not in msg
    assert (err.line, err.key) == (line, key), msg
    prefix = f"{path}:{line}: " + (f"{key}: " if key else "")
    assert msg.startswith(prefix), msg
    assert fragment in msg, msg
    assert isinstance(err, UserError)


# ----------------------------------------------------------------------------- the demo


def test_demo_is_the_thesis_table_5_1_mission(aircraft_root: Path) -> None:
    scn = load_scenario(REPO / "scenarios" / "demo.yaml", aircraft_root=aircraft_root)
    assert isinstance(scn, Scenario)
    m = scn.mission
    assert isinstance(m, Mission)
    assert m.field_xy == ((0.0, 0.0), (500.0, 0.0), (500.0, 500.0), (0.0, 500.0))
    assert m.swath_m == pytest.approx(30.0, abs=1e-4)  # 79.6111 deg, 10 % side overlap
    assert m.options.run_in_m == 0.0  # continuous-curvature turns need no run-in
    assert m.options.turns == "auto"
    assert m.coverage_alt_m == 20.0
    assert m.airframe.turn_radius_m == 40.0
    assert m.airframe.max_climb_rad == pytest.approx(math.pi / 6, abs=1e-15)
    assert m.airframe.max_dive_rad == pytest.approx(math.pi / 6, abs=1e-15)
    assert m.airframe.cruise_airspeed_mps == 17.0  # from the model
    assert m.airframe.bank_max_rad == pytest.approx(math.pi / 4, abs=1e-15)
    assert m.obstacles == ()
    assert m.options.direction == "auto"
    assert (m.options.seed, m.options.runs, m.options.solver) == (1, 5, "auto")
    assert m.options.home_xy is None
    # 4:3 sensor along track: 2 atan(0.75 tan(fov / 2)).
    assert math.degrees(scn.camera.fov_x_rad) == pytest.approx(79.6111, abs=1e-9)
    assert math.degrees(scn.camera.fov_y_rad) == pytest.approx(64.0107279, abs=1e-6)
    assert scn.camera.side_overlap == 0.1
    assert scn.camera.swath_m(20.0) == pytest.approx(m.swath_m, rel=1e-12)
    assert (scn.trigger_interval_s, scn.trigger_distance_m) == (0.5, None)
    assert scn.wind == WindSpec(0.0, math.radians(270.0), "none")
    assert scn.sim == SimSpec(120, 20, None)
    assert scn.origin == GeoOrigin()
    assert scn.origin.lat_deg == pytest.approx(50.0771)
    assert (scn.name, scn.seed, scn.aircraft_model) == ("demo", 1, "x8")
    assert scn.aircraft_dir == (aircraft_root / "x8").resolve()
    assert scn.expect == {}
    assert scn.text == (REPO / "scenarios" / "demo.yaml").read_text()


def test_demo_loads_with_the_repo_aircraft_folder() -> None:
    if not (AIRCRAFT_ROOT / "x8" / "limits.yaml").is_file():
        pytest.skip("aircraft/x8/limits.yaml is not in this checkout yet")
    scn = load_scenario(REPO / "scenarios" / "demo.yaml")
    assert scn.mission.airframe.turn_radius_m == 40.0


# ----------------------------------------------------------------------------- conventions


@pytest.mark.parametrize(
    ("from_deg", "east", "north"),
    [
        (270, 5.0, 0.0),
        (90, -5.0, 0.0),
        (0, 0.0, -5.0),
        (180, 0.0, 5.0),
        (225, 5 / 2**0.5, 5 / 2**0.5),
    ],
)
def test_wind_from_is_meteorological(from_deg: float, east: float, north: float) -> None:
    scn = parse_scenario(MINIMAL + f"wind:\n  speed_mps: 5\n  from_deg: {from_deg}\n")
    assert scn.wind.from_rad == pytest.approx(math.radians(from_deg))
    assert scn.wind.east_mps() == pytest.approx(east, abs=1e-12)
    assert scn.wind.north_mps() == pytest.approx(north, abs=1e-12)


def _signed_area(xy: tuple[tuple[float, float], ...]) -> float:
    nxt = xy[1:] + xy[:1]
    return sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(xy, nxt, strict=True)) / 2


def test_clockwise_field_and_obstacle_become_counter_clockwise() -> None:
    text = (
        MINIMAL.replace(
            "[[0, 0], [500, 0], [500, 500], [0, 500]]", "[[0, 0], [0, 500], [500, 500], [500, 0]]"
        )
        + "obstacles:\n  - polygon: [[0, 600], [0, 650], [500, 650], [500, 600]]\n"
        + "    height_m: 20\n"
    )
    m = parse_scenario(text).mission
    assert m.field_xy == ((500.0, 0.0), (500.0, 500.0), (0.0, 500.0), (0.0, 0.0))
    assert _signed_area(m.field_xy) == pytest.approx(250_000.0)
    assert _signed_area(m.obstacles[0].polygon_xy) == pytest.approx(25_000.0)
    assert m.obstacles[0].name == "obstacles[0]"
    assert m.obstacles[0].height_m == 20.0


@settings(max_examples=40, deadline=None)
@given(
    pts=st.lists(
        st.tuples(st.integers(-2000, 2000), st.integers(-2000, 2000)), min_size=3, max_size=12
    ),
    reverse=st.booleans(),
    shift=st.integers(0, 11),
)
def test_any_convex_polygon_in_either_winding_loads_ccw(
    pts: list[tuple[int, int]], reverse: bool, shift: int
) -> None:
    hull = MultiPoint(pts).convex_hull
    if not isinstance(hull, Polygon) or hull.area < 1e4:
        return
    ring = [(int(x), int(y)) for x, y in hull.exterior.coords[:-1]]
    if reverse:
        ring.reverse()
    ring = ring[shift % len(ring) :] + ring[: shift % len(ring)]
    text = MINIMAL.replace(
        "[[0, 0], [500, 0], [500, 500], [0, 500]]", str([list(p) for p in ring])
    ).replace("swath_m: 30", "swath_m: 1")  # narrower than any such hull (>= 3.5 m)
    # the winding is what is tested here, not the work such a field asks for (3,000 passes)
    with mock.patch.dict(os.environ, {"SKYSWEEP_NO_WORK_LIMITS": "1"}):
        field = parse_scenario(text).mission.field_xy
    assert _signed_area(field) > 0
    assert sorted(field) == sorted((float(x), float(y)) for x, y in ring)


@pytest.mark.parametrize(
    ("typo", "path", "suggestion"),
    [
        ("coverage_altitude: 20\n", "coverage_altitude", "coverage_altitude_m"),
        ("obstacle: []\n", "obstacle", "obstacles"),
        ("planner:\n  dirction: auto\n", "planner.dirction", "direction"),
        ("planner:\n  time_limit: 3\n", "planner.time_limit", "time_limit_s"),
        ("wind:\n  from: 270\n", "wind.from", "from_deg"),
        ("sim:\n  rate: 120\n", "sim.rate", "rate_hz"),
        ("evaluation:\n  resolution: 1\n", "evaluation.resolution", "resolution_m"),
        ("origin:\n  lat: 50\n", "origin.lat", "lat_deg"),
        ("expect:\n  min_flown_cov: 0.9\n", "expect.min_flown_cov", "min_flown_coverage"),
    ],
)
def test_did_you_mean(typo: str, path: str, suggestion: str) -> None:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(MINIMAL + typo, source="t.yaml")
    line = 9 + typo.count("\n")  # MINIMAL has 9 lines; the typo is on the typo's last line
    assert str(info.value) == f"t.yaml:{line}: {path}: unknown key (did you mean {suggestion!r}?)"


# ----------------------------------------------------------------------------- the rest


def test_fov_gives_swath_with_tan_and_overlap() -> None:
    text = MINIMAL.replace("swath_m: 30", "fov_deg: 90\n  side_overlap: 0.25")
    scn = parse_scenario(text)
    # w = 2 h tan(fov/2) (1 - overlap) = 2 * 20 * 1 * 0.75 = 30 (sin would give 21.2)
    assert scn.mission.swath_m == pytest.approx(30.0, rel=1e-12)
    assert scn.camera.fov_x_rad == pytest.approx(math.pi / 2)
    assert scn.camera.fov_y_rad == pytest.approx(2 * math.atan(0.75))
    assert scn.camera.side_overlap == 0.25


def test_swath_with_overlap_derives_a_wider_fov() -> None:
    scn = parse_scenario(MINIMAL.replace("swath_m: 30", "swath_m: 30\n  side_overlap: 0.5"))
    assert scn.mission.swath_m == 30.0
    assert scn.camera.fov_x_rad == pytest.approx(2 * math.atan(30 / 20))  # 2 atan(w/(2h(1-o)))
    assert scn.camera.swath_m(20.0) == pytest.approx(30.0, rel=1e-12)


def test_every_section_with_values() -> None:
    text = MINIMAL.replace("swath_m: 30", "swath_m: 30\n  trigger_distance_m: 12\n") + (
        "name: full\nseed: 7\n"
        "planner:\n  direction: 90\n  solver: ortools\n  runs: 2\n  time_limit_s: 1.5\n"
        "  home: [-50, -50]\n  penalty_k: 2\n"
        "clearance:\n  horizontal_m: 3\n  vertical_m: 4\n"
        "sim:\n  rate_hz: 200\n  guidance_rate_hz: 50\n  timeout_s: null\n"
        "evaluation:\n  resolution_m: 1e0\n  altitude_band_m: 3\n  max_tilt_deg: 20\n"
        "origin:\n  lat_deg: -33.9\n  lon_deg: 151.2\n  alt_m: 30\n"
        "expect:\n  min_flown_coverage: 0.9\n  max_xtrack_rms_m: 2\n"
    )
    scn = parse_scenario(text)
    o = scn.mission.options
    assert o.direction == pytest.approx(math.pi / 2)
    assert (o.solver, o.runs, o.seed, o.time_limit_s) == ("ortools", 2, 7, 1.5)
    assert (o.home_xy, o.penalty_k, o.clearance_h_m, o.clearance_v_m) == ((-50, -50), 2, 3, 4)
    assert (scn.name, scn.seed) == ("full", 7)
    assert (scn.trigger_interval_s, scn.trigger_distance_m) == (None, 12.0)
    assert scn.sim == SimSpec(200, 50, None)
    assert scn.sim.timeout_for_s(1700.0, 17.0) == pytest.approx(360.0)
    assert scn.evaluation.resolution_m == 1.0  # YAML 1.1 reads 1e0 as a string; we take it
    assert scn.evaluation.max_tilt_rad == pytest.approx(math.radians(20))
    assert scn.origin.lat_rad == pytest.approx(math.radians(-33.9))
    assert scn.origin.alt_m == 30.0
    assert scn.expect == {"min_flown_coverage": 0.9, "max_xtrack_rms_m": 2.0}


def test_model_gives_defaults_and_scenario_may_be_stricter(aircraft_root: Path) -> None:
    text = "aircraft:\n  model: x8\n  max_dive_deg: 20\n" + "area:" + MINIMAL.split("area:", 1)[1]
    a = parse_scenario(text, aircraft_root=aircraft_root).mission.airframe
    assert a.turn_radius_m == 30.0
    assert a.max_climb_rad == pytest.approx(math.radians(30))
    assert a.max_dive_rad == pytest.approx(math.radians(20))
    assert a.cruise_airspeed_mps == 17.0


def test_without_model_airspeed_and_bank_have_documented_defaults() -> None:
    a = parse_scenario(MINIMAL).mission.airframe
    assert (a.cruise_airspeed_mps, a.bank_max_rad) == (17.0, pytest.approx(math.radians(45)))


def test_bad_limits_file_is_reported_in_that_file(tmp_path: Path) -> None:
    (tmp_path / "z1").mkdir()
    (tmp_path / "z1" / "limits.yaml").write_text("min_turn_radius_m: 30\nmax_clim_deg: 30\n")
    with pytest.raises(ScenarioError) as info:
        parse_scenario(
            "aircraft:\n  model: z1\n" + MINIMAL.split("\n", 1)[1], aircraft_root=tmp_path
        )
    limits = tmp_path / "z1" / "limits.yaml"
    assert str(info.value) == (
        f"{limits}:2: max_clim_deg: unknown key (did you mean 'max_climb_deg'?)"
    )


def test_symlinked_model_outside_the_aircraft_folder_is_refused(tmp_path: Path) -> None:
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "limits.yaml").write_text(X8_LIMITS)
    root = tmp_path / "aircraft"
    root.mkdir()
    (root / "evil").symlink_to(outside)
    with pytest.raises(ScenarioError, match=r"aircraft\.model: aircraft folder .* is outside"):
        parse_scenario("aircraft:\n  model: evil\n" + MINIMAL.split("\n", 1)[1], aircraft_root=root)


def test_model_without_limits_file(tmp_path: Path) -> None:
    (tmp_path / "x8").mkdir()
    with pytest.raises(ScenarioError, match=r"has no limits\.yaml"):
        parse_scenario(
            "aircraft:\n  model: x8\n" + MINIMAL.split("\n", 1)[1], aircraft_root=tmp_path
        )


def test_missing_file_and_folder_are_user_errors(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(tmp_path / "nope.yaml")
    assert str(info.value).startswith(f"{tmp_path / 'nope.yaml'}: cannot read")
    with pytest.raises(ScenarioError, match="is a folder"):
        load_scenario(tmp_path)


def test_names_and_paths(tmp_path: Path) -> None:
    scn = parse_scenario(MINIMAL)
    assert (scn.name, scn.path, scn.text) == ("scenario", None, MINIMAL)
    p = tmp_path / "field_7.yaml"
    p.write_text(MINIMAL)
    scn = load_scenario(p)
    assert (scn.name, scn.path) == ("field_7", p)


def test_planner_seed_defaults_to_the_top_level_seed() -> None:
    assert parse_scenario(MINIMAL + "seed: 9\n").mission.options.seed == 9
    assert parse_scenario(MINIMAL + "seed: 9\nplanner:\n  seed: 3\n").mission.options.seed == 3


def test_string_errors_from_parse_name_the_source() -> None:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(MINIMAL.replace("20", "'20'"))
    assert str(info.value).startswith("<string>:7: coverage_altitude_m: expected a number")


def test_syntax_error_names_the_unclosed_list() -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(BAD / "yaml_syntax.yaml")
    assert "',' or ']'" in str(info.value)
    assert "while parsing a flow sequence at line 7" in str(info.value)


def test_control_character_line_is_found_by_both_parsers(monkeypatch: pytest.MonkeyPatch) -> None:
    text = MINIMAL + "name: ééé\x01\n"
    for loader_cls in (getattr(yaml, "CSafeLoader", yaml.SafeLoader), yaml.SafeLoader):
        monkeypatch.setattr(strict_yaml, "LOADER", loader_cls)
        with pytest.raises(ScenarioError) as info:
            parse_scenario(text)
        assert str(info.value) == "<string>:10: not a text file (unacceptable character #x0001)"


def test_a_5000_vertex_field_is_accepted() -> None:
    t = np.linspace(0.0, 2.0 * np.pi, 5000, endpoint=False)
    ring = np.round(np.stack([1000 * np.cos(t), 1000 * np.sin(t)], axis=1), 6).tolist()
    text = MINIMAL.replace("[[0, 0], [500, 0], [500, 500], [0, 500]]", str(ring))
    assert len(parse_scenario(text).mission.field_xy) == 5000


@settings(max_examples=60, deadline=None)
@given(pts=st.lists(st.tuples(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4)), min_size=3, max_size=30))
def test_calipers_match_brute_force(pts: list[tuple[float, float]]) -> None:
    hull = MultiPoint(pts).convex_hull
    if not isinstance(hull, Polygon) or hull.area < 1.0:
        return
    q = np.asarray(hull.exterior.coords[:-1])
    if _signed_area(tuple(map(tuple, q))) < 0:
        q = q[::-1]
    width, diameter = calipers(q)
    e = np.roll(q, -1, axis=0) - q
    normal = np.stack([-e[:, 1], e[:, 0]], axis=1) / np.hypot(e[:, 0], e[:, 1])[:, None]
    proj = normal @ q.T
    assert width == pytest.approx((proj.max(axis=1) - proj.min(axis=1)).min(), rel=1e-9)
    brute = np.sqrt(((q[:, None, :] - q[None, :, :]) ** 2).sum(axis=-1)).max()
    assert diameter == pytest.approx(brute, rel=1e-9)


def _readme() -> str:
    return (REPO / "scenarios" / "README.md").read_text()


def test_the_readme_complete_example_loads(aircraft_root: Path) -> None:
    readme = _readme()
    block = readme.split("## A complete example", 1)[1].split("```yaml\n", 1)[1].split("```")[0]
    scn = parse_scenario(block, source="README.md", aircraft_root=aircraft_root)
    assert scn.mission.options.home_xy == (-100.0, -100.0)
    assert scn.mission.obstacles[0].name == "trees south"
    assert len(scn.expect) == 5
    assert scn.camera.fov_y_rad == pytest.approx(math.radians(58.7))


def test_the_readme_documents_every_key() -> None:
    readme = _readme()
    keys = set(schema.TOP_KEYS) | set(schema.AIRCRAFT_KEYS)
    keys |= set(schema.CAMERA_KEYS) | set(schema.PLANNER_KEYS)
    keys |= set(schema.OBSTACLE_KEYS) | set(schema.EXPECT_BOUNDS)
    keys |= set(LIMIT_KEYS) | set(schema.CLEARANCE_KEYS)
    keys |= set(schema.WIND_KEYS) | set(schema.SIM_KEYS)
    keys |= set(schema.EVAL_KEYS) | set(schema.ORIGIN_KEYS)
    keys |= set(schema.AREA_KEYS) | set(schema.HOLE_KEYS)
    keys |= set(schema.TERRAIN_KEYS)
    undocumented = sorted(k for k in keys if f"`{k}`" not in readme)
    assert undocumented == []


def test_key_errors_come_before_value_errors() -> None:
    # A self-intersecting field (line 6) and, later in the file, a misspelt key: the key is
    # reported. (Non-convex fields are allowed since issue 9.)
    text = MINIMAL.replace(
        "[[0, 0], [500, 0], [500, 500], [0, 500]]", "[[0, 0], [500, 500], [500, 0], [0, 500]]"
    )
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text + "wind:\n  speed: 3\n")
    assert str(info.value) == "<string>:11: wind.speed: unknown key (did you mean 'speed_mps'?)"
    with pytest.raises(ScenarioError, match="crosses or touches itself"):
        parse_scenario(text)


def test_min_coverage_defaults_to_099_and_the_thesis_pins_0() -> None:
    """planner.min_coverage (issue 21): 0.99 unless the scenario says; the thesis's
    reproductions pin 0 (penalty_k alone, eq. 4.7)."""
    assert parse_scenario(MINIMAL).mission.options.min_coverage == 0.99
    text = MINIMAL + "planner:\n  min_coverage: 0.5\n"
    assert parse_scenario(text).mission.options.min_coverage == 0.5
    root = Path(__file__).resolve().parents[3] / "scenarios" / "thesis"
    for base in sorted(root.glob("*.yaml")):
        head = base.read_text()
        if "\nbase:" in head or head.startswith("base:"):
            continue  # a sweep: its variants are its base's
        assert load_scenario(base).mission.options.min_coverage == 0.0, base.name
    with pytest.raises(UserError, match="min_coverage"):
        parse_scenario(MINIMAL + "planner:\n  min_coverage: 1.5\n")


def test_planner_end_is_a_landing_point_or_free() -> None:
    """planner.end (issue 21): [x, y] after a home, or free; a landing point needs a home."""
    o = parse_scenario(MINIMAL + "planner:\n  home: [-100, -100]\n  end: [600, 600]\n")
    assert o.mission.options.end_xy == (600.0, 600.0) and not o.mission.options.free_end
    o = parse_scenario(MINIMAL + "planner:\n  end: free\n").mission.options
    assert o.free_end and o.end_xy is None and o.has_depot
    with pytest.raises(UserError, match=r"planner\.home"):
        parse_scenario(MINIMAL + "planner:\n  end: [600, 600]\n")
    with pytest.raises(UserError, match="end"):
        parse_scenario(MINIMAL + "planner:\n  end: somewhere\n")


def test_start_time_is_utc_nanoseconds_with_a_fixed_default() -> None:
    from sim.log.flightlog import DEFAULT_START_TIME_NS

    base = "aircraft: {model: x8}\narea: {polygon: [[0, 0], [300, 0], [300, 140], [0, 140]]}\n"
    base += "coverage_altitude_m: 20\ncamera: {swath_m: 30}\n"
    assert parse_scenario(base).start_time_ns == DEFAULT_START_TIME_NS == 1_782_036_000 * 10**9
    # the same instant, unquoted (a YAML timestamp) or quoted, in UTC or in another zone
    for text in ("2026-06-21T12:00:00+02:00", '"2026-06-21T10:00:00Z"', "2026-06-21 10:00:00Z"):
        assert parse_scenario(base + f"start_time: {text}\n").start_time_ns == (
            DEFAULT_START_TIME_NS
        ), text
    got = parse_scenario(base + "start_time: 2026-06-21T10:00:00.25Z\n").start_time_ns
    assert got == DEFAULT_START_TIME_NS + 250_000_000


def test_guidance_rate_down_to_20_hz_dividing_the_sim_rate() -> None:
    """A slower guidance (more JSBSim steps per guidance step) may be asked down to 20 Hz."""
    for hz in (20, 24, 30, 40):
        scn = parse_scenario(MINIMAL + f"sim:\n  guidance_rate_hz: {hz}\n")
        assert scn.sim == SimSpec(120, hz, None)
    with pytest.raises(ScenarioError, match="guidance_rate_hz"):
        parse_scenario(MINIMAL + "sim:\n  rate_hz: 190\n  guidance_rate_hz: 19\n")
    with pytest.raises(ScenarioError, match="must divide"):
        parse_scenario(MINIMAL + "sim:\n  guidance_rate_hz: 25\n")
