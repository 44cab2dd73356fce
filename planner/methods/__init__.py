"""The coverage methods over the tour kernel: `convex` (the thesis's method: every candidate
direction, the cheapest tour), `headland` (turns inside a field enclosed by tall obstacles),
`cells` (non-convex fields with holes, one GTSP over all cells, with `keepout` and
`terrain_profile`), and `reference` (the comparison method of thesis 5.5)."""
