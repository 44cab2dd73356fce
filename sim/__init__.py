"""skysweep's flight-simulation harness: it flies the planner's tours in JSBSim under an L1 /
TECS autopilot, logs every flight (MCAP, MAVLink), and judges the coverage the camera really
achieved, planned against flown. It may import `planner`; `planner` never imports it.

Layers, lowest first, each importing only from those below it (tests/meta/test_layers.py):
`errors`, `atomic`, `paths`, `progress` < `geo` < `log` < `flight` < `scenario`, `evaluate` <
`report`, `export` < `pipeline` < `regression` < `studies` < `cli`. See docs/architecture.md.
"""

__version__ = "0.1.0"  # pyproject.toml's [project] version (tests/meta pin that they agree)
