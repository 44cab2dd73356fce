# A 600 m x 500 m field given in WGS84 (issue 9): the field and a keep-out pond (its inner ring)
# come from fields-pond-barn.geojson, an 18 m barn from lon/lat vertices here. The origin is
# the field's centroid (no origin: key). The pond is never entered, at any height (the path
# keeps clearance.horizontal_m from it); the barn's top plus clearance (23 m) is above the
# coverage altitude, so the cells go around it and the maneuvers that cross it are lifted.
# Planned by boustrophedon cellular decomposition (planner.methods.cells); demo camera, calm air.
name: fields-pond-barn
seed: 1
aircraft:
  model: x8
  turn_radius_m: 40
  max_climb_deg: 30
  max_dive_deg: 30
area:
  file: fields-pond-barn.geojson
  holes:
    - name: barn
      polygon_lonlat:
        - [14.41720573, 50.08107881]
        - [14.41804401, 50.08107882]
        - [14.41804399, 50.08152834]
        - [14.41720571, 50.08152832]
      height_m: 18
coverage_altitude_m: 20
camera:
  fov_deg: 79.6111
  side_overlap: 0.1
planner:
  direction: auto
  run_in_m: 0    # continuous-curvature turns: level at the edge without a run-in
clearance:
  horizontal_m: 5
  vertical_m: 5
wind:
  speed_mps: 0
  turbulence: none
expect:
  min_planned_coverage: 0.99
  min_flown_coverage: 0.97
