"""reports/terrain.md: surveys over hills, planned and flown (issue 25's scenario set).

The set, `scenarios/terrain/` (written by `--make-scenarios`, deterministic): a 600 m x 500 m
field 300 m above sea level at the origin (50.0771 N, 14.4178 E) on a 1 % slope rising to the
east, with
- hill25, hill45, hill70: a Gaussian hill of 25, 45 or 70 m (sigma 140 m) at the field's centre,
  hill45 with a second one of 20 m (sigma 80 m) at (470, 390);
- ridge: a 40 m ridge running north-south through the field (sigma 90 m across it);
each in calm air and in a 5 m/s wind from the west (across the ridge; planned in that wind:
the cellular planner's air-relative trochoidal turns, climb limits and camera tilt on the
air-relative flight-path angle, `planner.methods.cells_maneuvers`; hill70 with
`planner.min_coverage: 0.9`: its climbs steeper than 12.75 deg pitch the camera beyond its
15 deg tilt limit, in calm air 8 % of the passes' length). The terrain files are
lon/lat GeoTIFFs (EPSG:4326, about 10 m pixels, `sim.geo.geotiff.write_geotiff`) of
z(x, y) = 300 + 0.01 x + the hills, x and y the ENU metres at the origin.

Every scenario is planned (the profile lifted onto the terrain within the climb and dive
limits, `planner.curves.lift`), flown in JSBSim over the same terrain by the harness, and
evaluated with the camera's rays cast onto the terrain. Per scenario: planned and flown
coverage; the altitude error on the passes (flown against the planned profile, RMS); the time on
the passes out of the evaluator's altitude band (the height above the ground under the aircraft
more than `evaluation.altitude_band_m` from the coverage altitude); the lowest height above the
ground flown; the planning time.

    .venv/bin/python -m sim.studies.terrain [--make-scenarios] [--out reports/terrain.md]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

SET_DIR = Path("scenarios/terrain")
ORIGIN = (50.0771, 14.4178, 300.0)
FIELD = [[0, 0], [600, 0], [600, 500], [0, 500]]
SLOPE = 0.01
PIXEL_M = 10.0
EXTENT_M = ((-700.0, 1300.0), (-700.0, 1200.0))  # x, y of the raster in ENU metres
TERRAINS = {
    "hill25": [(25.0, 300.0, 250.0, 140.0)],
    "hill45": [(45.0, 300.0, 250.0, 140.0), (20.0, 470.0, 390.0, 80.0)],
    "hill70": [(70.0, 300.0, 250.0, 140.0)],
}
RIDGE = (40.0, 300.0, 90.0)  # height, x of the crest, sigma across it
WINDS = {"calm": 0.0, "wind5": 5.0}


def terrain_height_m(name: str, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """The set's terrain `name` above sea level at ENU (x, y) (module docstring)."""
    z = ORIGIN[2] + SLOPE * x_m
    if name == "ridge":
        h, xc, sig = RIDGE
        return z + h * np.exp(-((x_m - xc) ** 2) / (2.0 * sig * sig))
    for h, xc, yc, sig in TERRAINS[name]:
        z = z + h * np.exp(-((x_m - xc) ** 2 + (y_m - yc) ** 2) / (2.0 * sig * sig))
    return z


SCENARIO = """# Issue 25's terrain set (sim.studies.terrain, written by --make-scenarios): a 600 m x
# 500 m field over {title}, {wind_text}. Demo camera, passes 20 m above the ground.
name: terrain-{name}-{wind}
seed: 1
aircraft:
  model: x8
  turn_radius_m: 40
  max_climb_deg: 30
  max_dive_deg: 30
area:
  polygon: {field}
coverage_altitude_m: 20
camera:
  fov_deg: 79.6111
  side_overlap: 0.1
planner:
  direction: auto
  run_in_m: 15{planner_extra}
terrain:
  file: {name}.tif
origin:
  lat_deg: {lat}
  lon_deg: {lon}
  alt_m: {alt:g}
wind:
  speed_mps: {speed:g}
  from_deg: 270
  turbulence: none
"""

TITLES = {
    "hill25": "a 25 m hill",
    "hill45": "a 45 m hill and a 20 m one",
    "hill70": "a 70 m hill",
    "ridge": "a 40 m north-south ridge",
}


def make_scenarios(out: Path = SET_DIR) -> list[Path]:
    """Write the GeoTIFFs and scenario files of the set into `out`; returns the scenarios."""
    from sim.geo.geodesy import enu_to_geodetic, geodetic_to_enu
    from sim.geo.geotiff import write_geotiff

    out.mkdir(parents=True, exist_ok=True)
    (x0, x1), (y0, y1) = EXTENT_M
    lat_n, lon_w, _ = enu_to_geodetic(np.array([x0]), np.array([y1]), np.array([0.0]), ORIGIN)
    lat_s, lon_e, _ = enu_to_geodetic(np.array([x1]), np.array([y0]), np.array([0.0]), ORIGIN)
    nx = math.ceil((x1 - x0) / PIXEL_M)
    ny = math.ceil((y1 - y0) / PIXEL_M)
    dlon = float(lon_e[0] - lon_w[0]) / nx
    dlat = float(lat_n[0] - lat_s[0]) / ny
    lon = float(lon_w[0]) + dlon * (np.arange(nx) + 0.5)
    lat = float(lat_n[0]) - dlat * (np.arange(ny) + 0.5)
    glon, glat = np.meshgrid(lon, lat)
    ex, ny_m, _ = geodetic_to_enu(glat.ravel(), glon.ravel(), np.zeros(glat.size), ORIGIN)
    scenarios = []
    for name in (*TERRAINS, "ridge"):
        z = terrain_height_m(name, np.asarray(ex), np.asarray(ny_m)).reshape(glat.shape)
        write_geotiff(out / f"{name}.tif", z, float(lon_w[0]), float(lat_n[0]), dlon, dlat)
        for wind, speed in WINDS.items():
            extra = ""
            if name == "hill70":
                extra += (
                    "\n  # its climbs steeper than 12.75 deg pitch (through the air) the camera"
                    "\n  # beyond its 15 deg tilt limit: the default 0.99 is refused with that"
                    "\n  # reason\n  min_coverage: 0.9"
                )
            text = SCENARIO.format(
                planner_extra=extra,
                title=TITLES[name],
                wind_text="calm air" if speed == 0 else f"a {speed:g} m/s wind from the west",
                name=name,
                wind=wind,
                field=FIELD,
                lat=ORIGIN[0],
                lon=ORIGIN[1],
                alt=ORIGIN[2],
                speed=speed,
            )
            path = out / f"{name}-{wind}.yaml"
            path.write_text(text)
            scenarios.append(path)
    return scenarios


def study_scenario(path: Path) -> dict:
    """Plan, fly and evaluate one scenario of the set (module docstring)."""
    from sim.errors import UserError
    from sim.pipeline import evaluate_run, fly_trajectory, make_plan
    from sim.scenario import load_scenario

    scn = load_scenario(path)
    t0 = time.perf_counter()
    try:
        p = make_plan(scn)
    except UserError as e:  # a plan the planner cannot make, or the check refuses
        return {"status": "not planned", "reason": str(e).split(": ", 1)[-1]}
    plan_s = time.perf_counter() - t0
    flight = fly_trajectory(scn, p.trajectory, progress=False)
    run = evaluate_run(scn, p, flight)
    m = run.metrics()
    log = flight.log
    kinds = np.array([p.trajectory.primitives[int(i)].kind for i in log.primitive])
    on_pass = kinds == "cover"
    band = scn.evaluation.altitude_band_m
    agl = np.asarray(log.alt_agl_m)
    out_of_band = np.abs(agl[on_pass] - scn.mission.coverage_alt_m) > band
    return {
        "status": m["flown"]["status"],
        "planned": m["planned"]["coverage"],
        "flown": m["flown"].get("coverage"),
        "alt_err_rms_m": m["flown"]["segments"]["alt_err_rms_m"],
        "out_of_band": float(np.mean(out_of_band)) if out_of_band.size else 0.0,
        "min_agl_m": float(np.min(agl)) if agl.size else None,
        "plan_s": plan_s,
        "band_m": band,
    }


def render(rows: dict[str, dict]) -> str:
    lines = [
        "# Surveys over hills: planned and flown",
        "",
        "Generated by `.venv/bin/python -m sim.studies.terrain` (the scenarios by "
        "`--make-scenarios`; module docstring). Harness flights in JSBSim over the scenario's "
        "terrain; the camera's rays cast onto it. *Altitude error*: flown against the planned "
        "profile on the passes (RMS). *Out of band*: the share of the time on the passes "
        "with the height above the ground more than the evaluator's band from the coverage "
        "altitude. *Planning*: wall time of the plan on this machine (2 cores, shared).",
        "",
        "| scenario | status | planned | flown | altitude error on passes | out of band "
        "| lowest above ground | planning |",
        "|---|---|---|---|---|---|---|---|",
    ]
    refused = []
    for name, r in rows.items():
        if r["status"] == "not planned":
            lines.append(f"| {name} | not planned | – | – | – | – | – | – |")
            refused.append(f"- {name}: {r['reason']}")
            continue
        flown = "–" if r["flown"] is None else f"{100 * r['flown']:.2f} %"
        lines.append(
            f"| {name} | {r['status']} | {100 * r['planned']:.2f} % | {flown} | "
            f"{r['alt_err_rms_m']:.2f} m | {100 * r['out_of_band']:.1f} % (band "
            f"{r['band_m']:g} m) | {r['min_agl_m']:.1f} m | {r['plan_s']:.1f} s |"
        )
    lines.append("")
    if refused:
        lines += ["Not planned (the plan failed the independent check):", "", *refused, ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--make-scenarios", action="store_true", help="(re)write scenarios/terrain/")
    ap.add_argument("--out", default="reports/terrain.md")
    args = ap.parse_args(argv)
    if args.make_scenarios:
        for path in make_scenarios():
            print(f"wrote {path}", file=sys.stderr)
    paths = sorted(SET_DIR.glob("*.yaml"))
    if not paths:
        print(f"no scenarios in {SET_DIR}: run with --make-scenarios", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    rows = {}
    for path in paths:
        print(f"{path} ...", file=sys.stderr, flush=True)
        rows[path.stem] = study_scenario(path)
    from sim.atomic import write_text

    write_text(args.out, render(rows))
    print(f"wrote {args.out} in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
