"""The report stage: format the statistics tables (``results/stats/``) as HTML and LaTeX/PDF.

``picker.report.data`` loads and checks the tables, ``tables`` and ``figures`` turn them into
the report's tables and figures (formatting only, no statistic is recomputed), ``provenance``
gathers config, code version, machine and time spent, and ``render`` writes the outputs.
"""
