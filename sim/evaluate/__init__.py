"""Coverage evaluation: camera footprints (pinhole over flat ground, the physically right form of
the thesis's eq. 3.1 cover radius, 000_1dbc527427ca7ccc ch. 3) rasterised over the field.

See `sim.evaluate.camera` for the frames and attitude conventions, `sim.evaluate.trigger` for
when the camera fires, `sim.evaluate.frames` for the poses it fires at (flown or planned),
`sim.evaluate.raster` for occlusion and the raster, `sim.evaluate.coverage` for usability and
the evaluation, and `sim.evaluate.plan_check` for the independent check of a plan.
"""

from sim.evaluate.camera import body_to_enu, camera_to_body, corner_rays_body, ground_footprints
from sim.evaluate.coverage import (
    CoverageResult,
    CoverageSettings,
    evaluate_frames,
    evaluate_log,
    evaluate_plan,
)
from sim.evaluate.frames import Frames, frames_from_log, frames_from_plan
from sim.evaluate.trigger import PassStations, Trigger, pass_stations, station_times

__all__ = [
    "CoverageResult",
    "CoverageSettings",
    "Frames",
    "PassStations",
    "Trigger",
    "body_to_enu",
    "camera_to_body",
    "corner_rays_body",
    "evaluate_frames",
    "evaluate_log",
    "evaluate_plan",
    "frames_from_log",
    "frames_from_plan",
    "ground_footprints",
    "pass_stations",
    "station_times",
]
