# Base of 5.1-shape.yaml (thesis section 5.1): the table 5.1 airplane; the field and the
# obstacles are set by the sweep.
name: thesis-5.1-shape
aircraft:                     # table 5.1, no model: the thesis sweeps are plan-only
  turn_radius_m: 40
  max_climb_deg: 30
  max_dive_deg: 30
coverage_altitude_m: 20
camera:
  swath_m: 30                 # pass spacing
planner:
  turns: dubins               # the thesis: arcs entered with a step of curvature
  min_coverage: 0             # the thesis: penalty_k alone trades coverage for path (eq. 4.7)
  direction: 90               # passes along y (side b): the dominant direction
  headlands: never           # the thesis's method: every turn is flown outside the field
  coverage_band_m: 0         # the thesis: any climb inside a segment loses it
  coverage_max_tilt_deg: 0       # nor does the thesis count the camera's tilt
clearance:
  horizontal_m: 0             # the thesis: obstacles 5 m from the field, no further margin
  vertical_m: 5
  tracking_margin_m: 0         # the thesis plans exactly to the clearance
area:
  polygon: [[0, 0], [500, 0], [500, 500], [0, 500]]
