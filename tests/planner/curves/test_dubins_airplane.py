"""Dubins airplane paths (planner.curves.dubins_airplane) against OMPL's OwenStateSpace and
properties.

OMPL's convention (`ompl.base.OwenStateSpace(turningRadius, maxPitch)`, OMPL 1.7, state
`s[0], s[1], s[2]` = x, y, z and `s.setYaw`): one symmetric pitch limit (the Python binding has
no separate dive limit); `distance` is the 3D length sqrt(L_h^2 + dz^2) in metres with the same
low / medium / high split as Owen et al. (2014). High: k full turns with the radius raised by
root finding. Medium: an extra arc of angle phi at the start, found by bracketing from phi = 0.1
upwards (left turns only in practice: the right-turn retry never brackets), then the shortest
Dubins path. Its root finder works to about 1e-6 relative, so lengths are compared to 1e-6
relative. Where its root finding fails (the Dubins length jumps over the target) `getPath`
returns None and `distance` a placeholder (the space's maximum extent); in those cases this
module still finds an exact lengthening in most cases (other words, right turns) and the test
pins that its length is then the lower bound |dz| / sin(gamma_max), i.e. shortest.

Where both return a path they agree: the lengths are equal, both being the least possible length
(low: the planar Dubins length lifted; medium / high: |dz| / sin(gamma_max)).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from planner.curves import dubins
from planner.curves import dubins_airplane as da

RHO = 40.0


def wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def check_path(path: da.DubinsAirplanePath, start, goal, rho, climb, dive) -> None:
    """End pose, continuity, curvature, angle limit, altitude knots, lengths."""
    x0, y0, z0, h0 = start
    x1, y1, z1, h1 = goal
    x, y, h = x0, y0, h0
    for p in path.pieces:
        assert math.hypot(p.x0_m - x, p.y0_m - y) < 1e-9 and abs(p.yaw0_rad - h) < 1e-12
        assert abs(p.curvature_1pm) <= 1.0 / rho * (1.0 + 1e-12)
        x, y, h = p.end_pose()
    assert math.hypot(x - x1, y - y1) < 1e-6
    assert abs(wrap(h - h1)) < 1e-9
    assert math.isclose(sum(p.length_m for p in path.pieces), path.length_2d_m, abs_tol=1e-9)
    assert path.alt_s_m == (0.0, path.length_2d_m) and path.alt_z_m == (z0, z1)
    assert math.isclose(path.length_3d_m, math.hypot(path.length_2d_m, z1 - z0), rel_tol=1e-12)
    dz = z1 - z0
    limit = climb if dz > 0 else dive
    assert abs(dz) <= path.length_2d_m * math.tan(limit) * (1 + 1e-12) + 1e-12
    assert abs(path.gamma_rad) <= limit + 1e-12
    planar = dubins.shortest_path(x0, y0, h0, x1, y1, h1, rho).length_m
    need = abs(dz) / math.tan(limit)
    if path.case == "low":
        assert need <= planar and math.isclose(path.length_2d_m, planar, abs_tol=1e-9)
        assert path.helix_turns == 0 and path.extra_turn_rad == 0.0
    else:
        assert need > planar
        assert (path.case == "high") == (need > planar + 2 * math.pi * rho)
        assert path.length_2d_m >= need * (1 - 1e-12)
        if path.at_limit:  # shortest possible: horizontal length |dz| / tan(limit), to within
            # the lengthening's bisection tolerance, 1e-11 of it and 1e-11 m at least
            want = abs(dz) / math.sin(limit)
            assert math.isclose(path.length_3d_m, want, rel_tol=1e-9, abs_tol=1e-10)
    assert path.radius_m >= rho
    if path.length_2d_m > 0:
        smp = path.trajectory("maneuver", 5).sample(5.0)
        assert np.all(np.abs(smp.gamma_rad) <= limit + 1e-12)
        assert abs(smp.z_m[-1] - z1) < 1e-9 and abs(smp.z_m[0] - z0) < 1e-12
        assert math.hypot(smp.x_m[-1] - x1, smp.y_m[-1] - y1) < 1e-6


coord = st.floats(-300.0, 300.0, allow_nan=False)
alt = st.floats(-600.0, 600.0, allow_nan=False)
yaw = st.floats(-7.0, 7.0, allow_nan=False)
angle = st.floats(0.05, 0.5, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(coord, coord, alt, yaw, coord, coord, alt, yaw, st.floats(10.0, 100.0), angle, angle)
# start and goal in one place, 4e-252 m apart in height: lengthened by 7e-12 m, at the limit
@example(0.0, 0.0, 3.6571904046480467e-252, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0, 0.5, 0.5)
def test_paths_reach_goal_within_limits(x0, y0, z0, h0, x1, y1, z1, h1, rho, climb, dive):
    path = da.shortest_path(x0, y0, z0, h0, x1, y1, z1, h1, rho, climb, dive)
    check_path(path, (x0, y0, z0, h0), (x1, y1, z1, h1), rho, climb, dive)
    assert math.isclose(
        da.length_3d(x0, y0, z0, h0, x1, y1, z1, h1, rho, climb, dive), path.length_3d_m
    )


def test_lengths_match_ompl_owen_where_ompl_finds_a_path():
    ob = pytest.importorskip("ompl.base")
    rng = np.random.default_rng(11)
    gamma = 0.25
    space = ob.OwenStateSpace(RHO, gamma)
    a, b = space.allocState(), space.allocState()
    seen: dict[str, int] = {"low": 0, "medium": 0, "high": 0}
    ompl_failed = ours_exact_where_ompl_failed = 0
    n = 500
    for _ in range(n):
        p = rng.uniform(-5 * RHO, 5 * RHO, 4)
        z = rng.uniform(-1, 1, 2) * rng.choice([20.0, 100.0, 400.0])
        h = rng.uniform(-math.pi, math.pi, 2)
        a[0], a[1], a[2] = p[0], p[1], z[0]
        a.setYaw(h[0])
        b[0], b[1], b[2] = p[2], p[3], z[1]
        b.setYaw(h[1])
        ours = da.shortest_path(p[0], p[1], z[0], h[0], p[2], p[3], z[1], h[1], RHO, gamma)
        ompl_path = space.getPath(a, b)
        if ompl_path is None:
            ompl_failed += 1
            assert ours.case != "low"
            ours_exact_where_ompl_failed += ours.at_limit
            continue
        category = str(ompl_path.category()).rsplit(".", 1)[-1]
        assert category == {"low": "LOW_ALTITUDE", "medium": "MEDIUM_ALTITUDE"}.get(
            ours.case, "HIGH_ALTITUDE"
        )
        assert ours.at_limit or ours.case == "low"
        assert math.isclose(space.distance(a, b), ours.length_3d_m, rel_tol=1e-6)
        seen[ours.case] += 1
    assert min(seen.values()) >= 40, seen
    assert ompl_failed < 0.15 * n
    assert ours_exact_where_ompl_failed >= 0.8 * ompl_failed


def test_high_altitude_helix_and_radius():
    # 1000 m climb over a 300 m straight at 0.2 rad: several turns, radius raised above rho
    path = da.shortest_path(0, 0, 0, 0, 300, 0, 1000, 0, RHO, 0.2)
    check_path(path, (0, 0, 0, 0), (300, 0, 1000, 0), RHO, 0.2, 0.2)
    assert path.case == "high" and path.at_limit
    need = 1000 / math.tan(0.2)
    assert path.helix_turns == math.floor((need - 300) / (2 * math.pi * RHO))
    assert path.radius_m > RHO
    helix = path.pieces[0]
    assert helix.length_m * abs(helix.curvature_1pm) == pytest.approx(
        2 * math.pi * path.helix_turns
    )
    assert math.isclose(path.length_3d_m, 1000 / math.sin(0.2), rel_tol=1e-10)


def test_medium_altitude_extra_arc():
    # planar path 300 m; the climb needs 400 m of track at the limit
    gamma = math.atan(50.0 / 400.0)
    path = da.shortest_path(0, 0, 0, 0, 300, 0, 50, 0, RHO, gamma)
    check_path(path, (0, 0, 0, 0), (300, 0, 50, 0), RHO, gamma, gamma)
    assert path.case == "medium" and path.at_limit and path.extra_turn_rad != 0.0
    assert math.isclose(path.length_2d_m, 400.0, rel_tol=1e-9)


def test_asymmetric_limits_use_dive_limit_when_descending():
    climb, dive = 0.4, 0.1
    down = da.shortest_path(0, 0, 100, 0, 300, 0, 0, 0, RHO, climb, dive)
    up = da.shortest_path(0, 0, 0, 0, 300, 0, 100, 0, RHO, climb, dive)
    assert up.case == "low" and up.length_2d_m == pytest.approx(300.0)
    assert down.case == "high"  # 100 / tan(0.1) = 997 m > 300 + 2 pi 40
    assert math.isclose(down.gamma_rad, -dive, rel_tol=1e-9)
    check_path(down, (0, 0, 100, 0), (300, 0, 0, 0), RHO, climb, dive)


def test_climb_in_place_needs_a_full_circle():
    # no curvature-bounded loop back to the same pose is shorter than 2 pi rho: fallback, shallower
    path = da.shortest_path(5, 5, 0, 1, 5, 5, 20, 1, RHO, 0.3)
    check_path(path, (5, 5, 0, 1), (5, 5, 20, 1), RHO, 0.3, 0.3)
    assert path.case == "medium" and not path.at_limit and path.helix_turns == 1
    assert math.isclose(path.length_3d_m, math.hypot(2 * math.pi * RHO, 20), rel_tol=1e-12)
    level = da.shortest_path(5, 5, 7, 1, 5, 5, 7, 1, RHO, 0.3)
    assert level.case == "low" and level.length_3d_m == 0.0 and level.pieces == ()


def test_bad_input_raises():
    with pytest.raises(ValueError, match="max_climb_rad"):
        da.shortest_path(0, 0, 0, 0, 100, 0, 0, 0, RHO, 0.0)
    with pytest.raises(ValueError, match="max_dive_rad"):
        da.shortest_path(0, 0, 0, 0, 100, 0, 0, 0, RHO, 0.2, 2.0)
    with pytest.raises(ValueError, match="radius_m"):
        da.shortest_path(0, 0, 0, 0, 100, 0, 0, 0, -1.0, 0.2)
    with pytest.raises(ValueError, match="z1_m"):
        da.shortest_path(0, 0, 0, 0, 100, 0, math.inf, 0, RHO, 0.2)
