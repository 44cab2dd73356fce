"""Physical constants shared by the planner and the harness (SI units, one definition each)."""

from __future__ import annotations

# Standard gravity (m/s^2), ISO 80000-3 / CGPM 1901: the g of every load factor and bank angle.
G_MPS2 = 9.80665
