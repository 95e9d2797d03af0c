"""The exact methods of :class:`LandmarkSelection`: the weighted sweep (§4) and the combination shortest path (§5)."""

from __future__ import annotations

from solvers import Result, Status

from .combination import combination_shortest_path
from .sweep import sweep_schedule


def sweep(problem, *, time_limit=None, seed=None, threads=None, switch_cost_type1=None,
           switch_cost_type2=None) -> Result:
    """The k = 1 sweep of §4 (type-1/type-2 switches, backtracking trick), O(m²); Theorem 4.1."""
    bad = problem._infeasible("sweep")
    if bad is not None:
        return bad
    tracked, value = sweep_schedule(problem, switch_cost_type1, switch_cost_type2)
    default = switch_cost_type1 is None and switch_cost_type2 is None
    return Result(Status.OPTIMAL if default else Status.FEASIBLE, solution=problem.make_schedule(tracked),
                  bound=value if default else None,
                  message="sweep (Theorem 4.1: optimal)" if default else
                  f"sweep with user switch costs (its own objective {value:.6g})")


def combination(problem, *, time_limit=None, seed=None, threads=None, undesirability=None,
                 undesirability_weight: float = 1.0, threshold: float | None = None, max_changes: int = 1,
                 samples: int = 5) -> Result:
    """Shortest path over selections of k visible landmarks (§5), optional undesirability U."""
    bad = problem._infeasible("combination")
    if bad is not None:
        return bad
    out = combination_shortest_path(problem, undesirability, undesirability_weight, threshold, max_changes,
                                    samples, time_limit)
    if out.tracked is None:
        return Result(Status.NO_SOLUTION, message=out.message)
    exact = undesirability is None and (max_changes >= problem.k or out.general_position)
    return Result(Status.OPTIMAL if exact else Status.FEASIBLE, solution=problem.make_schedule(out.tracked),
                  bound=out.value if exact else None, message=out.message, raw=out)
