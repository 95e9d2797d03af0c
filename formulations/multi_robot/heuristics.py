"""The paper's assignment strategies as methods (A10 §III): greedy, iterative and Hungarian rounds,
cluster-first route-second mTSP, and OR-Tools routing."""

from __future__ import annotations

import numpy as np

from solvers import Result, Status, solve

from ..exploration.strategies import greedy_assignment, hungarian_assignment, iterative_assignment, mtsp_routes


def rounds(problem, assign, rng=None):
    """Repeat an assignment strategy from the robots' latest goals until every goal is assigned."""
    D = problem.distances
    ends = list(problem.robots)
    remaining = list(problem.goals)
    routes: list[list[int]] = [[] for _ in range(problem.m)]
    while remaining:
        cost = D[np.ix_(ends, remaining)]
        a = assign(cost) if rng is None else assign(cost, rng)
        if (a < 0).all():
            return None
        taken = []
        for r in np.flatnonzero(a >= 0):
            g = remaining[int(a[r])]
            routes[r].append(g)
            ends[r] = g
            taken.append(g)
        remaining = [g for g in remaining if g not in taken]
    return routes


def greedy(problem, *, time_limit=None, seed=None, threads=None):
    """Yamauchi's greedy assignment (robots in random order), repeated round after round."""
    rng = np.random.default_rng(seed)
    return problem._result(problem._rounds(greedy_assignment, rng), "greedy rounds")


def iterative(problem, *, time_limit=None, seed=None, threads=None):
    """BLE's iterative assignment (pairs by increasing cost), repeated round after round."""
    return problem._result(problem._rounds(iterative_assignment), "iterative rounds")


def hungarian(problem, *, time_limit=None, seed=None, threads=None):
    """The Hungarian method (min-sum assignment), repeated round after round."""
    return problem._result(problem._rounds(hungarian_assignment), "hungarian rounds")


def mtsp(problem, *, time_limit=None, seed=None, threads=None, tour_method: str = "auto"):
    """A10's cluster-first route-second MTSP assignment (open routes)."""
    RG, GG, _ = problem._blocks()
    R = np.asarray(problem.robots)
    RR = problem.distances[np.ix_(R, R)]
    routes = mtsp_routes(RG, GG, RR, seed=seed, tour_method=tour_method)
    return problem._result([[problem.goals[g] for g in r] for r in routes], "mtsp (SMACOF + K-means + TSP)")


def ortools(problem, *, time_limit=None, seed=None, threads=None, verbose: bool = False, **options):
    """OR-Tools routing on the :class:`TourProblem` compile (a global span cost for min-max).

    Registered on the model so that ``"ortools"`` means routing here, not OR-Tools' MILP
    back-end on the :class:`LinearProgram` compile (``"ortools:SCIP"`` still reaches that one).
    """
    tp, decode = problem._compile_tour()
    r = solve(tp, "ortools", time_limit=time_limit, seed=seed, threads=threads, verbose=verbose, **options)
    if not r.status.has_solution:
        return Result(r.status, message=r.message)
    return Result(Status.FEASIBLE, solution=decode(r.solution), message=r.message, raw=r.raw)
