"""plan.json as an untrusted document: the strict reading every command does before using one.

A plan.json may be stale, truncated, edited by hand or written by something else; Python's json
reads NaN, Infinity and 1e999 without complaint. `check_plan_document` refuses, with one line
naming the file and the item (``runs/demo/plan.json: primitive 12: x0_m is NaN``):

- a number that is not finite (NaN, Infinity, or a literal that overflows a double), anywhere;
- sizes beyond the documented limits (`MAX_PRIMITIVES`, `MAX_PROFILE_KNOTS`,
  `MAX_TRAJECTORY_SAMPLES`; the file itself is at most `MAX_PLAN_BYTES`, read with the bound
  applied: `sim.inputs.read_bounded`);
- a primitive that is not ``[x0_m, y0_m, yaw0_rad, length_m, curvature_1pm, kind, index]``
  (plans of continuous-curvature turns, ``"turns": "continuous"``, add ``sharpness_1pm2``,
  the curvature's change per metre, as an eighth item) with a known `kind` (`KINDS`), an
  integer `index` >= -1, a length in [0, `MAX_LENGTH_M`], a start within `MAX_COORD_M` of the
  origin, a clothoid's heading sweep (|k0| L + |sharpness| L^2 / 2) within
  `MAX_CLOTHOID_SWEEP_RAD` (its positions are integrated in panels of a radian: an edited
  sharpness of 1e6 would take hours) and, in still air, a curvature (at both ends) within the
  plan's own ``1 / turn_radius_m`` (in a planning wind the ground track of a turn is tighter
  than the air's: the independent check measures it, `sim.evaluate.plan_check`);
- a track (the primitives' total length) longer than `MAX_TRACK_M`: the independent check
  samples it every 0.1 m and the exports chord its turns on a 0.1 m grid, so one length edited
  to 9,900 km took 13-15 GB of memory and a minute before the plan was refused;
- a gap between consecutive primitives: the end of one (the constant-curvature end pose of
  `planner.curves.trajectory.Primitive.end_pose`, a clothoid's by
  `planner.curves.clothoid.clothoid_xy`) more than `CONTINUITY_TOL_M` from the start
  of the next (the heading is the independent check's: the reference methods' sharp corners
  keep the position and turn on the spot, by design);
- an altitude profile whose knots `s_m` decrease, do not start at 0 or end at the primitives'
  total length (within `CONTINUITY_TOL_M` and 1e-6 of it), or whose altitudes `z_m` leave
  [-`MAX_ABS_ALT_M`, `MAX_ABS_ALT_M`];
- trajectory samples that are not [x, y, z] within the same bounds;
- the items besides the track that commands read, where present: `turn_radius_m` not a
  positive number, `wind_enu_mps` not [east, north] m/s within `MAX_WIND_MPS`, `closed` not a
  boolean, a covering segment (`segments`: the map's and the scene's yellow lines) without
  its `start` and `end` as [x, y, z] within the bounds above.

What remains is the flyability of the plan against the scenario's limits and obstacles, the
independent check's job (`sim.plan_trust` runs it on a document that passed this one).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from reprlib import repr as short  # a long list or text cut short in a message
from typing import Any

import numpy as np

from planner.curves.clothoid import clothoid_xy

__all__ = [
    "CONTINUITY_TOL_M",
    "KINDS",
    "MAX_ABS_ALT_M",
    "MAX_CLOTHOID_SWEEP_RAD",
    "MAX_COORD_M",
    "MAX_LENGTH_M",
    "MAX_PLAN_BYTES",
    "MAX_PRIMITIVES",
    "MAX_PROFILE_KNOTS",
    "MAX_TRACK_M",
    "MAX_TRAJECTORY_SAMPLES",
    "MAX_WIND_MPS",
    "PlanDocumentError",
    "check_plan_document",
    "loads_plan",
    "track_length_problem",
]

KINDS = ("cover", "maneuver")
PRIMITIVE_FIELDS = ("x0_m", "y0_m", "yaw0_rad", "length_m", "curvature_1pm", "kind", "index")
TURNS = ("dubins", "continuous")
MAX_PLAN_BYTES = 200_000_000
MAX_PRIMITIVES = 1_000_000
MAX_PROFILE_KNOTS = 5_000_000
MAX_TRAJECTORY_SAMPLES = 5_000_000
MAX_COORD_M = 1_000_000.0  # 1,000 km from the origin: far beyond any field the loader accepts
MAX_LENGTH_M = 10_000_000.0
MAX_TRACK_M = 2_000_000.0  # 2,000 km: more than any fixed-wing survey aircraft flies on a tour
MAX_ABS_ALT_M = 20_000.0
MAX_CLOTHOID_SWEEP_RAD = 100.0  # a continuous turn's ramps sweep a few radians (the demo: 0.6)
MAX_WIND_MPS = 100.0  # a plan's planning wind: the loader takes at most 65 % of the cruise airspeed
CONTINUITY_TOL_M = 0.01
_CURVATURE_REL_TOL = 1e-6
_BIG_LISTS = ("primitives", "altitude_profile", "trajectory")


class PlanDocumentError(ValueError):
    """What is wrong with a plan document and where (``primitive 12: x0_m is NaN``)."""


class _NonFinite(float):
    """A NaN or Infinity literal, kept (as a float) so that its place can be named."""


def loads_plan(text: str) -> Any:
    """The JSON of `text` with NaN / Infinity literals refused by `check_plan_document` (they
    are read as `_NonFinite`, a float, so that the item can be named)."""
    return json.loads(text, parse_constant=lambda c: _NonFinite(float(c)))


def _bad_number(v: Any) -> str | None:
    """Why `v` is not a finite number (None: it is one, or not a number at all)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    if isinstance(v, float) and not math.isfinite(v):
        return "is NaN" if math.isnan(v) else f"is {'-' if v < 0 else ''}Infinity"
    return None


def _walk(v: Any, where: str) -> None:
    """The first non-finite number below `v` (the big lists are checked as arrays)."""
    bad = _bad_number(v)
    if bad:
        raise PlanDocumentError(f"{where} {bad}")
    if isinstance(v, dict):
        for k, x in v.items():
            if where or k not in _BIG_LISTS:
                _walk(x, f"{where}.{k}" if where else str(k))
    elif isinstance(v, list):
        for i, x in enumerate(v):
            _walk(x, f"{where}[{i}]")


def check_plan_document(doc: Any) -> None:
    """Raise `PlanDocumentError` for the first thing wrong with plan document `doc` (module
    doc); return None for a document the commands may use."""
    if not isinstance(doc, dict):
        raise PlanDocumentError("not a JSON object")
    _walk(doc, "")
    prims = doc.get("primitives")
    if not isinstance(prims, list) or not prims:
        raise PlanDocumentError("primitives: missing or empty")
    _at_most(prims, "primitives", "of them", MAX_PRIMITIVES)
    turns = doc.get("turns", "dubins")
    if turns not in TURNS:
        raise PlanDocumentError(f"turns: {turns!r} is not one of {', '.join(TURNS)}")
    table = _primitive_table(prims, 8 if turns == "continuous" else 7)
    radius, wind = _check_radius_wind(doc)
    if radius is not None and wind == (0.0, 0.0):  # still air
        _check_curvature(table, radius)
    total_m = _check_continuity(table)
    if problem := track_length_problem(total_m):
        raise PlanDocumentError(f"primitives: {problem}")
    _check_profile(doc.get("altitude_profile"), total_m)
    _check_samples(doc.get("trajectory"))
    closed = doc.get("closed", False)
    if not isinstance(closed, bool):
        raise PlanDocumentError(f"closed: {short(closed)} is not true or false")
    _check_segments(doc.get("segments"))


def track_length_problem(length_m: float) -> str | None:
    """Why a track of `length_m` is more than a plan.json may hold (`MAX_TRACK_M`), or None:
    `fly` and `export` refuse such a plan on reading it, `plan` and `run` before writing it."""
    if length_m <= MAX_TRACK_M:
        return None
    return (
        f"a track of {length_m / 1000.0:.6g} km, more than the limit of "
        f"{MAX_TRACK_M / 1000.0:g} km (longer than any survey flight)"
    )


def _at_most(items: list, where: str, unit: str, limit: int) -> None:
    """Refuse a list of more than `limit` items ("trajectory: 6000000 samples, more than the
    limit of 5000000")."""
    if len(items) > limit:
        raise PlanDocumentError(f"{where}: {len(items)} {unit}, more than the limit of {limit}")


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_radius_wind(doc: dict) -> tuple[float | None, tuple[float, float]]:
    """The plan's turn radius (None: it records none) and planning wind (still air when it
    records none), each refused when it is there and is not what commands can use."""
    radius = doc.get("turn_radius_m")
    if radius is not None and not (_is_number(radius) and radius > 0):
        raise PlanDocumentError(f"turn_radius_m: {short(radius)} is not a positive number")
    radius = None if radius is None else float(radius)
    wind = doc.get("wind_enu_mps")
    if wind is None:
        return radius, (0.0, 0.0)
    if not (isinstance(wind, list) and len(wind) == 2 and all(_is_number(v) for v in wind)):
        raise PlanDocumentError(f"wind_enu_mps: {short(wind)} is not [east, north] in m/s")
    east, north = float(wind[0]), float(wind[1])
    if math.hypot(east, north) > MAX_WIND_MPS:
        raise PlanDocumentError(
            f"wind_enu_mps: {math.hypot(east, north):g} m/s is more than {MAX_WIND_MPS:g} m/s"
        )
    return radius, (east, north)


def _check_segments(segs: Any) -> None:
    """The covering segments, where the plan lists them: objects with `start` and `end` points
    [x, y, z] within `MAX_COORD_M` and `MAX_ABS_ALT_M` (their other items are not read)."""
    if segs is None:
        return
    if not isinstance(segs, list):
        raise PlanDocumentError("segments: not a list of {start, end} objects")
    _at_most(segs, "segments", "of them", MAX_PRIMITIVES)
    for i, seg in enumerate(segs):
        if not isinstance(seg, dict):
            raise PlanDocumentError(f"segments[{i}]: not an object with start and end")
        for end in ("start", "end"):
            p = seg.get(end)
            if not (isinstance(p, list) and len(p) == 3 and all(_is_number(v) for v in p)):
                raise PlanDocumentError(f"segments[{i}].{end}: {short(p)} is not [x, y, z] in m")
            if max(abs(p[0]), abs(p[1])) > MAX_COORD_M or abs(p[2]) > MAX_ABS_ALT_M:
                raise PlanDocumentError(
                    f"segments[{i}].{end}: {p} m is more than {MAX_COORD_M:g} m from the "
                    f"origin or outside +-{MAX_ABS_ALT_M:g} m"
                )


def _primitive_table(prims: list, n_fields: int = 7) -> np.ndarray:
    """The primitives' numbers as rows (x0, y0, yaw0, length, curvature, sharpness), every item
    checked; `n_fields` 8: each has its sharpness as the eighth item (else it is 0)."""
    rows = []
    names = PRIMITIVE_FIELDS + (("sharpness_1pm2",) if n_fields == 8 else ())
    for i, p in enumerate(prims):
        if not isinstance(p, list) or len(p) != n_fields:
            raise PlanDocumentError(f"primitive {i}: not a list of {', '.join(names)}")
        sharp = 0.0
        if n_fields == 8:
            bad = _bad_number(p[7])
            if bad or isinstance(p[7], bool) or not isinstance(p[7], (int, float)):
                raise PlanDocumentError(
                    f"primitive {i}: sharpness_1pm2 {bad or f'is {p[7]!r}, not a number'}"
                )
            sharp = float(p[7])
        for name, v in zip(PRIMITIVE_FIELDS[:5], p[:5], strict=True):
            bad = _bad_number(v)
            if bad or isinstance(v, bool) or not isinstance(v, (int, float)):
                raise PlanDocumentError(f"primitive {i}: {name} {bad or f'is {v!r}, not a number'}")
        kind, index = p[5], p[6]
        if kind not in KINDS:
            raise PlanDocumentError(
                f"primitive {i}: kind {kind!r} is not one of {', '.join(KINDS)}"
            )
        if isinstance(index, bool) or not isinstance(index, int) or index < -1:
            raise PlanDocumentError(f"primitive {i}: index {index!r} is not an integer >= -1")
        x0, y0, _, length, _ = (float(v) for v in p[:5])
        if not 0.0 <= length <= MAX_LENGTH_M:
            raise PlanDocumentError(
                f"primitive {i}: length_m {length:g} is outside [0, {MAX_LENGTH_M:g}]"
            )
        if max(abs(x0), abs(y0)) > MAX_COORD_M:
            raise PlanDocumentError(
                f"primitive {i}: starts at ({x0:g}, {y0:g}) m, more than {MAX_COORD_M:g} m "
                "from the origin"
            )
        sweep = abs(float(p[4])) * length + 0.5 * abs(sharp) * length * length
        if sharp != 0.0 and not sweep <= MAX_CLOTHOID_SWEEP_RAD:
            raise PlanDocumentError(
                f"primitive {i}: a clothoid whose heading turns {sweep:g} rad, more than the "
                f"limit of {MAX_CLOTHOID_SWEEP_RAD:g} rad"
            )
        rows.append([*(float(v) for v in p[:5]), sharp])
    return np.array(rows, dtype=float)


def _check_curvature(a: np.ndarray, radius_m: float) -> None:
    with np.errstate(over="ignore"):  # an absurd curvature overflows to inf: refused below
        k = np.maximum(np.abs(a[:, 4]), np.abs(a[:, 4] + a[:, 5] * a[:, 3]))  # both ends
    over = k > (1.0 + _CURVATURE_REL_TOL) / radius_m
    if np.any(over):
        i = int(np.flatnonzero(over)[0])
        raise PlanDocumentError(
            f"primitive {i}: curvature_1pm {k[i]:g} is a turn of radius {1.0 / k[i]:.4g} m, "
            f"tighter than the plan's turn_radius_m {radius_m:g}"
        )


def _check_continuity(a: np.ndarray) -> float:
    """Each primitive starts where the previous one ends; the total length."""
    x0, y0, p0, length, k, sig = a.T
    # an absurd curvature (in a wind, where it is not bounded above) overflows the end heading:
    # the end is then not finite, and the track not continuous
    with np.errstate(over="ignore", invalid="ignore"):
        p1 = p0 + k * length
        straight = np.abs(k) < 1e-12
        ks = np.where(straight, 1.0, k)
        x1 = np.where(straight, x0 + length * np.cos(p0), x0 + (np.sin(p1) - np.sin(p0)) / ks)
        y1 = np.where(straight, y0 + length * np.sin(p0), y0 - (np.cos(p1) - np.cos(p0)) / ks)
        spiral = np.flatnonzero(sig != 0.0)
        if spiral.size:  # each sweeps at most MAX_CLOTHOID_SWEEP_RAD (`_primitive_table`)
            i = spiral
            dx, dy = clothoid_xy(p0[i], k[i], sig[i], length[i])
            x1[i], y1[i] = x0[i] + dx, y0[i] + dy
        gap = np.hypot(x0[1:] - x1[:-1], y0[1:] - y1[:-1])
    lost = np.flatnonzero(~(np.isfinite(x1[:-1]) & np.isfinite(y1[:-1])))
    if lost.size:
        i = int(lost[0])
        raise PlanDocumentError(
            f"primitive {i}: its end is not a finite point (curvature_1pm {k[i]:g} over "
            f"{length[i]:g} m)"
        )
    if gap.size and float(gap.max()) > CONTINUITY_TOL_M:
        i = int(np.argmax(gap))
        raise PlanDocumentError(
            f"primitive {i + 1}: starts {float(gap[i]):.4g} m from the end of primitive {i} "
            f"(more than {CONTINUITY_TOL_M} m: the track is not continuous)"
        )
    return float(length.sum())


def _check_profile(prof: Any, total_m: float) -> None:
    if not isinstance(prof, Mapping):
        raise PlanDocumentError("altitude_profile: missing (s_m and z_m)")
    arrays = {}
    for key in ("s_m", "z_m"):
        v = prof.get(key)
        if not isinstance(v, list) or not v:
            raise PlanDocumentError(f"altitude_profile.{key}: missing or empty")
        _at_most(v, f"altitude_profile.{key}", "knots", MAX_PROFILE_KNOTS)
        arrays[key] = _numbers(v, f"altitude_profile.{key}")
    s, z = arrays["s_m"], arrays["z_m"]
    if s.size != z.size:
        raise PlanDocumentError(f"altitude_profile: {s.size} s_m knots but {z.size} z_m altitudes")
    back = np.flatnonzero(np.diff(s) < 0.0)
    if back.size:
        i = int(back[0]) + 1
        raise PlanDocumentError(
            f"altitude_profile.s_m[{i}]: {s[i]:g} m comes after {s[i - 1]:g} m (the knots must "
            "not decrease)"
        )
    tol = max(CONTINUITY_TOL_M, 1e-6 * total_m)
    if abs(s[0]) > tol or abs(s[-1] - total_m) > tol:
        raise PlanDocumentError(
            f"altitude_profile.s_m: spans [{s[0]:g}, {s[-1]:g}] m, not the primitives' "
            f"[0, {total_m:g}] m"
        )
    high = np.flatnonzero(np.abs(z) > MAX_ABS_ALT_M)
    if high.size:
        i = int(high[0])
        raise PlanDocumentError(
            f"altitude_profile.z_m[{i}]: {z[i]:g} m is outside +-{MAX_ABS_ALT_M:g} m"
        )


def _check_samples(samples: Any) -> None:
    if samples is None:
        return
    if not isinstance(samples, list):
        raise PlanDocumentError("trajectory: not a list of [x, y, z] samples")
    _at_most(samples, "trajectory", "samples", MAX_TRAJECTORY_SAMPLES)
    if not samples:
        return
    try:
        a = np.array(samples, dtype=float)
    except (TypeError, ValueError):
        a = None
    if a is None or a.ndim != 2 or a.shape[1] != 3:
        raise PlanDocumentError("trajectory: not a list of [x, y, z] samples")
    nonfinite = np.flatnonzero(~np.isfinite(a).all(axis=1))
    if nonfinite.size:
        i = int(nonfinite[0])
        raise PlanDocumentError(f"trajectory[{i}]: {a[i].tolist()} has a non-finite number")
    far = np.flatnonzero(np.abs(a[:, :2]).max(axis=1) > MAX_COORD_M)
    if far.size:
        raise PlanDocumentError(
            f"trajectory[{int(far[0])}]: more than {MAX_COORD_M:g} m from the origin"
        )
    high = np.flatnonzero(np.abs(a[:, 2]) > MAX_ABS_ALT_M)
    if high.size:
        raise PlanDocumentError(
            f"trajectory[{int(high[0])}]: altitude outside +-{MAX_ABS_ALT_M:g} m"
        )


def _numbers(v: list, where: str) -> np.ndarray:
    for i, x in enumerate(v):
        bad = _bad_number(x)
        if bad or isinstance(x, bool) or not isinstance(x, (int, float)):
            raise PlanDocumentError(f"{where}[{i}] {bad or f'is {x!r}, not a number'}")
    return np.asarray(v, dtype=float)
