# Fault: a steady 8 m/s wind from the west, with the plan made in still air (planner.wind: none):
# the pre-flight check detects that the downwind turns need more bank than the X8 has
name: wind_8_from_w_still_air_plan
seed: 7
aircraft: {model: x8, turn_radius_m: 40, max_climb_deg: 30, max_dive_deg: 30}
area:
  polygon: [[0, 0], [300, 0], [300, 140], [0, 140]]
coverage_altitude_m: 20
camera: {swath_m: 30}
planner: {direction: 0, wind: none}
obstacles:
  - name: trees west
    polygon: [[-35, -60], [-5, -60], [-5, 200], [-35, 200]]
    height_m: 20
  - name: trees east
    polygon: [[305, -60], [335, -60], [335, 200], [305, 200]]
    height_m: 20
clearance: {horizontal_m: 5, vertical_m: 5}
wind: {speed_mps: 8, from_deg: 270}
