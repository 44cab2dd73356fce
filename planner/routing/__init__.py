"""The order of the covering segments: the generalized TSP (thesis 3.7-3.16, 4.5), its
Noon-Bean transformation to an asymmetric TSP, and the solver backends behind one boundary."""
