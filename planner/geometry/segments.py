"""Covering segments of a convex field and the dominant direction (thesis 3.2 and 4.1).

Thesis eq. 3.2-3.4: the field is covered by a set of parallel covering segments, each a cluster
of two oriented segments (flown one way or the other). Section 4.1 (after Maza and Ollero 2007):
the dominant direction is the polygon-edge direction that needs the fewest parallel segments.

Spacing. Segments are spaced by the swath w (the thesis spaces them by its radius r, eq. 3.1).
The first and last lie w/2 inside the two support lines of the field in the sweep direction, so
the swaths cover the field edge to edge; with n = ceil(width / w) segments the spacing becomes
(width - w) / (n - 1) <= w, i.e. evenly spread and never wider than the swath.

Steps (issue 21). A boustrophedon cell (`make_segments_monotone`) is monotone but not convex:
where its extent along the passes jumps (an edge nearly along the passes inside its width), a
pass just past the jump is clipped to the short side while its swath reaches back over the long
side, and a strip along the jump is covered by no pass. The pattern is split there
(`step_offsets_m`): each side gets the rule above on its own extent (`pass_offsets_m`).

Units: metres and radians; yaw of the passes counter-clockwise from +x (ENU), taken modulo pi.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

_EPS_M = 1e-9


@dataclass(frozen=True)
class Segments:
    """Parallel covering segments, ordered across the field by their offset.

    p1_xy[i] -> p2_xy[i] points along `yaw_rad`; `offset_m[i]` is the signed distance of segment
    i from the origin along the normal (-sin yaw, cos yaw).
    """

    yaw_rad: float
    spacing_m: float
    p1_xy: np.ndarray  # (n, 2)
    p2_xy: np.ndarray  # (n, 2)
    offset_m: np.ndarray  # (n,)

    @property
    def n(self) -> int:
        return int(self.p1_xy.shape[0])

    @property
    def lengths_m(self) -> np.ndarray:
        return np.linalg.norm(self.p2_xy - self.p1_xy, axis=1)


def edge_directions_rad(field_xy: np.ndarray) -> np.ndarray:
    """Distinct edge directions of the polygon, as yaw in [0, pi), in edge order."""
    xy = np.asarray(field_xy, dtype=float)
    d = np.roll(xy, -1, axis=0) - xy
    yaw = np.mod(np.arctan2(d[:, 1], d[:, 0]), math.pi)
    return yaw[_first_distinct(yaw, 1e-9)]


def _first_distinct(yaw: np.ndarray, tol_rad: float) -> np.ndarray:
    """Indices, in order, of the first of each direction of `yaw` (in [0, pi)) within
    `tol_rad`, modulo pi: sorted, a new group starts wherever the gap to the previous direction
    exceeds the tolerance, and the last group joins the first across pi."""
    if yaw.size == 0:
        return np.zeros(0, dtype=np.int64)
    order = np.argsort(yaw, kind="stable")
    ys = yaw[order]
    group = np.concatenate([[0], np.cumsum(np.diff(ys) > tol_rad)])
    if group[-1] > 0 and math.pi - ys[-1] + ys[0] <= tol_rad:
        group[group == group[-1]] = 0
    first = np.full(int(group.max()) + 1, yaw.size, dtype=np.int64)
    np.minimum.at(first, group, order)
    return np.sort(first[first < yaw.size])


MAX_DIRECTIONS = 24  # `principal_directions_rad`: directions kept of a many-sided polygon


def principal_directions_rad(
    rings, max_n: int = MAX_DIRECTIONS, tol_rad: float = 1e-6
) -> list[float]:
    """The distinct edge directions of `rings` (yaw in [0, pi), in order of first appearance,
    within `tol_rad`); of more than `max_n`, those of the `max_n` one-degree bins holding the
    most edge length (each bin by its longest edge's direction): a round field's 5,000 edges
    are 2,500 directions, and each would be a planning run."""
    yaws, lens = [], []
    for ring in rings:
        xy = np.asarray(ring, dtype=float)
        d = np.roll(xy, -1, axis=0) - xy
        yaws.append(np.mod(np.arctan2(d[:, 1], d[:, 0]), math.pi))
        lens.append(np.hypot(d[:, 0], d[:, 1]))
    yaw, length = np.concatenate(yaws), np.concatenate(lens)
    firsts = _first_distinct(yaw, tol_rad)
    if len(firsts) <= max_n:  # a few: every one
        return [float(a) for a in yaw[firsts]]
    bins = np.floor(yaw / (math.pi / 180.0)).astype(int) % 180
    weight = np.bincount(bins, weights=length, minlength=180)
    top = np.argsort(-weight, kind="stable")[:max_n]
    order = np.lexsort((-length, bins))  # by bin, the longest edge first
    ids, first = np.unique(bins[order], return_index=True)
    rep = dict(zip(ids.tolist(), order[first].tolist(), strict=True))
    return [float(yaw[i]) for i in sorted(rep[b] for b in top.tolist() if b in rep)]


def width_m(field_xy: np.ndarray, yaw_rad: float) -> float:
    """Width of the field across the direction yaw (extent along the normal)."""
    n = np.array([-math.sin(yaw_rad), math.cos(yaw_rad)])
    proj = np.asarray(field_xy, dtype=float) @ n
    return float(proj.max() - proj.min())


def segment_count(field_xy: np.ndarray, yaw_rad: float, swath_m: float) -> int:
    """Number of parallel segments at spacing <= swath that cover the field (>= 1)."""
    w = width_m(field_xy, yaw_rad)
    return max(1, math.ceil(w / swath_m - 1e-9))


def make_segments(field_xy: np.ndarray, yaw_rad: float, swath_m: float) -> Segments:
    """The covering segments of a convex field in direction yaw at spacing <= swath."""
    if not swath_m > 0:
        raise ValueError(f"swath must be positive, got {swath_m}")
    xy = np.asarray(field_xy, dtype=float)
    yaw = float(np.mod(yaw_rad, math.pi))
    t = np.array([math.cos(yaw), math.sin(yaw)])
    nrm = np.array([-math.sin(yaw), math.cos(yaw)])
    proj_n = xy @ nrm
    lo, hi = float(proj_n.min()), float(proj_n.max())
    n = segment_count(xy, yaw, swath_m)
    if n == 1:
        offsets = np.array([(lo + hi) / 2.0])
        spacing = 0.0
    else:
        offsets = np.linspace(lo + swath_m / 2.0, hi - swath_m / 2.0, n)
        spacing = float(offsets[1] - offsets[0])
    p1, p2 = _clip_lines(xy, offsets, t, nrm)
    return Segments(yaw_rad=yaw, spacing_m=spacing, p1_xy=p1, p2_xy=p2, offset_m=offsets)


def _clip_lines(
    xy: np.ndarray, offsets: np.ndarray, t: np.ndarray, nrm: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Clip the lines {offset * nrm + s t} by the convex polygon, vectorised over lines and edges.

    The polygon is the intersection of the half-planes left of its (counter-clockwise) edges:
    cross(e_k, x - v_k) >= 0; along a line x = o + s t each gives a bound on s.
    """
    ring = xy if _signed_area(xy) > 0 else xy[::-1]
    v = ring
    e = np.roll(ring, -1, axis=0) - ring
    o = offsets[:, None] * nrm[None, :]  # (n, 2) a point of each line
    rel = o[:, None, :] - v[None, :, :]  # (n, k, 2)
    c0 = e[None, :, 0] * rel[..., 1] - e[None, :, 1] * rel[..., 0]  # cross(e, o - v)
    cd = e[:, 0] * t[1] - e[:, 1] * t[0]  # cross(e, t), (k,)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        bound = -c0 / cd[None, :]  # unused where |cd| is ~0 (the edge is parallel to the line)
    lo = np.max(np.where(cd[None, :] > 1e-12, bound, -np.inf), axis=1)
    hi = np.min(np.where(cd[None, :] < -1e-12, bound, np.inf), axis=1)
    # a line on the boundary (parallel edge) that lies outside the polygon: empty -> degenerate
    outside = np.any((np.abs(cd)[None, :] <= 1e-12) & (c0 < -1e-9), axis=1)
    hi = np.where(hi < lo, lo, hi)
    mid = np.where(outside, (lo + hi) / 2.0, 0.0)
    lo, hi = np.where(outside, mid, lo), np.where(outside, mid, hi)
    p1 = o + lo[:, None] * t[None, :]
    p2 = o + hi[:, None] * t[None, :]
    return p1, p2


def _signed_area(xy: np.ndarray) -> float:
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def dominant_directions_rad(field_xy: np.ndarray, swath_m: float) -> list[float]:
    """Edge directions needing the fewest segments (thesis 4.1); all of them when tied."""
    dirs = edge_directions_rad(field_xy)
    counts = np.array([segment_count(field_xy, float(a), swath_m) for a in dirs])
    return [float(a) for a, c in zip(dirs, counts, strict=True) if c == counts.min()]


def step_offsets_m(polygon_xy: np.ndarray, yaw_rad: float, swath_m: float) -> np.ndarray:
    """Offsets (along the normal of yaw) at which a monotone polygon's pass pattern is split.

    A *step* is an edge nearly parallel to the passes (it spans at most w/2 across them and at
    least w/2 along them) that lies inside the polygon's offset range: there the polygon's
    extent along the passes jumps, and a pass just beyond the step is clipped to the short
    side while its swath reaches back over the long side, which no pass then covers (the
    strip of issue 21). The split is on the polygon's side of the edge (interior to the left of
    the counter-clockwise ring): the passes on that side are placed from the step, so the last
    of them lies w/2 inside it and covers up to it. A step whose strip (its distance to the
    range's end or the previous split, times its length along the passes) is under w^2 / 4 is
    not split. Sorted, without the range's own ends."""
    xy = np.asarray(polygon_xy, dtype=float)
    if _signed_area(xy) < 0:
        xy = xy[::-1]
    yaw = float(np.mod(yaw_rad, math.pi))
    t = np.array([math.cos(yaw), math.sin(yaw)])
    nrm = np.array([-math.sin(yaw), math.cos(yaw)])
    v, u = xy @ nrm, xy @ t
    dv, du = np.roll(v, -1) - v, np.roll(u, -1) - u
    step = (np.abs(dv) <= swath_m / 2.0) & (np.abs(du) >= swath_m / 2.0)
    # (u, v) is right-handed, so the interior is left of (du, dv): above the edge when du > 0
    at = np.where(du > 0, np.maximum(v, np.roll(v, -1)), np.minimum(v, np.roll(v, -1)))[step]
    along = np.abs(du)[step]
    lo, hi = float(v.min()), float(v.max())
    # A split costs a pass; one that would save a strip of less than w^2 / 4 (a step this close
    # to the cell's end or to the last split) is not made.
    keep: list[float] = []
    small_m2 = swath_m * swath_m / 4.0
    for i in np.argsort(at, kind="stable"):
        a, du_m = float(at[i]), float(along[i])
        last = keep[-1] if keep else lo
        if min(a - last, hi - a) * du_m > small_m2:
            keep.append(a)
    return np.asarray(keep, dtype=float)


def pass_offsets_m(
    lo_m: float, hi_m: float, swath_m: float, breaks_m: np.ndarray | tuple[float, ...] = ()
) -> tuple[np.ndarray, float]:
    """Offsets of the passes across [lo, hi] and the widest spacing between neighbours.

    Each sub-range between consecutive breaks gets the rule of `make_segments` on its own
    extent: n = ceil(width / w) passes, the first and last w/2 inside its ends, evenly spread
    (spacing <= w), or one in its middle when it is narrower than a swath. Without breaks
    this is exactly `make_segments`'s placement."""
    ends = [float(lo_m), *(float(b) for b in breaks_m), float(hi_m)]
    parts = []
    spacing = 0.0
    for a, b in itertools.pairwise(ends):
        n = max(1, math.ceil((b - a) / swath_m - 1e-9))
        if n == 1:
            parts.append(np.array([(a + b) / 2.0]))
        else:
            parts.append(np.linspace(a + swath_m / 2.0, b - swath_m / 2.0, n))
            spacing = max(spacing, float(parts[-1][1] - parts[-1][0]))
    offsets = np.concatenate(parts)
    if len(parts) > 1 and len(offsets) > 1:
        spacing = max(spacing, float(np.max(np.diff(offsets))))
    return offsets, float(spacing)


def make_segments_monotone(polygon_xy: np.ndarray, yaw_rad: float, swath_m: float) -> Segments:
    """Covering segments of a polygon that is monotone in direction yaw (a boustrophedon cell).

    Same spacing rule as `make_segments` (first and last w/2 inside the support lines, spacing
    <= w), applied on each side of the polygon's steps (`step_offsets_m`, issue 21): a pass
    pattern over a monotone polygon whose extent along the passes jumps would otherwise leave
    a strip along the jump uncovered. Each line along yaw meets a monotone polygon in one
    interval, whose ends are the extreme crossings of the line with the polygon's edges
    (vectorised over lines and edges); for a convex polygon this is `make_segments`'s
    clipping. Monotonicity is the caller's promise (`planner.geometry.decompose.is_monotone`);
    for other polygons the segment would span the gaps between the intervals.
    """
    if not swath_m > 0:
        raise ValueError(f"swath must be positive, got {swath_m}")
    xy = np.asarray(polygon_xy, dtype=float)
    if xy.ndim != 2 or xy.shape[1] != 2 or len(xy) < 3:
        raise ValueError("polygon_xy must be three or more (x, y) vertices")
    yaw = float(np.mod(yaw_rad, math.pi))
    t = np.array([math.cos(yaw), math.sin(yaw)])
    nrm = np.array([-math.sin(yaw), math.cos(yaw)])
    v = xy @ nrm
    u = xy @ t
    lo, hi = float(v.min()), float(v.max())
    offsets, spacing = pass_offsets_m(lo, hi, swath_m, step_offsets_m(xy, yaw, swath_m))
    va, vb = v, np.roll(v, -1)
    ua, ub = u, np.roll(u, -1)
    dv = vb - va
    o = offsets[:, None]
    cross = (np.minimum(va, vb)[None, :] <= o) & (o <= np.maximum(va, vb)[None, :])
    cross &= np.abs(dv)[None, :] > 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        s = ua[None, :] + (o - va[None, :]) / dv[None, :] * (ub - ua)[None, :]
    s_lo = np.min(np.where(cross, s, np.inf), axis=1)
    s_hi = np.max(np.where(cross, s, -np.inf), axis=1)
    empty = ~np.isfinite(s_lo)
    mid = float(np.mean(u))
    s_lo = np.where(empty, mid, s_lo)
    s_hi = np.where(empty, mid, s_hi)
    p1 = offsets[:, None] * nrm[None, :] + s_lo[:, None] * t[None, :]
    p2 = offsets[:, None] * nrm[None, :] + s_hi[:, None] * t[None, :]
    return Segments(yaw_rad=yaw, spacing_m=spacing, p1_xy=p1, p2_xy=p2, offset_m=offsets)
