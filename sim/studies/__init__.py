"""Studies built on the pipeline: parameter sweeps (`sweep`, with the thesis's chapter 5 in
`thesis` and `thesis_figures`, joined in `catalog`), the wind, faults and reliability reports,
the fuzzing, and the experiments behind the reports (each a module run with `python -m`)."""
