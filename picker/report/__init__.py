"""The report stage: format the statistics tables (``results/stats/``) as HTML and LaTeX/PDF.

No statistic is recomputed here: every number shown is a cell of a statistics table (or of a scenario record; Fig.
2's random-actions level is the mean of runs.csv's random-actions finals, as the normalisation takes it).

- ``data``: load and check the tables (and the scenario records the stats stage read); ``provenance``: config,
  code version, machine, time spent.
- ``formatting``: the table model (``Cell``, ``Table``) and the only place numbers become text.
- tables, by what they show: ``board`` (the verdict board), ``claim_tables`` (the claims audit),
  ``paper_tables`` (the paper's Figs. 4 to 6), ``extension_tables`` (beyond the paper), ``run_tables`` (single
  runs, imports, diverged runs, the picker jobs' cost); ``tables.build_tables`` calls them in report order.
- figures, likewise: ``claim_figures``, ``paper_figures``, ``picker_curves`` (Fig. 3), ``extension_figures``,
  sharing ``plotting``; ``figures.build_figures`` draws them in report order.
- ``videos``: the replayed episodes; ``render``: the sections, the HTML and the LaTeX bundle.
"""
