"""Pyomo for :class:`~solvers.forms.LinearProgram` (LP and MILP): appsi HiGHS by default.

``"pyomo"`` solves with ``appsi_highs``; ``"pyomo:scip"`` with ``scip_direct`` (pyscipopt),
``"pyomo:cbc"`` / ``"pyomo:glpk"`` with the CBC / GLPK executables, which Pyomo finds only when
Debian's ``coinor-cbc`` / ``glpk-utils`` are installed (else :class:`~solvers.errors.BackendUnavailable`
names the package).  Any other Pyomo solver name is passed to ``SolverFactory`` as given.

The model is built block-wise: one indexed variable ``x[0..n-1]`` whose bounds and domain rules read
the column arrays, and one indexed constraint whose rule turns CSR row ``i`` into a single
``LinearExpression`` (coefficients and variables in two lists, no operator overloading per term) with
its two row bounds.  Every solver runs through Pyomo's legacy ``solve`` interface, so one table
(:data:`STATUS_TABLE`, Pyomo's ``TerminationCondition``) maps the outcome; ``timelimit`` is
Pyomo's own keyword for every solver, and the MIP dual bound is read from ``results.problem``.

Examples
--------
>>> from solvers import LinearProgram, solve
>>> lp = LinearProgram(c=[-1, -1], A=[[2, 2]], row_lower=[-float("inf")], row_upper=[3],
...                    integrality=[True, True])
>>> r = solve(lp, "pyomo")
>>> r.status.name, r.objective, r.bound
('OPTIMAL', -1.0, -1.0)
"""

from __future__ import annotations

import logging
import time

import numpy as np

from ..errors import BackendUnavailable
from ..forms import LinearProgram
from ..registry import Backend
from ..result import Result, Status
from ._shared import (HIGHS_OPTIONS_NOTE, highs_option_names, new_highs, nonempty_rows, resolve_limit,
                      set_thread_pool, unknown_options_error)

__all__ = ["solve_lp", "build_model", "write_model", "inner_solvers", "STATUS_TABLE", "SOLVER_NAMES"]

BACKENDS = [
    Backend("pyomo", LinearProgram, "solvers.backends.pyomo_backend:solve_lp", ("pyomo", "highspy"), "pyomo",
            "exact", "Pyomo with appsi HiGHS (pyomo:scip, pyomo:cbc, pyomo:glpk where available)"),
]

#: navopt inner name → (Pyomo solver name, what to install when it is missing, seed option name)
SOLVER_NAMES = {
    "highs": ("appsi_highs", "pip install highspy", "random_seed"),
    "scip": ("scip_direct", "pip install pyscipopt", "randomization/randomseedshift"),
    "cbc": ("cbc", "apt-get install coinor-cbc", "randomSeed"),
    "glpk": ("glpk", "apt-get install glpk-utils", None),
}


def _status_table():
    """Pyomo ``TerminationCondition`` → :class:`Status` (``"limit"`` resolved by the solution count)."""
    from pyomo.opt import TerminationCondition as TC

    return {
        TC.optimal: Status.OPTIMAL,
        TC.globallyOptimal: Status.OPTIMAL,
        TC.locallyOptimal: Status.OPTIMAL,      # an LP's local optimum is global
        TC.feasible: Status.FEASIBLE,
        TC.infeasible: Status.INFEASIBLE,
        TC.unbounded: Status.UNBOUNDED,
        TC.infeasibleOrUnbounded: Status.INFEASIBLE_OR_UNBOUNDED,
        TC.maxTimeLimit: "limit",
        TC.maxIterations: "limit",
        TC.maxEvaluations: "limit",
        TC.minFunctionValue: "limit",
        TC.minStepLength: "limit",
        TC.userInterrupt: "limit",
        TC.resourceInterrupt: "limit",
        TC.intermediateNonInteger: "limit",
        TC.noSolution: Status.NO_SOLUTION,
        TC.other: Status.ERROR,
        TC.unknown: Status.ERROR,
        TC.invalidProblem: Status.ERROR,
        TC.solverFailure: Status.ERROR,
        TC.internalSolverError: Status.ERROR,
        TC.error: Status.ERROR,
        TC.licensingProblems: Status.ERROR,
    }


#: filled on first use (importing Pyomo is slow): see :func:`_status_table`
STATUS_TABLE: dict = {}


def inner_solvers() -> list[str]:
    """The inner names of :data:`SOLVER_NAMES` whose Pyomo solver is available on this machine.

    Examples
    --------
    >>> "highs" in inner_solvers()
    True
    """
    import pyomo.environ as pyo

    out = []
    for inner, (name, _, _) in SOLVER_NAMES.items():
        try:
            if pyo.SolverFactory(name).available(exception_flag=False):
                out.append(inner)
        except Exception:  # a plugin that cannot even be asked counts as unavailable
            pass
    return out


def build_model(lp: LinearProgram, deadline: float | None = None):
    """The Pyomo ``ConcreteModel`` of ``lp``: variables ``x[j]``, constraints ``rows[i]``, objective ``cost``.

    ``deadline`` (a ``time.perf_counter()`` value): raise :class:`BuildTimeout` once it passes (checked
    every 256 rows), so building a huge model keeps a time limit.

    Examples
    --------
    >>> m = build_model(LinearProgram(c=[1, 2], A=[[1, 1]], row_lower=[1], row_upper=[1]))
    >>> len(m.x), len(m.rows)
    (2, 1)
    """
    import pyomo.environ as pyo
    from pyomo.core.expr.numeric_expr import LinearExpression

    n = lp.num_cols
    lower = [None if not np.isfinite(v) else float(v) for v in lp.col_lower]
    upper = [None if not np.isfinite(v) else float(v) for v in lp.col_upper]
    integer = lp.integrality.tolist()
    m = pyo.ConcreteModel()
    def bounds_rule(_, j):
        if deadline is not None and j % 256 == 0 and time.perf_counter() > deadline:
            raise BuildTimeout(f"{j} of {n} columns built")
        return lower[j], upper[j]

    m.x = pyo.Var(range(n), bounds=bounds_rule, domain=lambda _, j: pyo.Integers if integer[j] else pyo.Reals)
    x = [m.x[j] for j in range(n)]
    A = lp.A
    indptr, indices, data = A.indptr, A.indices.tolist(), A.data.tolist()
    row_lower = [None if not np.isfinite(v) else float(v) for v in lp.row_lower]
    row_upper = [None if not np.isfinite(v) else float(v) for v in lp.row_upper]

    def row_rule(_, i):
        if deadline is not None and i % 256 == 0 and time.perf_counter() > deadline:
            raise BuildTimeout(f"{i} of {lp.num_rows} rows built")
        lo, hi = row_lower[i], row_upper[i]
        a, b = indptr[i], indptr[i + 1]
        if (lo is None and hi is None) or a == b:  # free or empty rows (empty ones are checked by solve_lp)
            return pyo.Constraint.Skip
        expr = LinearExpression(constant=0.0, linear_coefs=data[a:b], linear_vars=[x[k] for k in indices[a:b]])
        if lo is not None and lo == hi:
            return expr == lo
        return (lo, expr, hi)

    m.rows = pyo.Constraint(range(lp.num_rows), rule=row_rule)
    nz = np.flatnonzero(lp.c)
    m.cost = pyo.Objective(expr=LinearExpression(constant=lp.c0, linear_coefs=lp.c[nz].tolist(),
                                                 linear_vars=[x[j] for j in nz]), sense=pyo.minimize)
    return m


def write_model(lp: LinearProgram, path: str) -> None:
    """Write ``lp`` with Pyomo's own writers (``.lp`` CPLEX LP, ``.mps`` free MPS, by extension): a
    second writer, independent of HiGHS's :meth:`LinearProgram.write`, to hand a model to any solver.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "tiny.lp")
    >>> write_model(LinearProgram(c=[1, 2], A=[[1, 1]], row_lower=[1], row_upper=[1]), path)
    >>> "x(0)" in open(path).read()
    True
    """
    options = {"symbolic_solver_labels": True} if str(path).endswith(".lp") else {}
    build_model(lp).write(str(path), io_options=options)


def solve_lp(lp: LinearProgram, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
             **options) -> Result:
    """Solve an LP/MILP through Pyomo.

    Parameters
    ----------
    lp : LinearProgram
    time_limit : float, optional
        A wall-clock bound on building the Pyomo model and solving it: building stops at the limit
        (``NO_SOLUTION``, termination ``time_limit``), and the solver gets what building left as
        Pyomo's ``timelimit``; a limit that is hit gives ``FEASIBLE`` (with the MIP bound) or
        ``NO_SOLUTION``.
    seed : int, optional
        Set with the solver's own option name where it has one (:data:`SOLVER_NAMES`).
    threads : int, optional
        Passed as the ``threads`` option to HiGHS and CBC.
    inner : str, optional
        ``"highs"`` (default), ``"scip"``, ``"cbc"``, ``"glpk"``, or any Pyomo solver name.
    verbose : bool
        The solver's log (Pyomo's ``tee=True``).
    **options
        Solver options, set verbatim (for HiGHS, checked against HiGHS's option names: an unknown one
        is a ``TypeError``).

    Raises
    ------
    BackendUnavailable
        The inner solver is not available on this machine (the message says what to install).
    """
    import pyomo.environ as pyo

    if not STATUS_TABLE:
        STATUS_TABLE.update(_status_table())
    key = (inner or "highs").lower()
    name, install, seed_option = SOLVER_NAMES.get(key, (key, f"a Pyomo solver plugin named {key!r}", None))
    trivial, rows = nonempty_rows(lp, f"pyomo:{key}")
    if trivial is not None:
        return trivial
    if rows.size == 0 and not lp.c.any():  # an empty Pyomo model: solvers answer "unknown"
        x = np.clip(0.0, lp.col_lower, lp.col_upper)
        x = np.where(lp.integrality & (x > 0), np.ceil(x), np.where(lp.integrality, np.floor(x), x))
        if lp.residual(x) > 0:
            return Result(Status.INFEASIBLE, message=f"pyomo:{key}: an integer column's bounds hold no integer")
        return Result(Status.OPTIMAL, objective=lp.c0, bound=lp.c0, solution=x,
                      message=f"pyomo:{key}: nothing to optimise (no rows, zero objective)")
    try:
        opt = pyo.SolverFactory(name)
        available = opt.available(exception_flag=False)
    except Exception:
        available = False
    if not available:
        raise BackendUnavailable(f"Pyomo solver {name!r} is not available on this machine: {install}")
    if key == "highs":  # swallow highspy's banner; let `threads` resize its pool

        new_highs()
        set_thread_pool(threads)
    if key == "highs":
        unknown = set(options) - set(highs_option_names())
        if unknown:
            raise unknown_options_error("pyomo", unknown, [], HIGHS_OPTIONS_NOTE, candidates=highs_option_names())
    solver_options = dict(options)
    if seed is not None and seed_option is not None:
        solver_options.setdefault(seed_option, int(seed))
    if threads is not None and key in ("highs", "cbc"):
        solver_options.setdefault("threads", int(threads))
    t0 = time.perf_counter()
    deadline = None if time_limit is None else t0 + float(time_limit)
    quiet = logging.getLogger("pyomo.core")  # a BuildTimeout is reported here, not logged as a rule failure
    level = quiet.level
    quiet.setLevel(logging.CRITICAL)
    try:
        model = build_model(lp, deadline=deadline)
    except BuildTimeout as exc:
        return Result(Status.NO_SOLUTION, termination="time_limit",
                      message=f"pyomo:{key}: building the model took the whole time limit of {time_limit:g} s "
                              f"({exc})")
    finally:
        quiet.setLevel(level)
    kwargs = {"load_solutions": False, "tee": bool(verbose)}
    if time_limit is not None:
        kwargs["timelimit"] = max(0.01, float(deadline - time.perf_counter()))
    if solver_options:
        kwargs["options"] = solver_options
    results = opt.solve(model, **kwargs)
    native = results.solver.termination_condition
    has_solution = len(getattr(results, "solution", ())) > 0
    status = resolve_limit(STATUS_TABLE.get(native, Status.ERROR), has_solution)
    message = f"pyomo:{key}: {native}"
    termination = _termination(native, time_limit is not None and time.perf_counter() >= 0.9 * deadline)
    if not status.has_solution or not has_solution:
        return Result(status if not status.has_solution else Status.ERROR, message=message, raw=results,
                      termination=termination)
    core_log = logging.getLogger("pyomo.core")  # "loading ... an 'aborted' status": the status says so
    level = core_log.level
    core_log.setLevel(logging.ERROR)
    try:
        model.solutions.load_from(results)
    finally:
        core_log.setLevel(level)
    x = np.array([pyo.value(model.x[j], exception=False) for j in range(lp.num_cols)], dtype=float)
    x = np.where(np.isnan(x), np.clip(0.0, lp.col_lower, lp.col_upper), x)  # unused columns are left unset
    if lp.is_mip:
        x = np.where(lp.integrality, np.round(x), x)
    objective = lp.objective(x)
    bound = None
    if lp.is_mip:
        native_bound = results.problem.lower_bound
        if native_bound is not None and np.isfinite(float(native_bound)):
            bound = float(native_bound)  # the objective carries c0
    elif status is Status.OPTIMAL:
        bound = objective
    return Result(status, objective=objective, bound=bound, solution=x, message=message, raw=results,
                  termination=termination)


def _termination(native, late: bool) -> str:
    """Pyomo's termination condition → :attr:`Result.termination`."""
    name = str(native)
    if name in ("optimal", "globallyOptimal", "locallyOptimal"):
        return "optimal"
    if name in ("infeasible", "unbounded", "infeasibleOrUnbounded"):
        return {"infeasibleOrUnbounded": "infeasible_or_unbounded"}.get(name, name)
    if name in ("maxTimeLimit",) or (late and name in ("maxIterations", "unknown", "other", "userInterrupt")):
        return "time_limit"
    return {"maxIterations": "iteration_limit", "maxEvaluations": "iteration_limit",
            "error": "error", "solverFailure": "error"}.get(name, "other")


class BuildTimeout(Exception):
    """Building the Pyomo model passed its deadline."""
