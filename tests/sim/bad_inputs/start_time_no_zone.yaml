# bad: a start time without a time zone (UTC or local time?)
aircraft: {model: x8}
area:
  polygon: [[0, 0], [300, 0], [300, 140], [0, 140]]
coverage_altitude_m: 20
camera: {swath_m: 30}
start_time: 2026-06-21T10:00:00
