"""Test-suite configuration: under CI, hypothesis runs derandomized, so a CI run is
reproducible (the same examples every time); locally it explores new examples each run.

Neither profile times anything: no per-example deadline and no "too slow" health check (the
time data generation takes), so a loaded machine cannot fail a property test
(benchmarks/suite_under_load.py runs the suite under CPU load)."""

import os

from hypothesis import HealthCheck, settings

UNTIMED = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow]}
settings.register_profile("untimed", **UNTIMED)
settings.register_profile("ci", derandomize=True, print_blob=True, **UNTIMED)
settings.load_profile("ci" if os.environ.get("CI") else "untimed")
