# Thesis section 5.5 (figures 5.9 and 5.11), the field without obstacles: the proposed method
# against the reference (Xu et al. 2014; sharp corners, and loops at the segment ends), planned
# and flown in JSBSim. 400 variants: side a from 500 m down to 101 m by 1 m, side b = 250000 / a
# (area 0.25 km^2 as in section 5.1), x 3 methods = 1200 flights.
#   skysweep sweep scenarios/thesis/5.5-open.yaml --workers 2
# or both settings, a subset first, then the figures: .venv/bin/python -m sim.studies.reference_comparison
base: 5.5-base.yaml
mode: run
parameters:
  $a: {start: 500, stop: 101, step: -1}
  planner.method: [thesis, reference, reference_loops]
derived:
  area.polygon: [[0, 0], ["=a", 0], ["=a", "=250000 / a"], [0, "=250000 / a"]]
