"""``"ortools"`` for a :class:`TourProblem`: OR-Tools' vehicle-routing solver with guided local search.

One model covers the variants of the form:

* one salesman, closed or open (an open end or start is a dummy node at distance 0), fixed start/end;
* several salesmen (``salesmen = m``) from their ``depots`` (default node 0), returning to them when
  ``closed`` (else ending anywhere); min-sum, or min-max (``minmax``) through a distance dimension
  with a global span cost, as issue 8's mTSP needs;
* clusters (generalised TSP) as mandatory disjunctions "exactly one node of each cluster", when the
  tour has a depot (``start``, ``depots``) or is open.

Arc costs are integers: a float matrix is scaled (:func:`solvers.tours.integer_matrix`, largest
entry 10⁸) and lengths are recomputed from the unscaled matrix.  The search is the path-cheapest-arc
first solution followed by guided local search, which stops at the first of: ``time_limit``
(default :func:`default_time_limit`, ``max(1, n / 20)`` seconds), ``no_improvement`` seconds since the
last improving solution (default :func:`default_no_improvement`, ``max(0.5, n / 100)`` s), or
``solution_limit`` solutions; ``Result.termination`` says which.  The status is ``FEASIBLE``.  OR-Tools' routing search is deterministic: ``seed`` is
accepted for uniformity and does not change the answer; ``threads`` is ignored (single-threaded).

References
----------
.. [1] Voudouris, Tsang (1999), "Guided local search and its application to the travelling
   salesman problem", EJOR 113(2).
.. [2] OR-Tools routing library, https://developers.google.com/optimization/routing
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import UnsupportedForm
from ..forms import TourProblem
from ..registry import Backend
from ..result import Result, Status
from ._shared import integer_matrix


def routing_refusal(tp: TourProblem) -> str | None:
    """Why OR-Tools routing refuses ``tp``: fixed edges, or a closed tour with clusters and no start."""
    if tp.fixed_edges:
        return "'ortools' does not take fixed_edges; use 'highs-bc', 'lkh' or '2opt'"
    if tp.closed and tp.clusters is not None and tp.start is None and tp.salesmen == 1:
        return "'ortools' needs a start node for a closed tour with clusters"
    return None


BACKENDS = [
    Backend("ortools", TourProblem, "solvers.backends.ortools_routing:solve_routing", ("ortools",), "ortools",
            "heuristic", "OR-Tools routing: guided local search, time-limited; mTSP (min-sum / min-max), GTSP",
            accepts=routing_refusal),
]


def status_table():
    """OR-Tools ``RoutingModel.status()`` codes → :class:`Status` (one table)."""
    return {
        0: Status.NO_SOLUTION,  # ROUTING_NOT_SOLVED
        1: Status.FEASIBLE,  # ROUTING_SUCCESS
        2: Status.FEASIBLE,  # ROUTING_PARTIAL_SUCCESS_LOCAL_OPTIMUM_NOT_REACHED
        3: Status.NO_SOLUTION,  # ROUTING_FAIL
        4: Status.NO_SOLUTION,  # ROUTING_FAIL_TIMEOUT
        5: Status.ERROR,  # ROUTING_INVALID
        6: Status.INFEASIBLE,  # ROUTING_INFEASIBLE
        7: Status.OPTIMAL,  # ROUTING_OPTIMAL (only reported when the search proves it)
    }


def default_time_limit(n: int) -> float:
    """Seconds OR-Tools routing may search a tour of ``n`` nodes when no limit is given.

    >>> default_time_limit(14), default_time_limit(400)
    (1.0, 20.0)
    """
    return max(1.0, n / 20.0)


def default_no_improvement(n: int) -> float:
    """Seconds without an improving solution after which the search of ``n`` nodes stops.

    >>> default_no_improvement(14), default_no_improvement(400)
    (0.5, 4.0)
    """
    return max(0.5, n / 100.0)


def search_log_to_stderr(on: bool) -> None:
    """Route OR-Tools' C++ log (absl) to stderr from INFO up (``on``) or from ERROR up, absl's default.

    The routing search log (``log_search``) is written at INFO. Once a CP-SAT solve in the same process has
    initialised absl's logging (the local-cut oracle, :class:`solvers.tours.local_cuts.TourOracle`, does),
    INFO no longer reaches stderr and ``verbose=True`` would show nothing; hence the threshold is set
    around a verbose solve and put back after it."""
    from ortools.init.python import init

    flags = init.CppFlags()
    flags.stderrthreshold = 0 if on else 2
    flags.log_prefix = not on
    init.CppBridge.set_flags(flags)


def solve_routing(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
                  first_solution: str = "PATH_CHEAPEST_ARC", metaheuristic: str = "GUIDED_LOCAL_SEARCH",
                  span_cost: int = 100, no_improvement: float | None = None,
                  solution_limit: int | None = None) -> Result:
    """Solve ``tp`` with OR-Tools routing; the solution is a node order (one salesman) or a list of
    routes, each starting at its depot (``salesmen > 1``).

    Parameters
    ----------
    time_limit : float, optional
        Seconds (default :func:`default_time_limit` of the instance).
    verbose : bool
        OR-Tools' search log (``log_search``, the routing form of ``log_search_progress``).
    first_solution, metaheuristic : str
        OR-Tools' ``FirstSolutionStrategy`` and ``LocalSearchMetaheuristic`` names.
    span_cost : int
        Coefficient of the global span cost of a min-max mTSP.
    no_improvement : float, optional
        Stop after this many seconds without an improving solution (default
        :func:`default_no_improvement`); ``termination == "no_improvement"``.
    solution_limit : int, optional
        Stop after this many solutions; ``termination == "solution_limit"``.

    Examples
    --------
    >>> from solvers import solve, TourProblem
    >>> d = np.abs(np.subtract.outer(np.arange(6.0), np.arange(6.0)))
    >>> r = solve(TourProblem(d), "ortools", time_limit=1)
    >>> r.status.name, r.objective
    ('FEASIBLE', 10.0)
    >>> r = solve(TourProblem(d, salesmen=2, depots=[0, 5], minmax=True), "ortools", time_limit=1)
    >>> sorted(len(route) for route in r.solution), r.objective
    ([3, 3], 4.0)
    """
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    if tp.fixed_edges:
        raise UnsupportedForm("'ortools' does not take fixed_edges; use 'highs-bc', 'lkh' or '2opt'")
    n = tp.n
    m = tp.salesmen
    single = m == 1
    need_dummy = (not tp.closed) and (tp.start is None or tp.end is None or not single)
    N = n + 1 if need_dummy else n
    D = np.zeros((N, N))
    D[:n, :n] = tp.distances
    Di, _ = integer_matrix(D, 1e8)
    dummy = n if need_dummy else None
    if single:
        s = tp.start if tp.start is not None else (tp.depots[0] if tp.depots else None)
        if tp.closed:
            if s is None:
                if tp.clusters is not None:
                    raise UnsupportedForm("'ortools' needs a start node for a closed tour with clusters")
                s = 0
            starts, ends = [int(s)], [int(s)]
        else:
            starts = [int(tp.start) if tp.start is not None else dummy]
            ends = [int(tp.end) if tp.end is not None else dummy]
    else:
        dep = list(tp.depots) if tp.depots is not None else [0] * m
        starts = dep
        ends = dep if tp.closed else [dummy] * m
    manager = pywrapcp.RoutingIndexManager(N, m, starts, ends)
    routing = pywrapcp.RoutingModel(manager)
    cb = routing.RegisterTransitMatrix(Di.tolist())  # no Python callback per arc
    routing.SetArcCostEvaluatorOfAllVehicles(cb)
    if tp.minmax and not single:
        routing.AddDimension(cb, 0, int(Di.sum()) + 1, True, "distance")
        routing.GetDimensionOrDie("distance").SetGlobalSpanCostCoefficient(int(span_cost))
    if tp.clusters is not None:
        terminals = set(starts) | set(ends)
        for cl in tp.clusters:
            nodes = [int(v) for v in cl]
            hit = [v for v in nodes if v in terminals]
            if hit:  # the cluster is served by a depot: its other nodes stay out
                for v in nodes:
                    if v not in terminals:
                        routing.solver().Add(routing.ActiveVar(manager.NodeToIndex(v)) == 0)
                continue
            routing.AddDisjunction([manager.NodeToIndex(v) for v in nodes], -1, 1)
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = getattr(routing_enums_pb2.FirstSolutionStrategy, first_solution)
    params.local_search_metaheuristic = getattr(routing_enums_pb2.LocalSearchMetaheuristic, metaheuristic)
    limit = float(time_limit) if time_limit is not None else default_time_limit(n)
    params.time_limit.FromMilliseconds(max(1, int(limit * 1000)))
    params.log_search = bool(verbose)
    if solution_limit is not None:
        params.solution_limit = int(solution_limit)
    stall = float(no_improvement) if no_improvement is not None else default_no_improvement(n)
    seen = {"best": None, "at": time.perf_counter(), "solutions": 0, "stalled": False}

    def on_solution():  # stop once `stall` seconds passed without an improving solution
        value, now = routing.CostVar().Min(), time.perf_counter()
        seen["solutions"] += 1
        if seen["best"] is None or value < seen["best"]:
            seen["best"], seen["at"] = value, now
        elif now - seen["at"] >= stall:
            seen["stalled"] = True
            routing.solver().FinishCurrentSearch()

    routing.AddAtSolutionCallback(on_solution)
    t0 = time.perf_counter()
    if verbose:
        search_log_to_stderr(True)
    try:
        sol = routing.SolveWithParameters(params)
    finally:
        if verbose:
            search_log_to_stderr(False)
    elapsed = time.perf_counter() - t0
    status = status_table().get(routing.status(), Status.ERROR)
    if seen["stalled"]:
        termination = "no_improvement"
    elif solution_limit is not None and seen["solutions"] >= solution_limit:
        termination = "solution_limit"
    elif elapsed >= 0.9 * limit or routing.status() == 4:
        termination = "time_limit"
    else:
        termination = {6: "infeasible", 7: "optimal"}.get(routing.status(), "converged")
    if sol is None:
        return Result(Status.NO_SOLUTION if status is not Status.INFEASIBLE else status, termination=termination,
                      message=f"OR-Tools routing status {routing.status()}")
    if status is Status.OPTIMAL:  # trust no proof from a local search on scaled costs
        status = Status.FEASIBLE
    routes = []
    for k in range(m):
        idx = routing.Start(k)
        route = []
        while not routing.IsEnd(idx):
            route.append(manager.IndexToNode(idx))
            idx = sol.Value(routing.NextVar(idx))
        last = manager.IndexToNode(idx)
        if not tp.closed and last != dummy:
            route.append(last)
        routes.append([v for v in route if v != dummy])
    solution = routes[0] if single else routes
    why = {"no_improvement": f"no improvement for {stall:g} s", "solution_limit": f"{solution_limit} solutions",
           "time_limit": f"time limit {limit:g} s"}.get(termination, termination)
    return Result(status, solution=solution, objective=tp.solution_objective(solution), termination=termination,
                  message=f"OR-Tools routing ({metaheuristic}), stopped after {elapsed:.3g} s: {why}; status "
                          f"{routing.status()}", raw=sol)
