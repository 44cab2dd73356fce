# The demo's field and camera, taking off at a strip south-west of the field and landing at
# another north-east of it (planner.home, planner.end, issue 21): an open tour from home to a
# separate landing point. `end: free` instead ends the tour at its last pass.
name: demo-landing
seed: 1
aircraft:
  model: x8
  turn_radius_m: 40
  max_climb_deg: 30
  max_dive_deg: 30
area:
  polygon: [[0, 0], [500, 0], [500, 500], [0, 500]]
coverage_altitude_m: 20
camera:
  fov_deg: 79.6111
  side_overlap: 0.1
planner:
  direction: auto
  run_in_m: 15
  home: [-150, -150]
  end: [650, 650]
wind:
  speed_mps: 0
  turbulence: none
expect:
  min_planned_coverage: 0.99
  min_flown_coverage: 0.97
