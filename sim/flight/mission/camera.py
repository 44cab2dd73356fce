"""The camera's distance trigger as ArduPilot's AP_Camera runs it, re-implemented from its docs.

Followed: ArduPilot's AP_Camera (MAV_CMD_DO_SET_CAM_TRIGG_DIST handling and the backend's
50 Hz update, ArduPlane 4.5; the MAVLink common message set's definition of command 206:
param1 distance [m] (0 stops), param2 shutter (ignored here), param3 1 = trigger once at once).
- Setting a distance stores it (the odometer's reference is kept); a distance of 0 stops the
  trigger, and each update while stopped clears the reference. With param3 = 1 a photo is
  taken at once (subject only to CAM1_INTRVAL_MIN).
- Each update with a positive distance: nothing while |roll| > CAM_MAX_ROLL (when that is > 0);
  the first update sets the reference to the current position; then a photo is taken once the
  horizontal distance from the reference reaches the trigger distance. Every photo, however
  triggered, moves the reference to where it was taken and is refused within CAM1_INTRVAL_MIN
  of the previous one.
A skipped photo (banked too far) is not lost: the next level update past the distance takes it.
"""

from __future__ import annotations

import math


class DistanceCamera:
    """`photos`: (t_s, x_m, y_m) of every photo taken, in order."""

    def __init__(self, max_roll_deg: float = 0.0, interval_min_s: float = 0.0) -> None:
        if not (math.isfinite(max_roll_deg) and max_roll_deg >= 0.0):
            raise ValueError(f"CAM_MAX_ROLL must be >= 0, got {max_roll_deg}")
        self.max_roll_rad = math.radians(max_roll_deg)
        self.interval_min_s = float(interval_min_s)
        self.distance_m = 0.0
        self.ref_xy: tuple[float, float] | None = None
        self.last_photo_t_s: float | None = None
        self.photos: list[tuple[float, float, float]] = []

    def take_picture(self, t_s: float, x_m: float, y_m: float) -> bool:
        """A photo now unless within the minimum interval of the last; True if taken."""
        last = self.last_photo_t_s
        if last is not None and t_s - last < self.interval_min_s:
            return False
        self.photos.append((float(t_s), float(x_m), float(y_m)))
        self.last_photo_t_s = t_s
        self.ref_xy = (x_m, y_m)
        return True

    def set_trigger_distance(
        self, distance_m: float, trigger_now: bool, t_s: float, x_m: float, y_m: float
    ) -> None:
        """MAV_CMD_DO_SET_CAM_TRIGG_DIST(distance_m, -, trigger_now)."""
        if not (math.isfinite(distance_m) and distance_m >= 0.0):
            raise ValueError(f"camera trigger distance must be >= 0, got {distance_m}")
        self.distance_m = float(distance_m)
        if trigger_now:
            self.take_picture(t_s, x_m, y_m)

    def update(self, t_s: float, x_m: float, y_m: float, roll_rad: float) -> None:
        """The backend's periodic update at the aircraft's current position and roll."""
        if self.distance_m <= 0.0:
            self.ref_xy = None
            return
        if self.max_roll_rad > 0.0 and abs(roll_rad) > self.max_roll_rad:
            return
        if self.ref_xy is None:
            self.ref_xy = (x_m, y_m)
            return
        if math.hypot(x_m - self.ref_xy[0], y_m - self.ref_xy[1]) < self.distance_m:
            return
        self.take_picture(t_s, x_m, y_m)
