# A 500 m x 500 m field on a hill (issue 9): terrain from fields-hill.tif, a lon/lat GeoTIFF of
# a 25 m Gaussian hill (sigma 140 m) at the field's centre on a 2 % slope rising to the east,
# 300 m above sea level at the origin (made by sim.geo.geotiff.write_geotiff; the recipe is in
# reports/fields/README.md). The passes fly 20 m above the ground under the aircraft, the
# profile follows the terrain within the 30 deg climb and dive limits, JSBSim flies over the
# same terrain, and the evaluator casts the camera's rays onto it. Demo camera, calm air.
name: fields-hill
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
  run_in_m: 0    # continuous-curvature turns: level at the edge without a run-in
terrain:
  file: fields-hill.tif
origin:
  lat_deg: 50.0771
  lon_deg: 14.4178
  alt_m: 300
wind:
  speed_mps: 0
  turbulence: none
expect:
  min_planned_coverage: 0.99
  min_flown_coverage: 0.97
