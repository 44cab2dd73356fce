"""Strict scenario loader: YAML -> validated `Scenario` (with the planner's `Mission` inside).

The schema is documented, key by key, in ``scenarios/README.md``. The loader is strict: unknown
keys, wrong types, missing required keys, NaN/inf, duplicate keys and impossible geometry are
all a `ScenarioError` whose one-line message names the file, the line, the key path and the
problem (``demo.yaml:12: area.polygn: unknown key (did you mean 'polygon'?)``). To know the
lines, the YAML is composed into a node tree with PyYAML's SafeLoader (no object construction)
and walked here; only scalars are converted, by the safe constructor.

Units: YAML says degrees where a key ends in ``_deg``; everything inside is SI and radians, ENU
(x east, y north, z up), yaw counter-clockwise from east. The wind is given meteorologically
(the direction it blows FROM, clockwise from north) and converted by `WindSpec.east_mps` /
`WindSpec.north_mps` to the velocity of the air.

Equations: the spacing of the covering passes follows the thesis (000_1dbc527427ca7ccc.txt),
eq. 3.1, with tan instead of sin, the flat-ground footprint of a down-looking pinhole camera:
w = 2 h tan(fov / 2) (1 - side_overlap) (see `planner.mission.CameraSpec.swath_m`). Given the
spacing w instead, the across-track field of view is fov = 2 atan(w / (2 h (1 - overlap))). The
default along-track field of view is that of a 4:3 sensor: fov_y = 2 atan(0.75 tan(fov_x / 2)).
The field's minimum width, which a single pass must not exceed, is the minimum over the edge
directions of the polygon's extent across that edge (rotating calipers, Shamos 1978; exact for
convex polygons). The thesis's method covers convex fields only (assumption 1 in chapter 3).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from shapely.geometry import Polygon
from shapely.validation import explain_validity

from planner.geometry.obstacles import validate_obstacles
from planner.mission import (
    PLANNER_METHODS,
    Airframe,
    CameraSpec,
    Hole,
    Mission,
    Obstacle,
    PlannerOptions,
)
from sim.errors import ScenarioError
from sim.flight.faults import AirspeedFault, FaultSpec, GpsFault, GustFault, MotorFault
from sim.paths import AIRCRAFT_ROOT

__all__ = [
    "DEFAULT_AIRCRAFT_ROOT",
    "DEFAULT_ORIGIN_ALT_M",
    "DEFAULT_ORIGIN_LAT_DEG",
    "DEFAULT_ORIGIN_LON_DEG",
    "TURBULENCE_LEVELS",
    "EvalSpec",
    "GeoOrigin",
    "Scenario",
    "SimSpec",
    "WindSpec",
    "load_scenario",
    "parse_scenario",
]

DEFAULT_AIRCRAFT_ROOT = AIRCRAFT_ROOT
# Prague, Czech Technical University (Charles Square campus, home of the thesis's AI Center).
DEFAULT_ORIGIN_LAT_DEG = 50.0771
DEFAULT_ORIGIN_LON_DEG = 14.4178
DEFAULT_ORIGIN_ALT_M = 0.0

TURBULENCE_LEVELS = ("none", "light", "moderate", "severe")
SOLVERS = ("auto", "lkh", "ortools")

MAX_VERTICES = 5000
MAX_FIELD_ACROSS_M = 50_000.0
MAX_DISTANCE_FROM_ORIGIN_M = 50_000.0
MAX_FILE_BYTES = 5_000_000
# camera.trigger_mode: over the whole flight, or at stations on the covering passes only
TRIGGER_MODES = ("continuous", "passes")
_SENSOR_ASPECT = 0.75  # 4:3 sensor: tan(fov_y / 2) = 0.75 tan(fov_x / 2)
_MIN_AREA_M2 = 1e-6
_MIN_VERTEX_GAP_M = 1e-6


# --------------------------------------------------------------------------------------------
# Result types


@dataclass(frozen=True)
class WindSpec:
    """A steady wind plus a turbulence level.

    `from_rad` is meteorological: the direction the wind blows FROM, clockwise from north, in
    radians (YAML ``from_deg: 270`` is a west wind, blowing toward the east). `turbulence` is
    one of `TURBULENCE_LEVELS` (JSBSim's Milspec/Tustin model severities).
    """

    speed_mps: float = 0.0
    from_rad: float = math.radians(270.0)
    turbulence: str = "none"

    def east_mps(self) -> float:
        """East component of the air's velocity (where it moves TOWARD), m/s."""
        return -self.speed_mps * math.sin(self.from_rad)

    def north_mps(self) -> float:
        """North component of the air's velocity (where it moves TOWARD), m/s."""
        return -self.speed_mps * math.cos(self.from_rad)


@dataclass(frozen=True)
class SimSpec:
    """Simulation rates. `timeout_s` None means `default_timeout_s` of the planned trajectory."""

    rate_hz: int = 120
    guidance_rate_hz: int = 60
    timeout_s: float | None = None

    def timeout_for_s(self, planned_length_m: float, airspeed_mps: float) -> float:
        """The timeout to use: `timeout_s` if given, else 3 x length / airspeed + 60 s."""
        if self.timeout_s is not None:
            return self.timeout_s
        return 3.0 * planned_length_m / airspeed_mps + 60.0


@dataclass(frozen=True)
class EvalSpec:
    """Coverage evaluation: grid cell size, altitude tolerance, and the steepest usable tilt."""

    resolution_m: float = 0.5
    altitude_band_m: float = 2.0
    max_tilt_rad: float = math.radians(15.0)


@dataclass(frozen=True)
class GeoOrigin:
    """Geodetic origin of the local ENU frame (WGS-84 latitude/longitude, altitude above MSL)."""

    lat_rad: float = math.radians(DEFAULT_ORIGIN_LAT_DEG)
    lon_rad: float = math.radians(DEFAULT_ORIGIN_LON_DEG)
    alt_m: float = DEFAULT_ORIGIN_ALT_M

    @property
    def lat_deg(self) -> float:
        return math.degrees(self.lat_rad)

    @property
    def lon_deg(self) -> float:
        return math.degrees(self.lon_rad)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. `mission` is what the planner takes; the rest drives the harness.

    `path` is the file it came from (None for text parsed without a file name); `text` is the
    YAML exactly as read. `expect` holds only the regression thresholds the file gives (keys as
    in the YAML: min_flown_coverage, min_planned_coverage, max_xtrack_rms_m, max_xtrack_max_m,
    min_clearance_m). Exactly one of `trigger_interval_s` / `trigger_distance_m` is set;
    `trigger_mode` (`TRIGGER_MODES`) says whether the camera fires on them over the whole
    flight ("continuous", a camera on its own timer) or only on the covering passes, with a
    photo at both ends of each ("passes", `sim.evaluate.pass_stations`).
    """

    path: Path | None
    name: str
    seed: int
    aircraft_model: str | None
    aircraft_dir: Path | None
    mission: Mission
    camera: CameraSpec
    trigger_interval_s: float | None
    trigger_distance_m: float | None
    trigger_mode: str
    wind: WindSpec
    sim: SimSpec
    evaluation: EvalSpec
    origin: GeoOrigin
    expect: dict[str, float] = field(default_factory=dict)
    text: str = ""
    faults: FaultSpec = field(default_factory=FaultSpec)


# --------------------------------------------------------------------------------------------
# Node walking


_REQUIRED: Any = object()
_PLAIN_NUMBER = re.compile(r"[-+]?(\d[\d_]*(\.\d*)?|\.\d+)([eE][-+]?\d+)?")
_NON_FINITE_WORDS = {"nan", "inf", "infinity", "+inf", "-inf", "+infinity", "-infinity"}
_TAG = "tag:yaml.org,2002:"
# libyaml's parser is about 20 times faster than the pure-Python one, gives the same node tree
# with the same marks, and is in the PyYAML wheels; fall back when PyYAML was built without it.
_Loader: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _line(node: yaml.Node) -> int:
    return node.start_mark.line + 1


class _Ctx:
    """Where we are reading from, and the safe constructor for scalars."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.constructor = yaml.constructor.SafeConstructor()

    def error(self, line: int | None, key: str | None, problem: str) -> ScenarioError:
        return ScenarioError(problem, source=self.source, line=line, key=key)


def _describe(node: yaml.Node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    tag = node.tag.removeprefix(_TAG)
    text = node.value if len(node.value) <= 40 else node.value[:37] + "..."
    if tag == "null":
        return "nothing (null)"
    if tag == "bool":
        return f"the boolean {text}"
    if tag in ("int", "float"):
        return f"the number {text}"
    if tag == "str":
        return f"the string {text!r}" if not node.style else f"the quoted string {text!r}"
    return f"{text!r} (YAML type {node.tag})"


def _is_null(node: yaml.Node | None) -> bool:
    return node is None or (isinstance(node, yaml.ScalarNode) and node.tag == _TAG + "null")


def _number(ctx: _Ctx, node: yaml.Node, path: str, *, what: str = "a number") -> float:
    """A finite number from a scalar node (int or float; bools and quoted strings refused)."""
    line = _line(node)
    if not isinstance(node, yaml.ScalarNode):
        raise ctx.error(line, path, f"expected {what}, got {_describe(node)}")
    tag = node.tag.removeprefix(_TAG)
    if tag in ("int", "float"):
        try:
            value = float(ctx.constructor.construct_object(node))
        except (yaml.YAMLError, ValueError, OverflowError) as exc:
            raise ctx.error(line, path, f"cannot read {node.value!r} as a number ({exc})") from None
    elif tag == "str" and not node.style and _PLAIN_NUMBER.fullmatch(node.value):
        # YAML 1.1 reads 1e3 (no dot, no exponent sign) as a string; people mean a number.
        value = float(node.value.replace("_", ""))
    elif tag == "str" and not node.style and node.value.lower() in _NON_FINITE_WORDS:
        raise ctx.error(line, path, f"must be a finite number, got {node.value}")
    elif tag == "str" and node.style and _PLAIN_NUMBER.fullmatch(node.value):
        raise ctx.error(
            line, path, f"expected {what}, got the quoted string {node.value!r} (remove the quotes)"
        )
    else:
        raise ctx.error(line, path, f"expected {what}, got {_describe(node)}")
    if not math.isfinite(value):
        raise ctx.error(line, path, f"must be a finite number, got {node.value}")
    return value


def _check_range(
    ctx: _Ctx,
    line: int,
    path: str,
    value: float,
    *,
    unit: str = "",
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
) -> None:
    u = f" {unit}" if unit else ""
    if gt is not None and not value > gt:
        raise ctx.error(line, path, f"must be greater than {_fmt(gt)}{u}, got {_fmt(value)}")
    if ge is not None and not value >= ge:
        raise ctx.error(line, path, f"must be at least {_fmt(ge)}{u}, got {_fmt(value)}")
    if lt is not None and not value < lt:
        raise ctx.error(line, path, f"must be less than {_fmt(lt)}{u}, got {_fmt(value)}")
    if le is not None and not value <= le:
        raise ctx.error(line, path, f"must be at most {_fmt(le)}{u}, got {_fmt(value)}")


def _xy(ctx: _Ctx, node: yaml.Node, path: str) -> tuple[float, float]:
    if not isinstance(node, yaml.SequenceNode) or len(node.value) != 2:
        got = _describe(node)
        if isinstance(node, yaml.SequenceNode):
            got = f"a list of {len(node.value)}"
        raise ctx.error(_line(node), path, f"expected a point [x, y] in metres, got {got}")
    x = _number(ctx, node.value[0], f"{path}[0]")
    y = _number(ctx, node.value[1], f"{path}[1]")
    return x, y


class _Map:
    """A mapping node with its key path; refuses unknown, duplicate and non-string keys."""

    def __init__(
        self,
        ctx: _Ctx,
        node: yaml.Node | None,
        path: str,
        line: int,
        allowed: Sequence[str],
    ) -> None:
        self.ctx = ctx
        self.path = path
        self.line = line
        self.items: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        if _is_null(node):
            return
        assert node is not None
        if not isinstance(node, yaml.MappingNode):
            raise ctx.error(_line(node), path or None, f"must be a mapping, got {_describe(node)}")
        for knode, vnode in node.value:
            kline = _line(knode)
            if not isinstance(knode, yaml.ScalarNode) or knode.tag != _TAG + "str":
                shown = knode.value if isinstance(knode, yaml.ScalarNode) else _describe(knode)
                raise ctx.error(kline, self.sub(str(shown)), "keys must be plain names")
            key = knode.value
            if key in self.items:
                first = _line(self.items[key][0])
                raise ctx.error(
                    kline, self.sub(key), f"duplicate key (first given at line {first})"
                )
            if key not in allowed:
                close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
                hint = (
                    f"did you mean {close[0]!r}?"
                    if close
                    else "expected one of: " + ", ".join(allowed)
                )
                raise ctx.error(kline, self.sub(key), f"unknown key ({hint})")
            self.items[key] = (knode, vnode)

    def sub(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def node(self, key: str) -> yaml.Node | None:
        """The value node, or None when the key is absent or null (null means: the default)."""
        item = self.items.get(key)
        if item is None or _is_null(item[1]):
            return None
        return item[1]

    def has(self, key: str) -> bool:
        return self.node(key) is not None

    def line_of(self, key: str) -> int:
        item = self.items.get(key)
        return _line(item[1]) if item is not None and not _is_null(item[1]) else self.key_line(key)

    def key_line(self, key: str) -> int:
        item = self.items.get(key)
        return _line(item[0]) if item is not None else self.line

    def missing(self, key: str, why: str = "required") -> ScenarioError:
        return self.ctx.error(self.key_line(key), self.sub(key), f"missing ({why})")

    def number(
        self, key: str, default: Any = _REQUIRED, *, unit: str = "", **bounds: float
    ) -> float:
        node = self.node(key)
        if node is None:
            if default is _REQUIRED:
                raise self.missing(key)
            return default
        value = _number(self.ctx, node, self.sub(key))
        _check_range(self.ctx, _line(node), self.sub(key), value, unit=unit, **bounds)
        return value

    def integer(self, key: str, default: Any = _REQUIRED, **bounds: float) -> int:
        node = self.node(key)
        if node is None:
            if default is _REQUIRED:
                raise self.missing(key)
            return default
        if not (isinstance(node, yaml.ScalarNode) and node.tag == _TAG + "int"):
            raise self.ctx.error(
                _line(node), self.sub(key), f"expected an integer, got {_describe(node)}"
            )
        value = int(self.ctx.constructor.construct_object(node))
        _check_range(self.ctx, _line(node), self.sub(key), value, **bounds)
        return value

    def string(
        self, key: str, default: Any = _REQUIRED, choices: Sequence[str] | None = None
    ) -> str:
        node = self.node(key)
        if node is None:
            if default is _REQUIRED:
                raise self.missing(key)
            return default
        return _string(self.ctx, node, self.sub(key), choices)

    def mapping(self, key: str, allowed: Sequence[str]) -> _Map:
        return _Map(self.ctx, self.node(key), self.sub(key), self.key_line(key), allowed)


def _string(ctx: _Ctx, node: yaml.Node, path: str, choices: Sequence[str] | None = None) -> str:
    if not (isinstance(node, yaml.ScalarNode) and node.tag == _TAG + "str"):
        hint = " (quote it)" if isinstance(node, yaml.ScalarNode) else ""
        raise ctx.error(_line(node), path, f"expected a string{hint}, got {_describe(node)}")
    value = node.value
    if choices is not None and value not in choices:
        close = difflib.get_close_matches(value, choices, n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ctx.error(
            _line(node), path, f"must be one of {', '.join(choices)}, got {value!r}{hint}"
        )
    return value


# --------------------------------------------------------------------------------------------
# Geometry


def _lonlat(ctx: _Ctx, node: yaml.Node, path: str) -> tuple[float, float]:
    if not isinstance(node, yaml.SequenceNode) or len(node.value) not in (2, 3):
        got = _describe(node)
        if isinstance(node, yaml.SequenceNode):
            got = f"a list of {len(node.value)}"
        raise ctx.error(_line(node), path, f"expected a point [lon, lat] in degrees, got {got}")
    lon = _number(ctx, node.value[0], f"{path}[0]")
    lat = _number(ctx, node.value[1], f"{path}[1]")
    _check_range(ctx, _line(node), f"{path}[0]", lon, unit="deg", ge=-180.0, le=180.0)
    _check_range(ctx, _line(node), f"{path}[1]", lat, unit="deg", gt=-90.0, lt=90.0)
    return lon, lat


def _polygon_points(
    ctx: _Ctx, node: yaml.Node, path: str, geo: Any = None
) -> tuple[np.ndarray, list[int]]:
    """Vertices (N, 2) and the line of each, with type, count and distance checks.

    With `geo` (a `_Geo`), the vertices are [lon, lat] degrees, converted to ENU metres."""
    what = "[lon, lat]" if geo is not None else "[x, y]"
    if not isinstance(node, yaml.SequenceNode):
        raise ctx.error(
            _line(node), path, f"expected a list of {what} vertices, got {_describe(node)}"
        )
    n = len(node.value)
    if n < 3:
        raise ctx.error(_line(node), path, f"a polygon needs at least 3 vertices, got {n}")
    if n > MAX_VERTICES:
        raise ctx.error(_line(node), path, f"{n} vertices is more than the limit of {MAX_VERTICES}")
    lines = [_line(item) for item in node.value]
    if geo is None:
        pts = np.array([_xy(ctx, item, f"{path}[{i}]") for i, item in enumerate(node.value)])
    else:
        ll = np.array([_lonlat(ctx, item, f"{path}[{i}]") for i, item in enumerate(node.value)])
        pts = geo.to_enu(ll)
    return _check_distance(ctx, pts, lines, path), lines


def _check_distance(ctx: _Ctx, pts: np.ndarray, lines: list[int], path: str) -> np.ndarray:
    dist = np.hypot(pts[:, 0], pts[:, 1])
    far = int(np.argmax(dist))
    if dist[far] > MAX_DISTANCE_FROM_ORIGIN_M:
        raise ctx.error(
            lines[far],
            f"{path}[{far}]",
            f"vertex is {_fmt(dist[far] / 1000.0)} km from the origin; coordinates are local "
            f"ENU metres around origin.lat_deg/lon_deg, at most "
            f"{_fmt(MAX_DISTANCE_FROM_ORIGIN_M / 1000.0)} km away",
        )
    return pts


def _signed_area(pts: np.ndarray) -> float:
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _check_simple_polygon(ctx: _Ctx, pts: np.ndarray, lines: list[int], path: str) -> None:
    """No repeated consecutive vertices, non-zero area, no self-intersection."""
    gaps = np.hypot(*(np.roll(pts, -1, axis=0) - pts).T)
    bad = np.flatnonzero(gaps < _MIN_VERTEX_GAP_M)
    if bad.size:
        i = int(bad[0])
        j = (i + 1) % len(pts)
        if j == 0:
            raise ctx.error(
                lines[i],
                f"{path}[{i}]",
                "the last vertex repeats the first; leave it out (the polygon closes itself)",
            )
        raise ctx.error(lines[j], f"{path}[{j}]", f"repeats the previous vertex {path}[{i}]")
    if Polygon(pts).convex_hull.area < _MIN_AREA_M2:
        raise ctx.error(lines[0], path, "the polygon has zero area (its vertices are collinear)")
    poly = Polygon(pts)
    if not poly.is_valid:
        why = explain_validity(poly)
        m = re.search(r"\[([-+0-9.eE]+) ([-+0-9.eE]+)\]", why)
        edges = [0]
        where = ""
        if m:
            p = np.array([float(m.group(1)), float(m.group(2))])
            edges = _edges_near(pts, p)
            where = f" near ({_fmt(p[0])}, {_fmt(p[1])})"
        which = " and ".join(f"{i}-{(i + 1) % len(pts)}" for i in edges[:2])
        raise ctx.error(
            lines[edges[0]],
            path,
            f"the polygon crosses or touches itself{where} (edges between vertices {which})",
        )


def _edges_near(pts: np.ndarray, p: np.ndarray) -> list[int]:
    """Indices of the edges (i, i+1) nearest to point p (all within a tolerance of the nearest)."""
    a = pts
    d = np.roll(pts, -1, axis=0) - a
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    dist = np.hypot(*(a + t[:, None] * d - p).T)
    tol = 1e-6 * max(1.0, float(np.abs(pts).max()))
    return [int(i) for i in np.flatnonzero(dist <= dist.min() + tol)]


def _calipers(pts: np.ndarray) -> tuple[float, float]:
    """(minimum width, diameter) of a convex counter-clockwise polygon, in O(n log n).

    Rotating calipers (Shamos 1978; Toussaint 1983): the minimum width is attained across an
    edge, and the diameter at an antipodal pair, which is an endpoint of some edge i together
    with the vertex farthest from that edge. That vertex is the one extreme in edge i's inward
    normal, found by bisection on the (monotone) edge angles: the vertex j between edges j-1
    and j is extreme for the edge angle phi_i + pi when phi_{j-1} <= phi_i + pi <= phi_j.
    """
    n = len(pts)
    e = np.roll(pts, -1, axis=0) - pts
    phi = np.arctan2(e[:, 1], e[:, 0])
    phi = phi[0] + np.concatenate([[0.0], np.cumsum(np.mod(np.diff(phi), 2.0 * np.pi))])
    phi_ext = np.concatenate([phi, phi + 2.0 * np.pi, phi + 4.0 * np.pi])
    j0 = np.searchsorted(phi_ext, phi + np.pi)
    # The bisection can be off by one at ties and rounding: take the best of the neighbours.
    cand = np.mod(j0[:, None] + np.arange(-1, 2)[None, :], n)  # (n, 3)
    inward = np.stack([-e[:, 1], e[:, 0]], axis=1) / np.hypot(e[:, 0], e[:, 1])[:, None]
    far = pts[cand]  # (n, 3, 2)
    width = np.einsum("ik,ijk->ij", inward, far - pts[:, None, :]).max(axis=1)
    nxt = np.roll(pts, -1, axis=0)
    d0 = np.hypot(*(far - pts[:, None, :]).transpose(2, 0, 1))
    d1 = np.hypot(*(far - nxt[:, None, :]).transpose(2, 0, 1))
    return float(width.min()), float(max(d0.max(), d1.max()))


# --------------------------------------------------------------------------------------------
# Aircraft limits

_LIMIT_KEYS = (
    "cruise_airspeed_mps",
    "min_turn_radius_m",
    "max_climb_deg",
    "max_dive_deg",
    "bank_max_deg",
    "stall_speed_mps",
    "min_pull_up_radius_m",
    "cruise_pitch_deg",
)
_MODEL_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.\-]*")


def _load_limits(
    ctx: _Ctx, model: str, line: int, key: str, root: Path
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
    text = _read_text(limits_path, str(limits_path))
    lctx = _Ctx(str(limits_path))
    top = _compose(lctx, text)
    # `measured:` holds figures the model tests pin; informative, not planner inputs.
    m = _Map(lctx, top, "", _line(top), (*_LIMIT_KEYS, "measured"))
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
    }
    for k in _LIMIT_KEYS:
        if m.has(k):
            limits[k] = m.number(k, **bounds[k])
    return folder, limits, str(limits_path)


# --------------------------------------------------------------------------------------------
# Reading text


def _read_text(path: Path, source: str) -> str:
    try:
        data = path.read_bytes()
    except IsADirectoryError:
        raise ScenarioError("is a folder, not a scenario file", source=source) from None
    except OSError as exc:
        raise ScenarioError(f"cannot read: {exc.strerror or exc}", source=source) from None
    if len(data) > MAX_FILE_BYTES:
        raise ScenarioError(
            f"file is {len(data)} bytes, larger than the limit of {MAX_FILE_BYTES}",
            source=source,
        )
    nul = data.find(b"\x00")
    if nul >= 0:
        raise ScenarioError(
            "not a text file (it contains NUL bytes; binary?)",
            source=source,
            line=data.count(b"\n", 0, nul) + 1,
        )
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ScenarioError(
            f"not UTF-8 text (byte 0x{data[exc.start]:02x}; binary?)",
            source=source,
            line=data.count(b"\n", 0, exc.start) + 1,
        ) from None


def _compose(ctx: _Ctx, text: str) -> yaml.Node:
    """The YAML node tree of a single document; errors become ScenarioError with the line."""
    loader = None
    try:
        loader = _Loader(text)
        node = loader.get_single_node()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = exc.problem or "invalid YAML"
        if exc.context:
            cline = f" at line {exc.context_mark.line + 1}" if exc.context_mark else ""
            problem = f"{problem} ({exc.context}{cline})"
        raise ctx.error(line, None, f"YAML syntax error: {problem}") from None
    except yaml.reader.ReaderError as exc:
        if _Loader is yaml.SafeLoader:
            line = text.count("\n", 0, exc.position) + 1
        else:  # libyaml counts bytes of the UTF-8 text
            line = text.encode("utf-8", "surrogatepass").count(b"\n", 0, exc.position) + 1
        raise ctx.error(
            line, None, f"not a text file (unacceptable character #x{exc.character:04x})"
        ) from None
    except yaml.YAMLError as exc:
        raise ctx.error(None, None, f"YAML error: {exc}") from None
    finally:
        if loader is not None:
            loader.dispose()
    if node is None:
        raise ctx.error(1, None, "empty file: a scenario needs at least aircraft, area, camera")
    return node


# --------------------------------------------------------------------------------------------
# The schema

_TOP_KEYS = (
    "name",
    "seed",
    "aircraft",
    "area",
    "coverage_altitude_m",
    "camera",
    "planner",
    "obstacles",
    "clearance",
    "wind",
    "sim",
    "evaluation",
    "origin",
    "expect",
    "faults",
    "terrain",
)
_AIRCRAFT_KEYS = (
    "model",
    "turn_radius_m",
    "max_climb_deg",
    "max_dive_deg",
    "cruise_airspeed_mps",
    "bank_max_deg",
    "pull_up_radius_m",
    "cruise_pitch_deg",
)
_CAMERA_KEYS = (
    "swath_m",
    "fov_deg",
    "fov_along_deg",
    "side_overlap",
    "tilt_roll_deg",
    "tilt_pitch_deg",
    "trigger_interval_s",
    "trigger_distance_m",
    "trigger_mode",
)
_PLANNER_KEYS = (
    "direction",
    "solver",
    "runs",
    "seed",
    "time_limit_s",
    "home",
    "home_lonlat",
    "penalty_k",
    "sample_step_m",
    "run_in_m",
    "coverage_band_m",
    "coverage_max_tilt_deg",
    "headlands",
    "headland_margin_m",
    "method",
    "wind",
)
_PLANNER_WIND_KEYS = ("speed_mps", "from_deg")
_OBSTACLE_KEYS = ("name", "polygon", "polygon_lonlat", "file", "height_m")
_AREA_KEYS = ("polygon", "polygon_lonlat", "file", "holes")
_HOLE_KEYS = ("name", "polygon", "polygon_lonlat", "height_m", "keep_out")
_TERRAIN_KEYS = ("file", "step_m")
_CLEARANCE_KEYS = ("horizontal_m", "vertical_m", "tracking_margin_m")
_WIND_KEYS = ("speed_mps", "from_deg", "turbulence")
_SIM_KEYS = ("rate_hz", "guidance_rate_hz", "timeout_s")
_EVAL_KEYS = ("resolution_m", "altitude_band_m", "max_tilt_deg")
_ORIGIN_KEYS = ("lat_deg", "lon_deg", "alt_m")
_FAULT_KEYS = ("gps", "airspeed", "gust", "motor")
_FAULT_SUBKEYS = {
    "gps": ("noise_m", "vertical_noise_m", "velocity_noise_mps", "correlation_s"),
    "airspeed": ("bias_mps", "noise_mps"),
    "gust": ("at_s", "duration_s", "speed_mps", "from_deg", "up_mps"),
    "motor": ("fails_at_s",),
}
_EXPECT_BOUNDS: dict[str, dict[str, float]] = {
    "min_flown_coverage": {"ge": 0.0, "le": 1.0},
    "min_planned_coverage": {"ge": 0.0, "le": 1.0},
    "max_xtrack_rms_m": {"ge": 0.0},
    "max_xtrack_max_m": {"ge": 0.0},
    "min_clearance_m": {},
}


def _read_aircraft(ctx: _Ctx, top: _Map, root: Path) -> tuple[Airframe, str | None, Path | None]:
    a = top.mapping("aircraft", _AIRCRAFT_KEYS)
    model = a.string("model", None)
    folder: Path | None = None
    limits: dict[str, float] = {}
    lsrc = ""
    if model is not None:
        folder, limits, lsrc = _load_limits(ctx, model, a.line_of("model"), a.sub("model"), root)
    from_model = f"required: the aircraft model {model!r} does not give it" if model else "required"

    def value(key: str, limit_key: str, fallback: Any, **bounds: float) -> float:
        default = limits.get(limit_key, fallback)
        if default is _REQUIRED and not a.has(key):
            raise a.missing(key, from_model)
        return a.number(key, default, **bounds)

    radius = value("turn_radius_m", "min_turn_radius_m", _REQUIRED, unit="m", gt=0.0)
    climb = value("max_climb_deg", "max_climb_deg", _REQUIRED, unit="deg", gt=0.0, lt=90.0)
    dive = value("max_dive_deg", "max_dive_deg", _REQUIRED, unit="deg", gt=0.0, lt=90.0)
    airspeed = value("cruise_airspeed_mps", "cruise_airspeed_mps", 17.0, unit="m/s", gt=0.0)
    bank = value("bank_max_deg", "bank_max_deg", 45.0, unit="deg", gt=0.0, lt=90.0)
    pull_up = value("pull_up_radius_m", "min_pull_up_radius_m", 0.0, unit="m", ge=0.0)
    pitch0 = value("cruise_pitch_deg", "cruise_pitch_deg", 0.0, unit="deg", gt=-30.0, lt=30.0)

    def over(key: str, got: float, lim_key: str, word: str, unit: str) -> None:
        raise ctx.error(
            a.line_of(key),
            a.sub(key),
            f"{_fmt(got)} {unit} is {word} the {model} model's {lim_key} {_fmt(limits[lim_key])} "
            f"{unit} ({lsrc})",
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
    airframe = Airframe(
        turn_radius_m=radius,
        max_climb_rad=math.radians(climb),
        max_dive_rad=math.radians(dive),
        cruise_airspeed_mps=airspeed,
        bank_max_rad=math.radians(bank),
        pull_up_radius_m=pull_up,
        cruise_pitch_rad=math.radians(pitch0),
    )
    return airframe, model, folder


class _Geo:
    """Where relative files are, and the origin that lon/lat input is converted at."""

    def __init__(self, base_dir: Path | None, origin: GeoOrigin) -> None:
        self.base_dir = base_dir
        self.origin = origin

    def to_enu(self, lonlat: np.ndarray) -> np.ndarray:
        from sim.geo.geoinput import lonlat_to_enu

        o = (self.origin.lat_deg, self.origin.lon_deg, self.origin.alt_m)
        x, y = lonlat_to_enu(lonlat[:, 0], lonlat[:, 1], o)
        return np.column_stack([x, y])

    def file(self, ctx: _Ctx, m: _Map, key: str) -> Path:
        node = m.node(key)
        assert node is not None
        name = _string(ctx, node, m.sub(key))
        if self.base_dir is None:
            raise ctx.error(_line(node), m.sub(key), "a file needs a scenario file to be next to")
        from sim.geo.geoinput import resolve_inside

        try:
            return resolve_inside(self.base_dir, name)
        except ValueError as e:
            raise ctx.error(_line(node), m.sub(key), str(e)) from None

    def polygons(self, ctx: _Ctx, m: _Map, key: str):
        from sim.geo.geoinput import read_polygons

        path = self.file(ctx, m, key)
        try:
            return read_polygons(path)
        except (ValueError, OSError, UnicodeDecodeError) as e:
            raise ctx.error(m.line_of(key), m.sub(key), str(e)) from None


_SOURCES = ("polygon", "polygon_lonlat", "file")


def _one_source(ctx: _Ctx, m: _Map, allowed: Sequence[str]) -> str:
    given = [k for k in allowed if m.has(k)]
    if len(given) > 1:
        raise ctx.error(
            m.line_of(given[1]), m.sub(given[1]), f"give one of {', '.join(allowed)}, not both"
        )
    if not given:
        raise m.missing(allowed[0], f"required: give one of {', '.join(allowed)}")
    return given[0]


def _ring_checked(
    ctx: _Ctx, pts: np.ndarray, lines: list[int], path: str
) -> tuple[tuple[float, float], ...]:
    _check_simple_polygon(ctx, pts, lines, path)
    if _signed_area(pts) < 0.0:
        pts = pts[::-1].copy()
    return tuple((float(x), float(y)) for x, y in pts)


def _file_ring(ctx, geo: _Geo, ring_ll: np.ndarray, line: int, path: str):
    if len(ring_ll) > MAX_VERTICES:
        raise ctx.error(line, path, f"{len(ring_ll)} vertices is more than the limit")
    pts = _check_distance(ctx, geo.to_enu(ring_ll), [line] * len(ring_ll), path)
    return _ring_checked(ctx, pts, [line] * len(pts), path)


def _geo_origin_default(ctx: _Ctx, top: _Map, base_dir: Path | None) -> tuple[float, float] | None:
    """(lon, lat) of the field's centroid when the field is given in lon/lat and no origin is."""
    if top.has("origin"):
        return None
    area = top.mapping("area", _AREA_KEYS)
    if area.has("polygon_lonlat"):
        node = area.node("polygon_lonlat")
        if not isinstance(node, yaml.SequenceNode) or len(node.value) < 3:
            return None
        ll = np.array(
            [_lonlat(ctx, it, f"area.polygon_lonlat[{i}]") for i, it in enumerate(node.value)]
        )
    elif area.has("file"):
        polys = _Geo(base_dir, GeoOrigin()).polygons(ctx, area, "file")
        ll = polys[0].exterior
    else:
        return None
    poly = Polygon(ll)
    if not poly.is_valid or poly.area <= 0:  # the field's own checks will say what is wrong
        lo, hi = ll.min(axis=0), ll.max(axis=0)
        return float((lo[0] + hi[0]) / 2), float((lo[1] + hi[1]) / 2)
    c = poly.centroid
    return float(c.x), float(c.y)


def _read_field(
    ctx: _Ctx, top: _Map, geo: _Geo
) -> tuple[tuple[tuple[float, float], ...], tuple[Hole, ...], float, int]:
    """The field, counter-clockwise; its holes; the minimum width of its hull; its line."""
    area = top.mapping("area", _AREA_KEYS)
    src = _one_source(ctx, area, _SOURCES)
    node = area.node(src)
    assert node is not None
    path = area.sub(src)
    holes: list[Hole] = []
    where: list[tuple[int, str]] = []
    if src == "file":
        polys = geo.polygons(ctx, area, "file")
        if len(polys) != 1:
            raise ctx.error(
                _line(node), path, f"the file has {len(polys)} polygons; the field must be one"
            )
        field_xy = _file_ring(ctx, geo, polys[0].exterior, _line(node), path)
        for k, h in enumerate(polys[0].holes):
            hxy = _file_ring(ctx, geo, h, _line(node), f"{path} hole {k}")
            holes.append(Hole(hxy, 0.0, True, f"{Path(str(node.value)).name} hole {k}"))
            where.append((_line(node), path))
    else:
        pts, lines = _polygon_points(ctx, node, path, geo if src == "polygon_lonlat" else None)
        field_xy = _ring_checked(ctx, pts, lines, path)
    for h, line, hpath in _read_holes(ctx, area, geo):
        holes.append(h)
        where.append((line, hpath))
    fpoly = Polygon(field_xy)
    for i, h in enumerate(holes):
        hp = Polygon(h.polygon_xy)
        if not fpoly.contains(hp) or hp.intersects(fpoly.exterior):
            raise ctx.error(
                where[i][0],
                where[i][1],
                f"hole {h.name!r} is not inside the field (holes must lie within its outer "
                "ring, not touching it; put a notch in area.polygon instead)",
            )
        for j in range(i):
            if Polygon(holes[j].polygon_xy).intersects(hp):
                raise ctx.error(
                    where[i][0],
                    where[i][1],
                    f"holes {holes[j].name!r} and {h.name!r} overlap or touch; merge them",
                )
    hull = np.asarray(fpoly.convex_hull.exterior.coords, dtype=float)[:-1]
    if _signed_area(hull) < 0:
        hull = hull[::-1]
    width, across = _calipers(hull)
    if across > MAX_FIELD_ACROSS_M:
        raise ctx.error(
            _line(node),
            path,
            f"the field is {_fmt(across / 1000.0)} km across, more than the limit of "
            f"{_fmt(MAX_FIELD_ACROSS_M / 1000.0)} km",
        )
    return field_xy, tuple(holes), width, _line(node)


def _read_holes(ctx: _Ctx, area: _Map, geo: _Geo) -> list[tuple[Hole, int, str]]:
    node = area.node("holes")
    if node is None:
        return []
    if not isinstance(node, yaml.SequenceNode):
        raise ctx.error(
            _line(node), area.sub("holes"), f"expected a list of holes, got {_describe(node)}"
        )
    out = []
    for i, item in enumerate(node.value):
        path = f"area.holes[{i}]"
        if _is_null(item):
            raise ctx.error(
                _line(item), path, "empty hole (needs polygon and height_m or keep_out)"
            )
        h = _Map(ctx, item, path, _line(item), _HOLE_KEYS)
        name = h.string("name", path)
        src = _one_source(ctx, h, ("polygon", "polygon_lonlat"))
        pnode = h.node(src)
        pts, lines = _polygon_points(ctx, pnode, h.sub(src), geo if src != "polygon" else None)
        xy = _ring_checked(ctx, pts, lines, h.sub(src))
        keep_out = False
        if h.has("keep_out"):
            kn = h.node("keep_out")
            if not (isinstance(kn, yaml.ScalarNode) and kn.tag == _TAG + "bool"):
                raise ctx.error(
                    _line(kn), h.sub("keep_out"), f"expected true or false, got {_describe(kn)}"
                )
            keep_out = bool(ctx.constructor.construct_object(kn))
        if keep_out:
            if h.has("height_m"):
                raise ctx.error(
                    h.line_of("height_m"),
                    h.sub("height_m"),
                    "a keep-out zone has no height (it is avoided at any height); drop height_m",
                )
            height = 0.0
        else:
            if not h.has("height_m"):
                raise h.missing("height_m", "required for a barn; or set keep_out: true")
            height = h.number("height_m", unit="m", gt=0.0)
        out.append((Hole(xy, height, keep_out, name), _line(item), path))
    return out


def _read_camera(
    ctx: _Ctx, top: _Map, alt_m: float
) -> tuple[CameraSpec, float, float | None, float | None]:
    c = top.mapping("camera", _CAMERA_KEYS)
    overlap = c.number("side_overlap", 0.0, ge=0.0, lt=1.0)
    if c.has("swath_m") and c.has("fov_deg"):
        raise ctx.error(
            c.line_of("fov_deg"),
            c.sub("fov_deg"),
            "give either camera.swath_m or camera.fov_deg, not both",
        )
    if c.has("swath_m"):
        swath = c.number("swath_m", unit="m", gt=0.0)
        fov_x = 2.0 * math.atan(swath / (2.0 * alt_m * (1.0 - overlap)))
    elif c.has("fov_deg"):
        fov_x = math.radians(c.number("fov_deg", unit="deg", gt=0.0, lt=180.0))
        swath = 2.0 * alt_m * math.tan(fov_x / 2.0) * (1.0 - overlap)
    else:
        raise ctx.error(
            c.line, c.sub("swath_m"), "missing (required: give camera.swath_m or camera.fov_deg)"
        )
    default_fov_y = math.degrees(2.0 * math.atan(_SENSOR_ASPECT * math.tan(fov_x / 2.0)))
    fov_y = math.radians(c.number("fov_along_deg", default_fov_y, unit="deg", gt=0.0, lt=180.0))
    roll = math.radians(c.number("tilt_roll_deg", 0.0, unit="deg", gt=-90.0, lt=90.0))
    pitch = math.radians(c.number("tilt_pitch_deg", 0.0, unit="deg", gt=-90.0, lt=90.0))
    for key, tilt, half, side in (
        ("tilt_roll_deg", roll, fov_x / 2.0, "across-track"),
        ("tilt_pitch_deg", pitch, fov_y / 2.0, "along-track"),
    ):
        if abs(tilt) + half >= math.pi / 2.0:
            raise ctx.error(
                c.line_of(key),
                c.sub(key),
                f"a tilt of {_fmt(math.degrees(tilt))} deg plus half the {side} field of view "
                f"({_fmt(math.degrees(half))} deg) reaches the horizon",
            )
    if c.has("trigger_interval_s") and c.has("trigger_distance_m"):
        raise ctx.error(
            c.line_of("trigger_distance_m"),
            c.sub("trigger_distance_m"),
            "give either camera.trigger_interval_s or camera.trigger_distance_m, not both",
        )
    interval: float | None = None
    distance: float | None = None
    if c.has("trigger_distance_m"):
        distance = c.number("trigger_distance_m", unit="m", gt=0.0)
    else:
        interval = c.number("trigger_interval_s", 0.5, unit="s", gt=0.0)
    camera = CameraSpec(
        fov_x_rad=fov_x,
        fov_y_rad=fov_y,
        side_overlap=overlap,
        tilt_roll_rad=roll,
        tilt_pitch_rad=pitch,
    )
    return camera, swath, interval, distance


def _point_near_origin(ctx: _Ctx, node: yaml.Node, path: str) -> tuple[float, float]:
    x, y = _xy(ctx, node, path)
    if math.hypot(x, y) > MAX_DISTANCE_FROM_ORIGIN_M:
        raise ctx.error(
            _line(node),
            path,
            f"point is {_fmt(math.hypot(x, y) / 1000.0)} km from the origin, more than the "
            f"limit of {_fmt(MAX_DISTANCE_FROM_ORIGIN_M / 1000.0)} km",
        )
    return x, y


def _read_planner(
    ctx: _Ctx, top: _Map, seed: int, clear_h: float, clear_v: float, geo: _Geo
) -> PlannerOptions:
    p = top.mapping("planner", _PLANNER_KEYS)
    direction: Any = "auto"
    dnode = p.node("direction")
    if dnode is not None:
        if (
            isinstance(dnode, yaml.ScalarNode)
            and dnode.tag == _TAG + "str"
            and (dnode.style or not _PLAIN_NUMBER.fullmatch(dnode.value))
        ):
            direction = _string(ctx, dnode, p.sub("direction"), ("auto", "edges"))
        else:
            deg = _number(ctx, dnode, p.sub("direction"), what="auto, edges or a yaw in degrees")
            _check_range(ctx, _line(dnode), p.sub("direction"), deg, unit="deg", ge=-360, le=360)
            direction = math.radians(deg)
    home: tuple[float, float] | None = None
    if p.has("home") and p.has("home_lonlat"):
        raise ctx.error(
            p.line_of("home_lonlat"), p.sub("home_lonlat"), "give home or home_lonlat, not both"
        )
    if p.has("home"):
        home = _point_near_origin(ctx, p.node("home"), p.sub("home"))
    elif p.has("home_lonlat"):
        ll = np.array([_lonlat(ctx, p.node("home_lonlat"), p.sub("home_lonlat"))])
        hx, hy = geo.to_enu(ll)[0]
        if math.hypot(hx, hy) > MAX_DISTANCE_FROM_ORIGIN_M:
            raise ctx.error(
                p.line_of("home_lonlat"),
                p.sub("home_lonlat"),
                f"point is {_fmt(math.hypot(hx, hy) / 1000.0)} km from the origin",
            )
        home = (float(hx), float(hy))
    return PlannerOptions(
        direction=direction,
        solver=p.string("solver", "auto", SOLVERS),
        runs=p.integer("runs", 5, ge=1),
        seed=p.integer("seed", seed, ge=0),
        time_limit_s=p.number("time_limit_s", 3.0, unit="s", gt=0.0),
        home_xy=home,
        penalty_k=p.number("penalty_k", 1.0, ge=0.0),
        clearance_h_m=clear_h,
        clearance_v_m=clear_v,
        sample_step_m=p.number("sample_step_m", 1.0, unit="m", gt=0.0),
        run_in_m=p.number("run_in_m", 0.0, unit="m", ge=0.0),
        headlands=p.string("headlands", "auto", ("auto", "never", "always")),
        headland_margin_m=p.number("headland_margin_m", 5.0, unit="m", ge=0.0),
        method=p.string("method", "thesis", PLANNER_METHODS),
    )


def _read_planner_wind(
    ctx: _Ctx, top: _Map, wind: WindSpec, airspeed_mps: float
) -> tuple[float, float]:
    """planner.wind: `scenario` (default: plan for the scenario's wind), `none` (plan in
    still air) or {speed_mps, from_deg} (meteorological, as `wind:`); the air's velocity, ENU."""
    p = top.mapping("planner", _PLANNER_KEYS)
    node = p.node("wind")
    if node is None:
        return (wind.east_mps(), wind.north_mps())
    if isinstance(node, yaml.ScalarNode):
        choice = _string(ctx, node, p.sub("wind"), ("scenario", "none"))
        if choice == "none":
            return (0.0, 0.0)
        return (wind.east_mps(), wind.north_mps())
    w = p.mapping("wind", _PLANNER_WIND_KEYS)
    speed, from_rad = _wind_speed_from(ctx, w, airspeed_mps)
    spec = WindSpec(speed_mps=speed, from_rad=from_rad)
    return (spec.east_mps(), spec.north_mps())


def _read_obstacles(ctx: _Ctx, top: _Map, geo: _Geo) -> tuple[Obstacle, ...]:
    node = top.node("obstacles")
    if node is None:
        return ()
    if not isinstance(node, yaml.SequenceNode):
        raise ctx.error(
            _line(node), "obstacles", f"expected a list of obstacles, got {_describe(node)}"
        )
    out = []
    for i, item in enumerate(node.value):
        path = f"obstacles[{i}]"
        if _is_null(item):
            raise ctx.error(_line(item), path, "empty obstacle (needs polygon and height_m)")
        o = _Map(ctx, item, path, _line(item), _OBSTACLE_KEYS)
        name = o.string("name", path)
        src = _one_source(ctx, o, _SOURCES)
        pnode = o.node(src)
        if src == "file":
            polys = geo.polygons(ctx, o, "file")
            for k, gp in enumerate(polys):
                xy = _file_ring(ctx, geo, gp.exterior, _line(pnode), f"{o.sub('file')}[{k}]")
                hv = gp.properties.get("height_m") if gp.properties else None
                if isinstance(hv, int | float) and not isinstance(hv, bool):
                    if not (math.isfinite(hv) and hv > 0):
                        raise ctx.error(
                            _line(pnode), o.sub("file"), f"polygon {k}: height_m {hv!r} is not > 0"
                        )
                    height = float(hv)
                else:
                    height = o.number("height_m", unit="m", gt=0.0)
                out.append(Obstacle(xy, height, gp.name or f"{name}[{k}]"))
            continue
        pts, lines = _polygon_points(ctx, pnode, o.sub(src), geo if src != "polygon" else None)
        xy = _ring_checked(ctx, pts, lines, o.sub(src))
        height = o.number("height_m", unit="m", gt=0.0)
        out.append(Obstacle(polygon_xy=xy, height_m=height, name=name))
    return tuple(out)


def _wind_speed_from(ctx: _Ctx, w: _Map, airspeed_mps: float) -> tuple[float, float]:
    """(speed_mps, from_rad) of a wind mapping; a wind at or above the airspeed is an error."""
    speed = w.number("speed_mps", 0.0, unit="m/s", ge=0.0)
    if speed >= airspeed_mps:
        raise ctx.error(
            w.line_of("speed_mps"),
            w.sub("speed_mps"),
            f"{_fmt(speed)} m/s is at or above the cruise airspeed {_fmt(airspeed_mps)} m/s "
            "(aircraft.cruise_airspeed_mps): the aircraft could not make headway",
        )
    from_deg = w.number("from_deg", 270.0, unit="deg", ge=0.0, le=360.0)
    return speed, math.radians(from_deg)


def _read_wind(ctx: _Ctx, top: _Map, airspeed_mps: float) -> WindSpec:
    w = top.mapping("wind", _WIND_KEYS)
    speed, from_rad = _wind_speed_from(ctx, w, airspeed_mps)
    turbulence = w.string("turbulence", "none", TURBULENCE_LEVELS)
    return WindSpec(speed_mps=speed, from_rad=from_rad, turbulence=turbulence)


def _read_sim(ctx: _Ctx, top: _Map) -> SimSpec:
    s = top.mapping("sim", _SIM_KEYS)
    rate = s.integer("rate_hz", 120, ge=100)
    guidance = s.integer("guidance_rate_hz", 60, ge=50)
    if guidance > rate or rate % guidance:
        raise ctx.error(
            s.line_of("guidance_rate_hz"),
            s.sub("guidance_rate_hz"),
            f"{guidance} Hz must divide sim.rate_hz ({rate} Hz)",
        )
    timeout = s.number("timeout_s", None, unit="s", gt=0.0)
    return SimSpec(rate_hz=rate, guidance_rate_hz=guidance, timeout_s=timeout)


def _read_eval(ctx: _Ctx, top: _Map) -> EvalSpec:
    e = top.mapping("evaluation", _EVAL_KEYS)
    return EvalSpec(
        resolution_m=e.number("resolution_m", 0.5, unit="m", gt=0.0),
        altitude_band_m=e.number("altitude_band_m", 2.0, unit="m", gt=0.0),
        max_tilt_rad=math.radians(e.number("max_tilt_deg", 15.0, unit="deg", gt=0.0, lt=90.0)),
    )


def _read_origin(
    ctx: _Ctx, top: _Map, default_lonlat: tuple[float, float] | None = None
) -> GeoOrigin:
    o = top.mapping("origin", _ORIGIN_KEYS)
    d_lon, d_lat = default_lonlat or (DEFAULT_ORIGIN_LON_DEG, DEFAULT_ORIGIN_LAT_DEG)
    lat = o.number("lat_deg", d_lat, unit="deg", ge=-90.0, le=90.0)
    lon = o.number("lon_deg", d_lon, unit="deg", ge=-180.0, le=180.0)
    alt = o.number("alt_m", DEFAULT_ORIGIN_ALT_M, unit="m", ge=-500.0, le=10_000.0)
    return GeoOrigin(lat_rad=math.radians(lat), lon_rad=math.radians(lon), alt_m=alt)


def _read_faults(ctx: _Ctx, top: _Map, airspeed_mps: float) -> FaultSpec:
    f = top.mapping("faults", _FAULT_KEYS)
    gps = airspeed = gust = motor = None
    if f.has("gps"):
        g = f.mapping("gps", _FAULT_SUBKEYS["gps"])
        gps = GpsFault(
            noise_m=g.number("noise_m", 0.0, unit="m", ge=0.0, le=100.0),
            vertical_noise_m=g.number("vertical_noise_m", 0.0, unit="m", ge=0.0, le=100.0),
            velocity_noise_mps=g.number("velocity_noise_mps", 0.0, unit="m/s", ge=0.0, le=10.0),
            correlation_s=g.number("correlation_s", 0.0, unit="s", ge=0.0),
        )
    if f.has("airspeed"):
        a = f.mapping("airspeed", _FAULT_SUBKEYS["airspeed"])
        lim = 0.5 * airspeed_mps
        airspeed = AirspeedFault(
            bias_mps=a.number("bias_mps", 0.0, unit="m/s", ge=-lim, le=lim),
            noise_mps=a.number("noise_mps", 0.0, unit="m/s", ge=0.0, le=lim),
        )
    if f.has("gust"):
        u = f.mapping("gust", _FAULT_SUBKEYS["gust"])
        gust = GustFault(
            at_s=u.number("at_s", unit="s", ge=0.0),
            duration_s=u.number("duration_s", unit="s", gt=0.0),
            speed_mps=u.number("speed_mps", unit="m/s", gt=0.0, lt=airspeed_mps),
            from_rad=math.radians(u.number("from_deg", 270.0, unit="deg", ge=0.0, le=360.0)),
            up_mps=u.number("up_mps", 0.0, unit="m/s", ge=-10.0, le=10.0),
        )
    if f.has("motor"):
        m = f.mapping("motor", _FAULT_SUBKEYS["motor"])
        motor = MotorFault(fails_at_s=m.number("fails_at_s", unit="s", ge=0.0))
    return FaultSpec(gps=gps, airspeed=airspeed, gust=gust, motor=motor)


def _read_terrain(ctx: _Ctx, top: _Map, geo: _Geo, field_xy, airframe: Airframe, options):
    """The terrain (a GeoTIFF next to the scenario) over the field and its turns, or None."""
    if not top.has("terrain"):
        return None
    t = top.mapping("terrain", _TERRAIN_KEYS)
    if not t.has("file"):
        raise t.missing("file")
    step = t.number("step_m", None, unit="m", gt=0.0)
    path = geo.file(ctx, t, "file")
    from sim.geo.geotiff import load_geotiff

    margin = 4.0 * airframe.turn_radius_m + 2.0 * options.run_in_m + 50.0
    o = (geo.origin.lat_deg, geo.origin.lon_deg, geo.origin.alt_m)
    try:
        terrain = load_geotiff(path, o, np.asarray(field_xy), margin, step)
    except ValueError as e:
        raise ctx.error(t.line_of("file"), t.sub("file"), str(e)) from None
    climb = min(airframe.max_climb_rad, airframe.max_dive_rad)
    slope = terrain.max_slope_rad()
    if slope >= climb:
        raise ctx.error(
            t.line_of("file"),
            t.sub("file"),
            f"the terrain is {_fmt(math.degrees(slope))} deg steep somewhere, as steep as the "
            f"aircraft's climb or dive limit ({_fmt(math.degrees(climb))} deg)",
        )
    return terrain


def _read_expect(ctx: _Ctx, top: _Map) -> dict[str, float]:
    e = top.mapping("expect", tuple(_EXPECT_BOUNDS))
    return {k: e.number(k, **b) for k, b in _EXPECT_BOUNDS.items() if e.has(k)}


def _check_keys(ctx: _Ctx, top: _Map) -> None:
    """Refuse unknown, duplicate and misplaced keys everywhere before judging any value."""
    sections = {
        "aircraft": _AIRCRAFT_KEYS,
        "area": _AREA_KEYS,
        "terrain": _TERRAIN_KEYS,
        "camera": _CAMERA_KEYS,
        "planner": _PLANNER_KEYS,
        "clearance": _CLEARANCE_KEYS,
        "wind": _WIND_KEYS,
        "sim": _SIM_KEYS,
        "evaluation": _EVAL_KEYS,
        "origin": _ORIGIN_KEYS,
        "expect": tuple(_EXPECT_BOUNDS),
        "faults": _FAULT_KEYS,
    }
    for knode, _ in sorted(top.items.values(), key=lambda kv: kv[0].start_mark.index):
        key = knode.value
        if key in sections:
            sec = top.mapping(key, sections[key])
            if key == "faults":
                for sub in sec.items:
                    sec.mapping(sub, _FAULT_SUBKEYS[sub])
        elif key == "obstacles":
            node = top.node(key)
            if isinstance(node, yaml.SequenceNode):
                for i, item in enumerate(node.value):
                    if not _is_null(item):
                        _Map(ctx, item, f"obstacles[{i}]", _line(item), _OBSTACLE_KEYS)
        if key == "area":
            holes = top.mapping("area", _AREA_KEYS).node("holes")
            if isinstance(holes, yaml.SequenceNode):
                for i, item in enumerate(holes.value):
                    if not _is_null(item):
                        _Map(ctx, item, f"area.holes[{i}]", _line(item), _HOLE_KEYS)


def _default_name(source: str) -> str:
    if source.startswith("<"):
        return "scenario"
    return Path(source).stem


# --------------------------------------------------------------------------------------------
# Public API


def parse_scenario(
    text: str,
    source: str = "<string>",
    base_dir: Path | None = None,
    *,
    aircraft_root: Path | None = None,
) -> Scenario:
    """Validate scenario YAML `text` into a `Scenario`; raise `ScenarioError` on any problem.

    `source` names the text in messages (a file name; ``"<string>"`` when there is none) and
    gives the default `name` (its stem). `base_dir` is the folder that relative file paths
    (`area.file`, `obstacles[].file`, `terrain.file`) are resolved in, and must stay inside;
    without it, file keys are an error. The aircraft
    model folder is looked up under `aircraft_root` (default: `DEFAULT_AIRCRAFT_ROOT`, the
    repository's ``aircraft/``).
    """
    root = DEFAULT_AIRCRAFT_ROOT if aircraft_root is None else Path(aircraft_root)
    ctx = _Ctx(source)
    if "\x00" in text:
        line = text.count("\n", 0, text.index("\x00")) + 1
        raise ctx.error(line, None, "not a text file (it contains NUL characters; binary?)")
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as exc:  # a lone surrogate: only a str given to parse_scenario
        line = text.count("\n", 0, exc.start) + 1
        raise ctx.error(
            line, None, f"not UTF-8 text (a lone surrogate U+{ord(text[exc.start]):04X})"
        ) from None
    node = _compose(ctx, text)
    if not isinstance(node, yaml.MappingNode):
        raise ctx.error(
            _line(node),
            None,
            f"the top level must be a mapping of keys (name:, aircraft:, area:, ...), "
            f"got {_describe(node)}",
        )
    top = _Map(ctx, node, "", _line(node), _TOP_KEYS)
    _check_keys(ctx, top)

    name = top.string("name", _default_name(source))
    seed = top.integer("seed", 1, ge=0)
    airframe, model, aircraft_dir = _read_aircraft(ctx, top, root)
    origin = _read_origin(ctx, top, _geo_origin_default(ctx, top, base_dir))
    geo = _Geo(base_dir, origin)
    field_xy, holes, width, field_line = _read_field(ctx, top, geo)
    alt_m = top.number("coverage_altitude_m", unit="m", gt=0.0)
    camera, swath_m, interval, distance = _read_camera(ctx, top, alt_m)
    trigger_mode = top.mapping("camera", _CAMERA_KEYS).string(
        "trigger_mode", "continuous", TRIGGER_MODES
    )
    if swath_m > width:
        c = top.mapping("camera", _CAMERA_KEYS)
        key = "swath_m" if c.has("swath_m") else "fov_deg"
        raise ctx.error(
            c.line_of(key),
            c.sub(key),
            f"the swath {_fmt(swath_m)} m is wider than the field's minimum width "
            f"{_fmt(width)} m (area.polygon, line {field_line})",
        )
    clearance = top.mapping("clearance", _CLEARANCE_KEYS)
    clear_h = clearance.number("horizontal_m", 5.0, unit="m", ge=0.0)
    clear_v = clearance.number("vertical_m", 5.0, unit="m", ge=0.0)
    margin_v = clearance.number("tracking_margin_m", 2.0, unit="m", ge=0.0)
    options = _read_planner(ctx, top, seed, clear_h, clear_v, geo)
    options = dataclasses.replace(options, tracking_margin_v_m=margin_v)
    obstacles = _read_obstacles(ctx, top, geo)
    if obstacles:
        try:
            validate_obstacles(field_xy, obstacles, clear_h, clear_v, alt_m)
        except ValueError as e:
            node = top.node("obstacles")
            line, key = _line(node), "obstacles"
            hit = re.search(r"\(index (\d+)\)", str(e))
            if hit and int(hit.group(1)) < len(node.value):
                i = int(hit.group(1))
                line, key = _line(node.value[i]), f"obstacles[{i}]"
            elif str(e).startswith("clearances leave nothing"):
                line, key = clearance.line_of("horizontal_m"), "clearance.horizontal_m"
            raise ctx.error(line, key, str(e)) from None
    wind = _read_wind(ctx, top, airframe.cruise_airspeed_mps)
    plan_wind = _read_planner_wind(ctx, top, wind, airframe.cruise_airspeed_mps)
    if plan_wind != (0.0, 0.0):
        options = dataclasses.replace(options, wind_enu_mps=plan_wind)
    sim = _read_sim(ctx, top)
    evaluation = _read_eval(ctx, top)
    planner_map = top.mapping("planner", _PLANNER_KEYS)
    band = planner_map.number("coverage_band_m", evaluation.altitude_band_m, unit="m", ge=0.0)
    tilt_deg = planner_map.number(
        "coverage_max_tilt_deg",
        math.degrees(evaluation.max_tilt_rad),
        unit="deg",
        ge=0.0,
        lt=90.0,
    )
    options = dataclasses.replace(
        options,
        coverage_band_m=band,
        coverage_max_tilt_rad=None if tilt_deg == 0.0 else math.radians(tilt_deg),
    )
    expect = _read_expect(ctx, top)
    faults = _read_faults(ctx, top, airframe.cruise_airspeed_mps)
    terrain = _read_terrain(ctx, top, geo, field_xy, airframe, options)

    mission = Mission(
        field_xy=field_xy,
        airframe=airframe,
        swath_m=swath_m,
        coverage_alt_m=alt_m,
        obstacles=obstacles,
        options=options,
        holes=holes,
        terrain=terrain,
    )
    return Scenario(
        path=None if source.startswith("<") else Path(source),
        name=name,
        seed=seed,
        aircraft_model=model,
        aircraft_dir=aircraft_dir,
        mission=mission,
        camera=camera,
        trigger_interval_s=interval,
        trigger_distance_m=distance,
        trigger_mode=trigger_mode,
        wind=wind,
        sim=sim,
        evaluation=evaluation,
        origin=origin,
        expect=expect,
        text=text,
        faults=faults,
    )


def load_scenario(path: str | Path, *, aircraft_root: Path | None = None) -> Scenario:
    """Read and validate the scenario file at `path` (see `parse_scenario`)."""
    p = Path(path)
    source = str(path)
    text = _read_text(p, source)
    return parse_scenario(text, source=source, base_dir=p.parent, aircraft_root=aircraft_root)
