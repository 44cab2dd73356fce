# Thesis table 5.2 field (475 m x 500 m, passes along the 500 m side) enclosed on all four sides
# by obstacles 5 m from its edges (section 5.3 says such a field cannot be covered by turning
# over them). planner.headlands: auto turns inside over headland strips where that is cheaper.
# The camera of demo.yaml (30 m spacing, 10 % side overlap); the x8 flies it.
#   .venv/bin/python -m sim.studies.headland_sweep   (heights 0 to 400 m, reports/thesis/)
name: headland-enclosed
seed: 1
aircraft:
  model: x8
  turn_radius_m: 40
  max_climb_deg: 30
  max_dive_deg: 30
area:
  polygon: [[0, 0], [475, 0], [475, 500], [0, 500]]
coverage_altitude_m: 20
camera:
  fov_deg: 79.6111
  side_overlap: 0.1
  trigger_mode: passes        # photos at both ends of every pass (and on the timer in turns):
                              # planned 98.2 % at every height, where the timer's phase gave
                              # 97.8-98.0 %
planner:
  turns: dubins               # the thesis: arcs entered with a step of curvature
  min_coverage: 0             # the thesis: penalty_k alone trades coverage for path (eq. 4.7)
  direction: auto
  headlands: auto
  penalty_k: 6                # a metre of pass left uncovered costs 6 m of flight (thesis 5.4;
                              # with 3, 30 m obstacles make it lift over one side: 95.2 %)
obstacles:
  - name: south
    polygon: [[0, -45], [475, -45], [475, -5], [0, -5]]
    height_m: 400
  - name: north
    polygon: [[0, 505], [475, 505], [475, 545], [0, 545]]
    height_m: 400
  - name: west
    polygon: [[-45, -45], [-5, -45], [-5, 545], [-45, 545]]
    height_m: 400
  - name: east
    polygon: [[480, -45], [520, -45], [520, 545], [480, 545]]
    height_m: 400
clearance:
  horizontal_m: 5
  vertical_m: 5
wind:
  speed_mps: 0
  turbulence: none
