"""Convex QPs through qpsolvers: OSQP (default, tolerances tightened) or Clarabel, and whichever other
solver qpsolvers has installed (``"qpsolvers:<name>"``).

OSQP's defaults (1e-3 absolute and relative) are loose; this back-end asks for 1e-7 with polishing
unless the caller passes its own ``eps_abs`` / ``eps_rel`` (polishing is off: it prints to stdout).
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ..forms import QuadraticProgram
from ..registry import Backend
from ..result import Result, Status
from ._shared import unknown_options_error

BACKENDS = [
    Backend("qpsolvers", QuadraticProgram, "solvers.backends.qpsolvers_backend:solve_qp", ("qpsolvers", "osqp"),
            "qp", "exact", "convex QP via qpsolvers (inner solver: osqp default, clarabel, ...)"),
]

DEFAULT_SOLVER = "osqp"


def status_table():
    """Native status names → :class:`Status` (OSQP's ``status`` strings and Clarabel's ``SolverStatus``)."""
    return {
        # OSQP
        "solved": Status.OPTIMAL,
        "solved inaccurate": "limit",
        "primal infeasible": Status.INFEASIBLE,
        "primal infeasible inaccurate": Status.INFEASIBLE,
        "dual infeasible": Status.UNBOUNDED,
        "dual infeasible inaccurate": Status.UNBOUNDED,
        "maximum iterations reached": "limit",
        "run time limit reached": "limit",
        "problem non convex": Status.ERROR,
        "interrupted": "limit",
        # Clarabel
        "Solved": Status.OPTIMAL,
        "AlmostSolved": "limit",
        "PrimalInfeasible": Status.INFEASIBLE,
        "AlmostPrimalInfeasible": Status.INFEASIBLE,
        "DualInfeasible": Status.UNBOUNDED,
        "AlmostDualInfeasible": Status.UNBOUNDED,
        "MaxIterations": "limit",
        "MaxTime": "limit",
        "NumericalError": Status.ERROR,
        "InsufficientProgress": "limit",
    }


def _native_status(solver: str, extras) -> str | None:
    info = getattr(extras.get("info") if isinstance(extras, dict) else None, "status", None)
    if info is not None:
        return str(info)
    st = getattr(extras, "status", None) if not isinstance(extras, dict) else extras.get("status")
    return None if st is None else str(st).split(".")[-1]


def solve_qp(qp: QuadraticProgram, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
             **options) -> Result:
    """Solve a :class:`QuadraticProgram` with qpsolvers.

    ``inner`` names the qpsolvers solver (``osqp`` default, ``clarabel``, ``highs``, ``scs``).
    ``time_limit`` is passed as ``time_limit`` (OSQP) / ``time_limit`` (Clarabel); a limit that is hit
    gives FEASIBLE when the returned point is feasible to 1e-6, else NO_SOLUTION.  ``verbose`` shows
    the solver's log; other options go to the solver verbatim (one it refuses is a ``TypeError``).
    """
    import qpsolvers

    solver = (inner or DEFAULT_SOLVER).lower()
    if solver not in qpsolvers.available_solvers:
        raise ValueError(f"qpsolvers solver {solver!r} is not installed; available: "
                         f"{', '.join(qpsolvers.available_solvers)}")
    kw = dict(options, verbose=bool(verbose))
    if solver == "osqp":
        kw.setdefault("eps_abs", 1e-7)
        kw.setdefault("eps_rel", 1e-7)
        kw.setdefault("polish", False)  # polishing prints to stdout; 1e-7 tolerances suffice
        kw.setdefault("max_iter", 200000)
        if time_limit is not None:
            kw["time_limit"] = float(time_limit)
    elif solver == "clarabel":
        kw.setdefault("tol_gap_abs", 1e-9)
        kw.setdefault("tol_gap_rel", 1e-9)
        kw.setdefault("tol_feas", 1e-9)
        if time_limit is not None:
            kw["time_limit"] = float(time_limit)
        if threads is not None:
            kw["max_threads"] = int(threads)
    elif time_limit is not None and solver == "highs":
        kw["time_limit"] = float(time_limit)
    G = qp.G if qp.G.shape[0] else None
    h = qp.h if qp.G.shape[0] else None
    if G is not None:
        fin = np.isfinite(h)
        G, h = (G[fin], h[fin]) if fin.any() else (None, None)
    A = qp.A if qp.A.shape[0] else None
    b = qp.b if qp.A.shape[0] else None
    lb = qp.lb if np.isfinite(qp.lb).any() else None
    ub = qp.ub if np.isfinite(qp.ub).any() else None
    problem = qpsolvers.Problem(qp.P, qp.q, G, h, A, b, lb, ub)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            sol = qpsolvers.solve_problem(problem, solver=solver, **kw)
        except (ValueError, TypeError) as exc:
            if not options:
                raise
            raise TypeError(f"{unknown_options_error(f'qpsolvers:{solver}', options, [], f'the settings of {solver}')}"
                            f" ({exc})") from None
    elapsed = time.perf_counter() - t0
    native = _native_status(solver, sol.extras)
    table = status_table()
    status = table.get(native) if native is not None else None
    if status is None:
        status = Status.OPTIMAL if sol.found else Status.ERROR
    x = None if sol.x is None else np.asarray(sol.x, dtype=float)
    if status == "limit":
        status = Status.FEASIBLE if x is not None and np.isfinite(x).all() and qp.residual(x) <= 1e-6 \
            else Status.NO_SOLUTION
    if status is Status.OPTIMAL and (x is None or not np.isfinite(x).all()):
        status = Status.ERROR
    objective = qp.objective(x) if status.has_solution else None
    return Result(status, objective=objective, bound=objective if status is Status.OPTIMAL else None,
                  solution=x if status.has_solution else None,
                  message=f"qpsolvers:{solver}: {native} in {elapsed:.3g}s", raw=sol)
