# bad: a camera trigger mode that does not exist
aircraft: {model: x8}
area:
  polygon: [[0, 0], [300, 0], [300, 140], [0, 140]]
coverage_altitude_m: 20
camera: {swath_m: 30, trigger_mode: turns}
