"""The three per-row messages of a flight MCAP, their frames, columns and attitude quaternion.

The flown track, attitude and controller telemetry of a simulated coverage flight (the thesis's
evaluation flights, 000_1dbc527427ca7ccc ch. 5) go, one message per log row and channel, to:

- `/tf` foxglove.FrameTransform, parent `world`, child `aircraft`;
- `/gps` foxglove.LocationFix, latitude/longitude from the log, altitude = origin alt_m + z_m
  (ground is flat at the origin's height);
- `/telemetry` skysweep.Telemetry (`sim.log.mcap.telemetry`): one named double field per
  FlightLog column, the flight time since the start among them.

Every message's timestamp, and its MCAP log time, is UTC: the flight's start time plus `t_ns`.

Each has a fixed layout, so it is encoded from a byte `Template` (`sim.log.mcap.wire`) rather
than built as a protobuf object (their field numbers from `sim.log.mcap.schema_store`: no
protobuf import): `TF_TEMPLATE`, `FIX_TEMPLATE`, `TELEMETRY_TEMPLATE` (its values:
`sim.log.mcap.telemetry.TELEMETRY_FIELDS`, in order).

Frames. World is ENU (x east, y north, z up). The aircraft frame is FLU (x forward, y left wing,
z up), the ROS / Foxglove body convention. The log's attitude is aviation: roll + right wing
down, pitch + nose up, yaw ENU counter-clockwise from east. In FLU a right-wing-down roll is a
positive rotation about +x (it lifts the left wing, +y, toward +z), a nose-up pitch is a
*negative* rotation about +y (a positive one takes +x toward -z), and the ENU yaw is a positive
rotation about +z. So, intrinsic z-y-x:

    R_world<-aircraft = Rz(yaw) Ry(-pitch) Rx(roll),   q = qz(yaw) qy(-pitch) qx(roll),

which equals the FRD body-to-ENU matrix of `sim.evaluate.camera.body_to_enu` times
diag(1, -1, -1) (FRD -> FLU); tests pin that.
"""

from __future__ import annotations

import numpy as np

from sim.log.flightlog import FLOAT_COLUMNS, INT_COLUMNS
from sim.log.mcap.schema_store import FIELDS
from sim.log.mcap.telemetry import TIMESTAMP_FIELD, field_numbers
from sim.log.mcap.wire import (
    Template,
    double_field,
    quaternion_field,
    string_field,
    vector3_field,
)

WORLD_FRAME = "world"
AIRCRAFT_FRAME = "aircraft"
# The FlightLog columns but t_ns, in this order (the writer's table; t_ns is the flight time).
TELEMETRY_COLUMNS: tuple[str, ...] = ("primitive", *FLOAT_COLUMNS)
ALL_COLUMNS: tuple[str, ...] = (*INT_COLUMNS, *FLOAT_COLUMNS)


# --------------------------------------------------------------------------- attitude


def attitude_quaternion(
    roll_rad: np.ndarray | float, pitch_rad: np.ndarray | float, yaw_rad: np.ndarray | float
) -> np.ndarray:
    """(N, 4) quaternions (x, y, z, w) of the FLU aircraft frame in ENU, see module docstring."""
    r = np.atleast_1d(np.asarray(roll_rad, dtype=float)) / 2.0
    p = -np.atleast_1d(np.asarray(pitch_rad, dtype=float)) / 2.0
    y = np.atleast_1d(np.asarray(yaw_rad, dtype=float)) / 2.0
    r, p, y = np.broadcast_arrays(r, p, y)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    # qz(y) * qy(p) * qx(r), Hamilton product
    w = cy * cp * cr + sy * sp * sr
    x = cy * cp * sr - sy * sp * cr
    yy = cy * sp * cr + sy * cp * sr
    z = sy * cp * cr - cy * sp * sr
    return np.stack([x, yy, z, w], axis=-1)


def quaternion_matrix(q_xyzw: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotation matrices of unit quaternions (x, y, z, w)."""
    q = np.atleast_2d(np.asarray(q_xyzw, dtype=float))
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


# --------------------------------------------------------------------------- message templates

_FRAMETRANSFORM = FIELDS["foxglove.FrameTransform"]
_LOCATIONFIX = FIELDS["foxglove.LocationFix"]
# foxglove.FrameTransform: parent, child, translation (x, y, z), rotation (x, y, z, w)
TF_TEMPLATE = Template.of(
    [
        *string_field(_FRAMETRANSFORM["parent_frame_id"], WORLD_FRAME),
        *string_field(_FRAMETRANSFORM["child_frame_id"], AIRCRAFT_FRAME),
        *vector3_field(_FRAMETRANSFORM["translation"]),
        *quaternion_field(_FRAMETRANSFORM["rotation"]),
    ],
    _FRAMETRANSFORM["timestamp"],
)
# foxglove.LocationFix: frame, latitude, longitude, altitude (covariance type UNKNOWN = 0)
FIX_TEMPLATE = Template.of(
    [
        *string_field(_LOCATIONFIX["frame_id"], AIRCRAFT_FRAME),
        *double_field(_LOCATIONFIX["latitude"]),
        *double_field(_LOCATIONFIX["longitude"]),
        *double_field(_LOCATIONFIX["altitude"]),
    ],
    _LOCATIONFIX["timestamp"],
)
# skysweep.Telemetry: the TELEMETRY_FIELDS doubles, in order
TELEMETRY_TEMPLATE = Template.of(
    [p for no in field_numbers().values() for p in double_field(no)], TIMESTAMP_FIELD
)
