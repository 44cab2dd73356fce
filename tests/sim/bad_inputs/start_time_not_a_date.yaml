# bad: a start time that is not an ISO-8601 date-time
aircraft: {model: x8}
area:
  polygon: [[0, 0], [300, 0], [300, 140], [0, 140]]
coverage_altitude_m: 20
camera: {swath_m: 30}
start_time: "next tuesday"
