"""cvxpy for :class:`~solvers.forms.LinearProgram` (LP and MILP), always naming its inner solver.

The program is built from sparse matrices in four vectorised pieces — one variable vector with its
bounds and integer indices, and the equality, ``>=`` and ``<=`` row blocks — never coefficient by
coefficient (which costs ~30× more).  The inner solver is always named: ``"cvxpy"`` means
``"cvxpy:HIGHS"`` (cvxpy would otherwise pick Clarabel for LPs and return 21.999999998 for 22);
``"cvxpy:SCIP"``, ``"cvxpy:SCIPY"``, ``"cvxpy:GLOP"``, ``"cvxpy:CLARABEL"`` ... take whichever solver
``cvxpy.installed_solvers()`` lists.  A MILP given to a solver that cannot take integers raises
:class:`~solvers.errors.UnsupportedForm`; a solver that is not installed raises
:class:`~solvers.errors.BackendUnavailable`.

cvxpy's status strings map to :class:`~solvers.Status` through :data:`STATUS_TABLE`; time limits,
seeds and threads are passed with each solver's own option names (:data:`SOLVER_OPTIONS`); the MIP
dual bound is reported where the solver gives it (HiGHS, SCIP, SciPy).

Examples
--------
>>> from solvers import LinearProgram, solve
>>> lp = LinearProgram(c=[-1, -1], A=[[2, 2]], row_lower=[-float("inf")], row_upper=[3],
...                    integrality=[True, True])
>>> solve(lp, "cvxpy").objective
-1.0
>>> solve(lp.relaxation(), "cvxpy:CLARABEL").objective  # doctest: +NUMBER
-1.5
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ..errors import BackendUnavailable, UnsupportedForm
from ..forms import LinearProgram
from ..registry import Backend
from ..result import Result, Status
from ._shared import new_highs, nonempty_rows, resolve_limit, run_in_thread, set_thread_pool, unknown_options_error

__all__ = ["solve_lp", "inner_solvers", "STATUS_TABLE", "SOLVER_OPTIONS", "DEFAULT_SOLVER"]

BACKENDS = [
    Backend("cvxpy", LinearProgram, "solvers.backends.cvxpy_backend:solve_lp", ("cvxpy",), "cvxpy", "exact",
            "cvxpy with a named inner solver (HIGHS by default; SCIP, SCIPY, GLOP, CLARABEL, ...)"),
]

#: the inner solver of plain ``"cvxpy"``
DEFAULT_SOLVER = "HIGHS"

#: cvxpy status string → :class:`Status` (``"limit"`` resolved by whether values came back)
STATUS_TABLE = {
    "optimal": Status.OPTIMAL,
    "optimal_inaccurate": Status.FEASIBLE,       # a solution, but optimality not proven to tolerance
    "infeasible": Status.INFEASIBLE,
    "infeasible_inaccurate": Status.INFEASIBLE,
    "unbounded": Status.UNBOUNDED,
    "unbounded_inaccurate": Status.UNBOUNDED,
    "infeasible_or_unbounded": Status.INFEASIBLE_OR_UNBOUNDED,
    "user_limit": "limit",                       # time / iteration / node limit
    "solver_error": Status.ERROR,
    "unknown": Status.ERROR,
}

#: cvxpy status string → :attr:`Result.termination` (``user_limit``: the time limit when one was set)
TERMINATION_OF = {"optimal": "optimal", "optimal_inaccurate": "converged", "infeasible": "infeasible",
                  "infeasible_inaccurate": "infeasible", "unbounded": "unbounded",
                  "unbounded_inaccurate": "unbounded", "infeasible_or_unbounded": "infeasible_or_unbounded",
                  "solver_error": "error", "user_limit": "other"}

#: solvers whose "infeasible" may mean "infeasible or unbounded" (OR-Tools' linear-solver wrapper
#: reports GLOP's/PDLP's presolve verdict "primal infeasible or unbounded" as MPSOLVER_INFEASIBLE;
#: an unbounded LP came back "infeasible" in the battery).  Their verdict is checked by solving the
#: same constraints with a zero objective.
AMBIGUOUS_INFEASIBLE = {"GLOP", "PDLP"}

#: inner solver → function ``(time_limit, seed, threads) -> solver keyword arguments``, in the
#: solver's own option names (an option the solver lacks is left out)
SOLVER_OPTIONS = {
    "HIGHS": lambda t, s, n: {**({"time_limit": float(t)} if t is not None else {}),
                              **({"random_seed": int(s)} if s is not None else {}),
                              **({"threads": int(n)} if n is not None else {})},
    "SCIP": lambda t, s, n: {"scip_params": {**({"limits/time": float(t)} if t is not None else {}),
                                             **({"randomization/randomseedshift": int(s)} if s is not None else {})}},
    "SCIPY": lambda t, s, n: {"scipy_options": {"time_limit": float(t)} if t is not None else {}},
    "GLOP": lambda t, s, n: {"time_limit_sec": float(t)} if t is not None else {},
    "PDLP": lambda t, s, n: {"time_limit_sec": float(t)} if t is not None else {},
    "CLARABEL": lambda t, s, n: {"time_limit": float(t)} if t is not None else {},
    "SCS": lambda t, s, n: {"time_limit_secs": float(t)} if t is not None else {},
    "OSQP": lambda t, s, n: {"time_limit": float(t)} if t is not None else {},
    "CBC": lambda t, s, n: {"maximumSeconds": int(np.ceil(t))} if t is not None else {},
    "GLPK_MI": lambda t, s, n: {"tm_lim": int(1000 * t)} if t is not None else {},
}


def inner_solvers(mip: bool = False) -> list[str]:
    """Installed cvxpy solvers that can take an LP (``mip=False``) or a MILP (``mip=True``).

    Examples
    --------
    >>> "HIGHS" in inner_solvers(mip=True)
    True
    """
    import cvxpy as cp
    from cvxpy.reductions.solvers.defines import INSTALLED_MI_SOLVERS

    installed = cp.installed_solvers()
    if mip:
        return [s for s in installed if s in INSTALLED_MI_SOLVERS]
    return [s for s in installed if s in SOLVER_OPTIONS]


def _native_bound(solver: str, stats) -> float | None:
    """The MIP dual bound in the solver's own statistics (cvxpy's objective here has no constant)."""
    extra = getattr(stats, "extra_stats", None)
    try:
        if solver == "HIGHS":
            return float(extra.mip_dual_bound)
        if solver == "SCIP":
            return float(extra["model"].getDualbound())
        if solver == "SCIPY":
            return float(extra["mip_dual_bound"])
    except (AttributeError, KeyError, TypeError, ValueError):
        return None
    return None


def solve_lp(lp: LinearProgram, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
             **options) -> Result:
    """Solve an LP/MILP through cvxpy with a named inner solver.

    Parameters
    ----------
    lp : LinearProgram
    time_limit, seed, threads
        Passed with the inner solver's own option names (:data:`SOLVER_OPTIONS`); a limit that is hit
        gives ``FEASIBLE`` (with the MIP bound where known) or ``NO_SOLUTION``.
    inner : str, optional
        The cvxpy solver name (case-insensitive); default ``"HIGHS"``.
    verbose : bool
        cvxpy's and the inner solver's log (``Problem.solve(verbose=True)``).
    **options
        Passed verbatim to ``Problem.solve`` as solver options; one the inner solver refuses is a
        ``TypeError`` naming it.

    Returns
    -------
    Result
        ``solution`` is the ``x`` vector.

    Raises
    ------
    BackendUnavailable
        The inner solver is not installed.
    UnsupportedForm
        A MILP given to a solver that cannot take integer variables.
    """
    import cvxpy as cp
    from cvxpy.reductions.solvers.defines import INSTALLED_MI_SOLVERS

    solver = (inner or DEFAULT_SOLVER).upper()
    installed = cp.installed_solvers()
    if solver not in installed:
        raise BackendUnavailable(f"cvxpy solver {solver!r} is not installed; installed: {', '.join(installed)}")
    if lp.is_mip and solver not in INSTALLED_MI_SOLVERS:
        raise UnsupportedForm(f"cvxpy solver {solver} cannot take integer variables; MILP solvers installed: "
                              f"{', '.join(s for s in installed if s in INSTALLED_MI_SOLVERS)}")
    trivial, rows = nonempty_rows(lp, f"cvxpy:{solver}")
    if trivial is not None:
        return trivial
    if solver == "HIGHS":  # swallow highspy's banner; let `threads` resize its pool

        new_highs()
        set_thread_pool(threads)

    ints = np.flatnonzero(lp.integrality)
    x = cp.Variable(lp.num_cols, integer=(ints,) if ints.size else False,
                    bounds=[lp.col_lower, lp.col_upper])
    lo, hi = lp.row_lower[rows], lp.row_upper[rows]
    equal = lo == hi
    rows_eq = np.flatnonzero(equal)
    rows_ge = np.flatnonzero(~equal & np.isfinite(lo))
    rows_le = np.flatnonzero(~equal & np.isfinite(hi))
    A = lp.A[rows]
    constraints = ([A[rows_eq] @ x == lo[rows_eq]] if rows_eq.size else []) \
        + ([A[rows_ge] @ x >= lo[rows_ge]] if rows_ge.size else []) \
        + ([A[rows_le] @ x <= hi[rows_le]] if rows_le.size else [])
    problem = cp.Problem(cp.Minimize(lp.c @ x), constraints)
    kwargs = SOLVER_OPTIONS.get(solver, lambda t, s, n: {})(time_limit, seed, threads)
    for key, value in options.items():
        if isinstance(value, dict) and isinstance(kwargs.get(key), dict):
            kwargs[key] = {**kwargs[key], **value}
        else:
            kwargs[key] = value
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():  # "Solution may be inaccurate": carried by the status instead
            warnings.simplefilter("ignore", UserWarning)
            # cvxpy's canonicalisation is outside the solver's own limit: the call runs in a thread
            # stopped at the limit (the solver inside keeps its limit; the stop lands once it returns)
            finished, _, _ = run_in_thread(lambda: problem.solve(solver=solver, verbose=bool(verbose), **kwargs),
                                           time_limit)
        if not finished:
            return Result(Status.NO_SOLUTION, termination="time_limit",
                          message=f"cvxpy:{solver}: time limit ({time_limit:g} s) hit while cvxpy built or solved "
                                  "the problem")
    except (ValueError, KeyError, TypeError) as exc:  # the inner solver refused an option
        if not options:
            raise
        raise TypeError(f"{unknown_options_error(f'cvxpy:{solver}', options, [], f'the options of cvxpy {solver}')}"
                        f" ({exc})") from None
    except cp.error.SolverError as exc:
        # cvxpy's SCIP and SciPy interfaces raise "Solver failed" when a limit stops them without a
        # solution; a failure once the time limit has passed is that limit.
        if time_limit is not None and time.perf_counter() - t0 >= time_limit:
            return Result(Status.NO_SOLUTION, message=f"cvxpy:{solver}: time limit {time_limit} s hit ({exc})",
                          termination="time_limit")
        return Result(Status.ERROR, message=f"cvxpy:{solver}: {exc}")
    native = problem.status
    values = None if x.value is None else np.asarray(x.value, dtype=float).ravel()
    status = resolve_limit(STATUS_TABLE.get(native, Status.ERROR), values is not None)
    if status is Status.INFEASIBLE and solver in AMBIGUOUS_INFEASIBLE:
        # the same constraints with a zero objective cannot be unbounded: their verdict decides
        # (x keeps its bounds; with no rows the bounds alone are feasible by construction)
        check = cp.Problem(cp.Minimize(0), constraints)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            try:
                check.solve(solver=solver, verbose=False, **kwargs)
                verdict = check.status
            except (cp.error.SolverError, ValueError) as exc:
                verdict = f"failed ({exc})"
        status = {"infeasible": Status.INFEASIBLE, "optimal": Status.UNBOUNDED}.get(
            verdict, Status.INFEASIBLE_OR_UNBOUNDED)
        native = f"{native}; zero-objective check: {verdict}"
    termination = TERMINATION_OF.get(str(native).split(";")[0], "other")
    if native == "user_limit" and time_limit is not None and time.perf_counter() - t0 >= 0.9 * time_limit:
        termination = "time_limit"
    if not status.has_solution:
        return Result(status, message=f"cvxpy:{solver}: {native}", raw=problem, termination=termination)
    if lp.is_mip:
        values = np.where(lp.integrality, np.round(values), values)
    objective = lp.objective(values)
    bound = None
    if lp.is_mip:
        native_bound = _native_bound(solver, problem.solver_stats)
        if native_bound is not None and np.isfinite(native_bound):
            bound = native_bound + lp.c0
    elif status is Status.OPTIMAL:
        bound = objective
    return Result(status, objective=objective, bound=bound, solution=values, termination=termination,
                  message=f"cvxpy:{solver}: {native}", raw=problem)
