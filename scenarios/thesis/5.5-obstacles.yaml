# Thesis section 5.5 (figures 5.10 and 5.11), the field surrounded by obstacles: four 20 m high
# obstacles 40 m deep, 5 m from every side of the field and as long as the side. The reference
# covers the field reduced by the turning radius on each obstacle side (planner.methods.reference); the
# proposed method lifts its maneuvers over the obstacles. 400 variants (side a from 500 m to
# 101 m by 1 m, b = 250000 / a) x 3 methods = 1200 flights.
#   skysweep sweep scenarios/thesis/5.5-obstacles.yaml --workers 2
base: 5.5-base.yaml
mode: run
parameters:
  $a: {start: 500, stop: 101, step: -1}
  planner.method: [thesis, reference, reference_loops]
derived:
  area.polygon: [[0, 0], ["=a", 0], ["=a", "=250000 / a"], [0, "=250000 / a"]]
  obstacles:
    - name: south
      polygon: [[0, -45], ["=a", -45], ["=a", -5], [0, -5]]
      height_m: 20
    - name: north
      polygon: [[0, "=250000 / a + 5"], ["=a", "=250000 / a + 5"], ["=a", "=250000 / a + 45"], [0, "=250000 / a + 45"]]
      height_m: 20
    - name: west
      polygon: [[-45, 0], [-5, 0], [-5, "=250000 / a"], [-45, "=250000 / a"]]
      height_m: 20
    - name: east
      polygon: [["=a + 5", 0], ["=a + 45", 0], ["=a + 45", "=250000 / a"], ["=a + 5", "=250000 / a"]]
      height_m: 20
