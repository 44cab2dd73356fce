"""skysweep's coverage planner: a field, its obstacles and an aircraft to a flyable 3D tour.

The method is J. Marek, *Area Coverage for Aerial Vehicles in the Presence of Obstacles* (CTU,
2018; 000_1dbc527427ca7ccc.txt), chapters 3 to 5. Pure planning: numpy and shapely (the solver
adapters import their own libraries); nothing here imports `sim`. Layers, lowest first, each
importing only from those below it (tests/meta/test_layers.py keeps this true):

- `planner.mission`, `planner.constants`: the inputs (SI, ENU metres) and shared constants;
- `planner.geometry`: covering segments, cell decomposition, obstacles, terrain;
- `planner.curves`: trajectories and the curve families (Dubins, Dubins airplane, trochoids)
  and the lifting of maneuvers over obstacles;
- `planner.routing`: the generalized TSP and its solvers (LKH-3, OR-tools);
- `planner.result`: `CoveragePlan` and its parts, `PlanningError`;
- `planner.tour`: the tour kernel: nodes, costs, profile, solve, build, and the maneuver model
  (still air or a steady wind);
- `planner.methods`: the coverage methods (the thesis's convex method, headland turns, cells
  for non-convex fields, the reference method of section 5.5);
- `planner.plan`: `plan(mission)`, which picks the method; nothing in the planner imports it.
"""
