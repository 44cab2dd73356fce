# An L-shaped field (issue 9): 600 m x 600 m with its north-east 350 m x 350 m quarter left
# out. Non-convex, so it is planned by boustrophedon cellular decomposition (planner.methods.cells):
# one GTSP over the segments of all cells, each cell in its own direction. Demo camera and
# run-in (30 m spacing at 20 m, 15 m straights before and after every pass), calm air.
name: fields-l-shape
seed: 1
aircraft:
  model: x8
  turn_radius_m: 40
  max_climb_deg: 30
  max_dive_deg: 30
area:
  polygon: [[0, 0], [600, 0], [600, 250], [250, 250], [250, 600], [0, 600]]
coverage_altitude_m: 20
camera:
  fov_deg: 79.6111
  side_overlap: 0.1
planner:
  direction: auto
  run_in_m: 0    # continuous-curvature turns: level at the edge without a run-in
wind:
  speed_mps: 0
  turbulence: none
expect:
  min_planned_coverage: 0.99
  min_flown_coverage: 0.97
