# Thesis section 5.2 (figure 5.6): the tour length against the minimum turn radius, 20 m to
# 100 m by 1 m, on the 500 m x 500 m square, with two 20 m obstacles 5 m from the field: beside
# the passes (not in the way, figure 5.2a) or across their ends (figure 5.2b). 162 plans.
#   .venv/bin/skysweep sweep scenarios/thesis/5.2-radius.yaml --workers 2
base: 5.2-radius-base.yaml
mode: thesis
figures: thesis_5_2
parameters:
  obstacles:
    - [{"name": "beside-west", "polygon": [[-45, 0], [-5, 0], [-5, 500], [-45, 500]], "height_m": 20}, {"name": "beside-east", "polygon": [[505, 0], [545, 0], [545, 500], [505, 500]], "height_m": 20}]
    - [{"name": "across-south", "polygon": [[0, -45], [500, -45], [500, -5], [0, -5]], "height_m": 20}, {"name": "across-north", "polygon": [[0, 505], [500, 505], [500, 545], [0, 545]], "height_m": 20}]
  aircraft.turn_radius_m: {start: 20, stop: 100, step: 1}
