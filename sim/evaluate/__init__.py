"""Coverage evaluation: camera footprints (pinhole over flat ground, the physically right form of
the thesis's eq. 3.1 cover radius, 000_1dbc527427ca7ccc ch. 3) rasterised over the field.

See `sim.evaluate.camera` for the frames and attitude conventions and `sim.evaluate.coverage`
for frames, usability, occlusion and the raster.
"""

from sim.evaluate.camera import body_to_enu, corner_rays_body, ground_footprints
from sim.evaluate.coverage import (
    CoverageResult,
    Frames,
    PassStations,
    Trigger,
    evaluate_frames,
    evaluate_log,
    evaluate_plan,
    frames_from_log,
    frames_from_plan,
    pass_stations,
    station_times,
)

__all__ = [
    "CoverageResult",
    "Frames",
    "PassStations",
    "Trigger",
    "body_to_enu",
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
