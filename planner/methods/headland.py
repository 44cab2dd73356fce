"""Headland turns: cover a field enclosed by tall obstacles by turning inside it.

Extends the thesis (000_1dbc527427ca7ccc, sections 4.3-4.6 and 5.3, figure 5.7). There every
maneuver between covering segments is flown where the Dubins path puts it, beyond the field's
edge, and lifted over the obstacles there (eq. 4.7 penalises the covering length lost to the
climb), so coverage falls linearly with the obstacles' height and a field enclosed on all sides
by tall obstacles cannot be covered. Here, per *blocked side* (a field edge the passes end on,
with an obstacle near it whose top plus vertical clearance is above coverage altitude), the
planner may instead turn inside the field:

- the covering segments stop short of that edge by the headland depth D, measured at right
  angles to the edge, D = R + margin + run-in. A U-turn between passes i and i + k spaced
  k s >= 2R apart is an LSL / RSR Dubins path (two quarter circles and a straight) whose arcs
  reach exactly R beyond the pass ends; neighbours (k s < 2R) need the CCC "bulb", reaching
  R + sqrt(4 R^2 - (R + k s / 2)^2) (98.3 m for s = 29.7 m, R = 40 m; 79.3 m for k = 2). The
  route solver picks skip turns by itself: a maneuver that leaves the field's airspace costs
  its lifted length plus k times the covering length lost (thesis eq. 4.7, `planner.tour.costs`),
  which for tall obstacles is prohibitive;
- the strip of depth D along the edge is covered by its own passes parallel to the edge, at
  coverage altitude, n_h = ceil(D / w) of them at w / 2, 3 w / 2, ... (n_h - 1/2) w from the
  edge, with w the swath: contiguous swaths, so that the spare width n_h w - D lies over the
  interior passes' ends, where the aircraft rolls into its turns before the planned arcs begin
  (the guidance's curvature feed-forward leads the arc; spread evenly over [0, D] instead, those
  photos' bank cost 1.5 pp of the enclosed field's flown coverage). They are extra clusters of
  the same GTSP, so the order of interior passes, headland passes and their connections is
  optimised together;
- where a headland pass ends at a side that is blocked too (a corner between two blocked
  sides), it stops short by the same depth, and the corner square that no pass reaches is
  lost: about (R + margin + run-in)^2 less what the neighbouring passes' swaths cover. It is
  computed exactly (shapely) as the field area outside every segment's swath rectangle and
  reported as `HeadlandInfo.uncovered_area_m2`; it enters the cost as k * area / w (area lost
  expressed as covering length, the unit of eq. 4.7).

The choice is part of the optimisation: every one of the 2^B inside/outside assignments of the
B blocked sides is planned (B is at most `MAX_ENUMERATED`; beyond, "all inside" and "all
outside" only), and the cheapest by cost = 3D length + k (lost covering length + area / w) is
kept; `PlannerOptions.headlands` "never" plans the thesis's assignment (all outside) only and
"always" the all-inside one. Safety does not depend on the cost model: the whole tour's altitude
profile is still the lowest one over every obstacle's clearance volume (`plan.tour_profile`).

Units: metres, radians, ENU; yaw counter-clockwise from +x.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

from planner.curves import dubins
from planner.geometry.obstacles import ObstacleField
from planner.geometry.segments import Segments, make_segments
from planner.mission import Mission
from planner.tour import wind as wind_plan
from planner.tour.costs import LIFT_CANDIDATES, lifted_costs
from planner.tour.nodes import segment_nodes

# Default distance (m) kept between a planned headland turn and the obstacles' clearance volume
# (for obstacles c_h from the field, the field's edge), so that a flown turn that overshoots a
# little stays out of it; PlannerOptions.headland_margin_m.
HEADLAND_MARGIN_M = 5.0
# Most blocked sides whose 2^B assignments are all planned.
MAX_ENUMERATED = 2
# An edge is an end edge of the passes when it is at least this far from parallel to them.
_MIN_SIN = 0.05
# Tolerance for "a pass end lies on this edge" (m).
_ON_EDGE_M = 1e-6

HEADLAND_MODES = ("auto", "never", "always")


@dataclass(frozen=True)
class HeadlandSide:
    """One blocked side: field edge `edge` (vertex edge -> edge + 1), what was chosen there.

    choice: "inside" (headland turns, `n_passes` headland passes over a strip `depth_m` deep)
    or "outside" (turns over the obstacles, lifted). obstacle_top_m: the highest obstacle top
    plus vertical clearance near the edge.
    """

    edge: int
    edge_xy: tuple[tuple[float, float], tuple[float, float]]
    choice: str
    depth_m: float
    n_passes: int
    obstacle_top_m: float


@dataclass(frozen=True)
class HeadlandOption:
    """One inside/outside assignment that was planned: its sides inside, length and cost."""

    inside_edges: tuple[int, ...]
    length_m: float
    cost_m: float
    uncovered_area_m2: float
    covered_fraction: float


@dataclass(frozen=True)
class HeadlandInfo:
    """What `planner.methods.headland_plan.plan_direction_headlands` chose for one direction.

    sides: every blocked side and its choice; uncovered_area_m2: field area outside every
    segment's swath (the corners no pass reaches); options: every assignment planned.
    """

    mode: str
    margin_m: float
    sides: tuple[HeadlandSide, ...]
    uncovered_area_m2: float
    options: tuple[HeadlandOption, ...]


@dataclass(frozen=True)
class MixedSegments(Segments):
    """Covering segments that are not all parallel: interior passes, then headland passes.

    `yaw_rad`, `spacing_m` and `offset_m` describe the interior passes; `pass_yaw_rad` (n,) is
    each segment's own direction p1 -> p2, `headland_edge` (n,) the field edge a headland pass
    runs along (-1 for an interior pass).
    """

    pass_yaw_rad: np.ndarray
    headland_edge: np.ndarray


def field_edges(field_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The field's edges as (start vertices, end vertices), edge i from vertex i to i + 1."""
    return field_xy, np.roll(field_xy, -1, axis=0)


def _edge_of_points(field_xy: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Index of the field edge each point lies on (the nearest edge), vectorised."""
    a, b = field_edges(field_xy)
    e = b - a
    rel = pts[:, None, :] - a[None, :, :]
    t = np.clip(np.sum(rel * e[None], axis=2) / np.sum(e * e, axis=1)[None], 0.0, 1.0)
    d = np.linalg.norm(rel - t[..., None] * e[None], axis=2)
    return np.argmin(d, axis=1)


def _sin_to_edge(field_xy: np.ndarray, edge: int, yaw_rad: float) -> float:
    a, b = field_edges(field_xy)
    e = b[edge] - a[edge]
    return abs(math.sin(math.atan2(e[1], e[0]) - yaw_rad))


def tops_near_edges(mission: Mission, obst: ObstacleField | None) -> np.ndarray:
    """Per field edge, the highest obstacle top + c_v within reach of a turn beyond it (else 0).

    Reach: horizontal clearance + 2R + run-in (a Dubins turn beyond an edge stays within 2R of
    it, plus the run-out straight).
    """
    xy = mission.field_array()
    out = np.zeros(len(xy))
    if obst is None:
        return out
    o = mission.options
    reach = o.clearance_h_m + 2.0 * mission.airframe.turn_radius_m + o.run_in_m
    a, b = field_edges(xy)
    lines = [LineString([tuple(p), tuple(q)]) for p, q in zip(a, b, strict=True)]
    for ob, top in zip(obst.obstacles, obst.tops_m, strict=True):
        poly = Polygon(ob.polygon_xy)
        for k, ln in enumerate(lines):
            if ln.distance(poly) <= reach:
                out[k] = max(out[k], float(top))
    return out


def headland_depth_m(mission: Mission, margin_m: float = HEADLAND_MARGIN_M) -> float:
    """Depth D of a headland strip: turn radius + margin + run-in (see the module docstring)."""
    return mission.airframe.turn_radius_m + margin_m + mission.options.run_in_m


def blocked_sides(mission: Mission, yaw_rad: float, obst: ObstacleField | None) -> list[int]:
    """Field edges the passes of direction yaw end on that have a tall obstacle near them."""
    if obst is None:
        return []
    xy = mission.field_array()
    seg = make_segments(xy, yaw_rad, mission.swath_m)
    ends = np.concatenate([seg.p1_xy, seg.p2_xy])
    on = set(int(k) for k in _edge_of_points(xy, ends))
    tops = tops_near_edges(mission, obst)
    return sorted(
        k
        for k in on
        if tops[k] > mission.coverage_alt_m and _sin_to_edge(xy, k, seg.yaw_rad) > _MIN_SIN
    )


def _trim(p: np.ndarray, q: np.ndarray, d_p: np.ndarray, d_q: np.ndarray):
    """Move p toward q by d_p and q toward p by d_q (rows); rows that vanish are flagged."""
    v = q - p
    ln = np.linalg.norm(v, axis=1)
    u = v / np.maximum(ln, 1e-12)[:, None]
    keep = ln - d_p - d_q > 1e-6
    return p + u * d_p[:, None], q - u * d_q[:, None], keep


def _turn_blocked(
    mission: Mission,
    obst: ObstacleField | None,
    end_xy: np.ndarray,
    fwd: np.ndarray,
    inward: np.ndarray,
    margin_m: float,
) -> bool:
    """Would a turn flown beyond a pass end at the field's edge meet a tall obstacle?

    The turn toward the field's inside sweeps at most R + run-in ahead of the end and 2R to the
    inward side: that box, grown by the horizontal clearance and the margin, is tested against
    the obstacles whose top plus clearance is above coverage altitude.
    """
    if obst is None:
        return False
    r = mission.airframe.turn_radius_m
    ahead = r + mission.options.run_in_m
    p0 = end_xy
    box = Polygon(
        [
            tuple(p0),
            tuple(p0 + fwd * ahead),
            tuple(p0 + fwd * ahead + inward * 2 * r),
            tuple(p0 + inward * 2 * r),
        ]
    ).buffer(mission.options.clearance_h_m + margin_m)
    return any(box.intersects(Polygon(ob.polygon_xy)) for ob in obst.obstacles)


def headland_segments(
    mission: Mission,
    yaw_rad: float,
    inside: tuple[int, ...],
    obst: ObstacleField | None,
    margin_m: float = HEADLAND_MARGIN_M,
) -> MixedSegments:
    """Interior passes trimmed at the `inside` edges, plus the headland passes along them.

    A headland pass whose turn beyond the field's edge would meet a tall obstacle
    (`_turn_blocked`) stops short of that edge by the depth, so the turn fits inside; otherwise
    it runs to the field's edge and turns outside.
    """
    xy = mission.field_array()
    w = mission.swath_m
    depth = headland_depth_m(mission, margin_m)
    seg = make_segments(xy, yaw_rad, w)
    yaw = seg.yaw_rad
    ins = np.zeros(len(xy), dtype=bool)
    ins[list(inside)] = True
    e1 = _edge_of_points(xy, seg.p1_xy)
    e2 = _edge_of_points(xy, seg.p2_xy)
    sin_e = np.array([max(_sin_to_edge(xy, k, yaw), _MIN_SIN) for k in range(len(xy))])
    d1 = np.where(ins[e1], depth / sin_e[e1], 0.0)
    d2 = np.where(ins[e2], depth / sin_e[e2], 0.0)
    p1, p2, keep = _trim(seg.p1_xy, seg.p2_xy, d1, d2)
    p1s, p2s = [p1[keep]], [p2[keep]]
    yaws = [np.full(int(keep.sum()), yaw)]
    hedge = [np.full(int(keep.sum()), -1)]
    field_poly = Polygon(xy)
    a, b = field_edges(xy)
    diam = float(np.max(np.linalg.norm(xy[:, None] - xy[None], axis=2)))
    for k in inside:
        ev = b[k] - a[k]
        ln = float(np.linalg.norm(ev))
        t = ev / ln
        nrm = np.array([-t[1], t[0]])  # inward: the field is counter-clockwise
        n_h = max(1, math.ceil(depth / w - 1e-9))
        offs = [(i + 0.5) * w for i in range(n_h)]  # contiguous swaths from the edge
        eyaw = math.atan2(t[1], t[0])
        for off in offs:
            o = a[k] + nrm * off
            line = LineString([tuple(o - t * 2 * diam), tuple(o + t * 2 * diam)])
            cut = line.intersection(field_poly)
            if cut.is_empty or cut.length <= 1e-6:
                continue
            c = np.asarray(cut.coords)
            q1, q2 = c[0], c[-1]
            if float(np.dot(q2 - q1, t)) < 0:
                q1, q2 = q2, q1
            ee = _edge_of_points(xy, np.array([q1, q2]))
            dd = []
            for end_edge, end, fwd in zip(ee, (q1, q2), (-t, t), strict=True):
                s_e = max(_sin_to_edge(xy, int(end_edge), eyaw), _MIN_SIN)
                blocked_end = _turn_blocked(mission, obst, end, fwd, nrm, margin_m)
                dd.append(depth / s_e if blocked_end else 0.0)
            r1, r2, kk = _trim(q1[None], q2[None], np.array([dd[0]]), np.array([dd[1]]))
            if not kk[0]:
                continue
            p1s.append(r1)
            p2s.append(r2)
            yaws.append(np.array([eyaw]))
            hedge.append(np.array([k]))
    offset = seg.offset_m[keep]
    return MixedSegments(
        yaw_rad=yaw,
        spacing_m=seg.spacing_m,
        p1_xy=np.concatenate(p1s),
        p2_xy=np.concatenate(p2s),
        offset_m=np.concatenate([offset, np.full(sum(len(h) for h in hedge[1:]), np.nan)]),
        pass_yaw_rad=np.concatenate(yaws),
        headland_edge=np.concatenate(hedge),
    )


def uncovered_area_m2(field_xy: np.ndarray, p1_xy: np.ndarray, p2_xy: np.ndarray, w: float):
    """Field area outside every segment's swath rectangle (segment +- w/2 across, flat ends)."""
    field_poly = Polygon(field_xy)
    p, q = np.asarray(p1_xy, dtype=float), np.asarray(p2_xy, dtype=float)
    v = q - p
    ln = np.linalg.norm(v, axis=1)
    keep = ln > 1e-9
    if not np.any(keep):
        return float(field_poly.area)
    p, q, v, ln = p[keep], q[keep], v[keep], ln[keep]
    n = np.column_stack([-v[:, 1], v[:, 0]]) / ln[:, None] * (w / 2.0)
    rects = shapely.polygons(np.stack([p - n, q - n, q + n, p + n], axis=1))
    return float(field_poly.difference(shapely.union_all(rects)).area)


# Samples per Dubins piece in the airspace check (an arc of 2 pi: 7.5 deg steps, 0.09 m sagitta
# at R = 40 m); the tour's altitude profile lifts whatever a sample step misses.
_PIECE_SAMPLES = 49
# Slack of the airspace check (m): paths built to touch the margin exactly still pass.
_CHECK_TOL_M = 0.01


def inside_costs(
    mission: Mission,
    seg: Segments,
    cost2d: np.ndarray,
    obst: ObstacleField,
    margin_m: float = HEADLAND_MARGIN_M,
    exact_lift: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Costs of maneuvers flown inside the field's airspace, vectorised over pairs and words.

    For every exit -> entry pair and each of the six Dubins words (not just the shortest, whose
    loop may leave the field when a longer word stays inside), the path is sampled and checked
    against the obstacles' clearance volumes grown by `margin_m` at coverage altitude. Where a
    word stays clear and is cheaper than the thesis's lifted cost
    (`planner.tour.costs.lifted_costs`, exact for the cheapest successors when `exact_lift`,
    else its pessimistic estimate), it replaces
    it. Returns (cost, words): words (2n, 2n) int8 index into `dubins.WORDS`, -1 where the
    lifted cost is kept (the shortest path, lifted where it must be).
    """
    out = lifted_costs(mission, seg, cost2d, obst, LIFT_CANDIDATES if exact_lift else 0)
    m = 2 * seg.n
    words = np.full((m, m), -1, dtype=np.int8)
    if m == 0:
        return out, words
    o = mission.options
    # a turn built to touch the margin exactly (R + margin from the edge) passes the check
    check = ObstacleField(
        obst.obstacles, o.clearance_h_m + max(margin_m - _CHECK_TOL_M, 0.0), o.plan_clearance_v_m
    )
    r = mission.airframe.turn_radius_m
    run = o.run_in_m
    nodes = segment_nodes(seg, run)
    sx, sy, sth = nodes.man_exit_xy[:, 0], nodes.man_exit_xy[:, 1], nodes.exit_yaw
    ex, ey, eth = nodes.man_entry_xy[:, 0], nodes.man_entry_xy[:, 1], nodes.entry_yaw
    tpq = dubins.word_pieces(
        sx[:, None] / r, sy[:, None] / r, sth[:, None], ex[None, :] / r, ey[None, :] / r, eth[None]
    )
    x0 = np.broadcast_to(sx[:, None], (m, m)).ravel()
    y0 = np.broadcast_to(sy[:, None], (m, m)).ravel()
    th0 = np.broadcast_to(sth[:, None], (m, m)).ravel()
    frac = np.linspace(0.0, 1.0, _PIECE_SAMPLES)
    z0 = mission.coverage_alt_m
    best = np.full(m * m, np.inf)
    best_w = np.full(m * m, -1, dtype=np.int8)
    sign = {"L": 1.0, "R": -1.0, "S": 0.0}
    # only each exit's cheapest successors can be in a good tour: test those (the rest keep the
    # lifted cost), so large fields are not m^2 x 6 words of sampled paths
    c2 = cost2d[:m, :m]
    kk = min(_INSIDE_CANDIDATES, m)
    cand = np.zeros((m, m), dtype=bool)
    rows = np.arange(m)[:, None]
    cand[rows, np.argpartition(c2, kk - 1, axis=1)[:, :kk]] = True
    cand_flat = cand.ravel()
    for k, (word, (t, p, q)) in enumerate(zip(dubins.WORDS, tpq, strict=True)):
        idx = np.flatnonzero(np.isfinite(p) & cand_flat)
        if idx.size == 0:
            continue
        x, y, th = x0[idx], y0[idx], th0[idx]
        ok = np.ones(idx.size, dtype=bool)
        for letter, piece in zip(word, (t[idx], p[idx], q[idx]), strict=True):
            ln = piece * r
            s = ln[:, None] * frac[None, :]
            kap = sign[letter] / r
            if kap == 0.0:
                px = x[:, None] + s * np.cos(th)[:, None]
                py = y[:, None] + s * np.sin(th)[:, None]
            else:
                px = x[:, None] + (np.sin(th[:, None] + kap * s) - np.sin(th)[:, None]) / kap
                py = y[:, None] - (np.cos(th[:, None] + kap * s) - np.cos(th)[:, None]) / kap
            ok &= np.all(check.required_alt_m(px, py) <= z0 + 1e-9, axis=1)
            x, y, th = px[:, -1], py[:, -1], th + kap * ln
        total = (t[idx] + p[idx] + q[idx]) * r + 2.0 * run
        better = ok & (total < best[idx])
        best[idx[better]] = total[better]
        best_w[idx[better]] = k
    best = best.reshape(m, m)
    best_w = best_w.reshape(m, m)
    use = best < out[:m, :m] - 1e-9
    out[:m, :m] = np.where(use, best, out[:m, :m])
    words[use] = best_w[use]
    return out, words


# Successors per exit whose six Dubins words are sampled against the clearance volumes.
_INSIDE_CANDIDATES = 24


def _wind_safe_factor(mission: Mission) -> float:
    """(V + W) / V for the planning wind W (1 in still air): the fastest ground speed over V."""
    w = wind_plan.planning_wind(mission)
    if w is None:
        return 1.0
    v = mission.airframe.cruise_airspeed_mps
    return (v + math.hypot(*w)) / v


def wind_safe_radius_m(mission: Mission) -> float:
    """The ground radius whose downwind half needs no more bank than the air-relative radius R:
    R ((V + W) / V)^2 (at ground speed V + W, bank tan(phi) = V_g^2 / (g R_g), the still-air
    bank of R at V). Ground circles of this radius are flyable in the planning wind."""
    return mission.airframe.turn_radius_m * _wind_safe_factor(mission) ** 2


def wind_safe_mission(mission: Mission) -> Mission:
    """The mission in still air with limits that hold relative to the air at any ground speed
    up to V + W: the wind-safe turn radius (`wind_safe_radius_m`); the pull-up radius times the
    same ((V + W) / V)^2 (over air distance sigma, ds = (V_g / V) dsigma, so d^2z / dsigma^2 =
    (V_g / V)^2 d^2z / ds^2); climb and dive angles with tan scaled by V / (V + W) (the air
    slope is the ground slope times V_g / V)."""
    af = mission.airframe
    k = _wind_safe_factor(mission)
    af = dataclasses.replace(
        af,
        turn_radius_m=wind_safe_radius_m(mission),
        pull_up_radius_m=af.pull_up_radius_m * k * k,
        max_climb_rad=math.atan(math.tan(af.max_climb_rad) / k),
        max_dive_rad=math.atan(math.tan(af.max_dive_rad) / k),
    )
    opts = dataclasses.replace(mission.options, wind_enu_mps=(0.0, 0.0))
    return dataclasses.replace(mission, airframe=af, options=opts)


def in_the_wind(p, mission: Mission, wind: tuple[float, float]):
    """A still-air plan put back into its windy mission: its time in the wind, and its cost in
    air-metres V t plus its coverage penalty, so it compares with the wind plans' costs."""
    v = mission.airframe.cruise_airspeed_mps
    _, t = wind_plan.time_along(p.trajectory, v, wind)
    time_s = float(t[-1])
    penalty = p.cost_m - p.length_m
    return dataclasses.replace(
        p, mission=mission, time_s=time_s, wind_enu_mps=wind, cost_m=v * time_s + penalty
    )
