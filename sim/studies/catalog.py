"""The sweep modes and figure hooks the project ships, in one explicit table.

`sweep_handlers` is what ``skysweep sweep`` runs sweep files with: the sweep's built-in modes
(check, plan, run: `sim.studies.sweep.modes`), the thesis's mode ``thesis``
(`sim.studies.thesis`) and its figure hooks ``thesis_5_1`` to ``thesis_5_4``
(`sim.studies.thesis_figures`; thesis 000_1dbc527427ca7ccc.txt, chapter 5). Nothing registers
itself on import: a new study adds its table here. No equation is implemented here.
"""

from __future__ import annotations

from sim.studies.sweep.model import SweepHandlers
from sim.studies.sweep.modes import builtin_handlers
from sim.studies.thesis import SWEEP_MODES
from sim.studies.thesis_figures import SWEEP_FIGURES

__all__ = ["sweep_handlers"]


def sweep_handlers() -> SweepHandlers:
    """A new table of every sweep mode and figure hook of the project (see the module)."""
    handlers = builtin_handlers()
    for name, work in SWEEP_MODES.items():
        handlers.register_mode(name, work)
    for name, figures in SWEEP_FIGURES.items():
        handlers.register_figures(name, figures)
    return handlers
