"""The tour kernel shared by every method: the GTSP nodes of the segments' orientations, the
maneuver costs (lifted over obstacles, thesis 4.3-4.4), the route (thesis 4.5), the altitude
profile, and the plan built by walking the route (`walk_tour`). `maneuvers.ManeuverModel`
supplies the maneuvers: `StillAir` (Dubins) or `SteadyWind` (trochoids)."""
