"""Local ENU metres <-> WGS84 geodetic coordinates around a geodetic origin.

The planner and the simulator work in a local ENU frame (x east, y north, z up) whose origin is
a geodetic point (lat_deg, lon_deg, alt_m). Log formats that carry geographic positions (MCAP
LocationFix, MAVLink missions and telemetry, GeoJSON, KML) need WGS84 latitude, longitude and
height. The conversion is PROJ's (through pyproj), a pipeline of two exact operations:
`+proj=cart` (geodetic -> Earth-centred Earth-fixed) and `+proj=topocentric` (ECEF -> the local
tangent plane at the origin), inverted for ENU -> geodetic. The same two steps are written out
here as well (`geodetic_to_ecef`, `ecef_to_geodetic`, `enu_basis`), as the independent check
the tests compare PROJ with, as `enu_to_geodetic_formulas`, the conversion of the flight log's
map and GIS files (`sim.gis_export`: a process that writes a log need not import pyproj, a
tenth of a second), and as `LocalFrame`, the scalar form the flight loop calls at every step
(PROJ's per-call cost is tens of microseconds; this is about one):

- geodetic -> ECEF: X = (N + h) cos(phi) cos(lam), Y = (N + h) cos(phi) sin(lam),
  Z = (N (1 - e^2) + h) sin(phi), with the prime-vertical radius N = a / sqrt(1 - e^2 sin^2 phi)
  (NIMA TR8350.2, "Department of Defense World Geodetic System 1984", eq. 4-14);
- ECEF -> ENU: the rotation of the local tangent plane at the origin,
  e = (-sin lam, cos lam, 0), n = (-sin phi cos lam, -sin phi sin lam, cos phi),
  u = (cos phi cos lam, cos phi sin lam, sin phi);
- ECEF -> geodetic: Bowring's (1976) parametric-latitude iteration, started from his closed-form
  first guess and repeated to convergence (three passes are below 1e-12 rad from the surface of
  the Earth to 1000 km up); the height uses the form h = p cos(phi) + Z sin(phi) - a^2 / N,
  which is well conditioned at every latitude.

WGS84: a = 6378137 m, f = 1 / 298.257223563.

`alt_m` is the height above the WGS84 ellipsoid. The project's ground is the flat plane z = 0
through the origin, so heights above ground are the ENU z, not the geodetic height difference
(which grows by d^2 / (2 R), 7.8 m at 10 km, on the curved Earth); exporters that need an
altitude above home write z.

`LocalFrame` (for the simulator, whose ground is JSBSim's: the ellipsoid at the origin's height
plus terrain) maps a geodetic point to the horizontal ENU position of the point below it at the
origin's height, exactly (ECEF and the tangent-plane rotation above), and back (the height in
the tangent-plane frame found by Newton's iteration so that the point lies at the origin's
height); the height above ground is the simulator's own, not the tangent plane's z.

Default origin (`DEFAULT_ORIGIN`): lat 50.0771 deg, lon 14.4178 deg, alt 0 m (Prague).
Everything but `LocalFrame` is vectorised over numpy arrays (broadcasting like numpy).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_B_M = WGS84_A_M * (1.0 - WGS84_F)
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)  # first eccentricity squared
WGS84_EP2 = WGS84_E2 / (1.0 - WGS84_E2)  # second eccentricity squared

Origin = tuple[float, float, float]
DEFAULT_ORIGIN: Origin = (50.0771, 14.4178, 0.0)
"""(lat_deg, lon_deg, alt_m): Prague, on the ellipsoid."""

_BOWRING_PASSES = 3


def check_origin(origin: Origin) -> Origin:
    """The origin as three floats; ValueError if it is not a valid geodetic point."""
    try:
        lat, lon, alt = (float(v) for v in origin)
    except (TypeError, ValueError):
        raise ValueError(f"origin must be (lat_deg, lon_deg, alt_m), got {origin!r}") from None
    if not (math.isfinite(lat) and math.isfinite(lon) and math.isfinite(alt)):
        raise ValueError(f"origin must be finite, got {origin!r}")
    if not -90.0 < lat < 90.0:
        raise ValueError(f"origin latitude must be in (-90, 90) deg, got {lat}")
    if not -180.0 <= lon <= 180.0:
        raise ValueError(f"origin longitude must be in [-180, 180] deg, got {lon}")
    return (lat, lon, alt)


def geodetic_to_ecef(
    lat_deg: np.ndarray | float, lon_deg: np.ndarray | float, alt_m: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """WGS84 geodetic (deg, deg, m above the ellipsoid) to ECEF metres."""
    phi = np.radians(np.asarray(lat_deg, dtype=float))
    lam = np.radians(np.asarray(lon_deg, dtype=float))
    h = np.asarray(alt_m, dtype=float)
    sphi = np.sin(phi)
    n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * sphi * sphi)
    r = (n + h) * np.cos(phi)
    return r * np.cos(lam), r * np.sin(lam), (n * (1.0 - WGS84_E2) + h) * sphi


def ecef_to_geodetic(
    x_m: np.ndarray | float, y_m: np.ndarray | float, z_m: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ECEF metres to WGS84 geodetic (lat_deg, lon_deg, alt_m above the ellipsoid)."""
    x = np.asarray(x_m, dtype=float)
    y = np.asarray(y_m, dtype=float)
    z = np.asarray(z_m, dtype=float)
    p = np.hypot(x, y)
    lam = np.arctan2(y, x)
    # Bowring: parametric latitude beta, geodetic latitude phi from
    # tan(phi) = (Z + e'^2 b sin^3 beta) / (p - e^2 a cos^3 beta), tan(beta) = (1 - f) tan(phi).
    beta = np.arctan2(z, (1.0 - WGS84_F) * p)
    for _ in range(_BOWRING_PASSES):
        sb, cb = np.sin(beta), np.cos(beta)
        phi = np.arctan2(z + WGS84_EP2 * WGS84_B_M * sb**3, p - WGS84_E2 * WGS84_A_M * cb**3)
        beta = np.arctan2((1.0 - WGS84_F) * np.sin(phi), np.cos(phi))
    sphi, cphi = np.sin(phi), np.cos(phi)
    n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * sphi * sphi)
    h = p * cphi + z * sphi - WGS84_A_M * WGS84_A_M / n
    return np.degrees(phi), np.degrees(lam), h


def enu_basis(origin: Origin) -> tuple[np.ndarray, np.ndarray]:
    """(R, o): rows of R are the e, n, u unit vectors in ECEF; o is the origin in ECEF."""
    lat, lon, alt = check_origin(origin)
    phi, lam = math.radians(lat), math.radians(lon)
    sp, cp, sl, cl = math.sin(phi), math.cos(phi), math.sin(lam), math.cos(lam)
    rot = np.array([[-sl, cl, 0.0], [-sp * cl, -sp * sl, cp], [cp * cl, cp * sl, sp]])
    o = np.array([float(v) for v in geodetic_to_ecef(lat, lon, alt)])
    return rot, o


@dataclass(frozen=True)
class LocalFrame:
    """Scalar geodetic <-> horizontal ENU at an origin, exact on the WGS84 ellipsoid.

    `enu_xy(lat, lon)` is the ENU (x east, y north) of the point (lat, lon, origin height):
    the same numbers as `geodetic_to_enu(lat, lon, origin_alt)[:2]` (PROJ), to well under a
    millimetre within 100 km. `latlon(x, y)` inverts it. Plain floats in and out, no numpy.
    """

    origin: Origin = DEFAULT_ORIGIN
    _basis: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lat, lon, alt = check_origin(self.origin)
        object.__setattr__(self, "origin", (lat, lon, alt))
        rot, o = enu_basis((lat, lon, alt))
        object.__setattr__(self, "_basis", (*map(float, rot.ravel()), *map(float, o)))

    def enu_xy(self, lat_deg: float, lon_deg: float) -> tuple[float, float]:
        """(x_m, y_m) east and north of the origin, of the point at the origin's height."""
        e0, e1, _, n0, n1, n2, _, _, _, ox, oy, oz = self._basis
        phi, lam = math.radians(lat_deg), math.radians(lon_deg)
        sphi = math.sin(phi)
        n = WGS84_A_M / math.sqrt(1.0 - WGS84_E2 * sphi * sphi)
        h = self.origin[2]
        r = (n + h) * math.cos(phi)
        dx = r * math.cos(lam) - ox
        dy = r * math.sin(lam) - oy
        dz = (n * (1.0 - WGS84_E2) + h) * sphi - oz
        return e0 * dx + e1 * dy, n0 * dx + n1 * dy + n2 * dz

    def latlon(self, x_m: float, y_m: float) -> tuple[float, float]:
        """(lat_deg, lon_deg) of the point at the origin's height whose `enu_xy` is (x, y)."""
        e0, e1, e2, n0, n1, n2, u0, u1, u2, ox, oy, oz = self._basis
        h0 = self.origin[2]
        z = -(x_m * x_m + y_m * y_m) / (2.0 * WGS84_A_M)  # the ellipsoid falls below the plane
        for _ in range(3):  # d(height)/dz is 1 to 1e-6 within 100 km: 3 passes reach 1e-12 m
            ex = ox + e0 * x_m + n0 * y_m + u0 * z
            ey = oy + e1 * x_m + n1 * y_m + u1 * z
            ez = oz + e2 * x_m + n2 * y_m + u2 * z
            lat, lon, h = ecef_to_geodetic(ex, ey, ez)
            z -= float(h) - h0
        return float(lat), float(lon)


@functools.lru_cache(maxsize=64)
def _topocentric(origin: Origin):
    """PROJ's geodetic (lon, lat deg, h m) -> ENU pipeline at `origin` (cached per origin)."""
    from pyproj import Transformer

    lat, lon, alt = origin
    return Transformer.from_pipeline(
        "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad "
        "+step +proj=cart +ellps=WGS84 "
        f"+step +proj=topocentric +ellps=WGS84 +lat_0={lat!r} +lon_0={lon!r} +h_0={alt!r}"
    )


def _shaped(a, b, c) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a, b, c = np.broadcast_arrays(
        np.asarray(a, dtype=float), np.asarray(b, dtype=float), np.asarray(c, dtype=float)
    )
    return a, b, c


def _out(shape, *cols) -> tuple[np.ndarray, ...]:
    return tuple(np.asarray(v, dtype=float).reshape(shape) for v in cols)


def geodetic_to_enu(
    lat_deg: np.ndarray | float,
    lon_deg: np.ndarray | float,
    alt_m: np.ndarray | float,
    origin: Origin = DEFAULT_ORIGIN,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """WGS84 geodetic to local ENU metres (x east, y north, z up) at `origin` (PROJ)."""
    o = tuple(float(v) for v in check_origin(origin))
    lat, lon, alt = _shaped(lat_deg, lon_deg, alt_m)
    x, y, z = _topocentric(o).transform(lon.ravel(), lat.ravel(), alt.ravel())
    return _out(lat.shape, x, y, z)


def enu_to_geodetic(
    x_m: np.ndarray | float,
    y_m: np.ndarray | float,
    z_m: np.ndarray | float,
    origin: Origin = DEFAULT_ORIGIN,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Local ENU metres at `origin` to WGS84 (lat_deg, lon_deg, alt_m above the ellipsoid)."""
    from pyproj.enums import TransformDirection

    o = tuple(float(v) for v in check_origin(origin))
    x, y, z = _shaped(x_m, y_m, z_m)
    lon, lat, alt = _topocentric(o).transform(
        x.ravel(), y.ravel(), z.ravel(), direction=TransformDirection.INVERSE
    )
    return _out(x.shape, lat, lon, alt)


def enu_to_geodetic_formulas(
    x_m: np.ndarray | float,
    y_m: np.ndarray | float,
    z_m: np.ndarray | float,
    origin: Origin = DEFAULT_ORIGIN,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`enu_to_geodetic` without PROJ: the same two exact steps written out (the module
    docstring), ENU -> ECEF by the transposed tangent-plane rotation, X = o + R^T (e, n, u)
    (`enu_basis`), then ECEF -> geodetic by Bowring's iteration (`ecef_to_geodetic`). Agrees
    with PROJ to well under a millimetre (tests); for the flight log's map and GIS files,
    whose one conversion is not worth pyproj's import (a tenth of a second a process)."""
    rot, o = enu_basis(origin)
    x, y, z = _shaped(x_m, y_m, z_m)
    ex = o[0] + rot[0, 0] * x + rot[1, 0] * y + rot[2, 0] * z
    ey = o[1] + rot[0, 1] * x + rot[1, 1] * y + rot[2, 1] * z
    ez = o[2] + rot[1, 2] * y + rot[2, 2] * z  # rot[0, 2] (east's Z) is 0
    return ecef_to_geodetic(ex, ey, ez)


@functools.lru_cache(maxsize=16)
def _to_wgs84(crs: str):
    from pyproj import CRS, Transformer
    from pyproj.exceptions import CRSError

    try:
        src = CRS.from_user_input(crs)
    except CRSError as e:
        raise ValueError(f"unknown CRS {crs!r} ({e})") from None
    return Transformer.from_crs(src, "EPSG:4326", always_xy=True)


def crs_to_lonlat(x: np.ndarray, y: np.ndarray, crs: str) -> tuple[np.ndarray, np.ndarray]:
    """(lon, lat) WGS84 degrees of points (x, y) in `crs` (any CRS PROJ knows: "EPSG:32633",
    WKT, a PROJ string), axis order x = easting / longitude; ValueError for an unknown CRS."""
    a, b = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    lon, lat = _to_wgs84(crs).transform(a.ravel(), b.ravel())
    return np.asarray(lon, dtype=float).reshape(a.shape), np.asarray(lat, dtype=float).reshape(
        a.shape
    )
