"""Obstacle queries for the lifting of maneuvers (thesis 4.3, "Obstacle avoidance").

The thesis checks every sample of a maneuver against the obstacles around the field and raises
each colliding sample "to a new altitude level without collision" (section 4.3). This module
answers that question, and the ones the plan checker and the flight evaluation ask, for many
points at once.

Model. An obstacle is a vertical prism: a simple polygon footprint (ENU metres) with a height
`height_m` above flat ground (`planner.mission.Obstacle`). With a horizontal clearance `c_h` and
a vertical clearance `c_v` its *clearance volume* is

    { (x, y, z) : d_h((x, y), footprint) <= c_h  and  z < height + c_v },

where d_h is the horizontal distance to the footprint (0 inside it). A point is safe iff it is
outside every clearance volume, so the altitude a point (x, y) requires is

    required_alt(x, y) = max over obstacles with d_h <= c_h of (height + c_v),   0 if none.

All queries are vectorised numpy over the points: a bounding-box prefilter picks the few points
near each obstacle, then exact point-to-edge distances and an even-odd crossing test run on those
only (no Python loop over points; the loop is over obstacles and their edges). Creating shapely
points for 1e6 samples alone takes ~0.6 s here, so shapely is used for validation only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Polygon

from planner.mission import Obstacle

_CHUNK = 1 << 17

__all__ = [
    "ObstacleField",
    "coverable_region",
    "validate_obstacles",
]


def _label(i: int, ob: Obstacle) -> str:
    return f"obstacle {ob.name!r} (index {i})" if ob.name else f"obstacle index {i}"


def _check_clearances(clearance_h_m: float, clearance_v_m: float) -> None:
    for name, v in (("clearance_h_m", clearance_h_m), ("clearance_v_m", clearance_v_m)):
        if not math.isfinite(v) or v < 0.0:
            raise ValueError(f"{name} must be finite and >= 0, got {v!r}")


def _polygon(points: object, what: str) -> Polygon:
    """A valid, non-degenerate shapely polygon from vertex tuples, or ValueError naming `what`."""
    try:
        xy = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: polygon vertices are not numbers") from None
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError(f"{what}: polygon must be a sequence of (x, y) pairs")
    if not np.all(np.isfinite(xy)):
        raise ValueError(f"{what}: polygon has non-finite coordinates")
    if len(xy) >= 2 and np.allclose(xy[0], xy[-1]):
        xy = xy[:-1]
    if len(xy) < 3:
        raise ValueError(f"{what}: polygon needs at least 3 distinct vertices, got {len(xy)}")
    poly = Polygon(xy)
    if not poly.is_valid:
        reason = shapely.is_valid_reason(poly)
        raise ValueError(f"{what}: invalid polygon ({reason})")
    if not poly.area > 0.0:
        raise ValueError(f"{what}: polygon has zero area")
    return poly


def _check_obstacle(i: int, ob: Obstacle) -> Polygon:
    h = ob.height_m
    if not isinstance(h, (int, float)) or not math.isfinite(h) or h <= 0.0:
        raise ValueError(f"{_label(i, ob)}: height_m must be finite and > 0, got {h!r}")
    return _polygon(ob.polygon_xy, _label(i, ob))


def _edges(poly: Polygon) -> np.ndarray:
    """(E, 4) array of edges x1, y1, x2, y2 of the exterior ring."""
    ring = np.asarray(poly.exterior.coords, dtype=float)
    return np.column_stack([ring[:-1], ring[1:]])


def _boundary_distance_inside(
    edges: np.ndarray, x: np.ndarray, y: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Distance from each point to the polygon boundary and whether it is inside (even-odd)."""
    d2 = np.full(x.shape, np.inf)
    inside = np.zeros(x.shape, dtype=bool)
    t = np.empty(x.shape)
    u = np.empty(x.shape)
    for x1, y1, x2, y2 in edges:
        ex, ey = x2 - x1, y2 - y1
        px = x - x1
        py = y - y1
        # t = clip((p . e) / |e|^2, 0, 1); squared distance to the closest point of the edge.
        np.multiply(px, ex / (ex * ex + ey * ey), out=t)
        t += py * (ey / (ex * ex + ey * ey))
        np.clip(t, 0.0, 1.0, out=t)
        np.multiply(t, ex, out=u)
        np.subtract(px, u, out=u)
        np.square(u, out=u)
        np.multiply(t, ey, out=t)
        np.subtract(py, t, out=t)
        np.square(t, out=t)
        u += t
        np.minimum(d2, u, out=d2)
        if ey != 0.0:
            # Crossing test: the edge straddles the point's y and crosses to its right.
            crosses = (y1 > y) != (y2 > y)
            crosses &= px * ey < py * ex if ey > 0 else px * ey > py * ex
            inside ^= crosses
    return np.sqrt(d2), inside


@dataclass(frozen=True)
class ObstacleField:
    """Obstacles with their clearances, ready for vectorised queries over many points.

    Build with `ObstacleField(mission.obstacles, options.clearance_h_m, options.clearance_v_m)`.
    Each obstacle is checked on construction (valid polygon, finite positive height); the checks
    against the field are in `validate_obstacles`.
    """

    obstacles: tuple[Obstacle, ...]
    clearance_h_m: float
    clearance_v_m: float
    _edges: tuple[np.ndarray, ...] = field(init=False, repr=False, compare=False)
    _bbox: np.ndarray = field(init=False, repr=False, compare=False)
    _height: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _check_clearances(self.clearance_h_m, self.clearance_v_m)
        polys = [_check_obstacle(i, ob) for i, ob in enumerate(self.obstacles)]
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        object.__setattr__(self, "_edges", tuple(_edges(p) for p in polys))
        bbox = np.array([p.bounds for p in polys], dtype=float).reshape(-1, 4)
        object.__setattr__(self, "_bbox", bbox)
        object.__setattr__(
            self, "_height", np.array([ob.height_m for ob in self.obstacles], dtype=float)
        )

    @property
    def tops_m(self) -> np.ndarray:
        """Height + vertical clearance of each obstacle: the altitude it requires near it."""
        return self._height + self.clearance_v_m

    def _near(self, k: int, x: np.ndarray, y: np.ndarray, margin: float) -> np.ndarray:
        """Indices of points within `margin` of obstacle k's bounding box."""
        x0, y0, x1, y1 = self._bbox[k]
        m = (x >= x0 - margin) & (x <= x1 + margin) & (y >= y0 - margin) & (y <= y1 + margin)
        return np.flatnonzero(m)

    def horizontal_distance_m(self, k: int, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """Horizontal distance from each point to obstacle k's footprint (0 inside it)."""
        x, y = _xy(x_m, y_m)
        d, inside = _boundary_distance_inside(self._edges[k], x, y)
        return np.where(inside, 0.0, d)

    def required_alt_m(self, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """For each point, max(height + c_v) over obstacles within c_h horizontally; 0 if none.

        "Within" is d_h <= c_h, inclusive. Shape follows the broadcast of x_m and y_m.
        """
        x, y = _xy(x_m, y_m)
        shape = x.shape
        x, y = x.ravel(), y.ravel()
        out = np.zeros(x.shape)
        tops = self.tops_m
        for k in range(len(self.obstacles)):
            idx = self._near(k, x, y, self.clearance_h_m)
            if idx.size == 0:
                continue
            idx = idx[out[idx] < tops[k]]  # only points this obstacle could raise
            if idx.size == 0:
                continue
            d, inside = _boundary_distance_inside(self._edges[k], x[idx], y[idx])
            hit = idx[inside | (d <= self.clearance_h_m)]
            out[hit] = tops[k]
        return out.reshape(shape)

    def clearance_violations(self, xyz_m: np.ndarray, tol_m: float = 1e-9) -> np.ndarray:
        """Boolean mask (N,): the point is inside some obstacle's clearance volume.

        That is z < required_alt_m(x, y) - tol_m: within c_h horizontally (inclusive) and below
        height + c_v. A point exactly at height + c_v is safe (it is where lifting puts it).
        """
        p = _xyz(xyz_m)
        return p[:, 2] < self.required_alt_m(p[:, 0], p[:, 1]) - tol_m

    def min_clearance_m(self, xyz_m: np.ndarray) -> np.ndarray:
        """Signed Euclidean distance (N,) from each point to the nearest solid obstacle prism.

        Below an obstacle's top it is the horizontal distance to the footprint; above the top it
        is sqrt(d_h^2 + (z - height)^2), which over the footprint is just z - height. Inside a
        prism it is negative: minus the depth, min(distance to the footprint edge, height - z).
        +inf when there are no obstacles. This measures distance to the obstacle itself, not the
        margin left in the clearance volume (that box-shaped volume is what
        `clearance_violations` tests); compare it with c_h (beside) or c_v (above) as needed.
        """
        p = _xyz(xyz_m)
        best = np.full(len(p), np.inf)
        if not self.obstacles:
            return best
        for a in range(0, len(p), _CHUNK):
            best[a : a + _CHUNK] = self._min_clearance_chunk(p[a : a + _CHUNK])
        return best

    def _signed_distance(self, k: int, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        d, inside = _boundary_distance_inside(self._edges[k], x, y)
        dz = z - self._height[k]
        dh = np.where(inside, 0.0, d)
        c = np.where(dz >= 0.0, np.hypot(dh, np.maximum(dz, 0.0)), dh)
        return np.where(inside & (dz < 0.0), -np.minimum(d, -dz), c)

    def _min_clearance_chunk(self, p: np.ndarray) -> np.ndarray:
        x, y, z = p[:, 0], p[:, 1], p[:, 2]
        # Lower bounds from the bounding boxes (K, n): exact distances are computed first for the
        # obstacle with the smallest bound, then only where another bound beats the best so far.
        b = self._bbox
        bx = np.maximum(np.maximum(b[:, :1] - x, x - b[:, 2:3]), 0.0)
        by = np.maximum(np.maximum(b[:, 1:2] - y, y - b[:, 3:4]), 0.0)
        bz = np.maximum(z - self._height[:, None], 0.0)
        lb2 = bx * bx + by * by + bz * bz  # squared lower bound
        first = np.argmin(lb2, axis=0)
        best = np.full(len(p), np.inf)
        for k in range(len(self.obstacles)):
            idx = np.flatnonzero(first == k)
            if idx.size:
                best[idx] = self._signed_distance(k, x[idx], y[idx], z[idx])
        for k in range(len(self.obstacles)):
            # A point already inside a prism (best <= 0) can only get deeper inside another.
            cand = np.where(best > 0.0, lb2[k] < best * best, lb2[k] == 0.0)
            idx = np.flatnonzero(cand & (first != k))
            if idx.size:
                c = self._signed_distance(k, x[idx], y[idx], z[idx])
                best[idx] = np.minimum(best[idx], c)
        return best


def _xy(x_m: np.ndarray, y_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x, y = np.broadcast_arrays(np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float))
    return x, y


def _xyz(xyz_m: np.ndarray) -> np.ndarray:
    p = np.asarray(xyz_m, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"xyz_m must have shape (N, 3), got {p.shape}")
    return p


def coverable_region(
    field_xy: tuple[tuple[float, float], ...],
    obstacles: tuple[Obstacle, ...],
    clearance_h_m: float,
    clearance_v_m: float,
    coverage_alt_m: float | None = None,
) -> shapely.Geometry:
    """The part of the field that can be flown at coverage altitude.

    The field minus the footprints, grown by c_h, of the obstacles whose clearance volume reaches
    the coverage altitude (height + c_v > coverage_alt_m). With coverage_alt_m None every obstacle
    counts (the conservative reading). The footprint is grown with round joins, matching the
    d_h <= c_h test of `ObstacleField`.
    """
    _check_clearances(clearance_h_m, clearance_v_m)
    region = _polygon(field_xy, "field")
    blocking = []
    for i, ob in enumerate(obstacles):
        poly = _check_obstacle(i, ob)
        if coverage_alt_m is None or ob.height_m + clearance_v_m > coverage_alt_m:
            blocking.append(poly.buffer(clearance_h_m) if clearance_h_m > 0 else poly)
    if blocking:
        region = region.difference(shapely.union_all(blocking))
    return region


def validate_obstacles(
    field_xy: tuple[tuple[float, float], ...],
    obstacles: tuple[Obstacle, ...],
    clearance_h_m: float,
    clearance_v_m: float,
    coverage_alt_m: float | None = None,
) -> None:
    """Raise ValueError (one line, naming the obstacle by name or index) if the input is unusable.

    Checked: clearances finite and >= 0; the field a valid polygon with area; each obstacle a
    valid, simple polygon with area and a finite height > 0; no obstacle overlapping the field's
    interior (sharing boundary points or edges is allowed: the thesis puts obstacles *around* the
    field).

    Impossible problem: the field is meant to be covered at coverage altitude, so a problem is
    impossible when nothing of it can be flown there, i.e. `coverable_region` (the field minus the
    blocking footprints grown by c_h) has no area left (< 1e-9 of the field's area). An obstacle
    blocks if height + c_v > coverage_alt_m; without coverage_alt_m every obstacle blocks. Losing
    only part of the field is not an error: the planner lifts or shortens those passes and the
    coverage report shows the loss.
    """
    _check_clearances(clearance_h_m, clearance_v_m)
    if coverage_alt_m is not None and (not math.isfinite(coverage_alt_m) or coverage_alt_m <= 0):
        raise ValueError(f"coverage_alt_m must be finite and > 0, got {coverage_alt_m!r}")
    fpoly = _polygon(field_xy, "field")
    for i, ob in enumerate(obstacles):
        poly = _check_obstacle(i, ob)
        if fpoly.relate_pattern(poly, "T********"):
            raise ValueError(f"{_label(i, ob)} overlaps the field interior")
    region = coverable_region(field_xy, obstacles, clearance_h_m, clearance_v_m, coverage_alt_m)
    if region.area <= 1e-9 * fpoly.area:
        raise ValueError(
            f"clearances leave nothing of the field coverable: clearance_h_m={clearance_h_m} "
            "around the obstacles covers the whole field"
        )
