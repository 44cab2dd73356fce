"""Pinhole camera footprints on flat ground under the full aircraft attitude.

The thesis (000_1dbc527427ca7ccc, ch. 3, eq. 3.1) models the sensor as a nadir-looking device
with a field of view alpha, covering r = 2 z sin(alpha / 2) at altitude z. That is the chord of a
sphere; a pinhole over flat ground covers w = 2 z tan(alpha / 2) when level (see
`planner.mission.CameraSpec.swath_m`), and under a bank or pitch the footprint is the
intersection of the four corner rays of the view pyramid with the ground plane z = 0. This module
computes that intersection for a batch of poses, vectorised.

Frames and conventions (these are the ones the whole project uses, see `sim.log.flightlog`):

- World: ENU (x east, y north, z up), ground is the plane z = 0.
- Body: aviation FRD (x forward, y right wing, z down). roll + is right wing down, pitch + is
  nose up, both applied as in aviation: C_ned<-body = Rz(psi) Ry(theta) Rx(phi), where psi is the
  aviation heading (clockwise from north). The ENU yaw (counter-clockwise from east) gives
  psi = pi/2 - yaw, and ENU <- NED swaps x and y and negates z.
- Camera: looks along body +z (straight down) with its image x axis along body x (forward). The
  half-angles are fov_y/2 along track (body x) and fov_x/2 across track (body y). The mounting
  offsets compose like an attitude: C_body<-cam = Ry(tilt_pitch) Rx(tilt_roll). So a positive
  `tilt_pitch_rad` swings the boresight forward (as nose-up pitch does) and a positive
  `tilt_roll_rad` swings it to the left (as right-wing-down roll does).

Corner order in the result (for level flight): forward-right, forward-left, back-left,
back-right, which is counter-clockwise seen from above. `ground_footprints` reorders every
footprint so it is counter-clockwise in ENU whatever the attitude.
"""

from __future__ import annotations

import numpy as np

from planner.mission import CameraSpec

# A corner ray must point at least this much below the horizon (its ENU z component, for a
# unit ray) for the frame to be usable; at or above the horizon the ray never meets the ground.
MIN_RAY_DOWN = 1e-6


def _rx(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2
    )


def _ry(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2
    )


def _rz(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2
    )


_ENU_FROM_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def body_to_enu(
    roll_rad: np.ndarray | float, pitch_rad: np.ndarray | float, yaw_rad: np.ndarray | float
) -> np.ndarray:
    """Rotation matrices (N, 3, 3) taking body FRD vectors to ENU.

    roll + right wing down, pitch + nose up, yaw ENU (counter-clockwise from east).
    """
    roll = np.atleast_1d(np.asarray(roll_rad, dtype=float))
    pitch = np.atleast_1d(np.asarray(pitch_rad, dtype=float))
    yaw = np.atleast_1d(np.asarray(yaw_rad, dtype=float))
    roll, pitch, yaw = np.broadcast_arrays(roll, pitch, yaw)
    psi = np.pi / 2.0 - yaw  # aviation heading, clockwise from north
    ned_from_body = _rz(psi) @ _ry(pitch) @ _rx(roll)
    return _ENU_FROM_NED @ ned_from_body


def corner_rays_body(camera: CameraSpec) -> np.ndarray:
    """The four corner rays (4, 3) in body FRD, mounting tilt applied, not normalised.

    Order: forward-right, forward-left, back-left, back-right.
    """
    if not (0.0 < camera.fov_x_rad < np.pi and 0.0 < camera.fov_y_rad < np.pi):
        raise ValueError("camera fov_x_rad and fov_y_rad must be in (0, pi)")
    ta = np.tan(camera.fov_x_rad / 2.0)  # across track, body y
    tb = np.tan(camera.fov_y_rad / 2.0)  # along track, body x
    cam = np.array([[tb, ta, 1.0], [tb, -ta, 1.0], [-tb, -ta, 1.0], [-tb, ta, 1.0]])
    return cam @ camera_to_body(camera).T


def camera_to_body(camera: CameraSpec) -> np.ndarray:
    """The mounting rotation (3, 3) taking camera vectors to body FRD:
    C_body<-cam = Ry(tilt_pitch) Rx(tilt_roll) (module docstring)."""
    return (_ry(np.array([camera.tilt_pitch_rad])) @ _rx(np.array([camera.tilt_roll_rad])))[0]


def ground_footprints(
    camera: CameraSpec,
    x_m: np.ndarray,
    y_m: np.ndarray,
    z_m: np.ndarray,
    roll_rad: np.ndarray,
    pitch_rad: np.ndarray,
    yaw_rad: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Footprints of a batch of camera poses on the ground z = 0.

    Arguments are arrays of shape (N,) (scalars broadcast): the aircraft position (ENU, z above
    the flat ground) and attitude. Returns `(footprints, valid)`: footprints (N, 4, 2) ENU x, y
    of the four corners, counter-clockwise; valid (N,) bool, False where the camera is not
    above the ground or any corner ray is at or above the horizon (those footprints are NaN).
    """
    x, y, z, roll, pitch, yaw = np.broadcast_arrays(
        *(
            np.atleast_1d(np.asarray(a, dtype=float))
            for a in (x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad)
        )
    )
    rays_b = corner_rays_body(camera)
    rays_b = rays_b / np.linalg.norm(rays_b, axis=1, keepdims=True)
    rot = body_to_enu(roll, pitch, yaw)  # (N, 3, 3)
    rays = np.einsum("nij,kj->nki", rot, rays_b)  # (N, 4, 3) in ENU
    dz = rays[..., 2]
    valid = np.all(dz < -MIN_RAY_DOWN, axis=1) & (z > 0.0) & np.isfinite(z)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(valid[:, None], z[:, None] / -dz, np.nan)
    fp = np.empty((*rays.shape[:2], 2))
    fp[..., 0] = x[:, None] + t * rays[..., 0]
    fp[..., 1] = y[:, None] + t * rays[..., 1]
    # Make every footprint counter-clockwise (shoelace sign).
    xs, ys = fp[..., 0], fp[..., 1]
    area2 = np.sum(xs * np.roll(ys, -1, axis=1) - np.roll(xs, -1, axis=1) * ys, axis=1)
    flip = area2 < 0
    if np.any(flip):
        fp[flip] = fp[flip][:, ::-1]
    return fp, valid
