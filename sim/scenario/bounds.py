"""Bounds a scenario is held to at load time, each with its reason: physical ranges of its
numbers, and an estimate of the work it asks for, checked before anything is allocated.

No paper or equation: limits and back-of-the-envelope arithmetic. The physical ranges (`RANGES`:
key -> (lowest, highest, reason)) are what a fixed-wing survey aircraft and its camera can be;
they are never lifted. The work estimate (`check_work`) bounds, from the field's bounding box
(diagonal D, area A), the swath w, the turn radius R and the run-in r:

- passes: D / w, at most `MAX_PASSES`;
- tour length: A / w + passes (pi R + 2 r), and its samples (length / planner.sample_step_m),
  at most `MAX_SAMPLES`;
- evaluation raster cells: A / evaluation.resolution_m^2, at most `MAX_RASTER_CELLS`;
- photos: length / trigger distance (or length / (airspeed x trigger interval)), at most
  `MAX_PHOTOS`;
- a planning wind at most `MAX_WIND_FRACTION` of the cruise airspeed (faster winds are refused
  by the physical range: the planner's trochoids fail the independent check from about 70 %).

Setting the environment variable ``SKYSWEEP_NO_WORK_LIMITS=1`` lifts the work estimate (not the
physical ranges), for those who mean it and have the memory and time (scenarios/README.md).
"""

from __future__ import annotations

import math
import os

__all__ = ["MAX_PASSES", "MAX_PHOTOS", "MAX_RASTER_CELLS", "MAX_SAMPLES", "RANGES", "check_work"]

WORK_LIMITS_ENV = "SKYSWEEP_NO_WORK_LIMITS"
MAX_PASSES = 5_000
MAX_SAMPLES = 20_000_000
MAX_RASTER_CELLS = 50_000_000
MAX_PHOTOS = 10_000_000
MAX_WIND_FRACTION = 0.65

# key -> (lowest, highest, reason); None: no bound on that side (the reader's own applies)
RANGES: dict[str, tuple[float | None, float | None, str]] = {
    "turn_radius_m": (None, 2_000.0, "a fixed-wing survey aircraft turns within 2 km"),
    "pull_up_radius_m": (None, 5_000.0, "a pull-up wider than 5 km never reaches its climb"),
    "cruise_airspeed_mps": (None, 100.0, "a survey aircraft flies below 100 m/s"),
    "coverage_altitude_m": (None, 5_000.0, "a survey camera is flown below 5 km"),
    "clearance": (None, 1_000.0, "a clearance beyond 1 km leaves no field to cover"),
    "run_in_m": (None, 2_000.0, "a straight beyond 2 km before each pass is no run-in"),
    "headland_margin_m": (None, 1_000.0, "a headland beyond 1 km leaves no field to cover"),
    "penalty_k": (
        None,
        1e6,
        "an exchange rate beyond a million metres per metre left uncovered "
        "is no trade-off, and the costs lose their precision",
    ),
    "runs": (None, 1_000, "each run is a full solve of the tour"),
    "time_limit_s": (None, 3_600.0, "a solver that needs more than an hour needs a smaller field"),
    "sample_step_m": (0.01, 50.0, "the planner samples between 1 cm and 50 m"),
    "resolution_m": (0.01, 100.0, "the coverage raster's cells are between 1 cm and 100 m"),
    "trigger_interval_s": (0.05, 3_600.0, "a camera fires at most 20 times a second"),
    "trigger_distance_m": (0.1, 10_000.0, "photos at least 10 cm apart"),
    "swath_m": (0.1, 10_000.0, "a swath between 10 cm and 10 km"),
    "rate_hz": (
        None,
        1_000,
        "JSBSim flies the aircraft at 120 Hz: the demo's flight takes 10 s at 1 kHz, weeks at "
        "1 GHz",
    ),
    "timeout_s": (None, 86_400.0, "no survey flight lasts a day"),
}


def bounds_of(key: str) -> dict[str, object]:
    """The keyword argument `limits` of `StrictMap.number` for `RANGES[key]`."""
    return {"limits": RANGES[key]}


def work_limits_on() -> bool:
    return os.environ.get(WORK_LIMITS_ENV, "") not in ("1", "true", "yes")


def check_work(
    bbox_wh_m: tuple[float, float],
    swath_m: float,
    turn_radius_m: float,
    run_in_m: float,
    sample_step_m: float,
    resolution_m: float,
    photo_spacing_m: float,
) -> tuple[str, str] | None:
    """The first work estimate over its limit, as (what to change, the message), else None
    (module doc); `photo_spacing_m` is the distance flown between photos."""
    if not work_limits_on():
        return None
    w, h = bbox_wh_m
    diag, area = math.hypot(w, h), max(w * h, 1.0)
    lift = f"; set {WORK_LIMITS_ENV}=1 to lift the limit"
    passes = diag / swath_m
    if passes > MAX_PASSES:
        return "swath", (
            f"a swath of {swath_m:.4g} m across a field of {diag:.4g} m is about {passes:.3g} "
            f"passes, more than the limit of {MAX_PASSES}{lift}"
        )
    length = area / swath_m + passes * (math.pi * turn_radius_m + 2.0 * run_in_m)
    samples = length / sample_step_m
    if samples > MAX_SAMPLES:
        return "sample_step_m", (
            f"a tour of about {length:.3g} m sampled every {sample_step_m:.4g} m is "
            f"{samples:.3g} samples, more than the limit of {MAX_SAMPLES}{lift}"
        )
    cells = area / resolution_m**2
    if cells > MAX_RASTER_CELLS:
        return "resolution_m", (
            f"a field of {w:.4g} m x {h:.4g} m at {resolution_m:.4g} m cells is {cells:.3g} "
            f"raster cells, more than the limit of {MAX_RASTER_CELLS}{lift}"
        )
    photos = length / photo_spacing_m
    if photos > MAX_PHOTOS:
        return "trigger", (
            f"a tour of about {length:.3g} m with a photo every {photo_spacing_m:.4g} m is "
            f"{photos:.3g} photos, more than the limit of {MAX_PHOTOS}{lift}"
        )
    return None
