"""The raster of the field: camera footprints counted over ground cells, with occlusion by prisms.

The thesis (000_1dbc527427ca7ccc, ch. 3, eq. 3.1 and sec. 5.3) counts a part of the field as
covered when the UAV passed over it within the cover radius. Here a ground cell counts as seen
by a frame when its centre is inside the frame's footprint (`sim.evaluate.camera`) and the line
of sight from the camera to it does not pass through an obstacle prism below the prism's top
nor, over terrain, below the ground itself (a hill hides the slope behind it).

Raster: cells of `resolution_m` over the field's bounding box; cell (j, i) has its centre at
(x0 + (i + 1/2) r, y0 + (j + 1/2) r), `count[j, i]` is the number of usable frames that saw it.
Only cells whose centre is inside the field count toward the field's area, so areas are
multiples of r^2 and exact to a raster cell.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from planner.geometry.terrain import Terrain
from planner.mission import CameraSpec, Obstacle
from sim.evaluate.camera import body_to_enu, camera_to_body, ground_footprints
from sim.evaluate.frames import Frames

# Upper bound on cells tested at once (frames x padded window): each array of a chunk is at most
# 2 MB (int64), so glibc keeps reusing the same heap memory from chunk to chunk; at 2^21 cells
# every 16 MB array was a fresh mapping, its pages faulted in anew, and the terrain's ray casts
# held ~140 MB (fields-hill: 85 000 page faults and 2.8 s an evaluation at 2^21, 17 000 and
# 1.3-2.2 s at 2^18). The raster is the same whatever the chunks.
CELL_BUDGET = 1 << 18


@dataclass(frozen=True)
class RasterGrid:
    """The raster: lower-left corner (x0, y0) (ENU m), cell side r (m), nx x ny cells; cell
    (j, i) spans [x0 + i r, x0 + (i + 1) r] x [y0 + j r, y0 + (j + 1) r]."""

    x0: float
    y0: float
    r: float
    nx: int
    ny: int


def field_raster(field: Polygon, resolution_m: float) -> tuple[RasterGrid, np.ndarray]:
    """The raster of `resolution_m` cells over the field's bounding box, and which cells have
    their centre inside the field, (ny, nx) bool (a copy of its own). Kept for the last few
    fields: a run rasterises its field for the planned coverage, then for the flown one."""
    grid, in_field = _field_raster(shapely.to_wkb(field), float(resolution_m))
    return grid, in_field.copy()


@functools.lru_cache(maxsize=4)
def _field_raster(field_wkb: bytes, r: float) -> tuple[RasterGrid, np.ndarray]:
    field = shapely.from_wkb(field_wkb)  # WKB keeps every coordinate's double exactly
    xmin, ymin, xmax, ymax = field.bounds
    grid = RasterGrid(
        x0=xmin,
        y0=ymin,
        r=r,
        nx=max(1, math.ceil((xmax - xmin) / r - 1e-9)),
        ny=max(1, math.ceil((ymax - ymin) / r - 1e-9)),
    )
    xc = grid.x0 + (np.arange(grid.nx) + 0.5) * r
    yc = grid.y0 + (np.arange(grid.ny) + 0.5) * r
    shapely.prepare(field)
    in_field = shapely.contains_xy(field, xc[None, :], yc[:, None])
    in_field.flags.writeable = False
    return grid, in_field


def field_polygon(field_xy, holes_xy: Sequence = ()) -> Polygon:
    """The field (ENU m vertices) less its holes as a shapely polygon; ValueError when it is
    not three or more finite vertices or not a valid polygon with positive area."""
    pts = np.asarray(field_xy, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 3 or not np.all(np.isfinite(pts)):
        raise ValueError("field_xy must be three or more finite (x, y) vertices")
    poly = Polygon(pts, [np.asarray(h, dtype=float) for h in holes_xy])
    if not poly.is_valid or poly.area <= 0.0:
        raise ValueError("field_xy is not a valid simple polygon with positive area")
    return poly


def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def occluded(
    cam: np.ndarray,
    px: np.ndarray,
    py: np.ndarray,
    ring: np.ndarray,
    height_m: float,
    pz: np.ndarray | float = 0.0,
) -> np.ndarray:
    """For lines of sight from cameras cam (M, 3) to ground points (px, py) (M,), whether they
    pass through the prism (ring (E+1, 2) closed, height_m) below its top.

    Height falls linearly from cam z to 0 along the sight line, so the part below the top is
    the 2D segment from Q = C + t_H (P - C), t_H = clip((z - H) / (z - z_P), 0, 1) (z_P = 0 on
    flat ground, the terrain's height at P otherwise), to P. It meets the
    prism iff that segment crosses an edge of the polygon or P lies inside it (exact in 2D).
    """
    cz = cam[:, 2]
    # with terrain, the ground point is at height pz and the line falls from cz to pz
    th = np.clip((cz - height_m) / np.maximum(cz - pz, 1e-12), 0.0, 1.0)
    qx = cam[:, 0] + th * (px - cam[:, 0])
    qy = cam[:, 1] + th * (py - cam[:, 1])
    hit = np.zeros(px.shape, dtype=bool)
    inside = np.zeros(px.shape, dtype=bool)
    for (ax, ay), (bx, by) in itertools.pairwise(ring):
        # Signs, not products: products of tiny orientations underflow to 0.
        s1 = np.sign(_orient(ax, ay, bx, by, qx, qy))
        s2 = np.sign(_orient(ax, ay, bx, by, px, py))
        s3 = np.sign(_orient(qx, qy, px, py, ax, ay))
        s4 = np.sign(_orient(qx, qy, px, py, bx, by))
        hit |= (s1 * s2 <= 0.0) & (s3 * s4 <= 0.0) & ~((s1 == 0.0) & (s2 == 0.0))
        # Crossing number for P (half-open rule on y).
        if ay != by:
            up = (ay <= py) != (by <= py)
            xint = ax + (py - ay) * (bx - ax) / (by - ay)
            inside ^= up & (px < xint)
    return hit | inside


@dataclass(frozen=True, eq=False)
class _Rays:
    """Terrain mode: cell-centre ground heights (ny, nx), camera-to-ENU rotations (K, 3, 3),
    the tangents of the half fields of view (along track, across track), the terrain and a
    bound on its steepest gradient (`terrain_gradient_bound`)."""

    ground: np.ndarray
    rot: np.ndarray
    tan_along: float
    tan_across: float
    terrain: Terrain
    gradient_bound: float


def rasterise(
    fp: np.ndarray,
    cam: np.ndarray,
    obstacles: Sequence[Obstacle],
    grid: RasterGrid,
    rays: _Rays | None = None,
) -> np.ndarray:
    """Count raster (ny, nx) of how many footprints fp (K, 4, 2, counter-clockwise) saw each
    cell, each footprint tested over its bounding-box window with four half-planes.

    With `rays` (terrain), fp only bounds the windows (K, M, 2), and a cell is seen when the
    ray from the camera to its ground point (x, y, g(x, y)) lies inside the view pyramid:
    in camera coordinates d = C^T (P - C_pos), |d_x / d_z| <= tan(fov_y / 2) and
    |d_y / d_z| <= tan(fov_x / 2), d_z > 0 (exact ray casting of the pinhole), and the terrain
    does not rise above the ray anywhere between (`_hide_behind_terrain`: a hill hides the
    ground behind it)."""
    nx, ny, r = grid.nx, grid.ny, grid.r
    counts = np.zeros(nx * ny, dtype=np.int64)
    if fp.shape[0] == 0:
        return counts.reshape(ny, nx).astype(np.int32)
    # Cell windows: centres inside each footprint's bounding box, clipped to the raster.
    lo, hi = fp.min(axis=1), fp.max(axis=1)
    i0 = np.clip(np.ceil((lo[:, 0] - grid.x0) / r - 0.5), 0, nx).astype(np.int64)
    i1 = np.clip(np.floor((hi[:, 0] - grid.x0) / r - 0.5), -1, nx - 1).astype(np.int64)
    j0 = np.clip(np.ceil((lo[:, 1] - grid.y0) / r - 0.5), 0, ny).astype(np.int64)
    j1 = np.clip(np.floor((hi[:, 1] - grid.y0) / r - 0.5), -1, ny - 1).astype(np.int64)
    w, h = i1 - i0 + 1, j1 - j0 + 1
    live = (w > 0) & (h > 0)
    if not np.any(live):
        return counts.reshape(ny, nx).astype(np.int32)
    fp, cam, i0, j0, w, h = fp[live], cam[live], i0[live], j0[live], w[live], h[live]
    rot = rays.rot[live] if rays is not None else None

    # Which frames could have a line of sight through each obstacle: the region spanned by
    # the camera's ground point and its footprint meets the obstacle's bounding box.
    obs = _near_obstacles(
        obstacles, np.minimum(lo[live], cam[:, :2]), np.maximum(hi[live], cam[:, :2])
    )

    # Chunks of frames, sorted by window side, padded to the chunk's largest window.
    side = np.maximum(w, h)
    order = np.argsort(side, kind="stable")
    a, k_all = 0, order.shape[0]
    while a < k_all:
        # Largest b with (b - a) * side[order[b - 1]]^2 <= budget (monotone in b).
        cost = np.arange(1, k_all - a + 1) * side[order[a:]] ** 2
        b = a + max(1, int(np.searchsorted(cost, CELL_BUDGET, side="right")))
        idx = order[a:b]
        a = b
        hw, ww = int(h[idx].max()), int(w[idx].max())
        jj = j0[idx, None] + np.arange(hw)  # (k, H)
        ii = i0[idx, None] + np.arange(ww)  # (k, W)
        yc = (grid.y0 + (jj + 0.5) * r)[:, :, None]
        xc = (grid.x0 + (ii + 0.5) * r)[:, None, :]
        inside = (
            ((np.arange(hw) < h[idx, None])[:, :, None])
            & ((np.arange(ww) < w[idx, None])[:, None, :])
        )
        if rays is None:
            _inside_footprints(inside, fp[idx], xc, yc)
        else:
            _inside_views(inside, rays, rot[idx], cam[idx], ii, jj, xc, yc, grid)
            _hide_behind_terrain(inside, rays, cam[idx], ii, jj, grid)
        _hide_occluded(inside, obs, idx, cam, ii, jj, grid, rays)
        flat = jj[:, :, None] * nx + ii[:, None, :]
        counts += np.bincount(flat[inside], minlength=nx * ny)
    return counts.reshape(ny, nx).astype(np.int32)


def _near_obstacles(
    obstacles: Sequence[Obstacle], span_lo: np.ndarray, span_hi: np.ndarray
) -> list[tuple[np.ndarray, float, np.ndarray, np.ndarray, np.ndarray]]:
    """The obstacles with a height, each as (closed ring, height, bounding box lo, hi, near):
    near (K,) marks the frames whose span (camera ground point and footprint, span_lo /
    span_hi (K, 2)) meets the obstacle's bounding box."""
    obs = []
    for ob in obstacles:
        if ob.height_m <= 0.0:
            continue
        ring = np.asarray(ob.polygon_xy, dtype=float)
        ring = np.vstack([ring, ring[:1]])
        blo, bhi = ring.min(axis=0), ring.max(axis=0)
        near = np.all((span_lo <= bhi) & (span_hi >= blo), axis=1)
        if np.any(near):
            obs.append((ring, float(ob.height_m), blo, bhi, near))
    return obs


def _inside_footprints(inside: np.ndarray, q: np.ndarray, xc: np.ndarray, yc: np.ndarray) -> None:
    """Keep in `inside` (k, H, W) the cell centres (xc, yc) inside the footprints q (k, 4, 2,
    counter-clockwise): on the left of all four edges."""
    for e in range(4):
        px, py = q[:, e, 0, None, None], q[:, e, 1, None, None]
        ex = q[:, (e + 1) % 4, 0, None, None] - px
        ey = q[:, (e + 1) % 4, 1, None, None] - py
        inside &= ex * (yc - py) - ey * (xc - px) >= 0.0


def _inside_views(
    inside: np.ndarray,
    rays: _Rays,
    rr: np.ndarray,
    c3: np.ndarray,
    ii: np.ndarray,
    jj: np.ndarray,
    xc: np.ndarray,
    yc: np.ndarray,
    grid: RasterGrid,
) -> None:
    """Keep in `inside` (k, H, W) the cells whose ground point is inside the view pyramid of the
    cameras at c3 (k, 3) with ENU <- camera rotations rr (k, 3, 3) (terrain mode)."""
    jc = np.clip(jj, 0, grid.ny - 1)[:, :, None]
    ic = np.clip(ii, 0, grid.nx - 1)[:, None, :]
    gz = rays.ground[jc, ic]
    dx = xc - c3[:, 0, None, None]
    dy = yc - c3[:, 1, None, None]
    dz = gz - c3[:, 2, None, None]
    cxv = rr[:, 0, 0, None, None] * dx + rr[:, 1, 0, None, None] * dy
    cxv = cxv + rr[:, 2, 0, None, None] * dz
    cyv = rr[:, 0, 1, None, None] * dx + rr[:, 1, 1, None, None] * dy
    cyv = cyv + rr[:, 2, 1, None, None] * dz
    czv = rr[:, 0, 2, None, None] * dx + rr[:, 1, 2, None, None] * dy
    czv = czv + rr[:, 2, 2, None, None] * dz
    inside &= czv > 0.0
    inside &= np.abs(cxv) <= rays.tan_along * czv
    inside &= np.abs(cyv) <= rays.tan_across * czv


def terrain_gradient_bound(terrain: Terrain) -> float:
    """An upper bound of |grad z| of the bilinear terrain anywhere: inside a grid cell dz/dx is
    a convex combination of the two x-edge slopes (and dz/dy of the y-edge ones), so
    |grad z| <= hypot(max |x-edge slope|, max |y-edge slope|)."""
    z = terrain.z_m
    sx = float(np.max(np.abs(np.diff(z, axis=1)))) / terrain.dx_m
    sy = float(np.max(np.abs(np.diff(z, axis=0)))) / terrain.dy_m
    return math.hypot(sx, sy)


def _hide_behind_terrain(
    inside: np.ndarray,
    rays: _Rays,
    c3: np.ndarray,
    ii: np.ndarray,
    jj: np.ndarray,
    grid: RasterGrid,
) -> None:
    """Clear in `inside` (k, H, W) the cells whose line of sight from the camera c3 (k, 3) to
    their ground point passes below the terrain (self-occlusion).

    Screen (exact): going from the ground point P toward the camera, the line rises
    (z_C - z_P) / D per horizontal metre (D the horizontal distance) and the terrain at most
    `gradient_bound`, so a line steeper than that is never below the ground. The others are
    marched at a quarter of a raster cell from P to the camera, against the bilinear terrain."""
    f, jw, iw = np.nonzero(inside)
    if f.size == 0:
        return
    r = grid.r
    px = grid.x0 + (ii[f, iw] + 0.5) * r
    py = grid.y0 + (jj[f, jw] + 0.5) * r
    pz = rays.ground[jj[f, jw], ii[f, iw]]
    cam = c3[f]
    d = np.hypot(cam[:, 0] - px, cam[:, 1] - py)
    cand = np.flatnonzero(cam[:, 2] - pz < rays.gradient_bound * d)
    step = 0.25 * r
    for a in range(0, cand.size, 4096):
        sel = cand[a : a + 4096]
        n = int(np.ceil(float(d[sel].max()) / step))
        if n < 2:
            continue
        u = np.arange(1, n)[None, :] * (step / np.maximum(d[sel], 1e-9))[:, None]  # (m, n-1)
        u = np.minimum(u, 1.0)
        lx = px[sel, None] + u * (cam[sel, 0, None] - px[sel, None])
        ly = py[sel, None] + u * (cam[sel, 1, None] - py[sel, None])
        lz = pz[sel, None] + u * (cam[sel, 2, None] - pz[sel, None])
        below = np.any((u < 1.0) & (rays.terrain.height_m(lx, ly) > lz + 1e-6), axis=1)
        hid = sel[below]
        inside[f[hid], jw[hid], iw[hid]] = False


def _hide_occluded(
    inside: np.ndarray,
    obs: list[tuple[np.ndarray, float, np.ndarray, np.ndarray, np.ndarray]],
    idx: np.ndarray,
    cam: np.ndarray,
    ii: np.ndarray,
    jj: np.ndarray,
    grid: RasterGrid,
    rays: _Rays | None,
) -> None:
    """Clear in `inside` (k, H, W) the cells of the frames idx whose line of sight from the
    camera passes through one of the obstacles `obs` (`_near_obstacles`, `occluded`)."""
    r = grid.r
    for ring, height, blo, bhi, near in obs:
        nk = near[idx]
        if not np.any(nk):
            continue
        f, jw, iw = np.nonzero(inside & nk[:, None, None])
        cx = grid.x0 + (ii[f, iw] + 0.5) * r
        cy = grid.y0 + (jj[f, jw] + 0.5) * r
        c3 = cam[idx][f]
        # Only sight lines whose bounding box meets the obstacle's can hit it.
        cand = (
            (np.minimum(cx, c3[:, 0]) <= bhi[0])
            & (np.maximum(cx, c3[:, 0]) >= blo[0])
            & (np.minimum(cy, c3[:, 1]) <= bhi[1])
            & (np.maximum(cy, c3[:, 1]) >= blo[1])
        )
        if not np.any(cand):
            continue
        sel = np.flatnonzero(cand)
        pz = 0.0
        if rays is not None:
            pz = rays.ground[jj[f[sel], jw[sel]], ii[f[sel], iw[sel]]]
        occ = occluded(c3[sel], cx[sel], cy[sel], ring, height, pz)
        sel = sel[occ]
        inside[f[sel], jw[sel], iw[sel]] = False


def gap_polygons(gap: np.ndarray, grid: RasterGrid, min_area_m2: float) -> tuple[Polygon, ...]:
    """Union of the gap cells as polygons (row runs of cells, then a union)."""
    if not np.any(gap):
        return ()
    padded = np.zeros((gap.shape[0], gap.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = gap
    d = np.diff(padded, axis=1)
    rs, cs = np.nonzero(d == 1)
    _, ce = np.nonzero(d == -1)  # same row-major order, so runs pair up
    r = grid.r
    boxes = shapely.box(
        grid.x0 + cs * r, grid.y0 + rs * r, grid.x0 + ce * r, grid.y0 + (rs + 1) * r
    )
    union = shapely.union_all(boxes)
    parts = [p for p in shapely.get_parts(union) if isinstance(p, Polygon)]
    parts = [p for p in parts if p.area >= min_area_m2]
    parts.sort(key=lambda p: (-p.area, p.bounds))
    return tuple(parts)


def rasterise_on_terrain(
    frames: Frames,
    usable: np.ndarray,
    cam: np.ndarray,
    camera: CameraSpec,
    obstacles: Sequence[Obstacle],
    grid: RasterGrid,
    terrain: Terrain,
) -> np.ndarray:
    """`rasterise` with rays cast onto the terrain; windows bound the footprints on the
    lowest and highest ground of the raster (the view pyramid between them)."""
    xc = grid.x0 + (np.arange(grid.nx) + 0.5) * grid.r
    yc = grid.y0 + (np.arange(grid.ny) + 0.5) * grid.r
    ground = terrain.height_m(xc[None, :], yc[:, None])
    g_lo, g_hi = float(ground.min()) - 1.0, float(ground.max()) + 1.0
    u = usable
    args = (frames.roll_rad[u], frames.pitch_rad[u], frames.yaw_rad[u])
    lo_fp, _ = ground_footprints(camera, cam[:, 0], cam[:, 1], cam[:, 2] - g_lo, *args)
    hi_z = np.maximum(cam[:, 2] - g_hi, 1e-3)
    hi_fp, _ = ground_footprints(camera, cam[:, 0], cam[:, 1], hi_z, *args)
    win = np.concatenate([lo_fp, hi_fp], axis=1)
    rot = body_to_enu(*args) @ camera_to_body(camera)  # ENU <- camera
    lifted = [
        dataclasses.replace(ob, height_m=ob.height_m + terrain.max_under_m(ob.polygon_xy))
        for ob in obstacles
    ]
    rays = _Rays(
        ground,
        rot,
        math.tan(camera.fov_y_rad / 2.0),
        math.tan(camera.fov_x_rad / 2.0),
        terrain,
        terrain_gradient_bound(terrain),
    )
    return rasterise(win, cam, lifted, grid, rays)
