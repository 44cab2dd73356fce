# bad: a pull-up radius of the scenario's own, too tight for its load-factor limit in a turn
aircraft: {model: x8, load_factor_max: 1.6, pull_up_radius_m: 60}
area:
  polygon: [[0, 0], [300, 0], [300, 140], [0, 140]]
coverage_altitude_m: 20
camera: {swath_m: 30}
