# Base of 5.2-radius.yaml (thesis section 5.2): the 500 m x 500 m square of section 5.1's
# first variant; the turn radius and the obstacles are set by the sweep. No aircraft model:
# the x8 model's limits refuse a radius below 40 m, and these runs are only planned.
name: thesis-5.2-radius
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
