"""HiGHS through highspy: LP and MILP, with the MIP dual bound and gap.

A fresh ``Highs`` object is used for every solve, since HiGHS's ``time_limit`` counts the total time
of an object; its banner and log are silenced.
"""

from __future__ import annotations

import time

import numpy as np

from ..forms import LinearProgram
from ..registry import Backend
from ..result import Result, Status
from ._shared import new_highs, set_highs_options, set_thread_pool, solve_without_columns

BACKENDS = [
    Backend("highs", LinearProgram, "solvers.backends.highs:solve_lp", ("highspy",), "highs", "exact",
            "HiGHS dual simplex / interior point for LP, branch-and-cut for MILP"),
]


def status_table():
    """Native ``HighsModelStatus`` → :class:`Status` (time-like limits resolved by the solution status)."""
    import highspy

    M = highspy.HighsModelStatus
    return {
        M.kOptimal: Status.OPTIMAL,
        M.kInfeasible: Status.INFEASIBLE,
        M.kUnbounded: Status.UNBOUNDED,
        M.kUnboundedOrInfeasible: Status.INFEASIBLE_OR_UNBOUNDED,
        M.kTimeLimit: "limit",
        M.kIterationLimit: "limit",
        M.kSolutionLimit: "limit",
        M.kInterrupt: "limit",
        M.kHighsInterrupt: "limit",
        M.kObjectiveBound: "limit",
        M.kObjectiveTarget: "limit",
        M.kMemoryLimit: "limit",
        M.kModelEmpty: Status.OPTIMAL,
        M.kNotset: Status.ERROR,
        M.kLoadError: Status.ERROR,
        M.kModelError: Status.ERROR,
        M.kPresolveError: Status.ERROR,
        M.kSolveError: Status.ERROR,
        M.kPostsolveError: Status.ERROR,
        M.kUnknown: Status.ERROR,
    }


def to_highs_lp(lp: LinearProgram):
    """The ``highspy.HighsLp`` of a :class:`LinearProgram` (column-wise matrix)."""
    import highspy

    inf = highspy.kHighsInf
    A = lp.A.tocsc()
    h = highspy.HighsLp()
    h.num_col_ = lp.num_cols
    h.num_row_ = lp.num_rows
    h.col_cost_ = lp.c
    h.offset_ = lp.c0
    h.col_lower_ = np.where(np.isinf(lp.col_lower), -inf, lp.col_lower)
    h.col_upper_ = np.where(np.isinf(lp.col_upper), inf, lp.col_upper)
    h.row_lower_ = np.where(np.isinf(lp.row_lower), -inf, lp.row_lower)
    h.row_upper_ = np.where(np.isinf(lp.row_upper), inf, lp.row_upper)
    h.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    h.a_matrix_.start_ = A.indptr
    h.a_matrix_.index_ = A.indices
    h.a_matrix_.value_ = A.data
    h.a_matrix_.num_col_ = lp.num_cols
    h.a_matrix_.num_row_ = lp.num_rows
    if lp.is_mip:
        h.integrality_ = [highspy.HighsVarType.kInteger if i else highspy.HighsVarType.kContinuous
                          for i in lp.integrality]
    return h


def write_model(lp: LinearProgram, path: str) -> None:
    """Write ``lp`` as MPS or LP text (by the file's extension) with HiGHS."""
    h = new_highs()
    h.passModel(to_highs_lp(lp))
    cols, rows = lp.names()
    for j, name in enumerate(cols):
        h.passColName(j, name)
    for i, name in enumerate(rows):
        h.passRowName(i, name)
    h.writeModel(path)


def solve_lp(lp: LinearProgram, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
             **options) -> Result:
    """Solve an LP/MILP with HiGHS.

    Parameters
    ----------
    verbose : bool
        HiGHS's own log (its ``output_flag``) on the console.
    **options
        HiGHS option names (``mip_rel_gap``, ``presolve``, ``solver``, ``mip_max_nodes`` ...), set
        verbatim; a name HiGHS does not know is a ``TypeError`` naming it.

    The returned ``bound`` is the MIP dual bound for MILPs and the objective for solved LPs;
    ``termination`` follows HiGHS's model status (``time_limit``, ``iteration_limit``, ...).
    """
    if lp.num_cols == 0:  # HiGHS calls any model without columns "empty" = optimal, even 1 <= 0

        return solve_without_columns(lp, "highs")
    t0 = time.perf_counter()
    h = new_highs()
    if seed is not None:
        h.setOptionValue("random_seed", int(seed))
    if threads is not None:
        set_thread_pool(threads)
        h.setOptionValue("threads", int(threads))
    if inner is not None:
        h.setOptionValue("solver", inner)
    set_highs_options(h, options, "highs", verbose=verbose)
    h.passModel(to_highs_lp(lp))
    if time_limit is not None:  # HiGHS's clock starts at run(): building the model counts against the limit
        h.setOptionValue("time_limit", max(1e-3, float(time_limit) - (time.perf_counter() - t0)))
    h.run()
    native = h.getModelStatus()
    info = h.getInfo()
    status = status_table().get(native, Status.ERROR)
    has_primal = info.primal_solution_status == 2
    if status == "limit":
        status = Status.FEASIBLE if has_primal else Status.NO_SOLUTION
    x = None
    objective = None
    bound = None
    if status in (Status.OPTIMAL, Status.FEASIBLE):
        if lp.num_cols:
            x = np.asarray(h.getSolution().col_value, dtype=float)
            if lp.is_mip:
                x = np.where(lp.integrality, np.round(x), x)
        else:
            x = np.zeros(0)
        objective = lp.objective(x)
        if lp.is_mip:
            bound = float(info.mip_dual_bound)
            if not np.isfinite(bound):
                bound = None
        elif status is Status.OPTIMAL:
            bound = objective
    return Result(status, objective=objective, bound=bound, solution=x, termination=termination_of(native),
                  message=f"HiGHS: {h.modelStatusToString(native)}", raw=native)


def termination_of(native) -> str:
    """Why HiGHS stopped (:attr:`solvers.Result.termination`) from its model status."""
    name = getattr(native, "name", str(native)).removeprefix("k")
    return {"Optimal": "optimal", "Infeasible": "infeasible", "Unbounded": "unbounded",
            "UnboundedOrInfeasible": "infeasible_or_unbounded", "TimeLimit": "time_limit",
            "IterationLimit": "iteration_limit", "SolutionLimit": "solution_limit", "Interrupt": "interrupted",
            "ObjectiveBound": "objective_limit", "ObjectiveTarget": "objective_limit",
            "MemoryLimit": "memory_limit"}.get(name, "other")
