"""Sweep variables ($name) and derived values (sim.studies.sweep, docs/sweeps.md)."""

from __future__ import annotations

import pytest

from sim.errors import ScenarioError
from sim.studies.sweep import parse_sweep
from sim.studies.sweep.derived import evaluate

BASE = """\
aircraft: {turn_radius_m: 40, max_climb_deg: 30, max_dive_deg: 30}
area: {polygon: [[0, 0], [500, 0], [500, 500], [0, 500]]}
coverage_altitude_m: 20
camera: {swath_m: 30}
"""


@pytest.fixture()
def folder(tmp_path):
    (tmp_path / "base.yaml").write_text(BASE)
    return tmp_path


def _parse(folder, text):
    return parse_sweep(text, source=str(folder / "s.yaml"), base_dir=folder)


def test_constant_area_fields_from_a_variable(folder):
    spec = _parse(
        folder,
        """\
base: base.yaml
parameters:
  $a: {start: 500, stop: 400, step: -50}
  planner.method: [thesis, reference]
derived:
  area.polygon: [[0, 0], ["=a", 0], ["=a", "=250000 / a"], [0, "=250000 / a"]]
""",
    )
    assert len(spec.runs) == 6
    for run in spec.runs:
        a = run.override("$a")
        xy = run.scenario.mission.field_xy
        assert max(x for x, _ in xy) == pytest.approx(a)
        assert max(y for _, y in xy) == pytest.approx(250000 / a)
        assert run.scenario.mission.options.method == run.override("planner.method")
    # the variable is in the overrides (run id, CSV column) but not in the scenario
    assert spec.runs[0].overrides[0] == ("$a", 500)
    assert "$a" not in spec.runs[0].scenario.text
    ids = {r.run_id for r in spec.runs}
    assert len(ids) == 6


def test_derived_lists_of_mappings_and_literal_strings(folder):
    spec = _parse(
        folder,
        """\
base: base.yaml
parameters:
  $h: [10, 30]
derived:
  obstacles:
    - name: "==east"
      polygon: [[505, 0], [545, 0], [545, 500], [505, 500]]
      height_m: "=h * 2 + max(0, h - 20)"
""",
    )
    obs = [r.scenario.mission.obstacles[0] for r in spec.runs]
    assert [o.height_m for o in obs] == [20.0, 70.0]
    assert obs[0].name == "=east"


def test_changing_a_derived_template_changes_the_fingerprint_not_the_run_id(folder):
    text = "base: base.yaml\nparameters:\n  $a: [400]\nderived:\n  coverage_altitude_m: '={}'\n"
    s1, s2 = _parse(folder, text.format("a / 20")), _parse(folder, text.format("a / 10"))
    assert s1.runs[0].run_id == s2.runs[0].run_id
    assert s1.runs[0].fingerprint != s2.runs[0].fingerprint
    assert s2.runs[0].scenario.mission.coverage_alt_m == 40.0


@pytest.mark.parametrize(
    ("derived", "line", "match"),
    [
        (
            "  area.polygon: [[0, 0], ['=b', 0], [1, 1]]",
            5,
            r"unknown variable 'b' \(variables: \$a\)",
        ),
        ("  coverage_altitude_m: '=__import__(1)'", 5, "only the functions"),
        ("  coverage_altitude_m: '=a.real'", 5, "Attribute is not allowed"),
        ("  coverage_altitude_m: '=a +'", 5, "not an arithmetic expression"),
        ("  coverage_altitude_m: '=a / (a - 400)'", 5, "division by zero"),
        ("  coverage_altitude_m: '=a - 500'", 5, "coverage_altitude_m: must be greater than 0"),
        ("  planner.method: thesis\n  planner: {}", 6, "overlaps planner.method"),
        ("  $a: 3", 5, "a variable cannot be derived"),
    ],
)
def test_errors_name_the_derived_line(folder, derived, line, match):
    text = f"base: base.yaml\nparameters:\n  $a: [400]\nderived:\n{derived}\n"
    with pytest.raises(ScenarioError, match=match) as exc:
        _parse(folder, text)
    assert exc.value.line == line


def test_a_derived_key_may_not_repeat_a_parameter(folder):
    text = "base: base.yaml\nparameters:\n  camera.swath_m: [20]\nderived:\n  camera: {}\n"
    with pytest.raises(ScenarioError, match=r"overlaps camera\.swath_m") as exc:
        _parse(folder, text)
    assert exc.value.line == 5


def test_bad_variable_name(folder):
    with pytest.raises(ScenarioError, match=r"a variable is \$ and a plain name"):
        _parse(folder, "base: base.yaml\nparameters:\n  $1a: [1]\n")


def test_evaluate_arithmetic():
    env = {"a": 400, "b": 2.5}
    assert evaluate("250000 / a", env) == 625.0
    assert evaluate("-a // 3 + a % 7 + 2 ** 3", env) == -134 + 1 + 8
    assert (
        evaluate("sqrt(a) + ceil(b) + floor(b) + round(b * 3) + abs(-b)", env)
        == 20 + 3 + 2 + 8 + 2.5
    )
    with pytest.raises(ValueError, match="not finite"):
        evaluate("1e308 * 10", env)


@pytest.mark.parametrize(
    ("expr", "match"),
    [
        ("a ** a ** a ** a", "a tower of powers"),
        ("(a ** a) ** a", "a tower of powers"),
        ("2 ** 64", "2 \\*\\* 64 is an integer beyond 2\\*\\*63"),
        ("9 ** 20", "beyond 2\\*\\*63"),
        ("2.0 ** 5000", "the exponent 5000 is larger than 1024"),
        ("ceil(1e300)", "an integer beyond 2\\*\\*63"),
        ("99999999999999999999999", "is beyond 2\\*\\*63"),
        ("1e308 * 10", "is not finite"),
        ("(" * 300 + "1" + ")" * 300, "more than 500"),
        ("+".join(["a"] * 150), "more than 200 terms"),
    ],
)
def test_expressions_have_bounded_cost(expr: str, match: str) -> None:
    """What made `9 ** 9 ** 9 ** 9` run forever is refused before it is computed."""
    with pytest.raises(ValueError, match=match):
        evaluate(expr, {"a": 9})
    assert evaluate("a ** 2 + 2 ** 62", {"a": 9}) == 81 + 2**62


def test_a_tower_in_a_sweep_file_is_bad_input_at_its_line(folder):
    with pytest.raises(ScenarioError, match=r"s.yaml:5: derived.seed: .*a tower of powers"):
        _parse(folder, "base: base.yaml\nparameters:\n  $a: [9]\nderived:\n  seed: '=a**a**a'\n")


def test_an_alias_bomb_in_a_sweep_file_is_refused_as_it_expands(folder):
    """A "billion laughs": 9 aliases of 9 aliases, 8 deep (43 million values from 10 lines)."""
    levels = ["  notes.a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for prev, name in zip("abcdefg", "bcdefgh", strict=True):
        levels.append(f"  notes.{name}: &{name} [{', '.join(['*' + prev] * 9)}]")
    text = "base: base.yaml\nparameters:\n  seed: [1]\nderived:\n" + "\n".join(levels) + "\n"
    with pytest.raises(ScenarioError, match="expands to more than 200000 values"):
        _parse(folder, text)
