"""The interval GREEDY of seed 000 §4 (optimal by theorem on uniform window instances)."""

from __future__ import annotations

from solvers import Result, Status

from .solution import GOAL, ORIGIN, DisjointPathsSolution


def solution_from_chains(problem, chains) -> DisjointPathsSolution:
    paths = tuple((ORIGIN, *map(int, ch), GOAL) for ch in chains)
    return DisjointPathsSolution(paths, problem.windows.schedule(chains))


def greedy(problem, *, time_limit=None, seed=None, threads=None) -> Result:
    """The paper's GREEDY (§3), optimal for the uniform LSP on window intervals (Theorem 3.1)."""
    chains = problem.windows.greedy(problem.k)
    if chains is None:
        return Result(Status.INFEASIBLE, certificate=problem.infeasibility_certificate(),
                      message="GREEDY: fewer than k landmarks visible somewhere on the path")
    sol = problem._solution_from_chains(chains)
    objective = float(sum(problem.window_weights[j] for ch in chains for j in ch))
    return Result(Status.OPTIMAL, solution=sol, bound=objective, message="GREEDY (Theorem 3.1: optimal)")
