# bad: continuous-curvature turns asked for with headland turns possible (not built yet)
aircraft: {model: x8}
area:
  polygon: [[0, 0], [300, 0], [300, 140], [0, 140]]
coverage_altitude_m: 20
camera: {swath_m: 30}
planner: {turns: continuous}
wind: {speed_mps: 4, from_deg: 0}
obstacles:
  - polygon: [[310, 0], [330, 0], [330, 140], [310, 140]]
    height_m: 30
