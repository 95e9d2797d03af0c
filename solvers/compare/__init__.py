"""Compare methods on problems: plan the runs, execute them isolated, store every row, draw the profiles.

* :mod:`.core` — :func:`compare`, :class:`Instance`, run keys and plans, gaps to the best proven optimum;
* :mod:`.tasks` — one run as a plain dict and the row it gives back;
* :mod:`.workers` — inline, local isolated processes, or a Dask cluster;
* :mod:`.store` — the SQLite store that lets an interrupted run resume;
* :mod:`.profiles` — Dolan–Moré performance profiles; :mod:`.report` — the HTML report.
"""

from .core import TABLE_COLUMNS, Instance, add_gaps, applicable_methods, compare, plan_runs, run_key, tidy
from .store import ResultStore, StoreError, open_store, salvage_store

__all__ = ["compare", "Instance", "run_key", "plan_runs", "add_gaps", "applicable_methods", "tidy", "TABLE_COLUMNS",
           "ResultStore", "StoreError", "open_store", "salvage_store"]
