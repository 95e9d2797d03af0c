"""The iterated inter-route local search method (``"local-search"``) on top of :class:`solvers.tours.routes.RouteSearch`."""

from __future__ import annotations

import numpy as np

from solvers import Result, Status, TourProblem, VerificationError, solve
from solvers.tours import two_opt
from solvers.tours.routes import RouteSearch


def local_search(problem, *, time_limit=None, seed=None, threads=None, start: str | None = None,
                  start_share: float = 0.5, perturbations: int | None = None, stall: int | None = None,
                  threshold: float = 0.03):
    """Iterated inter-route local search from the routes of ``start`` (default ``"ortools"`` when
    installed, else ``"iterative"``).

    Neighbourhoods between two routes: *relocate* / *or-opt* (a segment of 1–3 goals, either
    direction, to its best position in the other route), *exchange* (swap one goal of each route,
    both at their best insertion positions) and *2-opt\\** (swap the route tails; open or closed
    routes as the model defines).  After each accepted move both routes get intra-route 2-opt and
    Or-opt.  Min-max accepts a move when the pair's (longest route, sum) drops lexicographically
    (the longest route never grows; plateaus are crossed by the sum); min-sum when the pair gets
    shorter.  Then, while time remains, *ruin and recreate* (seeded: the goals nearest a random
    goal, or part of the longest route, reinserted min-max-aware) followed by the local search,
    keeping the best routes (iterated local search).  The result is never worse than the start;
    min-max stops early at the lower bound, which proves optimality.

    Parameters
    ----------
    start : str, optional
        Method giving the first routes; ``"ortools"`` gets ``start_share`` of ``time_limit``.
        Default (OR-Tools installed): a portfolio — the search from the iterative rounds for at
        most 15 ruin-and-recreate rounds and 30 % of the time (done if it reaches the lower
        bound), then OR-Tools for 25 % and the search from the better of the two for the rest.
    perturbations : int, optional
        Most ruin-and-recreate rounds (default: unlimited with a ``time_limit``, else 50).
    stall : int, optional
        Stop after this many rounds without improvement (default ``max(100, 10 n)``).
    threshold : float
        Record-to-record acceptance: the search moves on from a new local optimum within this
        relative distance of the best objective (0: always restart from the best routes).

    References
    ----------
    Savelsbergh, "The vehicle routing problem with time windows: minimizing route duration",
    ORSA J. Computing 4 (1992) (relocate, exchange, 2-opt* between routes); Taillard et al.,
    "A tabu search heuristic for the VRP with soft time windows", Transp. Sci. 31 (1997)
    (CROSS exchange); Schrimpf et al., "Record breaking optimization results using the ruin and
    recreate principle", J. Comput. Phys. 159 (2000); the model: thesis A10 §III (digest §11).
    """
    import importlib.util
    import time

    t0 = time.perf_counter()

    deadline = None if time_limit is None else t0 + time_limit
    portfolio = start is None and importlib.util.find_spec("ortools") is not None and TourProblem in problem.forms()
    if start is None:
        start = "ortools" if portfolio else "iterative"
    if perturbations is None:
        perturbations = 50 if deadline is None else 10 ** 9
    stall = max(100, 10 * problem.n) if stall is None else int(stall)
    lb = problem.lower_bound() if problem.objective == "minmax" else None
    rng = np.random.default_rng(seed)
    search = None
    starts, found, rounds = [], [], 0

    def ils(routes, until, budget):
        nonlocal search, rounds
        if search is None:
            search = RouteSearch(problem.distances, problem.robots, problem.closed, problem.objective == "minmax", float(problem.route_lengths(routes).max(initial=0.0)))
        out, _, done = search.iterated(routes, until, rng, budget, stall, stop_at=lb, threshold=float(threshold))
        rounds += done
        found.append(out)
        return out

    def key(routes):
        return search.key(problem.route_lengths(routes))

    if portfolio:   # phase 1: from the (instant) iterative rounds, for 30 % of the time
        first = solve(problem, "iterative")
        if first.status.has_solution:
            starts.append(("iterative", first.objective))
            r1 = ils([list(r) for r in first.solution.routes],
                     None if deadline is None else t0 + 0.3 * time_limit, min(15, max(1, int(perturbations) // 2)))
            if lb is not None and key(r1)[0] <= lb + search.tol:
                return problem._result(r1, f"local-search from 'iterative' ({first.objective:.6g}), "
                                        f"{rounds} ruin-and-recreate rounds: at the lower bound")
    if start == "ortools":
        share = None if time_limit is None else max((0.25 if portfolio else start_share) * time_limit, 0.1)

        try:
            first = solve(problem, "ortools", seed=seed, time_limit=share if share is not None else max(1.0, problem.n / 25))
        except VerificationError:     # routing's penalised legs: some goal has no path
            first = Result(Status.NO_SOLUTION, message="ortools: no routes with a path for every leg")
    else:
        first = solve(problem, start, seed=seed)
    if not first.status.has_solution and start != "iterative":  # e.g. no routing solution in time
        start, first = "iterative", solve(problem, "iterative")
    if not first.status.has_solution and not found:
        return Result(first.status, message=f"local-search: start {start!r} gave {first.status.name}")
    if first.status.has_solution:
        routes = [list(r) for r in first.solution.routes]
        starts.append((start, first.objective))
        if search is not None and found and search.better(key(found[-1]), key(routes)):
            routes = found[-1]          # phase 2 continues from the better of the two
        ils(routes, deadline, int(perturbations))
        found.append(routes)
    best = min(found, key=lambda r: key(r))                   # never worse than any start
    names = " and ".join(f"{n!r} ({v:.6g})" for n, v in starts)
    return problem._result(best, f"local-search from {names}, {rounds} ruin-and-recreate rounds")


def polish_route(problem, r: int, route: list[int]) -> list[int]:

    if len(route) < 3:
        return route
    s = problem.robots[r]
    nodes = [s, *route]
    d = problem.distances[np.ix_(nodes, nodes)]
    fin = np.isfinite(d)
    big = 10.0 * (d[fin].sum() + 1.0)
    d = np.where(fin, d, big)
    if not problem.closed:  # an end node: 0 to the start, `big` to every goal (so it sits beside the start)
        k = len(nodes)
        e = np.full((k + 1, k + 1), big)
        e[:k, :k] = d
        e[k, 0] = e[0, k] = 0.0
        e[k, k] = 0.0
        d = e
    order = two_opt(d, list(range(d.shape[0])))
    i = order.index(0)
    order = order[i:] + order[:i]
    if not problem.closed:
        if order[1] == len(nodes):
            order = [0] + order[1:][::-1]
        order = [v for v in order if v != len(nodes)]
    new = [nodes[v] for v in order[1:]]
    old_len = problem.route_lengths(problem._single(r, route))[r]
    return new if problem.route_lengths(problem._single(r, new))[r] < old_len - 1e-12 else route


def single(problem, r: int, route):
    routes = [[] for _ in range(problem.m)]
    routes[r] = route
    return routes


def relocate(problem, routes: list[list[int]], deadline) -> list[list[int]]:
    """Move single goals between routes (best insertion, then 2-opt of both routes) while it pays.

    Min-sum: accept a move that shortens the two routes together.  Min-max: accept a move out of
    a longest route that leaves both routes shorter than it was; the longest route never grows.
    At most ``100 (n + 1)`` moves.
    """
    import time

    D = problem.distances
    minmax = problem.objective == "minmax"
    lengths = problem.route_lengths(routes)
    tol = 1e-9 * max(1.0, float(lengths.max(initial=0.0)))

    def nodes(k):
        s = problem.robots[k]
        return np.asarray([s, *routes[k]] + ([s] if problem.closed else []), dtype=np.int64)

    improved = True
    moves = 0
    while improved and moves < 100 * (problem.n + 1) and (deadline is None or time.perf_counter() < deadline):
        improved = False
        moves += 1
        top = float(lengths.max())
        for L in np.argsort(-lengths, kind="stable"):
            if not routes[L]:
                continue
            sL = nodes(L)
            g = sL[1:1 + len(routes[L])]
            prev = sL[:len(g)]
            nxt = sL[2:2 + len(g)]
            drop = D[prev, g].copy()
            if nxt.size:
                drop[:nxt.size] += D[g[:nxt.size], nxt] - D[prev[:nxt.size], nxt]
            new_L = lengths[L] - drop
            ok = np.zeros((len(g), problem.m), dtype=bool)
            score = np.full((len(g), problem.m), np.inf)
            where = np.zeros((len(g), problem.m), dtype=np.int64)
            for k in range(problem.m):
                if k == L:
                    continue
                sk = nodes(k)
                a, b = sk[:-1], sk[1:]
                add = D[np.ix_(a, g)].T + D[np.ix_(g, b)] - D[a, b][None, :]       # (len g, positions)
                if not problem.closed:                                                # or at the end
                    add = np.hstack([add, D[sk[-1], g][:, None]]) if add.size else D[sk[-1], g][:, None]
                pos = np.argmin(add, axis=1)
                new_k = lengths[k] + add[np.arange(len(g)), pos]
                where[:, k] = pos
                if minmax:
                    pair = max(lengths[L], lengths[k])
                    ok[:, k] = (np.maximum(new_L, new_k) < pair - tol) & (pair >= top - tol)
                    score[:, k] = np.maximum(new_L, new_k)
                else:
                    ok[:, k] = new_L + new_k < lengths[L] + lengths[k] - tol
                    score[:, k] = new_L + new_k - lengths[L] - lengths[k]
            if ok.any():
                i = int(np.flatnonzero(ok.any(axis=1))[0])       # first goal along the route that can move
                k = int(np.argmin(np.where(ok[i], score[i], np.inf)))  # to the route where it helps most
                goal, at = int(g[i]), int(where[i, k])
                without = [v for v in routes[L] if v != goal]
                routes[L] = problem._polish_route(L, without)
                routes[k] = problem._polish_route(k, routes[k][:at] + [goal] + routes[k][at:])
                lengths = problem.route_lengths(routes)
                improved = True
            if improved:
                break
    return routes
