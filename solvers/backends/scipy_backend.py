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

from ..forms import LinearProgram
from ..registry import Backend
from ..result import Result, Status

__all__ = ["solve_lp", "solve_without_columns", "nonempty_rows", "resolve_limit", "STATUS_TABLE"]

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


def resolve_limit(status, has_solution: bool) -> Status:
    """Turn the pseudo-status ``"limit"`` of a status table into ``FEASIBLE`` / ``NO_SOLUTION``.

    Examples
    --------
    >>> resolve_limit("limit", True).name, resolve_limit("limit", False).name
    ('FEASIBLE', 'NO_SOLUTION')
    >>> resolve_limit(Status.OPTIMAL, True).name
    'OPTIMAL'
    """
    if status == "limit":
        return Status.FEASIBLE if has_solution else Status.NO_SOLUTION
    return status


def solve_without_columns(lp: LinearProgram, backend: str) -> Result:
    """Solve a program with no variables: ``Ax = 0`` must lie within the row bounds.

    Examples
    --------
    >>> import numpy as np
    >>> lp = LinearProgram(c=np.zeros(0), A=np.zeros((1, 0)), row_lower=[-1], row_upper=[1], c0=2.5)
    >>> solve_without_columns(lp, "demo").objective
    2.5
    """
    feasible = bool(np.all(lp.row_lower <= 0) and np.all(lp.row_upper >= 0))
    if not feasible:
        return Result(Status.INFEASIBLE, message=f"{backend}: a row's bounds exclude 0 in a program without columns")
    return Result(Status.OPTIMAL, objective=lp.c0, bound=lp.c0, solution=np.zeros(0),
                  message=f"{backend}: program without columns")


def nonempty_rows(lp: LinearProgram, backend: str) -> tuple[Result | None, np.ndarray]:
    """The rows with a nonzero coefficient, after checking that every empty row admits ``0``.

    Returns ``(result, rows)``: ``result`` is an ``INFEASIBLE`` (or, without columns, the final)
    :class:`Result` when no solver is needed, else None.  Some solver interfaces mishandle empty rows
    (cvxpy's SCIP interface fails to map duals back), so the LP back-ends leave them out.

    Examples
    --------
    >>> lp = LinearProgram(c=[1], A=[[0], [1]], row_lower=[1, 0], row_upper=[2, 1])
    >>> nonempty_rows(lp, "demo")[0].status.name
    'INFEASIBLE'
    >>> import scipy.sparse as sp  # a self-loop's +1 and -1 sum to an explicit zero
    >>> lp = LinearProgram(c=[1], A=sp.csr_matrix(([1.0, -1.0], ([0, 0], [0, 0])), shape=(1, 1)),
    ...                    row_lower=[0], row_upper=[0])
    >>> lp.A.nnz, nonempty_rows(lp, "demo")[1].tolist()
    (1, [])
    """
    A = lp.A
    row_of_entry = np.repeat(np.arange(lp.num_rows), np.diff(A.indptr))
    empty = np.bincount(row_of_entry[A.data != 0], minlength=lp.num_rows) == 0  # explicit zeros do not count
    bad = empty & ((lp.row_lower > 0) | (lp.row_upper < 0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        return Result(Status.INFEASIBLE, message=f"{backend}: row {i} has no coefficients and its bounds "
                                                 f"[{lp.row_lower[i]}, {lp.row_upper[i]}] exclude 0"), empty
    if lp.num_cols == 0:
        return solve_without_columns(lp, backend), np.zeros(0, dtype=np.int64)
    return None, np.flatnonzero(~empty)


def _status_of(res) -> Status | str:
    status = STATUS_TABLE.get(int(res.status), Status.ERROR)
    if res.status == 4 and "unbounded or infeasible" in str(res.message).lower():
        status = Status.INFEASIBLE_OR_UNBOUNDED
    return status


def solve_lp(lp: LinearProgram, *, time_limit=None, seed=None, threads=None, inner=None, **options) -> Result:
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
    **options
        Further ``milp`` options (``mip_rel_gap``, ``presolve``, ``node_limit``, ``disp``).

    Returns
    -------
    Result
        ``solution`` is the ``x`` vector; ``bound`` the MIP dual bound (the objective for an LP).
    """
    from scipy.optimize import Bounds, LinearConstraint, milp

    from ..errors import UnsupportedForm

    if inner is not None:
        raise UnsupportedForm(f"back-end 'scipy' has no inner solvers, got {inner!r}")
    if lp.num_cols == 0:
        return solve_without_columns(lp, "scipy")
    opts = {"disp": False, **options}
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
