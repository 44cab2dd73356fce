"""Forced landing after a motor failure: choose a glide path that stays clear of the obstacles.

Without thrust the aircraft can only trade height for distance: at the best-glide airspeed it
covers `glide_ratio` metres of ground per metre of height in straight flight, and glide_ratio
cos(bank) in a coordinated turn (the lift must carry 1 / cos(bank) g; with the induced drag
growing as the square of the load factor this is a conservative first-order figure from the
glide polar). The candidate glide paths turn from the present heading at the glide bank (ground
radius V^2 / (g tan(bank)), the coordinated turn of `sim.flight.faults`) to one of `n_headings`
headings and fly straight from there: the Dubins-like "turn, then straight" the L1 controller
follows. Each is sampled with its height z(s) falling from the present height to the ground at
the glide ratio, then a ground roll, out to `range_margin` times that range plus `rollout_m` (a
glide flatter than modelled must not reach an obstacle either), and checked against the
obstacles' clearance volumes (`planner.geometry.obstacles.ObstacleField`): the chosen path is a
clear one
that keeps farthest from the obstacles, up to `prefer_clearance_m` (more is not worth more), and
among those the one with the least turn (the least height lost in a bank close to the ground);
when none is clear, the one that keeps farthest (`GlidePlan.clear` is then False and the flight
reports it).

Units SI, radians, ENU (x east, y north, z up), yaw counter-clockwise from +x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.constants import G_MPS2
from planner.curves.trajectory import Primitive, Trajectory
from planner.geometry.obstacles import ObstacleField


@dataclass(frozen=True)
class GlideParams:
    """airspeed_mps [m/s]: best-glide airspeed the pitch holds; glide_ratio [-]: ground
    distance per height in straight gliding flight (the JSBSim X8 sinks 1.2 m/s at 14 m/s:
    11.6); range_margin [-]: the path is checked clear up to range_margin times the range the
    glide ratio gives (a glide flown flatter than modelled must not reach an obstacle);
    bank_rad [rad]: bank of the glide turns; n_headings: candidate headings, evenly spaced;
    rollout_m [m]: ground roll after touchdown that must be clear too; step_m [m]: sampling of
    the candidates; flare_agl_m [m]: height below which the pitch is held at flare_pitch_rad
    [rad] with the bank limited to flare_bank_rad [rad]; land_sink_max_mps [m/s] and
    land_bank_max_rad [rad]: a touchdown at most this fast and this banked is a landing, not a
    crash; touchdown_z_m [m]: the height of the centre of gravity at which the aircraft is on
    the ground (its belly contact points hold it a little above z = 0); prefer_clearance_m [m]:
    among clear paths, more clearance than this is not preferred to a smaller turn."""

    airspeed_mps: float = 14.0
    glide_ratio: float = 11.0
    range_margin: float = 1.25
    bank_rad: float = math.radians(30.0)
    n_headings: int = 36
    rollout_m: float = 25.0
    step_m: float = 2.0
    flare_agl_m: float = 3.0
    flare_pitch_rad: float = math.radians(4.0)
    flare_bank_rad: float = math.radians(10.0)
    land_sink_max_mps: float = 3.0
    land_bank_max_rad: float = math.radians(25.0)
    touchdown_z_m: float = 0.3
    prefer_clearance_m: float = 20.0

    def __post_init__(self) -> None:
        for name in ("airspeed_mps", "glide_ratio", "bank_rad", "step_m", "flare_agl_m"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"GlideParams {name} must be positive, got {v}")
        if not 0.0 < self.bank_rad < math.pi / 2.0:
            raise ValueError("GlideParams bank_rad must be in (0, pi/2)")
        if self.n_headings < 4:
            raise ValueError("GlideParams n_headings must be at least 4")

    @property
    def turn_radius_m(self) -> float:
        return self.airspeed_mps**2 / (G_MPS2 * math.tan(self.bank_rad))


@dataclass(frozen=True)
class GlidePlan:
    """trajectory: the glide path (turn, then straight, long enough never to end before
    touchdown), z(s) falling at the glide ratio; heading_rad: the heading after the turn;
    turn_rad: the signed turn (+ left); touchdown_xy: where the path reaches the ground;
    min_clearance_m: least distance from the sampled path (and roll) to an obstacle prism
    (inf without obstacles); clear: no sample inside a clearance volume."""

    trajectory: Trajectory
    heading_rad: float
    turn_rad: float
    touchdown_xy: tuple[float, float]
    min_clearance_m: float
    clear: bool


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def plan_glide(
    x_m: float,
    y_m: float,
    height_m: float,
    yaw_rad: float,
    obstacles: ObstacleField | None,
    params: GlideParams | None = None,
) -> GlidePlan:
    """The glide path from (x, y) at `height_m` above the ground, heading `yaw_rad`."""
    p = params or GlideParams()
    h0 = max(float(height_m), 0.0)
    rg = p.turn_radius_m
    e_turn = p.glide_ratio * math.cos(p.bank_rad)
    headings = yaw_rad + np.linspace(-math.pi, math.pi, p.n_headings, endpoint=False)
    turns = _wrap(headings - yaw_rad)
    best: tuple | None = None
    for turn in turns[np.argsort(np.abs(turns), kind="stable")]:
        arc_m = abs(float(turn)) * rg
        s_td = _range_m(h0, arc_m, e_turn, p.glide_ratio)
        s_far = _range_m(h0, arc_m, e_turn * p.range_margin, p.glide_ratio * p.range_margin)
        prims = _primitives(x_m, y_m, yaw_rad, float(turn), rg, s_far + p.rollout_m + 1000.0)
        traj = _trajectory(prims, h0, s_td)
        # checked over the far range, at the height of the nominal glide (the lower one)
        s = np.arange(0.0, s_far + p.rollout_m + p.step_m, p.step_m)
        smp = traj.sample_at(s)
        xyz = np.column_stack([smp.x_m, smp.y_m, smp.z_m])
        if obstacles is not None and obstacles.obstacles:
            clear = not bool(np.any(obstacles.clearance_violations(xyz)))
            mc = float(np.min(obstacles.min_clearance_m(xyz)))
        else:
            clear, mc = True, math.inf
        td = traj.sample_at(np.array([s_td]))
        plan = GlidePlan(
            trajectory=traj,
            heading_rad=float(yaw_rad + turn),
            turn_rad=float(turn),
            touchdown_xy=(float(td.x_m[0]), float(td.y_m[0])),
            min_clearance_m=mc,
            clear=clear,
        )
        key = (clear, round(min(mc, p.prefer_clearance_m), 6), -abs(float(turn)), mc)
        if best is None or key > best[0]:
            best = (key, plan)
    assert best is not None
    return best[1]


def _range_m(h0_m: float, arc_m: float, e_turn: float, e_straight: float) -> float:
    """Ground distance to touchdown from h0 with an arc of arc_m flown at e_turn first."""
    drop_arc = arc_m / e_turn
    if drop_arc >= h0_m:
        return h0_m * e_turn  # touchdown inside the turn
    return arc_m + (h0_m - drop_arc) * e_straight


def _primitives(
    x: float, y: float, yaw: float, turn: float, radius_m: float, straight_m: float
) -> tuple[Primitive, ...]:
    prims = []
    if abs(turn) > 1e-9:
        k = math.copysign(1.0 / radius_m, turn)
        arc = Primitive(x, y, yaw, abs(turn) * radius_m, k, "maneuver", -1)
        prims.append(arc)
        x, y, yaw = arc.end_pose()
    prims.append(Primitive(x, y, yaw, straight_m, 0.0, "maneuver", -1))
    return tuple(prims)


def _trajectory(prims: tuple[Primitive, ...], h0_m: float, s_td_m: float) -> Trajectory:
    total = sum(q.length_m for q in prims)
    s_td = min(max(s_td_m, 1e-3), total - 1e-3)
    return Trajectory(
        primitives=prims,
        alt_s_m=np.array([0.0, s_td, total]),
        alt_z_m=np.array([h0_m, 0.0, 0.0]),
    )
