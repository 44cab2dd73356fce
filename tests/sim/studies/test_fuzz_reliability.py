"""The small fuzzing profile (sim.studies.fuzz): every property holds on its examples, and the
generators reach the outcomes they are meant to reach (not only errors, not only successes)."""

from __future__ import annotations

import pytest

from sim.studies.fuzz import PROPERTIES, fuzz_markdown, loader_text, run_property

BY_NAME = {p.name: p for p in PROPERTIES}


@pytest.mark.parametrize("name", sorted(BY_NAME))
def test_property_holds_on_the_small_profile(name: str) -> None:
    prop = BY_NAME[name]
    res = run_property(prop, prop.small, seed=1)
    assert res.failure is None, res.failure
    assert res.calls >= prop.small
    if name == "loader_mutation":
        assert res.outcomes.get("ScenarioError", 0) > 0
        assert res.outcomes.get("valid Scenario", 0) > 0
    if name == "planner":
        assert sum(v for k, v in res.outcomes.items() if k.startswith("plan passed")) >= 10
    if name == "dubins":
        assert len(res.outcomes) >= 4  # several Dubins words


def test_a_broken_property_is_reported_with_its_example() -> None:
    from dataclasses import replace

    from hypothesis import strategies as st

    def broken(text: str) -> str:
        if "x" in text:
            raise AssertionError("found x")
        return loader_text(text)

    prop = replace(BY_NAME["loader_text"], func=broken, strategy=st.text(alphabet="ax", min_size=1))
    res = run_property(prop, 50, seed=0)
    assert res.failure is not None and "found x" in res.failure
    assert "x='x'" in res.failure  # the shrunk falsifying example
    md = fuzz_markdown([res], "small")
    assert "**FAILED**" in md and "found x" in md


def test_lone_surrogate_is_a_scenario_error() -> None:
    # found by the loader_text property: libyaml cannot encode a lone surrogate
    assert loader_text("name: \udcff") == "ScenarioError"
