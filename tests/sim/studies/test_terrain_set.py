"""scenarios/terrain/ (sim.studies.terrain): the committed set is what the generator writes, and
its terrain files read back as the formula they were made from."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sim.scenario import load_scenario
from sim.studies import terrain


@pytest.mark.parametrize("name", ["hill25", "hill45", "hill70", "ridge"])
def test_the_terrain_reads_back_as_its_formula(name: str) -> None:
    scn = load_scenario(terrain.SET_DIR / f"{name}-calm.yaml")
    t = scn.mission.terrain
    x, y = np.meshgrid(np.linspace(0.0, 600.0, 13), np.linspace(0.0, 500.0, 11))
    want = terrain.terrain_height_m(name, x, y) - terrain.ORIGIN[2]
    # 10 m pixels read bilinearly: the hills' curvature costs a few centimetres
    assert np.max(np.abs(t.height_m(x, y) - want)) < 0.15
    peak = {"hill25": 25.0, "hill45": 45.0, "hill70": 70.0, "ridge": 40.0}[name]
    # the named height above the 1 % slope at the crest (hill45's second hill adds 0.45 m)
    assert float(t.height_m(300.0, 250.0)) - 3.0 == pytest.approx(peak, abs=0.6)


def test_the_committed_set_is_the_generators(tmp_path: Path) -> None:
    written = terrain.make_scenarios(tmp_path)
    assert sorted(p.name for p in written) == sorted(p.name for p in terrain.SET_DIR.glob("*.yaml"))
    for p in written:
        assert p.read_text() == (terrain.SET_DIR / p.name).read_text(), p.name
    windy = load_scenario(terrain.SET_DIR / "ridge-wind5.yaml")
    # planned in the wind it is flown in (from the west: the air moves east), since issue 25's
    # wind-aware cellular planner; the calm ones in still air
    assert windy.mission.options.wind_enu_mps == pytest.approx((5.0, 0.0), abs=1e-9)
    assert windy.wind.speed_mps == 5.0
    calm = load_scenario(terrain.SET_DIR / "ridge-calm.yaml")
    assert calm.mission.options.wind_enu_mps == (0.0, 0.0)
