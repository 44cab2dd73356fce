# The thesis's table 5.1 setup (000_1dbc527427ca7ccc.txt, chapter 5): a 500 m x 500 m square
# field flown at 20 m with a 40 m turn radius and 30 deg climb/dive limits, calm air.
# The camera: 79.61 deg across track with 10 % side overlap gives the thesis's 30 m spacing
# (w = 2 h tan(fov/2) (1 - overlap)), so a pass a metre or two off its line leaves no gap.
# The turns are continuous-curvature (planner.turns, default auto): each turn leaves and joins
# its pass through a clothoid, so the aircraft is level at the field's edge and needs no
# run-in (run_in_m: 0; with Dubins turns the demo needed 15 m on both ends of every pass, and
# the thesis's own pattern, swath_m: 30 and Dubins turns, is 11 573.9 m and misses about 1.2 %
# of the field with the camera banked at the edges).
name: demo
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
  run_in_m: 0
wind:
  speed_mps: 0
  turbulence: none
