"""Sweeps: a grid of runs (models x interfaces x answer formats x controllers x dynamics x seeds x
commands x trials), one ordinary run folder per cell, summarized and reported together.

``grid`` reads a grid file (TOML) into cells, each a :class:`~saytap_eval.runs.config.RunConfig`
with a folder name made from its own axes; ``cell`` runs one cell (the unit of work: a fresh run,
the cell's own resume for a half-finished one, nothing for a finished one); ``executors`` runs the
cells in local processes or on Ray; ``summary`` writes ``sweep.csv`` from each cell's
``summary.json``; ``page`` writes the sweep report (heatmaps of realized accuracy by axis pair,
links to each cell's report); ``run`` ties them together (:func:`run_sweep`). Details:
``docs/sweeps.md``.

Rule: may import experiment and everything below it; the command line (cli) imports this package,
nothing below imports it. Ray is imported inside functions only (the ``ray`` extra).
"""
