# Issue 25's terrain set (sim.studies.terrain, written by --make-scenarios): a 600 m x
# 500 m field over a 45 m hill and a 20 m one, a 5 m/s wind from the west. Demo camera, passes 20 m above the ground.
name: terrain-hill45-wind5
seed: 1
aircraft:
  model: x8
  turn_radius_m: 40
  max_climb_deg: 30
  max_dive_deg: 30
area:
  polygon: [[0, 0], [600, 0], [600, 500], [0, 500]]
coverage_altitude_m: 20
camera:
  fov_deg: 79.6111
  side_overlap: 0.1
planner:
  direction: auto
  run_in_m: 15
terrain:
  file: hill45.tif
origin:
  lat_deg: 50.0771
  lon_deg: 14.4178
  alt_m: 300
wind:
  speed_mps: 5
  from_deg: 270
  turbulence: none
