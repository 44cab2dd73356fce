"""The Foxglove layout of a flight MCAP, generated for its scenario: panels, topics, map view.

`foxglove_layout(origin_lat_lon, field_xy)` is the layout JSON (Foxglove's *Import from
file...* format: `configById`, `layout` tree, `globalVariables`, `userNodes`,
`playbackConfig`) for a simulated coverage flight (the thesis's evaluation flights,
000_1dbc527427ca7ccc ch. 5):

- **3D** panel following the `aircraft` frame, `/scene` shown, a ground grid sized to the field;
- **Map** panel centred on the scenario's origin, zoomed so the whole field fits (`map_zoom`),
  showing `/gps` (the flown track) and `/geojson` (field, holes, obstacles, planned path,
  coverage gaps);
- **Plot** panels of `/telemetry` (`skysweep.Telemetry`, `sim.log.mcap.telemetry`) fields by
  name, angles in degrees (`.@degrees`).

Zoom: the Map panel uses Web Mercator tiles of 256 px, where a pixel covers
156 543.03 m cos(lat) / 2^zoom on the ground (https://wiki.openstreetmap.org/wiki/Zoom_levels);
the zoom is the largest whole level at which 1.2 times the field's extent around the origin
fits in `MAP_FIT_PX` pixels (a panel about a third of a laptop screen), within 3 .. 19.
`fly` and `run` write it beside the MCAP as `foxglove-layout.json`; `foxglove/skysweep-layout.json`
is the one of `scenarios/demo.yaml` (a test keeps them equal).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from sim.log.mcap.messages import AIRCRAFT_FRAME, WORLD_FRAME

MAP_FIT_PX = 400
_M_PER_PX_Z0 = 156_543.03392  # ground metres per pixel at zoom 0 on the equator (WGS-84)

# (panel id, title, [(field, label)...]); a field ending in _rad is plotted in degrees
PLOTS: tuple[tuple[str, str, tuple[tuple[str, str], ...]], ...] = (
    (
        "airspeed",
        "Airspeed [m/s]",
        (
            ("airspeed_mps", "airspeed"),
            ("airspeed_cmd_mps", "setpoint"),
            ("groundspeed_mps", "groundspeed"),
        ),
    ),
    ("altitude", "Altitude [m]", (("z_m", "altitude z"), ("alt_cmd_m", "setpoint"))),
    (
        "xtrack",
        "Cross-track and altitude error [m]",
        (("xtrack_m", "cross-track"), ("alt_err_m", "altitude error")),
    ),
    ("roll", "Roll [deg]", (("roll_rad", "roll"), ("roll_cmd_rad", "setpoint"))),
    ("pitch", "Pitch [deg]", (("pitch_rad", "pitch"), ("pitch_cmd_rad", "setpoint"))),
    (
        "yaw",
        "Yaw (ENU, CCW from east) [deg]",
        (("yaw_rad", "yaw"), ("yaw_cmd_rad", "setpoint")),
    ),
    (
        "throttle",
        "Throttle and surfaces [0..1 / -1..1]",
        (
            ("throttle_norm", "throttle"),
            ("elevator_norm", "elevator"),
            ("aileron_norm", "aileron"),
        ),
    ),
)
_COLORS = ("#4e98e2", "#f5774d", "#7fc97f")


def map_zoom(lat_deg: float, extent_m: float) -> int:
    """The Map panel's zoom level that fits `extent_m` metres (see the module docstring)."""
    span = max(1.2 * float(extent_m), 1.0)
    m_per_px = _M_PER_PX_Z0 * math.cos(math.radians(lat_deg))
    z = math.floor(math.log2(m_per_px * MAP_FIT_PX / span))
    return int(min(max(z, 3), 19))


def field_extent_m(field_xy: Sequence[Sequence[float]] | np.ndarray) -> float:
    """Twice the largest |x| or |y| of the field: the width of a view centred on the origin
    that holds the whole field."""
    f = np.abs(np.asarray(field_xy, dtype=float).reshape(-1, 2))
    return 2.0 * float(f.max()) if f.size else 0.0


def _plot(title: str, series: tuple[tuple[str, str], ...]) -> dict[str, Any]:
    paths = [
        {
            "value": f"/telemetry.{name}" + (".@degrees" if name.endswith("_rad") else ""),
            "enabled": True,
            "timestampMethod": "receiveTime",
            "label": label,
            "color": _COLORS[i % len(_COLORS)],
            "showLine": True,
        }
        for i, (name, label) in enumerate(series)
    ]
    return {
        "paths": paths,
        "showXAxisLabels": True,
        "showYAxisLabels": True,
        "showLegend": True,
        "legendDisplay": "floating",
        "showPlotValuesInLegend": True,
        "isSynced": True,
        "xAxisVal": "timestamp",
        "sidebarDimension": 240,
        "foxglovePanelTitle": title,
        "followingViewWidth": 60,
    }


def _three_d(grid_m: float) -> dict[str, Any]:
    return {
        "followMode": "follow-position",
        "followTf": AIRCRAFT_FRAME,
        "cameraState": {
            "distance": 120,
            "perspective": True,
            "phi": 55,
            "thetaOffset": 45,
            "target": [0, 0, 0],
            "targetOffset": [0, 0, 0],
            "targetOrientation": [0, 0, 0, 1],
            "fovy": 45,
            "near": 0.5,
            "far": 20000,
        },
        "scene": {"enableStats": False, "transforms": {"showLabel": True, "axisScale": 3}},
        "transforms": {
            f"frame:{WORLD_FRAME}": {"visible": True},
            f"frame:{AIRCRAFT_FRAME}": {"visible": True},
        },
        "topics": {"/scene": {"visible": True}},
        "layers": {
            "grid": {
                "visible": True,
                "frameLocked": True,
                "label": "Grid",
                "instanceId": "grid",
                "layerId": "foxglove.Grid",
                "size": grid_m,
                "divisions": 20,
                "lineWidth": 1,
                "color": "#248eff40",
                "position": [0, 0, 0],
                "rotation": [0, 0, 0],
                "frameId": WORLD_FRAME,
            }
        },
        "publish": {"type": "point"},
        "imageMode": {},
    }


def _split(direction: str, items: list[Any]) -> Any:
    """A layout tree splitting `items` evenly along `direction`."""
    if len(items) == 1:
        return items[0]
    k = len(items) // 2
    return {
        "direction": direction,
        "splitPercentage": round(100.0 * k / len(items), 1),
        "first": _split(direction, items[:k]),
        "second": _split(direction, items[k:]),
    }


def foxglove_layout(
    origin_lat_lon: tuple[float, float], field_xy: Sequence[Sequence[float]] | np.ndarray
) -> dict[str, Any]:
    """The layout of a flight over `field_xy` (ENU metres) around `origin_lat_lon` (degrees)."""
    lat, lon = (float(v) for v in origin_lat_lon)
    extent = field_extent_m(field_xy)
    grid_m = float(max(100, 100 * math.ceil(1.2 * extent / 100)))
    cfg: dict[str, Any] = {
        "3D!skysweep": _three_d(grid_m),
        "map!skysweep": {
            "center": {"lat": round(lat, 7), "lon": round(lon, 7)},
            "customTileUrl": "",
            "disabledTopics": [],
            "followTopic": "/gps",
            "layer": "map",
            "topicColors": {"/gps": "#ff6600", "/geojson": "#1f78b4"},
            "zoomLevel": map_zoom(lat, extent),
        },
    }
    for pid, title, series in PLOTS:
        cfg[f"Plot!{pid}"] = _plot(title, series)
    plots = [f"Plot!{pid}" for pid, _, _ in PLOTS]
    return {
        "configById": cfg,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1},
        "layout": {
            "direction": "row",
            "splitPercentage": 55,
            "first": {
                "direction": "column",
                "splitPercentage": 55,
                "first": "3D!skysweep",
                "second": "map!skysweep",
            },
            "second": _split("column", plots),
        },
    }
