"""SciPy's LP/MILP solvers (``scipy.optimize.milp``, the HiGHS copy bundled inside SciPy).

A cheap, independent cross-check of the other LP back-ends: SciPy ships its own build of HiGHS, so
this back-end does not share a binary with ``"highs"`` (highspy).  ``milp`` solves pure LPs too (all
columns continuous); its ``mip_dual_bound`` is reported as the bound of a MILP.

The module also holds small helpers the LP back-ends of this package share:
:func:`solve_without_columns` (a program with no variables, which most solvers refuse),
:func:`nonempty_rows` (empty rows checked up front) and :func:`resolve_limit` (a limit that was hit gives ``FEASIBLE`` or ``NO_SOLUTION``).

Examples
--------
>>> from solvers import LinearProgram, solve
>>> lp = LinearProgram(c=[-1, -1], A=[[2, 2]], row_lower=[-float("inf")], row_upper=[3],
...                    integrality=[True, True])
>>> r = solve(lp, "scipy")
>>> r.status.name, r.objective, r.bound
('OPTIMAL', -1.0, -1.0)
"""

from __future__ import annotations

import numpy as np

from ..errors import UnsupportedForm
from ..forms import LinearProgram
from ..registry import Backend
from ..result import Result, Status
from ._shared import check_options, resolve_limit, solve_without_columns

__all__ = ["solve_lp", "STATUS_TABLE"]

BACKENDS = [
    Backend("scipy", LinearProgram, "solvers.backends.scipy_backend:solve_lp", ("scipy",), "", "exact",
            "scipy.optimize.milp (SciPy's bundled HiGHS) for LP and MILP"),
]

#: ``OptimizeResult.status`` of ``scipy.optimize.milp`` → :class:`Status`; ``"limit"`` is resolved by
#: whether a solution came back (:func:`resolve_limit`).  Status 4 ("other") whose message says
#: "unbounded or infeasible" is refined to ``INFEASIBLE_OR_UNBOUNDED`` (see :func:`_status_of`).
STATUS_TABLE = {
    0: Status.OPTIMAL,
    1: "limit",              # iteration or time limit reached
    2: Status.INFEASIBLE,
    3: Status.UNBOUNDED,
    4: Status.ERROR,         # "other"
}


def _status_of(res) -> Status | str:
    status = STATUS_TABLE.get(int(res.status), Status.ERROR)
    if res.status == 4 and "unbounded or infeasible" in str(res.message).lower():
        status = Status.INFEASIBLE_OR_UNBOUNDED
    return status


#: the ``milp`` options this back-end passes on (``time_limit`` and ``disp`` come from ``time_limit``, ``verbose``)
MILP_OPTIONS = ("mip_rel_gap", "presolve", "node_limit")


def solve_lp(lp: LinearProgram, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
             **options) -> Result:
    """Solve an LP/MILP with ``scipy.optimize.milp``.

    Parameters
    ----------
    lp : LinearProgram
    time_limit : float, optional
        Passed as milp's ``time_limit`` option; a limit that is hit gives ``FEASIBLE`` (with the MIP
        dual bound) or ``NO_SOLUTION``.
    seed, threads
        Not exposed by SciPy's ``milp`` (its HiGHS runs single-threaded and deterministically); they
        are accepted and recorded in the message.
    inner : None
        No inner solvers.
    verbose : bool
        HiGHS's log through milp's ``disp``.
    **options
        Further ``milp`` options (:data:`MILP_OPTIONS`: ``mip_rel_gap``, ``presolve``, ``node_limit``).

    Returns
    -------
    Result
        ``solution`` is the ``x`` vector; ``bound`` the MIP dual bound (the objective for an LP).
    """
    from scipy.optimize import Bounds, LinearConstraint, milp


    if inner is not None:
        raise UnsupportedForm(f"back-end 'scipy' has no inner solvers, got {inner!r}")
    check_options("scipy", options, MILP_OPTIONS)
    if lp.num_cols == 0:
        return solve_without_columns(lp, "scipy")
    opts = {"disp": bool(verbose), **options}
    if time_limit is not None:
        opts["time_limit"] = float(time_limit)
    constraints = [LinearConstraint(lp.A, lp.row_lower, lp.row_upper)] if lp.num_rows else []
    res = milp(lp.c, integrality=lp.integrality.astype(np.uint8), bounds=Bounds(lp.col_lower, lp.col_upper),
               constraints=constraints, options=opts)
    x = None if res.x is None else np.asarray(res.x, dtype=float)
    if x is not None and lp.is_mip:
        x = np.where(lp.integrality, np.round(x), x)
    status = resolve_limit(_status_of(res), x is not None)
    if not status.has_solution:
        x = None
    objective = lp.objective(x) if x is not None else None
    bound = None
    if status.has_solution:
        if lp.is_mip and res.mip_dual_bound is not None and np.isfinite(res.mip_dual_bound):
            bound = float(res.mip_dual_bound) + lp.c0
        elif status is Status.OPTIMAL:
            bound = objective
    ignored = [f"{k}={v}" for k, v in (("seed", seed), ("threads", threads)) if v is not None]
    message = f"scipy.milp: {res.message}" + (f" (not exposed by milp: {', '.join(ignored)})" if ignored else "")
    return Result(status, objective=objective, bound=bound, solution=x, message=message, raw=res)
