"""The curves a tour is made of: `Trajectory` (constant-curvature primitives with an altitude
profile), shortest Dubins paths (thesis 3.3), Dubins airplane paths (Owen et al. 2015), minimum-time
paths in a steady wind (trochoids), and the lifting of maneuvers over obstacles (thesis 4.3)."""
