"""Evaluation: the true optimum, benchmark sweeps, reports and the paper re-run.

:mod:`.optimum` (shortest paths with full knowledge), :mod:`.bench` (resumable
SQLite sweeps, local or on Dask), :mod:`.report` (tables and figures from a
database) and :mod:`.reproduce` (the paper's Tables 4 to 6 and Figs. 11, 12).
"""
