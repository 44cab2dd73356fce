"""WGS84 <-> ECEF <-> ENU (sim.geo.geodesy)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.geo.geodesy import (
    DEFAULT_ORIGIN,
    WGS84_A_M,
    WGS84_B_M,
    LocalFrame,
    check_origin,
    ecef_to_geodetic,
    enu_to_geodetic,
    geodetic_to_ecef,
    geodetic_to_enu,
)


def test_default_origin_is_prague():
    assert DEFAULT_ORIGIN == (50.0771, 14.4178, 0.0)


def test_ecef_known_points():
    x, y, z = geodetic_to_ecef(0.0, 0.0, 0.0)
    assert (float(x), float(y), float(z)) == pytest.approx((WGS84_A_M, 0.0, 0.0), abs=1e-9)
    x, y, z = geodetic_to_ecef(90.0, 0.0, 0.0)
    assert float(z) == pytest.approx(WGS84_B_M, abs=1e-9)
    assert math.hypot(float(x), float(y)) < 1e-9
    x, y, z = geodetic_to_ecef(0.0, 90.0, 100.0)
    assert (float(x), float(y), float(z)) == pytest.approx((0.0, WGS84_A_M + 100.0, 0.0), abs=1e-9)


def test_ecef_to_geodetic_inverse_at_many_latitudes():
    lat = np.linspace(-89.9, 89.9, 181)
    lon = np.linspace(-180.0, 180.0, 181)
    alt = np.linspace(-500.0, 1.0e6, 181)
    la, lo, al = ecef_to_geodetic(*geodetic_to_ecef(lat, lon, alt))
    np.testing.assert_allclose(la, lat, atol=1e-11)
    np.testing.assert_allclose(np.cos(np.radians(lo - lon)), 1.0, atol=1e-15)
    np.testing.assert_allclose(al, alt, atol=1e-6)


def test_enu_axes_at_origin():
    lat0, lon0, _ = DEFAULT_ORIGIN
    # 100 m north is a higher latitude, 100 m east a higher longitude, 100 m up a higher height
    la, lo, al = enu_to_geodetic(0.0, 100.0, 0.0)
    assert float(la) > lat0 and float(lo) == pytest.approx(lon0, abs=1e-12)
    # one metre north is 1 / M degrees, M the meridian radius of curvature at lat0
    e2 = 6.69437999014e-3
    s2 = math.sin(math.radians(lat0)) ** 2
    m = WGS84_A_M * (1 - e2) / (1 - e2 * s2) ** 1.5
    assert float(la) - lat0 == pytest.approx(math.degrees(100.0 / m), rel=1e-6)
    la, lo, al = enu_to_geodetic(100.0, 0.0, 0.0)
    n = WGS84_A_M / math.sqrt(1 - e2 * s2)
    lon_step = math.degrees(100.0 / (n * math.cos(math.radians(lat0))))
    assert float(lo) - lon0 == pytest.approx(lon_step, rel=1e-6)
    la, lo, al = enu_to_geodetic(0.0, 0.0, 100.0)
    assert float(al) == pytest.approx(100.0, abs=1e-6)
    assert float(la) == pytest.approx(lat0, abs=1e-12)


def test_tangent_plane_rises_with_curvature():
    """A point 10 km east on the tangent plane is d^2 / (2 N) above the ellipsoid."""
    _, _, al = enu_to_geodetic(10_000.0, 0.0, 0.0)
    assert float(al) == pytest.approx(10_000.0**2 / (2 * 6.39e6), rel=0.01)


def test_round_trip_1mm_over_10km_grid():
    g = np.linspace(-10_000.0, 10_000.0, 41)
    x, y = np.meshgrid(g, g)
    z = np.linspace(-100.0, 3000.0, x.size).reshape(x.shape)
    for origin in (DEFAULT_ORIGIN, (-33.9, 151.2, 40.0), (89.0, -120.0, 0.0), (0.0, 179.99, 5.0)):
        xb, yb, zb = geodetic_to_enu(*enu_to_geodetic(x, y, z, origin), origin)
        err = np.sqrt((xb - x) ** 2 + (yb - y) ** 2 + (zb - z) ** 2)
        assert float(err.max()) < 1e-3
        assert xb.shape == x.shape


@settings(max_examples=60, deadline=None)
@given(
    lat=st.floats(-85.0, 85.0),
    lon=st.floats(-180.0, 180.0),
    x=st.floats(-10_000.0, 10_000.0),
    y=st.floats(-10_000.0, 10_000.0),
    z=st.floats(-500.0, 5_000.0),
)
def test_round_trip_property(lat, lon, x, y, z):
    origin = (lat, lon, 200.0)
    xb, yb, zb = geodetic_to_enu(*enu_to_geodetic(x, y, z, origin), origin)
    assert math.dist((float(xb), float(yb), float(zb)), (x, y, z)) < 1e-3


def test_bad_origin():
    with pytest.raises(ValueError, match="latitude"):
        check_origin((91.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="origin must be"):
        check_origin((1.0, 2.0))
    with pytest.raises(ValueError, match="finite"):
        enu_to_geodetic(0.0, 0.0, 0.0, (math.nan, 0.0, 0.0))


def test_proj_agrees_with_the_ecef_formulas_to_a_millimetre_over_100_km():
    # the conversion is PROJ's (cart + topocentric); the module's own TR8350.2 / Bowring
    # formulas are the independent check
    from sim.geo.geodesy import ecef_to_geodetic, enu_basis, geodetic_to_ecef

    rng = np.random.default_rng(7)
    for origin in ((50.0771, 14.4178, 300.0), (-33.9, 151.2, 0.0), (78.2, 15.6, 40.0)):
        x, y, z = (
            rng.uniform(-1e5, 1e5, 500),
            rng.uniform(-1e5, 1e5, 500),
            rng.uniform(-50, 3e3, 500),
        )
        rot, o = enu_basis(origin)
        xe = o[0] + rot[0, 0] * x + rot[1, 0] * y + rot[2, 0] * z
        ye = o[1] + rot[0, 1] * x + rot[1, 1] * y + rot[2, 1] * z
        ze = o[2] + rot[0, 2] * x + rot[1, 2] * y + rot[2, 2] * z
        lat_f, lon_f, alt_f = ecef_to_geodetic(xe, ye, ze)
        lat, lon, alt = enu_to_geodetic(x, y, z, origin)
        # 1e-8 deg is about a millimetre
        np.testing.assert_allclose(lat, lat_f, atol=1e-8)
        np.testing.assert_allclose(lon, lon_f, atol=1e-8)
        np.testing.assert_allclose(alt, alt_f, atol=1e-3)
        bx, by, bz = geodetic_to_enu(lat_f, lon_f, alt_f, origin)
        np.testing.assert_allclose(
            np.column_stack([bx, by, bz]), np.column_stack([x, y, z]), atol=1e-3
        )
        gx, gy, gz = geodetic_to_ecef(lat, lon, alt)
        np.testing.assert_allclose(
            np.column_stack([gx, gy, gz]), np.column_stack([xe, ye, ze]), atol=1e-3
        )


@pytest.mark.parametrize("origin", [DEFAULT_ORIGIN, (-33.9, 151.2, 45.0), (69.6, 18.9, 300.0)])
def test_local_frame_matches_proj_at_the_origin_height(origin):
    """The scalar frame the flight loop uses gives PROJ's ENU of the point at the origin's
    height (x, y) to 0.1 mm over 20 km, and inverts to 1e-10 deg."""
    frame = LocalFrame(origin)
    rng = np.random.default_rng(7)
    for x, y in rng.uniform(-20_000.0, 20_000.0, size=(50, 2)):
        lat, lon, _ = enu_to_geodetic(x, y, 0.0, origin)
        lat, lon = float(lat), float(lon)
        px, py, _ = geodetic_to_enu(lat, lon, origin[2], origin)
        fx, fy = frame.enu_xy(lat, lon)
        assert abs(fx - float(px)) < 1e-4 and abs(fy - float(py)) < 1e-4
        blat, blon = frame.latlon(fx, fy)
        assert abs(blat - lat) < 1e-10 and abs(blon - lon) < 1e-10


def test_local_frame_by_hand_one_arc_minute_north():
    """One arc minute of latitude north of the equator at lon 0 on the ellipsoid: the meridian
    arc M dphi, M = a (1 - e^2) / (1 - e^2 sin^2 phi)^1.5 = 6335439.327 m at phi = 0, is
    1842.905 m; the chord the tangent plane measures is shorter by M dphi^3 / 6 (1e-4 m) and
    east is 0."""
    frame = LocalFrame((0.0, 0.0, 0.0))
    x, y = frame.enu_xy(1.0 / 60.0, 0.0)
    assert abs(x) < 1e-9
    assert y == pytest.approx(1842.9, abs=0.01)


@pytest.mark.parametrize(
    ("origin", "enu"),
    [
        # Prague, the default origin: the origin, a field corner, 10 km out and 3 km up
        (DEFAULT_ORIGIN, [(0.0, 0.0, 0.0), (250.0, -180.0, 35.0), (1e4, 1e4, 3e3)]),
        # on the equator at the antimeridian: east of the origin crosses lon 180
        ((0.0, 179.999, 0.0), [(500.0, 0.0, 0.0), (-1e4, 2e3, 120.0)]),
        # Svalbard and near the pole, where latitude is ill-conditioned for naive formulas
        ((78.2, 15.6, 40.0), [(5e4, -5e4, 10.0), (0.0, 0.0, -40.0)]),
        ((89.99, -60.0, 0.0), [(1111.0, 0.0, 100.0), (-3e3, 2e3, 0.0)]),
        # southern hemisphere, high origin, below the tangent plane
        ((-33.9, 151.2, 1800.0), [(-2e4, 3e4, -500.0)]),
    ],
)
def test_formulas_agree_with_proj_to_a_millimetre_at_hand_picked_points(origin, enu):
    """The log's PROJ-free conversion (`enu_to_geodetic_formulas`) lands within 1 mm of PROJ's:
    the distance between the two geodetic points, compared in ECEF metres."""
    from sim.geo.geodesy import enu_to_geodetic_formulas, geodetic_to_ecef

    x, y, z = np.array(enu, dtype=float).T
    lat_p, lon_p, alt_p = enu_to_geodetic(x, y, z, origin)
    lat_f, lon_f, alt_f = enu_to_geodetic_formulas(x, y, z, origin)
    assert lat_f.shape == x.shape
    gap_m = np.hypot.reduce(
        np.subtract(geodetic_to_ecef(lat_f, lon_f, alt_f), geodetic_to_ecef(lat_p, lon_p, alt_p)),
        axis=0,
    )
    assert float(gap_m.max()) < 1e-3
    np.testing.assert_allclose(alt_f, alt_p, atol=1e-3)
    # and the point really is (x, y, z) from the origin: PROJ's forward conversion
    bx, by, bz = geodetic_to_enu(lat_f, lon_f, alt_f, origin)
    np.testing.assert_allclose(np.column_stack([bx, by, bz]), np.array(enu), atol=1e-3)


def test_formulas_broadcast_like_proj_and_refuse_a_bad_origin():
    from sim.geo.geodesy import enu_to_geodetic_formulas

    lat, lon, alt = enu_to_geodetic_formulas(np.zeros((2, 3)), 5.0, 0.0, DEFAULT_ORIGIN)
    assert lat.shape == lon.shape == alt.shape == (2, 3)
    # 5 m north: the latitude grows by 5 m over the meridian radius M = a (1 - e^2) / W^3
    # (6.3747e6 m at 50.08 deg, 4.494e-5 deg); the longitude does not move
    np.testing.assert_allclose(lat - DEFAULT_ORIGIN[0], 4.494e-5, rtol=1e-3)
    np.testing.assert_allclose(lon, DEFAULT_ORIGIN[1], atol=1e-12)
    np.testing.assert_allclose(alt, 0.0, atol=1e-5)
    with pytest.raises(ValueError, match="latitude"):
        enu_to_geodetic_formulas(0.0, 0.0, 0.0, (91.0, 0.0, 0.0))
