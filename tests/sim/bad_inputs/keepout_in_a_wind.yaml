# bad: a keep-out zone planned in a wind (the cellular planner reroutes around keep-outs in
# still air only; issue 25)
aircraft: {model: x8}
area:
  polygon: [[0, 0], [300, 0], [300, 200], [0, 200]]
  holes:
    - name: pond
      polygon: [[120, 80], [170, 80], [170, 120], [120, 120]]
      keep_out: true
coverage_altitude_m: 20
camera: {swath_m: 30}
planner: {runs: 1}
wind: {speed_mps: 5, from_deg: 270}
