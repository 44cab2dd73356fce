"""The aircraft of a scenario: ``aircraft:`` read against the model's ``limits.yaml``.

``aircraft.model`` names a folder under the aircraft root (default `sim.paths.AIRCRAFT_ROOT`,
the repository's ``aircraft/``); its ``limits.yaml`` gives the defaults of the airframe's values and
the limits they must keep (turn radius at least the model's, climb, dive and bank at most its,
airspeed above its stall speed). The result is the planner's `planner.mission.Airframe`
(degrees in the YAML, radians inside). No equation is implemented here.
"""

from __future__ import annotations

import difflib
import math
import re
from pathlib import Path
from typing import Any

from planner.curves.load_factor import pull_up_radius_within_load_m, stall_margin, turn_load_g
from planner.mission import Airframe
from sim.scenario.bounds import bounds_of as _b
from sim.scenario.keys import AIRCRAFT_KEYS
from sim.scenario.strict_yaml import (
    REQUIRED,
    Ctx,
    StrictMap,
    compose,
    fmt_number,
    node_line,
    read_text,
)

__all__ = ["LIMIT_KEYS", "STALL_MARGIN", "read_aircraft"]

# The airspeed stays at least this many times the stall speed at the load-factor limit
# (V >= 1.2 V_s sqrt(n_max)), the margin aircraft/x8/limits.yaml's load_factor_max is set by.
STALL_MARGIN = 1.2


# The keys of an aircraft model's limits.yaml (besides `measured:`, informative only).
LIMIT_KEYS = (
    "cruise_airspeed_mps",
    "min_turn_radius_m",
    "max_climb_deg",
    "max_dive_deg",
    "bank_max_deg",
    "stall_speed_mps",
    "min_pull_up_radius_m",
    "cruise_pitch_deg",
    "load_factor_max",
    "roll_rate_max_deg_s",
)
_MODEL_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.\-]*")


def _load_limits(
    ctx: Ctx, model: str, line: int, key: str, root: Path
) -> tuple[Path, dict[str, float], str]:
    """Find aircraft/<model>/limits.yaml (inside `root`) and read its numbers."""
    if not _MODEL_NAME.fullmatch(model) or ".." in model:
        raise ctx.error(
            line, key, f"{model!r} is not a plain folder name (no path separators, no '..')"
        )
    root_resolved = root.resolve()
    folder = (root / model).resolve()
    if not folder.is_relative_to(root_resolved) or folder == root_resolved:
        raise ctx.error(line, key, f"aircraft folder {folder} is outside {root_resolved}")
    if not folder.is_dir():
        known = sorted(p.name for p in root.iterdir() if p.is_dir()) if root.is_dir() else []
        close = difflib.get_close_matches(model, known, n=1, cutoff=0.6)
        hint = (
            f" (did you mean {close[0]!r}?)"
            if close
            else (f" (available: {', '.join(known)})" if known else "")
        )
        raise ctx.error(line, key, f"no aircraft folder {model!r} in {root}{hint}")
    limits_path = folder / "limits.yaml"
    if not limits_path.is_file():
        raise ctx.error(line, key, f"aircraft {model!r} has no limits.yaml in {folder}")
    text = read_text(limits_path, str(limits_path))
    lctx = Ctx(str(limits_path))
    top = compose(lctx, text)
    # `measured:` holds figures the model tests pin; informative, not planner inputs.
    m = StrictMap(lctx, top, "", node_line(top), (*LIMIT_KEYS, "measured"))
    limits: dict[str, float] = {}
    bounds: dict[str, dict[str, float]] = {
        "cruise_airspeed_mps": {"gt": 0.0},
        "min_turn_radius_m": {"gt": 0.0},
        "max_climb_deg": {"gt": 0.0, "lt": 90.0},
        "max_dive_deg": {"gt": 0.0, "lt": 90.0},
        "bank_max_deg": {"gt": 0.0, "lt": 90.0},
        "stall_speed_mps": {"gt": 0.0},
        "min_pull_up_radius_m": {"ge": 0.0},
        "cruise_pitch_deg": {"gt": -30.0, "lt": 30.0},
        "load_factor_max": {"gt": 1.0, "le": 10.0},
        "roll_rate_max_deg_s": {"gt": 0.0, "le": 720.0},
    }
    for k in LIMIT_KEYS:
        if m.has(k):
            limits[k] = m.number(k, **bounds[k])
    return folder, limits, str(limits_path)


def read_aircraft(ctx: Ctx, top: StrictMap, root: Path) -> tuple[Airframe, str | None, Path | None]:
    """`aircraft:` as an `Airframe`, with its model's name and folder (None without a model);
    values default to the model's limits.yaml and must keep its limits."""
    a = top.mapping("aircraft", AIRCRAFT_KEYS)
    model = a.string("model", None)
    folder: Path | None = None
    limits: dict[str, float] = {}
    lsrc = ""
    if model is not None:
        folder, limits, lsrc = _load_limits(ctx, model, a.line_of("model"), a.sub("model"), root)
    from_model = f"required: the aircraft model {model!r} does not give it" if model else "required"

    def value(key: str, limit_key: str, fallback: Any, **bounds: Any) -> float:
        default = limits.get(limit_key, fallback)
        if default is REQUIRED and not a.has(key):
            raise a.missing(key, from_model)
        return a.number(key, default, **bounds)

    radius = value(
        "turn_radius_m", "min_turn_radius_m", REQUIRED, unit="m", gt=0.0, **_b("turn_radius_m")
    )
    climb = value("max_climb_deg", "max_climb_deg", REQUIRED, unit="deg", gt=0.0, lt=90.0)
    dive = value("max_dive_deg", "max_dive_deg", REQUIRED, unit="deg", gt=0.0, lt=90.0)
    airspeed = value(
        "cruise_airspeed_mps",
        "cruise_airspeed_mps",
        17.0,
        unit="m/s",
        gt=0.0,
        **_b("cruise_airspeed_mps"),
    )
    bank = value("bank_max_deg", "bank_max_deg", 45.0, unit="deg", gt=0.0, lt=90.0)
    pull_up = value(
        "pull_up_radius_m", "min_pull_up_radius_m", 0.0, unit="m", ge=0.0, **_b("pull_up_radius_m")
    )
    pitch0 = value("cruise_pitch_deg", "cruise_pitch_deg", 0.0, unit="deg", gt=-30.0, lt=30.0)
    n_max = value("load_factor_max", "load_factor_max", 0.0, unit="g", ge=0.0, le=10.0)

    def over(key: str, got: float, lim_key: str, word: str, unit: str) -> None:
        raise ctx.error(
            a.line_of(key),
            a.sub(key),
            f"{fmt_number(got)} {unit} is {word} the {model} model's {lim_key} "
            f"{fmt_number(limits[lim_key])} {unit} ({lsrc})",
        )

    if "min_turn_radius_m" in limits and radius < limits["min_turn_radius_m"]:
        over("turn_radius_m", radius, "min_turn_radius_m", "below", "m")
    if "max_climb_deg" in limits and climb > limits["max_climb_deg"]:
        over("max_climb_deg", climb, "max_climb_deg", "above", "deg")
    if "max_dive_deg" in limits and dive > limits["max_dive_deg"]:
        over("max_dive_deg", dive, "max_dive_deg", "above", "deg")
    if "bank_max_deg" in limits and bank > limits["bank_max_deg"]:
        over("bank_max_deg", bank, "bank_max_deg", "above", "deg")
    if "stall_speed_mps" in limits and airspeed <= limits["stall_speed_mps"]:
        over("cruise_airspeed_mps", airspeed, "stall_speed_mps", "at or below", "m/s")
    if pull_up > 0.0 and pull_up < limits.get("min_pull_up_radius_m", 0.0):
        over("pull_up_radius_m", pull_up, "min_pull_up_radius_m", "below", "m")
    if "load_factor_max" in limits and n_max > limits["load_factor_max"]:
        over("load_factor_max", n_max, "load_factor_max", "above", "g")
    if n_max > 0.0:
        pull_up = _pull_up_within_load(ctx, a, limits, airspeed, radius, pull_up, n_max)
    # the roll rate is the model's (not overridable): the sharpness of continuous-curvature turns
    roll_rate = limits.get("roll_rate_max_deg_s")
    extra = {} if roll_rate is None else {"roll_rate_max_rad_s": math.radians(roll_rate)}
    airframe = Airframe(
        turn_radius_m=radius,
        max_climb_rad=math.radians(climb),
        max_dive_rad=math.radians(dive),
        cruise_airspeed_mps=airspeed,
        bank_max_rad=math.radians(bank),
        pull_up_radius_m=pull_up,
        cruise_pitch_rad=math.radians(pitch0),
        load_factor_max=n_max,
        **extra,
    )
    return airframe, model, folder


def _pull_up_within_load(
    ctx: Ctx,
    a: StrictMap,
    limits: dict[str, float],
    airspeed: float,
    radius: float,
    pull_up: float,
    n_max: float,
) -> float:
    """The pull-up radius, raised to what a pull-up in the tightest turn needs to stay within
    `n_max` (`pull_up_radius_within_load_m`) when the scenario did not set it; one line naming
    the numbers when the turn alone exceeds the limit, when the stall margin at that load is
    below `STALL_MARGIN`, or when a `pull_up_radius_m` the scenario set is too tight."""
    named = ("load_factor_max", "turn_radius_m", "cruise_airspeed_mps")
    key = next((k for k in named if a.has(k)), "model")
    n_turn = math.hypot(1.0, turn_load_g(airspeed, radius))
    if n_turn >= n_max:
        raise ctx.error(
            a.line_of(key),
            a.sub(key),
            f"a level turn of {fmt_number(radius)} m at {fmt_number(airspeed)} m/s needs "
            f"{n_turn:.3g} g, at or above load_factor_max {fmt_number(n_max)} g",
        )
    stall = limits.get("stall_speed_mps")
    if stall is not None and stall_margin(airspeed, stall, n_max) < STALL_MARGIN:
        raise ctx.error(
            a.line_of(key),
            a.sub(key),
            f"at load_factor_max {fmt_number(n_max)} g the stall speed is "
            f"{stall * math.sqrt(n_max):.3g} m/s, less than {STALL_MARGIN:g} times below the "
            f"{fmt_number(airspeed)} m/s airspeed",
        )
    if pull_up == 0.0:
        return pull_up  # the thesis's sharp profile: no pull-up radius to keep
    need = math.ceil(pull_up_radius_within_load_m(airspeed, radius, n_max) * 10.0) / 10.0
    if pull_up >= need:
        return pull_up
    if a.has("pull_up_radius_m"):
        raise ctx.error(
            a.line_of("pull_up_radius_m"),
            a.sub("pull_up_radius_m"),
            f"a pull-up of {fmt_number(pull_up)} m in a {fmt_number(radius)} m turn at "
            f"{fmt_number(airspeed)} m/s exceeds load_factor_max {fmt_number(n_max)} g: it "
            f"needs at least {fmt_number(need)} m",
        )
    return need
