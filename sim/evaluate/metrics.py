"""Run metrics: what a plan and its flight achieved, as one `CoverageReport` and as metrics.json.

`Scenario -> Mission -> CoveragePlan -> Trajectory -> FlightLog -> CoverageReport` (DESIGN.md):
the report holds the planned and the flown camera coverage with their gaps
(`sim.evaluate.coverage`, the thesis's coverage measure of 000_1dbc527427ca7ccc sec. 5.3 judged
from the camera's frames), the flight's tracking errors (cross-track and altitude error, RMS
and maximum, over the covering segments and the maneuvers; bank, airspeed, clearance to the
obstacles) and its pass/fail (the flight's status). `CoverageReport.metrics` is its
metrics.json form (`sim.pipeline.write_metrics` rounds and writes it), all SI:

- planned: length_m (3D), length_2d_m, n_segments, direction_deg, covered_fraction (of the
  segments' length flown at coverage altitude), coverage (camera raster, ideal attitude),
  gap_area_m2;
- flown: status, reason, duration_s, length_m (3D), xtrack_rms_m / xtrack_max_m (whole tour),
  alt_err_rms_m (covering segments), segments / maneuvers: {xtrack_rms_m, xtrack_max_m,
  alt_err_rms_m}, bank_max_deg, airspeed_min_mps, min_clearance_m (distance to the nearest
  obstacle prism over the flight, null without obstacles), coverage, gap_area_m2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from planner.curves.trajectory import Trajectory
from planner.geometry.obstacles import ObstacleField
from planner.result import CoveragePlan
from sim.evaluate.coverage import CoverageResult
from sim.log.flightlog import FlightLog


def _rms(a: np.ndarray) -> float | None:
    return float(np.sqrt(np.mean(a * a))) if a.size else None


def _amax(a: np.ndarray) -> float | None:
    return float(np.max(np.abs(a))) if a.size else None


@dataclass(frozen=True)
class TrackErrors:
    """Tracking errors over a set of log samples (None: no samples): cross-track RMS and
    largest magnitude (m), altitude error RMS (m)."""

    xtrack_rms_m: float | None
    xtrack_max_m: float | None
    alt_err_rms_m: float | None

    def as_dict(self) -> dict[str, Any]:
        return {
            "xtrack_rms_m": self.xtrack_rms_m,
            "xtrack_max_m": self.xtrack_max_m,
            "alt_err_rms_m": self.alt_err_rms_m,
        }


@dataclass(frozen=True)
class FlightMetrics:
    """What a flight did, from its log (`measure_flight`).

    status / reason: how the flight ended ("completed" is a pass); duration_s: the log's last
    time; length_m: the flown 3D length; xtrack_rms_m / xtrack_max_m: cross-track error over
    the whole tour (None for an empty log); segments / maneuvers: the errors over the samples
    on covering segments and on maneuvers; bank_max_deg: the largest |roll|; airspeed_min_mps:
    the lowest airspeed (None for an empty log); min_clearance_m: the smallest distance to an
    obstacle prism (None without obstacles)."""

    status: str
    reason: str
    duration_s: float
    length_m: float
    xtrack_rms_m: float | None
    xtrack_max_m: float | None
    segments: TrackErrors
    maneuvers: TrackErrors
    bank_max_deg: float
    airspeed_min_mps: float | None
    min_clearance_m: float | None

    def as_dict(self) -> dict[str, Any]:
        """The metrics.json form ("flown" without the coverage; module docstring)."""
        return {
            "status": self.status,
            "reason": self.reason,
            "duration_s": self.duration_s,
            "length_m": self.length_m,
            "xtrack_rms_m": self.xtrack_rms_m,
            "xtrack_max_m": self.xtrack_max_m,
            "alt_err_rms_m": self.segments.alt_err_rms_m,
            "segments": self.segments.as_dict(),
            "maneuvers": self.maneuvers.as_dict(),
            "bank_max_deg": self.bank_max_deg,
            "airspeed_min_mps": self.airspeed_min_mps,
            "min_clearance_m": self.min_clearance_m,
        }


def measure_flight(
    traj: Trajectory,
    log: FlightLog,
    status: str,
    reason: str,
    obstacles: ObstacleField | None,
) -> FlightMetrics:
    """The `FlightMetrics` of a flight of `traj` that ended with `status` / `reason`; the
    clearance to `obstacles` (None: not measured)."""
    kinds = np.array([p.kind for p in traj.primitives])
    kind = kinds[np.clip(log.primitive, 0, len(kinds) - 1)] if len(log) else kinds[:0]
    xyz = np.column_stack([log.x_m, log.y_m, log.z_m])
    length = float(np.sum(np.linalg.norm(np.diff(xyz, axis=0), axis=1))) if len(log) > 1 else 0.0
    part: dict[str, TrackErrors] = {}
    for name, k in (("segments", "cover"), ("maneuvers", "maneuver")):
        m = kind == k
        part[name] = TrackErrors(
            xtrack_rms_m=_rms(log.xtrack_m[m]),
            xtrack_max_m=_amax(log.xtrack_m[m]),
            alt_err_rms_m=_rms(log.alt_err_m[m]),
        )
    min_clear = None
    if obstacles is not None and len(log):
        min_clear = float(np.min(obstacles.min_clearance_m(xyz)))
    return FlightMetrics(
        status=status,
        reason=reason,
        duration_s=float(log.t_s[-1]) if len(log) else 0.0,
        length_m=length,
        xtrack_rms_m=_rms(log.xtrack_m),
        xtrack_max_m=_amax(log.xtrack_m),
        segments=part["segments"],
        maneuvers=part["maneuvers"],
        bank_max_deg=math.degrees(_amax(log.roll_rad) or 0.0),
        airspeed_min_mps=float(np.min(log.airspeed_mps)) if len(log) else None,
        min_clearance_m=min_clear,
    )


def planned_metrics(p: CoveragePlan, cov: CoverageResult | None) -> dict[str, Any]:
    """The metrics.json "planned" block of a plan and its planned coverage (module docstring)."""
    out: dict[str, Any] = {
        "length_m": p.length_m,
        "length_2d_m": p.length_2d_m,
        "n_segments": len(p.segments),
        "direction_deg": math.degrees(p.yaw_rad),
        "covered_fraction": p.covered_fraction,
    }
    if cov is not None:
        out["coverage"] = cov.coverage
        out["gap_area_m2"] = cov.gap_area_m2
    return out


@dataclass(frozen=True, eq=False)
class CoverageReport:
    """A scenario's run, evaluated (module docstring): the plan and its planned coverage, the
    flight's metrics (errors, pass/fail) and its flown coverage (None when the log was too
    short to evaluate)."""

    scenario: str
    seed: int
    plan: CoveragePlan
    planned: CoverageResult
    flight: FlightMetrics
    flown: CoverageResult | None

    @property
    def passed(self) -> bool:
        """Whether the flight completed."""
        return self.flight.status == "completed"

    def metrics(self) -> dict[str, Any]:
        """The metrics.json form, unrounded and without the timings (module docstring)."""
        flown = self.flight.as_dict()
        if self.flown is not None:
            flown["coverage"] = self.flown.coverage
            flown["gap_area_m2"] = self.flown.gap_area_m2
        return {
            "scenario": self.scenario,
            "seed": self.seed,
            "planned": planned_metrics(self.plan, self.planned),
            "flown": flown,
        }
