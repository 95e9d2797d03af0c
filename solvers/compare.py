"""``compare(problems, methods)``: every method on every problem, every answer verified, one tidy table.

(First version: runs in-process, sequentially.  Resumable stores, isolation and Dask executors
extend it without changing the call.)
"""

from __future__ import annotations

import math
from typing import Any, Iterable, Mapping

from .errors import BackendUnavailable, UnsupportedForm, VerificationError
from .result import Result, Status, relative_gap
from .solving import solve

__all__ = ["compare"]


def _items(problems) -> list[tuple[str, Any]]:
    if isinstance(problems, Mapping):
        return [(str(k), v) for k, v in problems.items()]
    return [(getattr(p, "name", None) or f"problem{i}", p) for i, p in enumerate(problems)]


def compare(problems: Mapping[str, Any] | Iterable[Any], methods: Iterable[str], *, time_limit: float | None = None,
            seed: int | None = None, progress: bool = False, **options):
    """Run every method on every problem and return a pandas DataFrame.

    Columns: ``instance, method, status, objective, bound, gap, gap_to_best, seconds, message``,
    where ``gap_to_best`` is the relative gap of the objective to the best *proven* optimum among all
    methods on that instance (None where no method proved one).

    Examples
    --------
    >>> from solvers import LinearProgram
    >>> lp = LinearProgram(c=[1.0], A=[[1.0]], row_lower=[2.0], row_upper=[3.0])
    >>> df = compare({"tiny": lp}, ["highs"])
    >>> df[["instance", "method", "status", "objective"]].to_dict("records")
    [{'instance': 'tiny', 'method': 'highs', 'status': 'OPTIMAL', 'objective': 2.0}]
    """
    import pandas as pd

    rows = []
    items = _items(problems)
    for name, prob in items:
        for m in methods:
            try:
                r = solve(prob, m, time_limit=time_limit, seed=seed, **options)
            except (BackendUnavailable, UnsupportedForm) as exc:
                r = Result(Status.ERROR, method=m, message=f"{type(exc).__name__}: {exc}")
            except VerificationError as exc:
                r = Result(Status.ERROR, method=m, message=f"VerificationError: {exc}")
            rows.append({"instance": name, "method": m, "status": r.status.name, "objective": r.objective,
                         "bound": r.bound, "gap": r.gap, "seconds": sum(r.timings.values()),
                         "message": r.message})
    df = pd.DataFrame(rows, columns=["instance", "method", "status", "objective", "bound", "gap", "seconds",
                                     "message"])
    best = {}
    for name, g in df[df.status == "OPTIMAL"].groupby("instance"):
        best[name] = g.objective.min()
    df.insert(6, "gap_to_best", [relative_gap(o, best.get(i)) if o is not None and not
                                 (isinstance(o, float) and math.isnan(o)) else None
                                 for i, o in zip(df.instance, df.objective)])
    return df
