"""Planar geometry of the field: covering segments and the dominant direction (thesis 3.2,
4.1), the boustrophedon cell decomposition, the obstacles' clearance volumes, the terrain."""
