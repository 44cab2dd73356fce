"""Figures and the run report: what was planned, what was flown, and what the camera covered.

The report of a run puts the planned and the flown run side by side the way the thesis
evaluates its tours (000_1dbc527427ca7ccc, ch. 5):

- `sim.report.run_report`: `write_report`, report.md next to its figures;
- `sim.report.markdown`: the text of report.md (`render_markdown`, `format_value`);
- `sim.report.figures`: the run's figures (`plot_plan`, `plot_top_view`,
  `plot_altitude_profile`, `plot_errors`), the only importer of matplotlib, lazily;
- `sim.report.tracks`: obstacle tops under a track, covering and maneuver runs;
- `sim.report.sweeps`: the chapter 5 sweep figures (`plot_panels`, `plot_headland_sweep`);
- `sim.report.reference`: the thesis 5.5 comparison with the reference method.
"""
