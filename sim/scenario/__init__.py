"""Strict scenario loader: YAML -> validated `Scenario` (with the planner's `Mission` inside).

The package's interface, re-exported from its modules: `load_scenario` / `parse_scenario`
(`sim.scenario.load`), the `Scenario` and its parts (`sim.scenario.model`), the default aircraft
root (`sim.scenario.limits`) and `ScenarioError` (`sim.errors`), which every problem is. The
strict YAML reading with lines is `sim.scenario.strict_yaml`, the known keys
`sim.scenario.keys`, the geometry `sim.scenario.geometry` (rotating calipers, Shamos 1978), the
other sections `sim.scenario.sections` (the swath of the thesis 000_1dbc527427ca7ccc.txt,
eq. 3.1). The schema is documented, key by key, in ``scenarios/README.md``.
"""

from __future__ import annotations

from sim.errors import ScenarioError
from sim.scenario.load import load_scenario, parse_scenario
from sim.scenario.model import (
    DEFAULT_ORIGIN_ALT_M,
    DEFAULT_ORIGIN_LAT_DEG,
    DEFAULT_ORIGIN_LON_DEG,
    TRIGGER_MODES,
    TURBULENCE_LEVELS,
    EvalSpec,
    GeoOrigin,
    Scenario,
    SimSpec,
    WindSpec,
)

__all__ = [
    "DEFAULT_ORIGIN_ALT_M",
    "DEFAULT_ORIGIN_LAT_DEG",
    "DEFAULT_ORIGIN_LON_DEG",
    "TRIGGER_MODES",
    "TURBULENCE_LEVELS",
    "EvalSpec",
    "GeoOrigin",
    "Scenario",
    "ScenarioError",
    "SimSpec",
    "WindSpec",
    "load_scenario",
    "parse_scenario",
]
