r"""A7's reference methods: ``simple`` (the TSP without uncertainty) and ``single-perim`` (the TSP, then
the Thales-circle waypoint before each goal).

``single-perim`` (A7 §V): for the leg ``g_{i-1} → g_i`` the waypoint ``p`` on the perimeter of
radius ``r`` about ``g_i`` where ``(g_{i-1}, p)`` and ``(p, g_i)`` form a right angle — ``p`` lies on
the Thales circle over ``g_{i-1} g_i``, at the angle ``±arccos(r / |g_{i-1} g_i|)`` from the direction
``g_i → g_{i-1}``; one of the two is drawn at random (``seed``).  A leg shorter than ``r`` has no such
point and goes straight.  In a map the point is replaced by the nearest waypoint of ``P_g`` (the
Thales point may lie in an obstacle) and ``g_{i-1}`` by the last vertex of the shortest path.
"""

from __future__ import annotations

import numpy as np

from solvers import Result, Status, TourProblem, solve

__all__ = ["tsp_order", "method_simple", "method_single_perim", "thales_point"]


def tsp_order(problem, tour_method: str = "highs-bc", time_limit=None, seed=None, threads=None):
    """The shortest closed goal order by ``solvers.solve(TourProblem(D), tour_method)``, rotated to
    start at the start goal; ``(order, inner Result)``."""
    n = problem.n
    if n <= 3:
        return [problem.start] + [g for g in range(n) if g != problem.start], None
    r = solve(TourProblem(problem.tour_distances()), tour_method, time_limit=time_limit, seed=seed, threads=threads)
    if not r.status.has_solution:
        return None, r
    order = [int(g) for g in r.solution]
    k = order.index(problem.start)
    return order[k:] + order[:k], r


def method_simple(problem, *, time_limit=None, seed=None, threads=None, tour_method: str = "highs-bc", **options):
    """A7's ``simple``: the TSP through the goals, no waypoints (uncertainty ignored)."""
    if options:
        raise TypeError(f"unknown option(s) for simple: {', '.join(sorted(options))}; it accepts tour_method")
    order, r = tsp_order(problem, tour_method, time_limit, seed, threads)
    if order is None:
        return Result(Status.NO_SOLUTION, message=f"simple: the TSP by {tour_method} ended {r.status.name}", raw=r)
    route = problem.route(order, [None] * problem.n, label="simple")
    return Result(Status.FEASIBLE, solution=route, message=f"simple: TSP by {tour_method}", raw=r,
                  metrics={"order": order})


def thales_point(prev, goal, radius: float, sign: int):
    """The perimeter point ``p`` (radius about ``goal``) with a right angle at ``p`` between
    ``prev → p`` and ``p → goal``; None when ``|prev goal| <= radius``.

    Examples
    --------
    >>> p = thales_point(np.array([0.0, 0.0]), np.array([10.0, 0.0]), 6.0, 1)
    >>> p.round(3).tolist(), round(float(np.dot(p - [0, 0], p - [10, 0])), 9)
    ([6.4, 4.8], 0.0)
    """
    d = np.asarray(prev, dtype=float) - np.asarray(goal, dtype=float)
    D = float(np.hypot(*d))
    if D <= radius:
        return None
    phi = np.arctan2(d[1], d[0]) - sign * np.arccos(radius / D)
    return np.asarray(goal, dtype=float) + radius * np.array([np.cos(phi), np.sin(phi)])


def method_single_perim(problem, *, time_limit=None, seed=None, threads=None, tour_method: str = "highs-bc",
                        snap: bool | None = None, **options):
    """A7's ``single-perim``: the TSP, then a Thales-circle waypoint before each goal (random side);
    ``snap=True`` (always in a map) takes the nearest waypoint of ``P_g`` instead of the exact point."""
    if options:
        raise TypeError(f"unknown option(s) for single-perim: {', '.join(sorted(options))}; "
                        f"it accepts tour_method, snap")
    order, r = tsp_order(problem, tour_method, time_limit, seed, threads)
    if order is None:
        return Result(Status.NO_SOLUTION, message=f"single-perim: the TSP by {tour_method} ended {r.status.name}", raw=r)
    snap = problem.map is not None if snap is None else bool(snap)
    rng = np.random.default_rng(seed)
    radius = problem.perimeter_radius[0]
    seq = order[1:] + order[:1]
    choice, prev = [], problem.goals[order[0]]
    for g in seq:
        goal = problem.goals[g]
        if problem.map is not None:
            prev = problem.leg(prev, goal)[-2]
        p = thales_point(prev, goal, radius, 1 if rng.random() < 0.5 else -1)
        if p is not None and snap:
            w = problem.waypoints[g]
            p = int(np.argmin(np.linalg.norm(w - p, axis=1)))
            prev = w[p]
        elif p is not None:
            prev = p
        else:
            prev = goal
        choice.append(p)
        prev = goal
    route = problem.route(order, choice, label="single-perim")
    return Result(Status.FEASIBLE, solution=route, message=f"single-perim: TSP by {tour_method}, Thales waypoints",
                  raw=r, metrics={"order": order})
