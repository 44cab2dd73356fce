"""Mission and parameter files read strictly (sim.log.mission_files): detection by content,
one-line refusals naming the file and the item, ArduPilot parameter files of three ground
stations."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import sim.log.mission_files as mf
from sim.errors import UserError
from sim.flight.mission.params import ArduPlaneParams
from sim.log.mission_files import (
    param_file_text,
    read_mission_file,
    read_param_file,
    write_param_file,
)

REPO = Path(__file__).resolve().parents[3]
HOME = "0\t1\t0\t16\t0\t0\t0\t0\t50.07710000\t14.41780000\t250\t1"
WP = "{n}\t0\t3\t16\t0\t0\t0\t0\t50.0772\t14.4179\t30\t1"
CAM = "{n}\t0\t2\t206\t12.5\t0\t1\t0\t0\t0\t0\t1"


def wpl(*lines: str) -> str:
    return "QGC WPL 110\n" + "\n".join(lines) + "\n"


def plan_doc(items: list, **extra) -> dict:
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "version": 2,
            "firmwareType": 3,
            "vehicleType": 1,
            "plannedHomePosition": [50.0771, 14.4178, 250.0],
            "items": items,
        },
        **extra,
    }


def simple(command=16, frame=3, params=None, **kw) -> dict:
    p = [0, 0, 0, None, 50.0772, 14.4179, 30] if params is None else params
    return {"type": "SimpleItem", "command": command, "frame": frame, "params": p,
            "autoContinue": True, "doJumpId": 1, **kw}  # fmt: skip


def one_line_error(path: Path) -> str:
    with pytest.raises(UserError) as e:
        read_mission_file(path)
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(str(path))
    return msg


def test_wpl_is_read_through_pymavlink_home_apart(tmp_path):
    f = tmp_path / "m.txt"  # the name says nothing: the content does
    f.write_text(wpl(HOME, "# a comment", WP.format(n=1), CAM.format(n=2), WP.format(n=3)))
    m = read_mission_file(f)
    assert m.fmt == "wpl" and m.path == f
    assert m.home == pytest.approx((50.0771, 14.4178, 250.0))
    assert [it.command for it in m.items] == [16, 206, 16]
    assert m.items[1].params == (12.5, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)
    assert m.items[0].params[4:] == pytest.approx((50.0772, 14.4179, 30.0))
    assert m.fence_inclusion == m.fence_exclusion == m.rally == ()


def test_plan_json_with_nulls_fence_circles_and_both_rally_versions(tmp_path):
    f = tmp_path / "m.waypoints"  # a .plan under a WPL name
    fence = {
        "version": 2,
        "polygons": [
            {"inclusion": True, "polygon": [[50.0, 14.0], [50.01, 14.0], [50.01, 14.01]],
             "version": 1},
            {"inclusion": False, "polygon": [[50.001, 14.001], [50.002, 14.001],
                                             [50.002, 14.002]], "version": 1},
        ],
        "circles": [{"circle": {"center": [50.005, 14.005], "radius": 300}, "inclusion": True,
                     "version": 1}],
    }  # fmt: skip
    rally_v2 = {"points": [[50.0771, 14.4178, 40]], "version": 2}
    doc = plan_doc(
        [simple(), simple(206, 2, [12.5, 0, 1, None, None, None, None]), simple(20, 2)],
        geoFence=fence,
        rallyPoints=rally_v2,
    )
    f.write_text(json.dumps(doc, indent=4))
    m = read_mission_file(f)
    assert m.fmt == "plan" and m.home == (50.0771, 14.4178, 250.0)
    assert m.items[0].params == (0.0, 0.0, 0.0, 0.0, 50.0772, 14.4179, 30.0)  # null yaw -> 0
    assert m.items[1].params == (12.5, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)
    assert m.items[2].command == 20  # RTL in MAV_FRAME_MISSION, no location
    assert m.fence_inclusion == (((50.0, 14.0), (50.01, 14.0), (50.01, 14.01)),)
    assert len(m.fence_exclusion) == 1 and m.fence_circles_inclusion == (((50.005, 14.005), 300.0),)
    assert m.rally == ((50.0771, 14.4178, 40.0),)
    v3 = {"points": [{"coordinate": [50.0771, 14.4178, 290.5], "frame": 0}], "version": 3}
    f.write_text(json.dumps(plan_doc([simple()], rallyPoints=v3)))
    assert read_mission_file(f).rally == ((50.0771, 14.4178, 40.5),)  # AMSL - home alt


BAD_WPL = {
    "nan param": (wpl(HOME, "1\t0\t3\t16\tnan\t0\t0\t0\t50\t14\t30\t1"), ":3: item 1: non-finite"),
    "11 fields": (wpl(HOME, "1\t0\t3\t16\t0\t0\t0\t50\t14\t30\t1"), ":3: item 1: 11 fields"),
    "terrain frame below the ground": (
        wpl(HOME, "1\t0\t10\t16\t0\t0\t0\t0\t50\t14\t-3\t1"),
        ":3: item 1: altitude -3 m in frame 10 (above the terrain) is below the ground",
    ),
    "home in the terrain frame": (
        "QGC WPL 110\n0\t1\t10\t16\t0\t0\t0\t0\t50\t14\t0\t1\n" + WP.format(n=1) + "\n",
        ":2: item 0: home in frame 10 (expected 0, MAV_FRAME_GLOBAL: AMSL)",
    ),
    "nav in frame 2": (
        wpl(HOME, "1\t0\t2\t16\t0\t0\t0\t0\t50\t14\t30\t1"),
        "item 1: NAV command 16 in frame 2 (expected one of [0, 3, 5, 6, 10, 11])",
    ),
    "do in frame 4": (
        wpl(HOME, WP.format(n=1), "2\t0\t4\t206\t12\t0\t1\t0\t0\t0\t0\t1"),
        ":4: item 2: command 206 in frame 4 (expected 2, MAV_FRAME_MISSION)",
    ),
    "index out of sequence": (wpl(HOME, WP.format(n=2)), "item 1: index 2 out of sequence"),
    "word param": (wpl(HOME, "1\t0\t3\t16\t0\t0\t0\t0\tfifty\t14\t30\t1"), "must be numbers"),
    "home only": (wpl(HOME), "the mission is empty"),
    "latitude 95": (wpl(HOME, "1\t0\t3\t16\t0\t0\t0\t0\t95\t14\t30\t1"), "out of range"),
    "not a mission": ("hello\nworld\n", "not a QGC WPL 110 or QGroundControl .plan mission"),
    "WPL 100": ("QGC WPL 100\n", "(first line 'QGC WPL 100')"),
    "empty": ("", "(an empty file)"),
}


def test_terrain_frames_read_back_as_they_were_written(tmp_path):
    # MAV_FRAME_GLOBAL_TERRAIN_ALT (10) and its _INT form (11) on waypoints; a DO command in
    # Mission Planner's altitude frame; QGC's terrain frame AltitudeMode 4
    f = tmp_path / "t.waypoints"
    f.write_text(
        wpl(
            HOME,
            "1\t0\t10\t16\t0\t0\t0\t0\t50.0772\t14.4179\t20\t1",
            "2\t0\t10\t206\t12.5\t0\t1\t0\t0\t0\t0\t1",
            "3\t0\t11\t16\t0\t0\t0\t0\t50.0773\t14.4179\t0\t1",
        )
    )
    m = read_mission_file(f)
    assert [(it.frame, it.params[6]) for it in m.items] == [(10, 20.0), (10, 0.0), (11, 0.0)]
    f = tmp_path / "t.plan"
    f.write_text(json.dumps(plan_doc([simple(frame=10, AltitudeMode=4), simple(frame=10)])))
    assert [it.frame for it in read_mission_file(f).items] == [10, 10]


@pytest.mark.parametrize("case", sorted(BAD_WPL))
def test_bad_text_missions_are_one_line_errors(case, tmp_path):
    text, expected = BAD_WPL[case]
    f = tmp_path / "bad.waypoints"
    f.write_text(text)
    assert expected in one_line_error(f)


BAD_PLAN = {
    "complex item": (
        plan_doc([simple(), {"type": "ComplexItem", "complexItemType": "survey"}]),
        "item 2 (mission.items[1]): a ComplexItem (survey) is not read: convert it to simple "
        "items in QGC",
    ),
    "no items": (plan_doc([]), "the mission is empty"),
    "null latitude": (plan_doc([simple(params=[0, 0, 0, 0, None, 14, 30])]), "param 5 must be"),
    "terrain frame under another AltitudeMode": (
        plan_doc([simple(frame=10, AltitudeMode=1)]),
        "item 1 (mission.items[0]): AltitudeMode 1 and frame 10 disagree (QGC's terrain frame "
        "is AltitudeMode 4 with frame 10, MAV_FRAME_GLOBAL_TERRAIN_ALT)",
    ),
    "terrain AltitudeMode in another frame": (
        plan_doc([simple(frame=3, AltitudeMode=4)]),
        "item 1 (mission.items[0]): AltitudeMode 4 and frame 3 disagree",
    ),
    "terrain frame below the ground": (
        plan_doc([simple(frame=10, params=[0, 0, 0, None, 50.0772, 14.4179, -0.5])]),
        "altitude -0.5 m in frame 10 (above the terrain) is below the ground",
    ),
    "not a plan": ({"fileType": "GeoJSON"}, 'JSON without fileType "Plan"'),
    "fence of two vertices": (
        plan_doc(
            [simple()],
            geoFence={"polygons": [{"inclusion": True, "polygon": [[50, 14], [50.1, 14]]}]},
        ),
        "geoFence.polygons[0]: a polygon needs at least 3 vertices, got 2",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_PLAN))
def test_bad_plan_missions_are_one_line_errors(case, tmp_path):
    doc, expected = BAD_PLAN[case]
    f = tmp_path / "bad.plan"
    f.write_text(json.dumps(doc))
    assert expected in one_line_error(f)
    f.write_text('{"fileType": "Plan", "mission": {"items": [NaN]')  # cut short
    assert "JSON that does not parse" in one_line_error(f)


def test_more_than_65535_items_is_refused_before_reading_them(tmp_path):
    f = tmp_path / "big.waypoints"
    rows = [HOME] + [WP.format(n=n) for n in range(1, 65_536)]  # 65,536 with home
    f.write_text(wpl(*rows))
    assert "65536 items, more than the limit of 65535" in one_line_error(f)
    f.write_text(wpl(*rows[:-1]))  # 65,535 with home: the limit itself is fine
    assert len(read_mission_file(f).items) == 65_534
    g = tmp_path / "big.plan"
    g.write_text(json.dumps(plan_doc([simple()] * 65_535)))
    assert "65536 items with home, more than the limit of 65535" in one_line_error(g)


def test_non_regular_and_oversized_files(tmp_path, monkeypatch):
    assert "is a directory, not a regular file" in one_line_error(tmp_path)
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    assert "is a FIFO, not a regular file" in one_line_error(fifo)  # and does not block
    assert "cannot read the mission file" in one_line_error(tmp_path / "missing.plan")
    f = tmp_path / "m.waypoints"
    f.write_text(wpl(HOME, WP.format(n=1)))
    monkeypatch.setattr(mf, "MAX_MISSION_FILE_BYTES", f.stat().st_size - 1)
    assert f"larger than the limit of {f.stat().st_size - 1} bytes" in one_line_error(f)
    f.write_bytes(b"QGC WPL 110\n\xff\xfe\n")
    monkeypatch.setattr(mf, "MAX_MISSION_FILE_BYTES", 1000)
    assert "not UTF-8 text (byte 12)" in one_line_error(f)


def test_a_bad_mission_in_a_real_process_is_one_line_exit_2(tmp_path):
    f = tmp_path / "bad.plan"
    f.write_text(json.dumps(plan_doc([{"type": "ComplexItem", "complexItemType": "survey"}])))
    code = (
        "import sys\nfrom sim.errors import UserError\n"
        "from sim.log.mission_files import read_mission_file\n"
        "try:\n    read_mission_file(sys.argv[1])\n"
        "except UserError as e:\n    print(e, file=sys.stderr)\n    sys.exit(2)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code, str(f)],
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith(f"{f}: item 1 (mission.items[0]): a ComplexItem (survey)")


# --------------------------------------------------------------------------- parameters


def test_the_three_ground_stations_parameter_files_read_alike(tmp_path):
    mp = "NAVL1_PERIOD,17\nWP_RADIUS,40.5\n# comment\n\nCAM_MAX_ROLL , 30\n"
    mavproxy = "NAVL1_PERIOD     17.000000\nWP_RADIUS\t40.5  # inline\nCAM_MAX_ROLL 30\n"
    qgc = (
        "# Onboard parameters for Vehicle 1\n#\n# Vehicle-Id Component-Id Name Value Type\n"
        "1\t1\tNAVL1_PERIOD\t17\t4\n1\t1\tWP_RADIUS\t40.5\t9\n1\t1\tCAM_MAX_ROLL\t30\t4\n"
    )
    want = {"NAVL1_PERIOD": 17.0, "WP_RADIUS": 40.5, "CAM_MAX_ROLL": 30.0}
    for name, text in (("mp", mp), ("mavproxy", mavproxy), ("qgc", qgc)):
        f = tmp_path / f"{name}.param"
        f.write_text(text)
        assert read_param_file(f) == want, name


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("NAVL1_PERIOD,17\nWP_RADIUS\n", ":2: expected NAME,VALUE or NAME VALUE"),
        ("NAVL1_PERIOD,nan\n", ":1: NAVL1_PERIOD: the value must be a finite number"),
        ("WP_RADIUS,1e999\n", ":1: WP_RADIUS: the value must be a finite number"),
        (
            "WP_RADIUS,40\n#\nWP_RADIUS,60\n",
            ":3: WP_RADIUS: given twice with different values (40 at line 1, 60 here)",
        ),
        ("A_NAME_OF_SEVENTEEN,1\n", ":1: 'A_NAME_OF_SEVENTEEN' is not a parameter name"),
        ("# nothing\n", ": no parameters in the file"),
    ],
)
def test_bad_parameter_files_are_one_line_errors(text, expected, tmp_path):
    f = tmp_path / "x.param"
    f.write_text(text)
    with pytest.raises(UserError) as e:
        read_param_file(f)
    assert str(e.value).startswith(f"{f}{expected}") and "\n" not in str(e.value)


def test_duplicates_with_the_same_value_are_fine(tmp_path):
    f = tmp_path / "x.param"
    f.write_text("WP_RADIUS,40\nWP_RADIUS 40.0\n")
    assert read_param_file(f) == {"WP_RADIUS": 40.0}


def test_parameter_file_round_trip(tmp_path):
    p = ArduPlaneParams.for_airframe(17.0, 10.0, 0.576)
    f = tmp_path / "out" / "m.param"
    write_param_file(f, p.as_mapping(), ["plan: x/plan.json", "verified with skysweep fly"])
    text = f.read_text()
    assert text.startswith("# plan: x/plan.json\n# verified with skysweep fly\nNAVL1_PERIOD,20\n")
    assert "TRIM_THROTTLE,57.6\n" in text and "AIRSPEED_MIN,12\n" in text
    back = read_param_file(f)
    assert list(back) == list(p.as_mapping())
    assert back == pytest.approx(p.as_mapping(), rel=1e-9)
    assert ArduPlaneParams.from_mapping(back)[1] == ()  # every name is one ArduPlane knows
    assert sorted(q.name for q in f.parent.iterdir()) == ["m.param"]  # no temporary left
    with pytest.raises(ValueError, match="one line"):
        param_file_text({"WP_RADIUS": 40.0}, ["two\nlines"])
    with pytest.raises(ValueError, match="finite"):
        param_file_text({"WP_RADIUS": float("inf")})
