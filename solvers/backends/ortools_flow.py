"""OR-Tools' ``SimpleMinCostFlow`` (cost-scaling push-relabel, C++) for :class:`~solvers.forms.FlowNetwork`.

OR-Tools takes 64-bit integers only, so the network is scaled to integers exactly as for the
networkx back-end (:func:`~solvers.backends._shared.integer_flow_data`); data that are not
rationals of small denominator are refused with :class:`~solvers.errors.UnsupportedForm`.  Arcs are
added in one vectorised call (``add_arcs_with_capacity_and_unit_cost``), supplies with
``set_nodes_supplies``.

Infinite capacities are replaced by a finite bound no optimal flow needs to exceed,
``sum(positive supply) + sum(finite capacities) + 1`` (the bound ``sum |supply|`` alone is not
safe: a negative cycle through a finite arc may carry flow without any supply).  That replacement
would hide unboundedness, so a negative-cost cycle made of infinite arcs only is looked for first
(Bellman–Ford, :func:`scipy.sparse.csgraph.bellman_ford`); when one exists and the network is
feasible the status is ``UNBOUNDED``.

``SimpleMinCostFlow.solve`` holds the GIL and cannot be interrupted, so with a ``time_limit`` the
solve runs in a forked child process that is killed when the limit passes (status
``NO_SOLUTION``); without a limit it runs in-process (and in daemonic worker processes, which may
not fork, a run that overran the limit is reported as ``NO_SOLUTION``).

The module also gives ``"ortools"`` for :class:`~solvers.forms.LinearProgram` through OR-Tools'
``model_builder``, filled in one vectorised call (``fill_model_from_sparse_data``): GLOP for LPs and
SCIP for MILPs by default, or ``"ortools:sat"`` (CP-SAT, all-integer programs only) /
``"ortools:pdlp"`` (first-order, approximate) / ``"ortools:scip"`` / ``"ortools:glop"``.

Examples
--------
>>> from solvers import FlowNetwork, solve
>>> net = FlowNetwork(3, tail=[0, 0, 1], head=[1, 2, 2], capacity=[1, 1, 1], weight=[1, 5, 1],
...                   supply=[2, 0, -2])
>>> r = solve(net, "ortools")
>>> r.status.name, r.objective, r.solution.tolist()
('OPTIMAL', 7.0, [1.0, 1.0, 1.0])
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import BackendUnavailable, UnsupportedForm
from ..forms import FlowNetwork, LinearProgram
from ..registry import Backend
from ..result import Result, Status
from ._shared import (  # noqa: F401  (integer_flow_data: doctests)
    MAX_DENOMINATOR,
    IntegerFlowData,
    integer_flow_data,
    integer_scalable_flow_only,
    resolve_limit,
    run_in_child,
    scaled_input,
    solve_without_columns,
)

__all__ = ["solve_flow", "solve_lp", "model_builder_of", "write_model", "has_negative_infinite_cycle", "STATUS_TABLE", "LP_STATUS_TABLE"]

BACKENDS = [
    Backend("ortools", FlowNetwork, "solvers.backends.ortools_flow:solve_flow", ("ortools",), "ortools", "exact",
            "OR-Tools SimpleMinCostFlow (cost scaling, integer-scaled data)", accepts=integer_scalable_flow_only),
    Backend("ortools", LinearProgram, "solvers.backends.ortools_flow:solve_lp", ("ortools",), "ortools", "exact",
            "OR-Tools model_builder: GLOP for LP, SCIP for MILP (ortools:sat, ortools:pdlp)"),
]

#: ``SimpleMinCostFlow.Status`` name → :class:`Status`
STATUS_TABLE = {
    "OPTIMAL": Status.OPTIMAL,
    "FEASIBLE": Status.FEASIBLE,
    "INFEASIBLE": Status.INFEASIBLE,
    "UNBALANCED": Status.INFEASIBLE,      # supplies cannot all be routed
    "NOT_SOLVED": Status.ERROR,
    "BAD_RESULT": Status.ERROR,
    "BAD_COST_RANGE": Status.ERROR,       # costs too large for the solver's internal scaling
    "BAD_CAPACITY_RANGE": Status.ERROR,
}


def has_negative_infinite_cycle(data: IntegerFlowData, num_nodes: int) -> bool:
    """True when some cycle of infinite-capacity arcs has negative total cost.

    Found with the solver itself: the min-cost circulation on the infinite arcs, each given capacity
    1 and no supplies, has a negative optimum exactly when such a cycle exists.

    Examples
    --------
    >>> from solvers import FlowNetwork
    >>> inf = float("inf")
    >>> net = FlowNetwork(2, tail=[0, 1], head=[1, 0], capacity=[inf, inf], weight=[1, -2], supply=[0, 0])
    >>> has_negative_infinite_cycle(integer_flow_data(net), 2)
    True
    """
    from ortools.graph.python import min_cost_flow

    inf = data.infinite
    if not (inf & (data.weight < 0)).any():
        return False
    smcf = min_cost_flow.SimpleMinCostFlow()
    smcf.add_arcs_with_capacity_and_unit_cost(data.tail[inf].astype(np.int32), data.head[inf].astype(np.int32),
                                              np.ones(int(inf.sum()), dtype=np.int64),
                                              data.weight[inf].astype(np.int64))
    smcf.set_nodes_supplies(np.arange(num_nodes, dtype=np.int32), np.zeros(num_nodes, dtype=np.int64))
    if smcf.solve() != min_cost_flow.SimpleMinCostFlow.OPTIMAL:
        raise RuntimeError("ortools: the negative-cycle check did not solve")
    return smcf.optimal_cost() < 0


def _min_cost_flow(data: IntegerFlowData, num_nodes: int):
    """Run ``SimpleMinCostFlow``; return ``(status name, integer flows or None)``."""
    from ortools.graph.python import min_cost_flow

    capacity = np.where(data.infinite, data.safe_capacity(), data.capacity).astype(np.int64)
    smcf = min_cost_flow.SimpleMinCostFlow()
    if data.tail.size:
        arcs = smcf.add_arcs_with_capacity_and_unit_cost(
            data.tail.astype(np.int32), data.head.astype(np.int32), capacity, data.weight.astype(np.int64))
        arcs = np.asarray(arcs)
    else:
        arcs = np.zeros(0, dtype=np.int64)
    # every node exists even if no arc touches it (a lone node with supply makes the problem UNBALANCED)
    smcf.set_nodes_supplies(np.arange(num_nodes, dtype=np.int32), data.supply.astype(np.int64))
    status = smcf.solve()
    name = status.name
    flows = np.asarray(smcf.flows(arcs), dtype=np.int64) if name in ("OPTIMAL", "FEASIBLE") and arcs.size else None
    if flows is None and name in ("OPTIMAL", "FEASIBLE"):
        flows = np.zeros(0, dtype=np.int64)
    return name, flows


def _run_with_deadline(data: IntegerFlowData, num_nodes: int, time_limit: float):
    """Run :func:`_min_cost_flow` in a forked child killed at the limit (:func:`run_in_child`); ``None``
    when the limit passes first."""
    finished, out = run_in_child(_min_cost_flow, (data, num_nodes), time_limit)
    return out if finished else None


def solve_flow(net: FlowNetwork, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
               max_denominator: int = MAX_DENOMINATOR) -> Result:
    """Solve a min-cost flow with OR-Tools ``SimpleMinCostFlow`` on integer-scaled data.

    Takes the arguments of :func:`solvers.backends.networkx_flow.solve_flow`; with a ``time_limit``
    the solve runs in a child process killed when the limit passes (``NO_SOLUTION``).  ``seed`` and
    ``threads`` are ignored (the algorithm is deterministic and single-threaded).
    """
    data = scaled_input(net, "ortools", inner, max_denominator)
    t0 = time.perf_counter()
    unbounded = has_negative_infinite_cycle(data, net.num_nodes)
    if time_limit is None:
        name, flows = _min_cost_flow(data, net.num_nodes)
    else:
        left = time_limit - (time.perf_counter() - t0)
        out = _run_with_deadline(data, net.num_nodes, left) if left > 0 else None
        if out is None:
            return Result(Status.NO_SOLUTION, message=f"ortools: time limit {time_limit} s hit; solver process killed")
        name, flows = out
    status = STATUS_TABLE.get(name, Status.ERROR)
    if unbounded and status.has_solution:
        return Result(Status.UNBOUNDED, message="ortools: feasible, and a negative-cost cycle of infinite arcs exists")
    if flows is None or not status.has_solution:
        return Result(status, message=f"ortools: {name}")
    flow = flows.astype(float) / data.flow_scale
    objective = net.objective(flow)
    return Result(status, objective=objective, bound=objective if status is Status.OPTIMAL else None,
                  solution=flow, message=f"ortools: {name} (flow scale {data.flow_scale}, "
                                         f"cost scale {data.cost_scale})")


#: ``model_builder.SolveStatus`` name → :class:`Status` (``"limit"`` resolved by the solution)
LP_STATUS_TABLE = {
    "OPTIMAL": Status.OPTIMAL,
    "FEASIBLE": "limit",                 # stopped (time limit) with a solution
    "INFEASIBLE": Status.INFEASIBLE,
    "UNBOUNDED": Status.UNBOUNDED,
    "CANCELLED_BY_USER": "limit",
    "NOT_SOLVED": "limit",
    "ABNORMAL": Status.ERROR,
    "UNKNOWN_STATUS": Status.ERROR,
    "MODEL_IS_VALID": Status.ERROR,
    "MODEL_INVALID": Status.ERROR,
    "INVALID_SOLVER_PARAMETERS": Status.ERROR,
    "SOLVER_TYPE_UNAVAILABLE": Status.ERROR,
    "INCOMPATIBLE_OPTIONS": Status.ERROR,
}

#: inner solvers that ignore integrality, and the one that rounds continuous columns (CP-SAT)
_LP_ONLY = {"glop", "pdlp"}
#: inner solver → ``(seed, threads) -> solver-specific parameter text``
_PARAMETERS = {
    "scip": lambda s, n: f"randomization/randomseedshift = {s}" if s is not None else "",
    "glop": lambda s, n: f"random_seed: {s}" if s is not None else "",
    "sat": lambda s, n: " ".join(([f"random_seed: {s}"] if s is not None else [])
                                 + ([f"num_workers: {n}"] if n is not None else [])),
}


def model_builder_of(lp: LinearProgram, cost=None):
    """The OR-Tools ``model_builder.Model`` of ``lp`` (objective ``cost`` instead of ``lp.c`` if given),
    filled in one vectorised call."""
    from ortools.linear_solver.python import model_builder as mb

    model = mb.Model()
    model.helper.fill_model_from_sparse_data(lp.col_lower, lp.col_upper, lp.c if cost is None else cost,
                                             lp.row_lower, lp.row_upper, lp.A)
    for j in np.flatnonzero(lp.integrality).tolist():
        model.helper.set_var_integrality(j, True)
    model.helper.set_objective_offset(lp.c0)
    return model


def write_model(lp: LinearProgram, path: str) -> None:
    """Write ``lp`` with OR-Tools' exporter (``.lp`` or ``.mps``, by extension): a writer independent of
    HiGHS's :meth:`LinearProgram.write`.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "tiny.mps")
    >>> write_model(LinearProgram(c=[1, 2], A=[[1, 1]], row_lower=[1], row_upper=[1]), path)
    >>> "ROWS" in open(path).read()
    True
    """
    model = model_builder_of(lp)
    text = model.export_to_mps_string() if str(path).endswith(".mps") else model.export_to_lp_string()
    with open(path, "w") as f:
        f.write(text)


def solve_lp(lp: LinearProgram, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
             parameters: str = "") -> Result:
    """Solve an LP/MILP with OR-Tools' ``model_builder``.

    Parameters
    ----------
    lp : LinearProgram
    time_limit : float, optional
        ``set_time_limit_in_seconds``; a limit that is hit gives ``FEASIBLE`` (with SCIP's / CP-SAT's
        bound) or ``NO_SOLUTION``.
    seed, threads
        Passed as solver-specific parameters where the solver has them (SCIP, GLOP, CP-SAT).
    inner : str, optional
        ``"glop"`` (default for LPs), ``"scip"`` (default for MILPs), ``"sat"``, ``"pdlp"``, ...
    verbose : bool
        The solver's log (``model_builder``'s ``enable_output``).
    parameters : str
        Extra solver-specific parameter text.

    Raises
    ------
    BackendUnavailable
        The inner solver is not in this OR-Tools build.
    UnsupportedForm
        A MILP for GLOP/PDLP, or continuous columns for CP-SAT (which would round them).
    """
    from ortools.linear_solver.python import model_builder as mb


    solver_name = (inner or ("scip" if lp.is_mip else "glop")).lower()
    if lp.is_mip and solver_name in _LP_ONLY:
        raise UnsupportedForm(f"ortools:{solver_name} ignores integrality; use ortools:scip or ortools:sat")
    if solver_name == "sat" and not lp.integrality.all():
        raise UnsupportedForm("ortools:sat (CP-SAT) needs every column integer; it would round continuous ones")
    if not mb.Solver(solver_name).solver_is_supported():
        raise BackendUnavailable(f"OR-Tools solver {solver_name!r} is not available in this OR-Tools build")
    if lp.num_cols == 0:
        return solve_without_columns(lp, f"ortools:{solver_name}")
    text = " ".join(t for t in (_PARAMETERS.get(solver_name, lambda s, n: "")(seed, threads),
                                parameters) if t)

    def run(cost):
        model = model_builder_of(lp, cost)
        run_solver = mb.Solver(solver_name)
        run_solver.enable_output(bool(verbose))
        if time_limit is not None:
            run_solver.set_time_limit_in_seconds(float(time_limit))
        if text:
            run_solver.set_solver_specific_parameters(text)
        return run_solver, model, run_solver.solve(model).name

    solver, model, native = run(lp.c)
    status = LP_STATUS_TABLE.get(native, Status.ERROR)
    x = None
    if native in ("OPTIMAL", "FEASIBLE"):
        x = np.asarray(solver.values(model.get_variables()).to_numpy(), dtype=float)
        if not np.isfinite(x).all():
            x = None
    status = resolve_limit(status, x is not None)
    if status is Status.INFEASIBLE and lp.c.any():
        # OR-Tools' MPSolver response has no "infeasible or unbounded": GLOP and SCIP say INFEASIBLE for
        # unbounded programs.  The same constraints with a zero objective cannot be unbounded.
        _, _, check = run(np.zeros_like(lp.c))
        status = {"INFEASIBLE": Status.INFEASIBLE, "OPTIMAL": Status.UNBOUNDED,
                  "FEASIBLE": Status.UNBOUNDED}.get(check, Status.INFEASIBLE_OR_UNBOUNDED)
        native = f"{native}; zero-objective check: {check}"
    if x is None or not status.has_solution:
        return Result(status if not status.has_solution else Status.ERROR, message=f"ortools:{solver_name}: {native}")
    if lp.is_mip:
        x = np.where(lp.integrality, np.round(x), x)
    objective = lp.objective(x)
    bound = None
    if lp.is_mip:
        native_bound = float(solver.best_objective_bound)
        bound = native_bound if np.isfinite(native_bound) else None
    elif status is Status.OPTIMAL:
        bound = objective
    return Result(status, objective=objective, bound=bound, solution=x, message=f"ortools:{solver_name}: {native}")
