# Base scenario of the thesis's section 5.5 comparison (5.5-open.yaml, 5.5-obstacles.yaml): the
# table 5.1 airplane (40 m turn radius, 30 deg climb and dive, 20 m coverage altitude) flying
# the x8 JSBSim model, a 30 m swath, the thesis's own pattern (no run-in straights), calm air.
# The sweeps replace the field (a x b with a b = 0.25 km^2) and add the obstacles.
name: thesis-5.5
seed: 1
aircraft:
  model: x8
  turn_radius_m: 40
  max_climb_deg: 30
  max_dive_deg: 30
  pull_up_radius_m: 0          # the thesis's profile: the flight-path angle may jump
  cruise_pitch_deg: 0          # planned frames look along the flight path, as before
area:
  polygon: [[0, 0], [500, 0], [500, 500], [0, 500]]
coverage_altitude_m: 20
camera:
  swath_m: 30
planner:
  turns: dubins               # the thesis: arcs entered with a step of curvature
  min_coverage: 0             # the thesis: penalty_k alone trades coverage for path (eq. 4.7)
  direction: auto
  method: thesis
  coverage_band_m: 0          # the thesis: any climb inside a segment loses it
  coverage_max_tilt_deg: 0        # nor does the thesis count the camera's tilt
clearance:
  horizontal_m: 5
  vertical_m: 5
  tracking_margin_m: 0         # the thesis plans exactly to the clearance
wind:
  speed_mps: 0
  turbulence: none
