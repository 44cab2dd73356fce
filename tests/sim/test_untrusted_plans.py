"""Plans as untrusted documents (issue 24): the strict reading of plan.json
(sim.log.plan_strict), provenance over every file the scenario reads
(sim.scenario.provenance), and the independent check of a plan read from a file
(sim.plan_trust), through the real CLI; and input files read as regular files of bounded
size (sim.inputs).

The scenario here reads its field from a GeoJSON file, so that a plan can go stale without its
YAML changing. Every refusal is exit 2 with one line naming the file and the item.
"""

from __future__ import annotations

import copy
import json
import os
import random
import threading
from pathlib import Path

import pytest

from sim.cli import main
from sim.log import plan_strict
from sim.log.plan_io import read_plan_json
from sim.log.plan_strict import PlanDocumentError, check_plan_document
from sim.plan_trust import reusable_plan
from sim.scenario import load_scenario
from sim.studies.adversarial import (
    FIELD_FEATURE,
    FROM_FILE_SCENARIO,
    TAMPERED,
    tampered_plan_text,
)

FIELD = FIELD_FEATURE  # shared with the report (sim.studies.adversarial)
SCENARIO = FROM_FILE_SCENARIO


@pytest.fixture(scope="module")
def planned(tmp_path_factory) -> tuple[Path, Path]:
    """(scenario path, plan.json path) of the scenario above, planned once."""
    d = tmp_path_factory.mktemp("planned")
    (d / "field.geojson").write_text(json.dumps(FIELD))
    (d / "s.yaml").write_text(SCENARIO)
    assert main(["plan", str(d / "s.yaml"), "-o", str(d / "out")]) == 0
    return d / "s.yaml", d / "out" / "plan.json"


def _error(rc: int, err: str) -> str:
    assert rc == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err.removeprefix("skysweep: error: ").rstrip("\n")


def _export(plan: Path, out: Path, capsys, *extra: str) -> tuple[int, str]:
    rc = main(["export", str(plan), "--format", "geojson", "-o", str(out), *extra])
    return rc, capsys.readouterr().err


_tampered = tampered_plan_text  # shared with the report (sim.studies.adversarial)


@pytest.mark.parametrize("how", sorted(TAMPERED))
def test_export_refuses_a_tampered_plan_naming_the_item(how, planned, tmp_path, capsys) -> None:
    _, plan = planned
    bad = tmp_path / "plan.json"
    bad.write_text(_tampered(json.loads(plan.read_text()), how))
    out = tmp_path / "track.geojson"
    rc, err = _export(bad, out, capsys)
    assert _error(rc, err) == f"{bad}: {TAMPERED[how]}"
    assert not out.exists()


def test_a_profile_whose_knots_go_back_is_refused(planned) -> None:
    _, plan = planned
    doc = json.loads(plan.read_text())
    total = sum(p[3] for p in doc["primitives"])
    doc["altitude_profile"] = {"s_m": [0.0, 10.0, 5.0, total], "z_m": [20.0] * 4}
    with pytest.raises(PlanDocumentError, match=r"s_m\[2\]: 5 m comes after 10 m"):
        check_plan_document(doc)
    doc["altitude_profile"] = {"s_m": [0.0, total - 1.0], "z_m": [20.0] * 2}
    with pytest.raises(PlanDocumentError, match=r"spans \[0, .*\] m, not the primitives'"):
        check_plan_document(doc)


def test_the_plans_skysweep_writes_pass_the_strict_reading(planned) -> None:
    _, plan = planned
    doc = read_plan_json(plan)
    assert len(doc["primitives"]) > 10 and doc["inputs"]["files"][1]["path"] == "field.geojson"


def test_sizes_beyond_the_limits_are_refused(planned, monkeypatch) -> None:
    _, plan = planned
    doc = json.loads(plan.read_text())
    monkeypatch.setattr(plan_strict, "MAX_PRIMITIVES", len(doc["primitives"]) - 1)
    with pytest.raises(PlanDocumentError, match="more than the limit of"):
        check_plan_document(doc)


def test_a_plan_flown_in_still_air_keeps_its_own_turn_radius(planned) -> None:
    _, plan = planned
    doc = json.loads(plan.read_text())
    arc = next(i for i, p in enumerate(doc["primitives"]) if p[4] != 0.0)
    doc["primitives"][arc][4] *= 2.0  # a 20 m turn in a plan of 40 m
    with pytest.raises(PlanDocumentError, match=f"primitive {arc}: curvature_1pm .* tighter"):
        check_plan_document(doc)


def _continuous_in_wind(doc: dict) -> dict:
    """`doc` as a plan of continuous turns (every primitive with its sharpness: 0 where a
    plan of Dubins turns has none) planned in a wind, where the curvature is not held to the
    plan's turn radius."""
    if doc.get("turns") != "continuous":
        doc["turns"] = "continuous"
        for p in doc["primitives"]:
            p.append(0.0)
    doc["wind_enu_mps"] = [3.0, 0.0]
    return doc


def test_a_clothoid_that_turns_without_end_is_refused_before_it_is_integrated(planned) -> None:
    """A clothoid's positions are integrated in panels of a radian of heading: one sharpness
    edited to 1e6 made the strict reading integrate 1e8 panels (hours; 1e3 took 17 s)."""
    _, plan = planned
    doc = _continuous_in_wind(json.loads(plan.read_text()))
    line = next(i for i, p in enumerate(doc["primitives"]) if p[4] == 0.0 and p[3] > 20.0)
    length = doc["primitives"][line][3]
    doc["primitives"][line][7] = 2.0 * 101.0 / length**2  # a sweep of 101 rad: just over
    with pytest.raises(
        PlanDocumentError, match=rf"primitive {line}: a clothoid whose heading turns 101 rad, "
    ):
        check_plan_document(doc)
    doc["primitives"][line][7] = 1e300
    sweep = f"{0.5 * 1e300 * length**2:g}".replace("+", r"\+")
    with pytest.raises(PlanDocumentError, match=rf"primitive {line}: .* turns {sweep} rad"):
        check_plan_document(doc)
    doc["primitives"][line][7] = 2.0 * 99.0 / length**2  # within the limit: integrated, and
    with pytest.raises(PlanDocumentError, match="the track is not continuous"):  # off the track
        check_plan_document(doc)


def test_a_curvature_that_overflows_in_a_wind_ends_the_track_nowhere(planned) -> None:
    """In a wind the curvature is not held to the turn radius; 1e308 over a 500 m primitive
    overflows its end heading, whose NaN end passed the continuity check (NaN > tol is false)."""
    _, plan = planned
    doc = _continuous_in_wind(json.loads(plan.read_text()))
    doc["primitives"][0][4] = 1e308
    length = doc["primitives"][0][3]
    with pytest.raises(
        PlanDocumentError,
        match=rf"primitive 0: its end is not a finite point \(curvature_1pm 1e\+308 over "
        rf"{length:g} m\)",
    ):
        check_plan_document(doc)


def test_a_track_longer_than_any_survey_flight_is_refused_before_it_is_sampled(planned):
    """The last primitive made 2,100 km long (the altitude profile ending there too): the
    track stays continuous, and its samples every 0.1 m in the independent check (13 GB for
    9,900 km, before the plan was refused) are never made."""
    _, plan = planned
    doc = json.loads(plan.read_text())
    last = doc["primitives"][-1]
    if len(last) == 8:
        last[7] = 0.0  # an arc or a line, not a clothoid (whose sweep is bounded first)
    last[3] = 2.1e6
    total = sum(p[3] for p in doc["primitives"])
    doc["altitude_profile"]["s_m"][-1] = total
    doc.pop("trajectory")
    with pytest.raises(PlanDocumentError) as e:
        check_plan_document(doc)
    assert str(e.value) == (
        f"primitives: a track of {total / 1000:.6g} km, more than the limit of 2000 km (longer "
        "than any survey flight)"
    )
    last[3] = 1.9e6  # within the limit: read
    doc["altitude_profile"]["s_m"][-1] = sum(p[3] for p in doc["primitives"])
    check_plan_document(doc)


def test_a_structurally_sound_plan_that_climbs_too_steeply_fails_the_check(
    planned, tmp_path, capsys
) -> None:
    scenario, plan = planned
    doc = json.loads(plan.read_text())
    total = sum(p[3] for p in doc["primitives"])
    doc["altitude_profile"] = {"s_m": [0.0, 100.0, 200.0, total], "z_m": [20.0, 120.0, 20.0, 20.0]}
    bad = tmp_path / "plan.json"
    bad.write_text(json.dumps(doc))
    rc, err = _export(bad, tmp_path / "t.geojson", capsys, "--scenario", str(scenario))
    msg = _error(rc, err)
    assert msg.startswith(f"{bad}: the plan failed the independent check: ") and "climb" in msg


def test_a_plan_whose_field_file_changed_is_refused_by_export_unless_forced(
    planned, tmp_path, capsys
) -> None:
    scenario, plan = planned
    d = tmp_path / "moved"
    d.mkdir()
    wider = json.loads(json.dumps(FIELD))
    wider["geometry"]["coordinates"][0][1][0] = 14.4230  # the field widened since
    (d / "field.geojson").write_text(json.dumps(wider))
    (d / "s.yaml").write_text(scenario.read_text())
    rc, err = _export(plan, tmp_path / "t.geojson", capsys, "--scenario", str(d / "s.yaml"))
    assert _error(rc, err) == (
        f"{plan}: not planned from {d / 's.yaml'} as it is now: field.geojson changed since it "
        "was planned (plan it again, or pass --force to use it anyway)"
    )
    forced = ("--scenario", str(d / "s.yaml"), "--force")
    rc, _ = _export(plan, tmp_path / "t.geojson", capsys, *forced)
    assert rc == 0
    rc, _ = _export(plan, tmp_path / "u.geojson", capsys, "--scenario", str(scenario))
    assert rc == 0


def test_fly_plans_again_when_its_plan_is_stale_and_says_why(planned, tmp_path, capsys) -> None:
    scenario, plan = planned
    scn = load_scenario(scenario)
    got = reusable_plan(plan, scn)
    assert got is not None and got[0] == json.loads(plan.read_text())
    old = json.loads(plan.read_text())
    del old["inputs"]  # planned before plan.json kept the hash of the files
    (tmp_path / "plan.json").write_text(json.dumps(old))
    assert reusable_plan(tmp_path / "plan.json", scn) is None
    out = capsys.readouterr().out
    assert out == (
        f"note: planning again: {tmp_path / 'plan.json'} is stale (it records no hash of the "
        "scenario's files (planned by an older skysweep))\n"
    )
    (tmp_path / "plan.json").write_text("{not json")
    assert reusable_plan(tmp_path / "plan.json", scn) is None
    assert capsys.readouterr().out.startswith("note: planning again: ")


def test_fly_refuses_a_tampered_plan_that_claims_the_current_inputs(
    planned, tmp_path, capsys
) -> None:
    scenario, plan = planned
    out = tmp_path / "out"
    out.mkdir()
    (out / "plan.json").write_text(_tampered(json.loads(plan.read_text()), "moved_10km"))
    rc = main(["fly", str(scenario), "-o", str(out), "-q"])
    msg = _error(rc, capsys.readouterr().err)
    assert msg == f"{out / 'plan.json'}: {TAMPERED['moved_10km']}"
    assert not (out / "flight.mcap").exists()


def test_a_fifo_scenario_does_not_block_and_dev_zero_is_not_read_whole(tmp_path, capsys) -> None:
    fifo = tmp_path / "s.yaml"
    os.mkfifo(fifo)
    done: list[int] = []
    t = threading.Thread(target=lambda: done.append(main(["plan", str(fifo), "-o", "o"])))
    t.start()
    t.join(30)  # a bound on a hang, not a timing: it returns at once
    assert done == [2]
    assert _error(2, capsys.readouterr().err) == (
        f"{fifo}: is a FIFO (named pipe), not a regular scenario file"
    )
    rc = main(["plan", "/dev/zero", "-o", str(tmp_path / "o")])
    assert _error(rc, capsys.readouterr().err) == (
        "/dev/zero: is a character device, not a regular scenario file"
    )
    fifo_plan = tmp_path / "plan.json"
    os.mkfifo(fifo_plan)
    rc, err = _export(fifo_plan, tmp_path / "t.geojson", capsys)
    assert _error(rc, err) == (
        f"{fifo_plan}: not a readable plan.json (is a FIFO (named pipe), not a regular plan.json)"
    )


def test_an_input_over_the_size_limit_is_refused_before_it_is_read(tmp_path, monkeypatch):
    from sim import inputs

    big = tmp_path / "big"
    big.write_bytes(b"x" * 101)
    with pytest.raises(inputs.InputFileError, match="file is 101 bytes, larger than the limit"):
        inputs.read_bounded(big, 100)
    assert inputs.read_bounded(big, 101) == b"x" * 101


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("[]", "not a skysweep.baseline/1 baseline"),
        ('{"schema": "skysweep.baseline/1", "scenarios": {"a": 3}}', "scenarios.a: not a mapping"),
        (
            '{"schema": "skysweep.baseline/1", "scenarios": {"a": {"flown_coverage": "x"}}}',
            "scenarios.a.flown_coverage: 'x' is not a finite number or null",
        ),
        (
            '{"schema": "skysweep.baseline/1", "scenarios": {"a": {"flown_coverage": NaN}}}',
            "not a readable baseline (NaN is not a number JSON allows)",
        ),
        ("\xff{", "not a readable baseline"),
    ],
)
def test_check_with_a_malformed_baseline_exits_2_before_any_flight(
    text, problem, planned, tmp_path, capsys
) -> None:
    scenario, _ = planned
    folder = tmp_path / "reg"
    folder.mkdir()
    (folder / "field.geojson").write_text(json.dumps(FIELD))
    (folder / "a.yaml").write_text(scenario.read_text())
    base = tmp_path / "baseline.json"
    base.write_bytes(text.encode("latin-1"))
    rc = main(["check", str(folder), "--baseline", str(base), "-o", str(tmp_path / "o"), "-q"])
    msg = _error(rc, capsys.readouterr().err)
    assert msg.startswith(f"{base}: ") and problem in msg
    assert not (tmp_path / "o").exists()


def test_evaluate_reads_the_plan_attached_to_an_mcap_as_strictly(
    planned, tmp_path, capsys, monkeypatch
) -> None:
    """The plan an MCAP carries is read like a plan.json file: a tampered one is exit 2 naming
    the attachment and the item, before the log is evaluated."""
    from sim.log.mcap import reading as mcap_flight

    scenario, plan = planned
    log = tmp_path / "f.mcap"
    log.write_bytes(b"")  # read_flight_mcap_info is replaced below
    info = mcap_flight.FlightMcapInfo(
        metadata={"skysweep": {"scenario_path": str(scenario)}},
        attachments={
            "scenario.yaml": scenario.read_bytes(),
            "plan.json": tampered_plan_text(json.loads(plan.read_text()), "nan").encode(),
        },
        topics={},
        message_counts={},
    )
    monkeypatch.setattr(mcap_flight, "read_flight_mcap_info", lambda path: info)
    rc = main(["evaluate", str(log)])
    assert _error(rc, capsys.readouterr().err) == f"{log}[plan.json]: {TAMPERED['nan']}"


# a seeded random edit of one or two items of a real plan.json (any item, any of these values,
# or a number scaled), through `export` to each format: the strict reading and the exports take
# it (exit 0) or refuse it in one line (exit 2), never an internal error. Before the strict
# reading of the items besides the track, 9 in 400 such edits were internal errors (exit 4).
ODD_VALUES = (None, True, -1, 0, 1e308, -1e308, 2**63, 3.5, "x", "", [], {}, [1], [[1, 2, 3]], 1e20)


def _paths(o, rng, pre=()):
    """Paths of the items of a JSON document (a few of each long list)."""
    if isinstance(o, dict):
        for k, v in o.items():
            yield (*pre, k)
            yield from _paths(v, rng, (*pre, k))
    elif isinstance(o, list):
        n = len(o)
        for i in sorted({0, n // 2, n - 1, rng.randrange(n)} if n > 4 else set(range(n))):
            yield (*pre, i)
            yield from _paths(o[i], rng, (*pre, i))


@pytest.mark.parametrize("seed", range(6))
def test_random_edits_of_a_plan_are_exported_or_refused_in_one_line(
    planned, tmp_path, capsys, seed
):
    _, plan = planned
    src = json.loads(plan.read_text())
    rng = random.Random(seed)
    paths = list(_paths(src, rng))
    # the track's items (primitives, profile, samples) are most of the paths; the others, which
    # more commands read without the track's checks, get half the edits
    track = ("primitives", "altitude_profile", "trajectory")
    others = [p for p in paths if p[0] not in track]
    outcomes = []
    for i in range(20):
        doc = copy.deepcopy(src)
        for _ in range(rng.choice((1, 2))):
            *parents, last = rng.choice(others if rng.random() < 0.5 else paths)
            try:
                node = doc
                for k in parents:
                    node = node[k]
                v = node[last]
                if isinstance(v, float) and rng.random() < 0.5:
                    node[last] = v * rng.choice((-1.0, 10.0, 1e6, 0.0))
                else:
                    node[last] = rng.choice(ODD_VALUES)
            except (KeyError, IndexError, TypeError):
                pass  # an earlier edit changed the shape above this item
        bad = tmp_path / f"plan{i}.json"
        bad.write_text(json.dumps(doc))
        fmt = ("geojson", "kml", "wpl", "plan")[i % 4]
        out = tmp_path / f"out{i}.{fmt}"
        rc = main(["export", str(bad), "--format", fmt, "-o", str(out)])
        err = capsys.readouterr().err
        assert rc in (0, 2), err
        if rc == 2:
            _error(rc, err)
            assert not out.exists()
        outcomes.append(rc)
    assert 2 in outcomes  # the edits do reach the checks
