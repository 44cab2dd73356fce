"""Continuous-curvature turns in a steady wind (planner.curves.cc_trochoid): the zero-wind limit,
straight head- and tailwind legs by hand, a crosswind U-turn against dense integration of the
kinematic model, the ground clothoids' error bound, and properties over random poses and winds."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point

from planner.curves import cc_trochoid as ct
from planner.curves import ccturns, dubins, trochoid

V, R = 17.0, 40.0
SIGMA = ccturns.sharpness_1pm2(V, math.radians(45.0))  # the X8's roll rate


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def air_curvature(path: ct.CCTrochoidPath):
    """k(s) of the air-frame path from its primitives (the lead straight first)."""
    prims = path.air.primitives()
    starts = path.lead_m + np.concatenate([[0.0], np.cumsum([p.length_m for p in prims])])

    def k(s: float) -> float:
        if s < path.lead_m or s > starts[-1]:
            return 0.0  # the lead and trail straights
        i = min(int(np.searchsorted(starts, s, side="right")) - 1, len(prims) - 1)
        return float(prims[i].curvature_at(s - starts[i]))

    return k


def rk4(path: ct.CCTrochoidPath, dt_s: float = 2e-3) -> np.ndarray:
    """Integrate x' = V cos psi + Wx, y' = V sin psi + Wy, psi' = V k(V t) (RK4); the states
    (t, x, y, psi) every dt_s."""
    wx, wy = path.wind_enu_mps
    v = path.airspeed_mps
    k = air_curvature(path)

    def f(t, s):
        return np.array([v * math.cos(s[2]) + wx, v * math.sin(s[2]) + wy, v * k(v * t)])

    n = max(1, round(path.time_s / dt_s))
    h = path.time_s / n
    s = np.array([path.air.x0_m - path.lead_m * math.cos(path.air.yaw0_rad), 0.0, 0.0])
    s[1] = path.air.y0_m - path.lead_m * math.sin(path.air.yaw0_rad)
    s[2] = path.air.yaw0_rad
    out = [np.concatenate([[0.0], s])]
    for j in range(n):
        t = j * h
        k1 = f(t, s)
        k2 = f(t + h / 2, s + h / 2 * k1)
        k3 = f(t + h / 2, s + h / 2 * k2)
        k4 = f(t + h, s + h * k3)
        s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(np.concatenate([[t + h], s]))
    return np.array(out)


def test_zero_wind_is_the_still_air_cc_path() -> None:
    rng = np.random.default_rng(7)
    n = 400
    s, e = rng.uniform(-150, 150, (n, 2)), rng.uniform(-150, 150, (n, 2))
    sy, ey = rng.uniform(-math.pi, math.pi, n), rng.uniform(-math.pi, math.pi, n)
    length = ccturns.lengths_pairwise(s, sy, e, ey, R, SIGMA)
    # the six words' roots are the still-air lengths
    tau = ct.solve_times(
        ct.unit_turn(R, SIGMA),
        *(a / R for a in (s[:, 0], s[:, 1])),
        sy,
        *(a / R for a in (e[:, 0], e[:, 1])),
        ey,
        (0.0, 0.0),
        1e-6 / R,
    )
    assert np.max(np.abs(tau.min(axis=0) * R - length)) < 1e-9
    # S L S / S R S (scs_times) only ever shorten them: here 6 of the 400, by up to 58 %
    t = ct.times_pairwise(s, sy, e, ey, V, R, SIGMA, (0.0, 0.0))
    better = t * V < length - 1e-9
    assert np.all(t * V <= length + 1e-9) and 1 <= better.sum() <= 20
    for i in [j for j in range(0, n, 40) if not better[j]]:
        p = ct.shortest_path(*s[i], sy[i], *e[i], ey[i], V, R, SIGMA, (0.0, 0.0))
        still = ccturns.shortest_path(*s[i], sy[i], *e[i], ey[i], R, SIGMA)
        assert p.word == still.word and p.lead_m == 0.0
        assert p.time_s * V == pytest.approx(still.length_m, abs=1e-9)
        # on the ground the still-air path itself, at s = V t
        starts = np.concatenate([[0.0], np.cumsum([q.length_m for q in still.primitives()])])
        for q, s0 in zip(still.primitives(), starts, strict=False):
            u = np.linspace(0.0, q.length_m, 5)
            x, y, h = q.pose_at(u)
            g = p.samples_at((s0 + u) / V)
            assert np.max(np.hypot(g.x_m - x, g.y_m - y)) < 1e-9
            assert np.max(np.abs(wrap(g.course_rad - h))) < 1e-9
        assert sum(q.length_m for q in p.ground_primitives()) == pytest.approx(
            still.length_m, abs=1e-9
        )


@pytest.mark.parametrize("wx", [-5.0, 5.0])
def test_a_straight_leg_in_a_head_or_tailwind_by_hand(wx) -> None:
    # east 200 m, wind along the leg: the time is 200 / (V + wx), one ground line
    p = ct.shortest_path(0.0, 0.0, 0.0, 200.0, 0.0, 0.0, V, R, SIGMA, (wx, 0.0))
    assert p.time_s == pytest.approx(200.0 / (V + wx), abs=1e-9)
    assert p.air_length_m == pytest.approx(V * 200.0 / (V + wx), abs=1e-7)
    (g,) = p.ground_primitives()
    assert g.curvature_1pm == 0.0 and g.sharpness_1pm2 == 0.0
    assert g.length_m == pytest.approx(200.0, abs=1e-7)
    assert (g.x0_m, g.y0_m, g.yaw0_rad) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)


def test_a_crosswind_u_turn_against_dense_integration() -> None:
    # 180 deg between passes 30 m apart, 5 m/s across them (from the north), crabbed ends
    w = (0.0, -5.0)
    a0 = float(trochoid.crab_heading(0.0, V, w))
    a1 = float(trochoid.crab_heading(math.pi, V, w))
    p = ct.shortest_path(0.0, 0.0, a0, 0.0, 30.0, a1, V, R, SIGMA, w)
    traj = rk4(p)
    t, x, y, psi = traj.T
    # the integrated kinematic model ends at the goal, at the goal's air heading
    assert math.hypot(x[-1] - 0.0, y[-1] - 30.0) < 1e-3
    assert abs(wrap(psi[-1] - a1)) < 1e-6
    # the path's own ground states agree with the integration everywhere
    g = p.samples_at(t)
    assert float(np.max(np.hypot(g.x_m - x, g.y_m - y))) < 1e-3
    # never faster than the Dubins trochoid, and the ramps cost 4 % here
    td = trochoid.shortest_trochoid(0.0, 0.0, a0, 0.0, 30.0, a1, V, R, w).time_s
    assert td * 1.03 <= p.time_s <= 1.05 * td
    # the ground clothoids: within 1 mm of the exact track sampled every 5 cm of air
    prims = p.ground_primitives()
    dense = p.samples_at(np.linspace(0.0, p.time_s, int(p.time_s * V / 0.05)))
    pts = []
    for q in prims:
        u = np.linspace(0.0, q.length_m, max(2, math.ceil(q.length_m / 0.05)))
        x, y, _ = q.pose_at(u)
        pts.append(np.column_stack([x, y]))
    pts = np.concatenate(pts)
    exact = LineString(np.column_stack([dense.x_m, dense.y_m]))
    fitted = LineString(pts)
    err = max(exact.distance(Point(*pt)) for pt in pts[::7])
    err = max(
        err,
        max(
            fitted.distance(Point(a, b))
            for a, b in zip(dense.x_m[::7], dense.y_m[::7], strict=True)
        ),
    )
    assert err < 2e-3  # 1 mm of fit plus the chords of the 5 cm polylines


def test_the_ground_curvature_is_the_exact_one_at_every_joint() -> None:
    w = (-5.7, 5.7)
    p = ct.shortest_path(0.0, 0.0, 0.3, 60.0, -40.0, 2.5, V, R, SIGMA, w)
    prims = p.ground_primitives()
    s = np.concatenate([[0.0], np.cumsum([q.length_m for q in prims])])
    # arc length along the exact track to each joint, and its curvature there
    t = np.linspace(0.0, p.time_s, 200001)
    g = p.samples_at(t)
    sg = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(g.x_m), np.diff(g.y_m)))])
    k_exact = np.interp(s[1:-1], sg, g.curvature_1pm)
    k_fit = np.array([q.curvature_1pm for q in prims[1:]])
    assert float(np.max(np.abs(k_fit - k_exact))) < 5e-6  # interp on a 3 mm grid (kinks)
    assert abs(sg[-1] - s[-1]) < 1e-3


coord = st.floats(-150.0, 150.0)
yaw = st.floats(-math.pi, math.pi)
winds = st.tuples(st.floats(0.0, 8.0), st.floats(-math.pi, math.pi)).map(
    lambda sw: (sw[0] * math.cos(sw[1]), sw[0] * math.sin(sw[1]))
)


@settings(max_examples=50, deadline=None)
@given(coord, coord, yaw, coord, coord, yaw, winds)
def test_continuity_rate_bound_and_no_faster_than_dubins(x0, y0, h0, x1, y1, h1, w) -> None:
    p = ct.shortest_path(x0, y0, h0, x1, y1, h1, V, R, SIGMA, w)
    # reaches the goal (ground position, air heading)
    ex, ey, eh = p.end_pose()
    assert math.hypot(ex - x1, ey - y1) < 1e-5 and abs(wrap(eh - h1)) < 1e-9
    # the air frame: curvature within 1 / R, changing at most at sigma, continuous
    air = p.air.primitives()
    assert all(abs(q.sharpness_1pm2) <= SIGMA * (1 + 1e-12) for q in air)
    assert all(max(abs(q.curvature_1pm), abs(q.end_curvature_1pm)) <= 1 / R + 1e-12 for q in air)
    ks = [0.0] + [v for q in air for v in (q.curvature_1pm, q.end_curvature_1pm)] + [0.0]
    assert max(abs(a - b) for a, b in zip(ks[0::2], ks[1::2], strict=True)) < 1e-12
    # never shorter than Dubins: the Dubins path to the same virtual goal p1 - W T is no longer
    gx, gy = x1 - w[0] * p.time_s, y1 - w[1] * p.time_s
    ax0 = p.air.x0_m - p.lead_m * math.cos(h0)
    ay0 = p.air.y0_m - p.lead_m * math.sin(h0)
    dub = dubins.shortest_path(ax0, ay0, h0, gx, gy, h1, R).length_m
    assert dub <= V * p.time_s + 1e-6
    # on the ground: position, heading and curvature continuous from piece to piece
    g = p.ground_primitives()
    for a, b in itertools.pairwise(g):
        xa, ya, ha = a.end_pose()
        assert math.hypot(xa - b.x0_m, ya - b.y0_m) < 1e-3
        assert abs(wrap(ha - b.yaw0_rad)) < 1e-5
        assert abs(a.end_curvature_1pm - b.curvature_1pm) < 1e-12
    assert g[0].curvature_1pm == 0.0 and abs(g[-1].end_curvature_1pm) < 1e-12
