"""Mission and parameter files as ground stations write them, read strictly.

Formats (by content, never by file name):

- QGC WPL 110 (mavlink.io "File Formats", "Mission Plain-Text File Format"): the first line
  "QGC WPL 110", then one tab-separated line per item, INDEX CURRENT FRAME COMMAND P1 P2 P3 P4
  X/LAT Y/LON Z/ALT AUTOCONTINUE; line 0 is home (AMSL). The lines are checked here, item by
  item, and then parsed by pymavlink (`sim.log.mavlink_io.read_wpl`, the one importer).
- QGroundControl .plan JSON (QGC developer guide, "Plan File Format"): fileType "Plan";
  mission.items of type "SimpleItem" (command, frame, params[7], autoContinue);
  mission.plannedHomePosition [lat, lon, AMSL alt]; geoFence.polygons ({inclusion, polygon
  [[lat, lon], ...]}) and circles; rallyPoints.points, version 2 ([lat, lon, alt above home])
  or version 3 ({coordinate, frame}). QGC writes null for the params a command does not use
  (e.g. a waypoint's yaw, param 4): null reads as 0, except a location a command needs.
- ArduPilot parameter files: Mission Planner's "NAME,VALUE", MAVProxy's "NAME VALUE" (spaces
  or tabs) and QGroundControl's "SYSID COMPID NAME VALUE TYPE" (tab-separated), '#' comments.

Frames: NAV commands (id <= 95, MAV_CMD_NAV_LAST, as ArduPilot's AP_Mission::is_nav_cmd) take
MAV_FRAME_GLOBAL (0, AMSL), GLOBAL_RELATIVE_ALT (3), GLOBAL_TERRAIN_ALT (10, above the terrain
at the waypoint) or their _INT forms (5, 6, 11); RTL, GUIDED and DELAY, which carry no
location, also MAV_FRAME_MISSION (2). Other commands (DO_, CONDITION_) take 2, or a global frame
(Mission Planner writes its altitude frame on every line, and DO_SET_ROI / DO_SET_HOME carry a
location). A terrain-relative location must be at or above the ground (altitude >= 0), and in a
.plan its "AltitudeMode", when given, must be QGC's terrain frame (4, AltitudeModeTerrainFrame,
QGC's QGroundControlQmlGlobal::AltMode) and the other way round: a file that says two things is
refused. Home is AMSL (frame 0 or 5). A mission holds at most 65,535 items with home
(MISSION_COUNT's count is a uint16). Every refusal is one `UserError` line naming the file
and the item.
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from sim.atomic import write_text
from sim.errors import UserError
from sim.log.mavlink_io import MissionItem, read_wpl

MAX_MISSION_ITEMS = 65_535  # home included: MISSION_COUNT.count is a uint16
MAX_MISSION_FILE_BYTES = 64 * 1024 * 1024  # a full 65,535-item .plan, indented, is ~35 MB
MAX_PARAM_FILE_BYTES = 4 * 1024 * 1024
MAV_CMD_NAV_LAST = 95
TERRAIN_FRAMES = (10, 11)
NAV_FRAMES = (0, 3, 5, 6, *TERRAIN_FRAMES)
QGC_ALT_MODE_TERRAIN_FRAME = 4  # QGroundControlQmlGlobal::AltMode::AltitudeModeTerrainFrame
NAV_WITHOUT_LOCATION = (20, 92, 93)  # RETURN_TO_LAUNCH, GUIDED_ENABLE, DELAY
PARAM_NAME = re.compile(r"[A-Za-z0-9_]{1,16}")
NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(nan|inf|infinity)", re.I)

LatLon = tuple[float, float]
Polygon = tuple[LatLon, ...]


@dataclass(frozen=True)
class MissionFile:
    """A mission file read back: home (lat_deg, lon_deg, alt_amsl_m), the items after home in
    order, the fence polygons ((lat, lon), ...), the fence circles ((lat, lon), radius_m), the
    rally points (lat, lon, alt above home m), the format and the file."""

    home: tuple[float, float, float]
    items: tuple[MissionItem, ...]
    fence_inclusion: tuple[Polygon, ...]
    fence_exclusion: tuple[Polygon, ...]
    rally: tuple[tuple[float, float, float], ...]
    fmt: Literal["wpl", "plan"]
    path: Path
    fence_circles_inclusion: tuple[tuple[LatLon, float], ...] = ()
    fence_circles_exclusion: tuple[tuple[LatLon, float], ...] = ()


def read_bounded_text(path: str | os.PathLike, limit_bytes: int, what: str) -> str:
    """The UTF-8 text of a regular file of at most `limit_bytes` (read with the bound, so a
    growing or endless file stops there); UserError naming `path` otherwise. A FIFO is opened
    without blocking and refused."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as e:
        raise UserError(f"{path}: cannot read the {what} ({e.strerror or e})") from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        kind = {stat.S_IFDIR: "a directory", stat.S_IFIFO: "a FIFO"}.get(
            stat.S_IFMT(mode), "not a regular file"
        )
        raise UserError(f"{path}: the {what} is {kind}, not a regular file")
    with os.fdopen(fd, "rb") as f:
        data = f.read(limit_bytes + 1)
    if len(data) > limit_bytes:
        raise UserError(f"{path}: the {what} is larger than the limit of {limit_bytes} bytes")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise UserError(f"{path}: the {what} is not UTF-8 text (byte {e.start})") from None


def nav_command(command: int) -> bool:
    """A NAV command (AP_Mission::is_nav_cmd: id <= MAV_CMD_NAV_LAST)."""
    return command <= MAV_CMD_NAV_LAST


def item_problem(command: int, frame: int, params: Sequence[float]) -> str | None:
    """Why the item cannot be flown (see the module docstring), or None."""
    if not all(math.isfinite(v) for v in params):
        return f"non-finite params {[float(v) for v in params]}"
    if nav_command(command):
        ok = NAV_FRAMES + ((2,) if command in NAV_WITHOUT_LOCATION else ())
        if frame not in ok:
            return f"NAV command {command} in frame {frame} (expected one of {list(ok)})"
        if frame != 2 and not (-90.0 <= params[4] <= 90.0 and -180.0 <= params[5] <= 180.0):
            return f"latitude/longitude ({params[4]}, {params[5]}) out of range"
        located = command not in NAV_WITHOUT_LOCATION
        if frame in TERRAIN_FRAMES and located and params[6] < 0.0:
            return (
                f"altitude {params[6]:g} m in frame {frame} (above the terrain) is below the ground"
            )
    elif frame not in (2, *NAV_FRAMES):
        return f"command {command} in frame {frame} (expected 2, MAV_FRAME_MISSION)"
    return None


def read_mission_file(path: str | os.PathLike) -> MissionFile:
    """Read a QGC WPL 110 or QGroundControl .plan mission, detected by its content."""
    path = Path(path)
    text = read_bounded_text(path, MAX_MISSION_FILE_BYTES, "mission file")
    first = text.lstrip().split("\n", 1)[0].strip()
    if first == "QGC WPL 110":
        return wpl_mission(path, text)
    why = f"first line {first[:40]!r}" if first else "an empty file"
    if first.startswith("{"):
        try:
            doc = json.loads(text)
        except (json.JSONDecodeError, RecursionError) as e:
            why = f"JSON that does not parse: {e}"
        else:
            if isinstance(doc, dict) and doc.get("fileType") == "Plan":
                return plan_mission(path, doc)
            why = 'JSON without fileType "Plan"'
    raise UserError(f"{path}: not a QGC WPL 110 or QGroundControl .plan mission ({why})")


def wpl_row(path: Path, lineno: int, n: int, line: str) -> tuple[int, int, tuple[float, ...]]:
    """(command, frame, params) of WPL line `lineno`, item `n`, after its checks."""
    where = f"{path}:{lineno}: item {n}"
    fields = line.split()
    if len(fields) != 12:
        raise UserError(f"{where}: {len(fields)} fields, a QGC WPL 110 line has 12")
    if not all(re.fullmatch(r"\d+", f) for f in (*fields[:4], fields[11])):
        raise UserError(f"{where}: INDEX, CURRENT, FRAME, COMMAND, AUTOCONTINUE must be integers")
    if not all(NUMBER.fullmatch(f) for f in fields[4:11]):
        raise UserError(f"{where}: params must be numbers, got {fields[4:11]}")
    if int(fields[0]) != n:
        raise UserError(f"{where}: index {fields[0]} out of sequence (expected {n})")
    frame, command = int(fields[2]), int(fields[3])
    params = tuple(float(f) for f in fields[4:11])
    problem = item_problem(command, frame, params)
    if n == 0 and problem is None and frame not in (0, 5):
        problem = f"home in frame {frame} (expected 0, MAV_FRAME_GLOBAL: AMSL)"
    if problem is not None:
        raise UserError(f"{where}: {problem}")
    return command, frame, params


def wpl_mission(path: Path, text: str) -> MissionFile:
    """A WPL 110 mission: every line checked (`wpl_row`), then parsed by pymavlink."""
    lines = text.splitlines()
    head = next(k for k, line in enumerate(lines) if line.strip())  # "QGC WPL 110"
    rows = [
        (k + 1, line.strip())
        for k, line in enumerate(lines)
        if k > head and line.strip() and not line.lstrip().startswith("#")
    ]
    if len(rows) > MAX_MISSION_ITEMS:
        raise UserError(f"{path}: {len(rows)} items, more than the limit of {MAX_MISSION_ITEMS}")
    if len(rows) < 2:
        raise UserError(f"{path}: the mission is empty (no items after home)")
    checked = [wpl_row(path, lineno, n, line) for n, (lineno, line) in enumerate(rows)]
    with tempfile.TemporaryDirectory(prefix="skysweep-wpl-") as tmp:
        copy = Path(tmp) / "mission.waypoints"
        copy.write_text("QGC WPL 110\n" + "\n".join(r[1] for r in rows) + "\n", encoding="ascii")
        try:
            back = read_wpl(copy)
        except ValueError as e:
            raise UserError(f"{path}: not a readable QGC WPL file ({e})") from None
    if len(back.items) + 1 != len(checked):
        raise UserError(f"{path}: pymavlink read {len(back.items) + 1} of {len(checked)} items")
    h = back.home.params
    return MissionFile(
        home=(h[4], h[5], h[6]),
        items=back.items,
        fence_inclusion=(),
        fence_exclusion=(),
        rally=(),
        fmt="wpl",
        path=path,
    )


def plan_params(where: str, command: int, raw: Any) -> tuple[float, ...]:
    """The seven params of a .plan SimpleItem; null is 0 except a NAV command's location."""
    if not (isinstance(raw, list) and len(raw) == 7):
        raise UserError(f"{where}: params must be a list of 7, got {raw!r:.60}")
    located = nav_command(command) and command not in NAV_WITHOUT_LOCATION
    out = []
    for i, v in enumerate(raw):
        if v is None and not (located and i >= 4):
            v = 0.0
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise UserError(f"{where}: param {i + 1} must be a number, got {v!r:.40}")
        out.append(float(v))
    return tuple(out)


def plan_alt_mode_problem(it: Mapping[str, Any], frame: int) -> str | None:
    """Why a .plan item's QGC "AltitudeMode" contradicts its frame (terrain frame only), or
    None."""
    mode = it.get("AltitudeMode")
    if mode is None or not nav_command(int(it.get("command", 0))):
        return None
    if (mode == QGC_ALT_MODE_TERRAIN_FRAME) != (frame in TERRAIN_FRAMES):
        return (
            f"AltitudeMode {mode!r:.20} and frame {frame} disagree (QGC's terrain frame is "
            f"AltitudeMode {QGC_ALT_MODE_TERRAIN_FRAME} with frame 10, "
            "MAV_FRAME_GLOBAL_TERRAIN_ALT)"
        )
    return None


def plan_item(path: Path, k: int, it: Any) -> MissionItem:
    """mission.items[k], item k + 1 (home is item 0)."""
    where = f"{path}: item {k + 1} (mission.items[{k}])"
    if not isinstance(it, dict):
        raise UserError(f"{where}: expected an object, got {type(it).__name__}")
    if it.get("type") == "ComplexItem":
        kind = it.get("complexItemType", "complex")
        raise UserError(
            f"{where}: a ComplexItem ({kind}) is not read: convert it to simple items in QGC"
        )
    if it.get("type") != "SimpleItem":
        raise UserError(f"{where}: type must be SimpleItem, got {it.get('type')!r:.40}")
    command, frame = it.get("command"), it.get("frame")
    if not (type(command) is int and type(frame) is int and command >= 0 and frame >= 0):
        raise UserError(f"{where}: command and frame must be integers")
    params = plan_params(where, command, it.get("params"))
    problem = item_problem(command, frame, params) or plan_alt_mode_problem(it, frame)
    if problem is not None:
        raise UserError(f"{where}: {problem}")
    auto = it.get("autoContinue", True)
    if not isinstance(auto, bool):
        raise UserError(f"{where}: autoContinue must be true or false")
    return MissionItem(command, frame, params, auto)  # type: ignore[arg-type]


def lat_lon_list(where: str, pts: Any, n: int) -> tuple[tuple[float, ...], ...]:
    """[[lat, lon(, alt)], ...] as tuples of `n` finite numbers in range."""
    out = []
    for j, p in enumerate(pts if isinstance(pts, list) else [None]):
        ok = isinstance(p, list) and len(p) == n
        ok = ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in p)
        if not (
            ok and all(math.isfinite(v) for v in p) and -90 <= p[0] <= 90 and -180 <= p[1] <= 180
        ):
            raise UserError(f"{where}[{j}]: expected [lat, lon{', alt' * (n > 2)}], got {p!r:.60}")
        out.append(tuple(float(v) for v in p))
    return tuple(out)


def plan_fence(path: Path, fence: Any) -> tuple[list, list, list, list]:
    """(inclusion polygons, exclusion polygons, inclusion circles, exclusion circles)."""
    inc: list = []
    exc: list = []
    cinc: list = []
    cexc: list = []
    fence = fence if isinstance(fence, dict) else {}
    for j, poly in enumerate(fence.get("polygons") or []):
        where = f"{path}: geoFence.polygons[{j}]"
        if not (isinstance(poly, dict) and isinstance(poly.get("inclusion"), bool)):
            raise UserError(f"{where}: expected {{inclusion: bool, polygon: [...]}}")
        pts = lat_lon_list(f"{where}.polygon", poly.get("polygon"), 2)
        if len(pts) < 3:
            raise UserError(f"{where}: a polygon needs at least 3 vertices, got {len(pts)}")
        (inc if poly["inclusion"] else exc).append(pts)
    for j, c in enumerate(fence.get("circles") or []):
        where = f"{path}: geoFence.circles[{j}]"
        circle = c.get("circle") if isinstance(c, dict) else None
        if not (isinstance(circle, dict) and isinstance(c.get("inclusion"), bool)):
            raise UserError(f"{where}: expected {{circle: {{center, radius}}, inclusion}}")
        (center,) = lat_lon_list(f"{where}.center", [circle.get("center")], 2)
        r = circle.get("radius")
        if not (isinstance(r, int | float) and math.isfinite(r) and r > 0):
            raise UserError(f"{where}: radius must be a positive number, got {r!r:.40}")
        (cinc if c["inclusion"] else cexc).append((center, float(r)))
    return inc, exc, cinc, cexc


def plan_rally(path: Path, rally: Any, home_alt_m: float) -> tuple[tuple[float, ...], ...]:
    """Rally points (lat, lon, alt above home): version 2 arrays, version 3 objects."""
    rally = rally if isinstance(rally, dict) else {}
    out = []
    for j, p in enumerate(rally.get("points") or []):
        where = f"{path}: rallyPoints.points[{j}]"
        if isinstance(p, dict):
            frame = p.get("frame", 3)
            if frame not in (0, 3):
                raise UserError(f"{where}: frame {frame!r:.20} (expected 0 AMSL or 3 relative)")
            (lat, lon, alt) = lat_lon_list(where, [p.get("coordinate")], 3)[0]
            out.append((lat, lon, alt - home_alt_m if frame == 0 else alt))
        else:
            out.append(lat_lon_list(where, [p], 3)[0])
    return tuple(out)


def plan_mission(path: Path, doc: Mapping[str, Any]) -> MissionFile:
    """A QGroundControl .plan mission (see the module docstring)."""
    mission = doc.get("mission")
    items = mission.get("items") if isinstance(mission, dict) else None
    if not isinstance(items, list):
        raise UserError(f"{path}: mission.items is missing (not a QGC .plan mission)")
    if len(items) + 1 > MAX_MISSION_ITEMS:
        raise UserError(
            f"{path}: {len(items) + 1} items with home, more than the limit of {MAX_MISSION_ITEMS}"
        )
    if not items:
        raise UserError(f"{path}: the mission is empty (mission.items has no items)")
    (home,) = lat_lon_list(
        f"{path}: mission.plannedHomePosition", [mission.get("plannedHomePosition")], 3
    )
    parsed = tuple(plan_item(path, k, it) for k, it in enumerate(items))
    inc, exc, cinc, cexc = plan_fence(path, doc.get("geoFence"))
    return MissionFile(
        home=(home[0], home[1], home[2]),
        items=parsed,
        fence_inclusion=tuple(inc),
        fence_exclusion=tuple(exc),
        rally=plan_rally(path, doc.get("rallyPoints"), home[2]),  # type: ignore[arg-type]
        fmt="plan",
        path=path,
        fence_circles_inclusion=tuple(cinc),
        fence_circles_exclusion=tuple(cexc),
    )


# --------------------------------------------------------------------------- parameters


def param_line(line: str) -> tuple[str, str] | None:
    """(name, value text) of one parameter-file line, None for a blank or comment line."""
    line = line.split("#", 1)[0].strip()
    if not line:
        return None
    if "\t" in line and len(line.split("\t")) == 5:
        fields = line.split("\t")  # QGC: sysid compid name value type
        if all(re.fullmatch(r"\d+", f.strip()) for f in (fields[0], fields[1], fields[4])):
            return fields[2].strip(), fields[3].strip()
    fields = [f.strip() for f in line.split(",")] if "," in line else line.split()
    if len(fields) != 2:
        raise ValueError(f"expected NAME,VALUE or NAME VALUE, got {line[:60]!r}")
    return fields[0], fields[1]


def read_param_file(path: str | os.PathLike) -> dict[str, float]:
    """{NAME: value} of an ArduPilot parameter file (Mission Planner, MAVProxy or QGC)."""
    path = Path(path)
    text = read_bounded_text(path, MAX_PARAM_FILE_BYTES, "parameter file")
    out: dict[str, float] = {}
    first_at: dict[str, int] = {}
    for lineno, line in enumerate(text.splitlines(), start=1):
        try:
            got = param_line(line)
        except ValueError as e:
            raise UserError(f"{path}:{lineno}: {e}") from None
        if got is None:
            continue
        name, value = got
        if not PARAM_NAME.fullmatch(name):
            raise UserError(
                f"{path}:{lineno}: {name[:40]!r} is not a parameter name (A-Z, 0-9, _; 16 at most)"
            )
        if not NUMBER.fullmatch(value) or not math.isfinite(float(value)):
            raise UserError(
                f"{path}:{lineno}: {name}: the value must be a finite number, got {value[:40]!r}"
            )
        v = float(value)
        if name in out and out[name] != v:
            raise UserError(
                f"{path}:{lineno}: {name}: given twice with different values "
                f"({out[name]:g} at line {first_at[name]}, {v:g} here)"
            )
        out.setdefault(name, v)
        first_at.setdefault(name, lineno)
    if not out:
        raise UserError(f"{path}: no parameters in the file")
    return out


def param_file_text(values: Mapping[str, float], comment_lines: Sequence[str] = ()) -> str:
    """An ArduPilot parameter file: '# ' comment lines, then "NAME,VALUE" lines (Mission
    Planner's form, which MAVProxy and QGC also load); values to 9 significant digits (a
    float32, which is what ArduPilot stores, survives the trip)."""
    lines = []
    for c in comment_lines:
        if "\n" in c or "\r" in c:
            raise ValueError(f"a comment line must be one line, got {c!r}")
        lines.append(f"# {c}".rstrip())
    for name, v in values.items():
        if not PARAM_NAME.fullmatch(name):
            raise ValueError(f"{name!r} is not a parameter name")
        if not math.isfinite(float(v)):
            raise ValueError(f"{name}: the value must be finite, got {v}")
        lines.append(f"{name},{float(v):.9g}")
    return "\n".join(lines) + "\n"


def write_param_file(
    path: str | os.PathLike, values: Mapping[str, float], comment_lines: Sequence[str] = ()
) -> None:
    """Write `param_file_text` to `path` atomically."""
    write_text(path, param_file_text(values, comment_lines))
