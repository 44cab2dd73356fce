"""Keep-out zones in the cellular planner: maneuvers that stay out of them, or are barred.

A keep-out zone (`Hole.keep_out`) is an infinitely tall obstacle grown by the horizontal
clearance. A maneuver between two segments that may enter one (an ellipse bound on its
length, as for lifted maneuvers, thesis 4.3) is checked by sampling; when the shortest Dubins
path enters it, it is replaced by the shortest of the other Dubins words that does not (Dubins
1957: the optimum is one of six words, so these are the candidates; with continuous-curvature
turns the six CC-Dubins words of Fraichard and Scheuer 2004, `planner.curves.ccturns`), and priced
`INFEASIBLE_M` when none does; the home legs take the shortest home heading that stays out;
`check_keepout` judges the finished tour. Used by `planner.methods.cells`.

Units: metres and radians, ENU.
"""

from __future__ import annotations

import math

import numpy as np

from planner.curves import dubins
from planner.curves.trajectory import Primitive, Trajectory
from planner.geometry.obstacles import ObstacleField
from planner.result import PlanningError
from planner.tour.nodes import HOME_HEADINGS, Nodes, node_pose
from planner.tour.still_air import run_ends, turn_path, turn_sharpness

# Cost of a maneuver that cannot avoid a keep-out zone (m): larger than any real tour.
INFEASIBLE_M = 1e7
# Per exit, the cheapest successors whose maneuvers are checked exactly against keep-out zones.
KEEPOUT_CANDIDATES = 6
# Sample step for keep-out checks (m).
CHECK_STEP_M = 1.0


def path_primitives(
    a_pose,
    b_pose,
    r: float,
    run: float,
    run_out: bool,
    run_in: bool,
    word: str | None,
    idx: int,
    sigma_1pm2: float | None = None,
) -> tuple[str, list[Primitive]] | None:
    """Run-out, Dubins path (shortest, or of `word`; continuous-curvature at sharpness
    `sigma_1pm2`), run-in; None if the word is infeasible."""
    ends, before, after = run_ends(run, a_pose, b_pose, run_out, run_in, idx)
    path = turn_path(ends[:3], ends[3:], r, word, sigma_1pm2)
    if path is None:
        return None
    return path.word, [*before, *path.primitives("maneuver", idx), *after]


def sample_xy(prims: list[Primitive], step_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Points every `step_m` along the primitives (and their ends), without a Trajectory."""
    xs, ys = [], []
    for p in prims:
        k = max(1, math.ceil(p.length_m / step_m))
        x, y, _ = p.pose_at(np.linspace(0.0, p.length_m, k + 1))
        xs.append(x)
        ys.append(y)
    return np.concatenate(xs), np.concatenate(ys)


def enters(keepout: ObstacleField, prims: list[Primitive]) -> bool:
    """Whether the primitives, sampled every `CHECK_STEP_M`, come into a keep-out zone."""
    prims = [p for p in prims if p.length_m > 0]
    if not prims:
        return False
    x, y = sample_xy(prims, CHECK_STEP_M)
    return bool(np.any(keepout.required_alt_m(x, y) > 0.0))


def _paths_by_length(ax, ay, ayaw, bx, by, byaw, r: float, sigma_1pm2: float | None) -> list:
    """The feasible paths of the six words (Dubins, or continuous-curvature at `sigma_1pm2`),
    shortest first."""
    if sigma_1pm2 is None:
        tpq = dubins.word_pieces_scalar(ax, ay, ayaw, bx, by, byaw, r)
        order = sorted(range(len(tpq)), key=lambda i: sum(tpq[i]))
        return [
            dubins.path_from_pieces(i, *tpq[i], ax, ay, ayaw, r)
            for i in order
            if math.isfinite(sum(tpq[i]))
        ]
    paths = (turn_path((ax, ay, ayaw), (bx, by, byaw), r, w, sigma_1pm2) for w in dubins.WORDS)
    return sorted((p for p in paths if p is not None), key=lambda p: p.length_m)


def avoiding_maneuver(keepout, a_pose, b_pose, r, run, run_out, run_in, idx, sigma_1pm2=None):
    """(word, length) of the shortest maneuver that stays out of the keep-outs, or None."""
    ends, before, after = run_ends(run, a_pose, b_pose, run_out, run_in, idx)
    for path in _paths_by_length(*ends, r, sigma_1pm2):
        prims = [*before, *path.primitives("maneuver", idx), *after]
        if not enters(keepout, prims):
            return path.word, float(sum(p.length_m for p in prims))
    return None


def keepout_costs(pb, nodes: Nodes, c2: np.ndarray, cost: np.ndarray, words) -> np.ndarray:
    """Maneuvers between segments that may enter a keep-out zone: checked, rerouted or barred.

    `pb`: the cellular planner's problem (its `mission`, `keepout` zones and `cache` of checks);
    the rerouted maneuvers' words go into `words[(a, b)]`."""
    ko = pb.keepout
    m = pb.mission
    r = m.airframe.turn_radius_m
    run = m.options.run_in_m
    sigma = turn_sharpness(m)
    n = len(nodes.exit_yaw)
    kk = len(ko.obstacles)
    d_exit = np.stack(
        [ko.horizontal_distance_m(j, nodes.exit_xy[:, 0], nodes.exit_xy[:, 1]) for j in range(kk)],
        axis=1,
    )
    d_entry = np.stack(
        [
            ko.horizontal_distance_m(j, nodes.entry_xy[:, 0], nodes.entry_xy[:, 1])
            for j in range(kk)
        ],
        axis=1,
    )
    d_exit = np.maximum(d_exit - ko.clearance_h_m, 0.0)
    d_entry = np.maximum(d_entry - ko.clearance_h_m, 0.0)
    cc = c2[:n, :n]
    flagged = np.any(d_exit[:, None, :] + d_entry[None, :, :] <= cc[:, :, None] + 1e-6, axis=2)
    out = cost.copy()
    sub = out[:n, :n]
    order = np.argsort(np.where(flagged, cc, np.inf), axis=1, kind="stable")
    for a in range(n):
        checked = 0
        for b in order[a]:
            if not flagged[a, b]:
                break
            if b // 2 == a // 2:
                sub[a, b] = INFEASIBLE_M
                continue
            if checked >= KEEPOUT_CANDIDATES:
                sub[a, b] = INFEASIBLE_M + cc[a, b]
                continue
            checked += 1
            ap = node_pose(nodes.exit_xy, nodes.exit_yaw, a)
            bp = node_pose(nodes.entry_xy, nodes.entry_yaw, int(b))
            key = (*(round(v, 6) for v in ap), *(round(v, 6) for v in bp))
            if key not in pb.cache:
                res = path_primitives(ap, bp, r, run, True, True, None, 0, sigma)
                if res is not None and not enters(ko, res[1]):
                    pb.cache[key] = "ok"
                else:
                    pb.cache[key] = avoiding_maneuver(ko, ap, bp, r, run, True, True, 0, sigma)
            alt = pb.cache[key]
            if alt == "ok":
                continue
            if alt is None:
                sub[a, b] = INFEASIBLE_M + cc[a, b]
            else:
                words[(a, int(b))] = alt[0]
                # the lifting estimate of the shortest word, plus the detour
                sub[a, b] = sub[a, b] + (alt[1] - cc[a, b])
    out[:n, :n] = sub
    return out


def keepout_home(pb, nodes, cost, out_c, in_c, home_out, home_in):
    """Home maneuvers that enter a keep-out: the shortest heading whose path stays out."""
    ko = pb.keepout
    m = pb.mission
    r = m.airframe.turn_radius_m
    run = m.options.run_in_m
    sigma = turn_sharpness(m)
    n = len(nodes.exit_yaw)
    hx, hy = m.options.home_xy
    home_out, home_in = home_out.copy(), home_in.copy()
    for v in range(n):
        for direction in ("out", "in"):
            lengths = out_c[:, v] if direction == "out" else in_c[v, :]
            ok = None
            for h in np.argsort(lengths, kind="stable"):
                hp = (float(hx), float(hy), h * 2 * math.pi / HOME_HEADINGS)
                if direction == "out":
                    res = path_primitives(
                        hp,
                        node_pose(nodes.entry_xy, nodes.entry_yaw, v),
                        r,
                        run,
                        False,
                        True,
                        None,
                        0,
                        sigma,
                    )
                else:
                    res = path_primitives(
                        node_pose(nodes.exit_xy, nodes.exit_yaw, v),
                        hp,
                        r,
                        run,
                        True,
                        False,
                        None,
                        0,
                        sigma,
                    )
                if not enters(ko, res[1]):
                    ok = int(h)
                    break
            if direction == "out":
                if ok is None:
                    cost[n, v] = INFEASIBLE_M
                else:
                    cost[n, v] += lengths[ok] - lengths[home_out[v]]
                    home_out[v] = ok
            else:
                if ok is None:
                    cost[v, n] = INFEASIBLE_M
                else:
                    cost[v, n] += lengths[ok] - lengths[home_in[v]]
                    home_in[v] = ok
    return home_out, home_in


def tour_cost_infeasible(cost: np.ndarray, tour) -> bool:
    """True when the tour uses a maneuver priced as infeasible (through a keep-out zone)."""
    t = np.asarray(tour, dtype=np.int64)
    return bool(np.any(cost[t, np.roll(t, -1)] >= INFEASIBLE_M))


def check_keepout(pb, traj: Trajectory) -> None:
    """PlanningError when the tour `traj` comes closer to a keep-out zone of `pb` (the
    cellular planner's problem) than the horizontal clearance (5 cm of slack)."""
    if pb.keepout is None:
        return
    smp = traj.sample(CHECK_STEP_M)
    ko = pb.keepout
    for j, name in enumerate(pb.keepout_names):
        d = ko.horizontal_distance_m(j, smp.x_m, smp.y_m)
        worst = float(np.min(d))
        if worst < ko.clearance_h_m - 0.05:
            raise PlanningError(
                f"the tour comes {worst:.1f} m from keep-out zone {name!r} "
                f"(clearance {ko.clearance_h_m:g} m): no maneuver avoids it"
            )
