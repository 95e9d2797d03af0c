"""Goal selection: the TSP distance cost (A9) and the four multi-robot assignment strategies (A10).

All functions work on geodesic distance matrices, so the simulator and the
:class:`formulations.MultiRobotAssignment` model share them.

* :func:`open_path_order` — the shortest open path from the robot through all goals (the virtual
  vertex trick of A9 turns it into a closed TSP for LKH; exact Held–Karp when small).
* :func:`greedy_assignment` (Yamauchi: robots in random order take their nearest free goal),
  :func:`iterative_assignment` (BLE: pairs sorted by cost), :func:`hungarian_assignment`
  (``scipy.optimize.linear_sum_assignment``), :func:`fix_assignment` (a robot left without a goal
  takes its closest one).
* :func:`mtsp_routes` — cluster first, route second: SMACOF embedding of the geodesic distances,
  K-means initialised at the robots, the TSP distance cost per cluster, and the fix of empty
  clusters by expected visit times.

References
----------
Faigl, thesis, A9 §III (digest §10) and A10 §III (digest §11).
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.cluster.vq import kmeans2
from scipy.optimize import linear_sum_assignment

from solvers import TourProblem, solve

__all__ = ["open_path_order", "open_path_length", "held_karp_table", "held_karp_path", "greedy_assignment", "iterative_assignment",
           "hungarian_assignment", "fix_assignment", "smacof", "mtsp_routes", "ASSIGNMENT_STRATEGIES",
           "SINGLE_ROBOT_STRATEGIES"]

SINGLE_ROBOT_STRATEGIES = ("greedy", "tsp-cost")
ASSIGNMENT_STRATEGIES = ("greedy", "iterative", "hungarian", "mtsp")

#: open paths through at most this many goals are solved exactly by Held–Karp
EXACT_PATH_LIMIT = 7


def open_path_length(start_dist, goal_dist, order) -> float:
    """Length ``d(s0, s_π1) + Σ d(s_πi, s_πi+1)`` of an open path through the goals in ``order``."""
    order = np.asarray(order, dtype=np.int64)
    if order.size == 0:
        return 0.0
    return float(np.asarray(start_dist)[order[0]] + np.asarray(goal_dist)[order[:-1], order[1:]].sum())


def held_karp_table(start_dist: np.ndarray, goal_dist: np.ndarray):
    """Held–Karp table of open paths from a start: ``dp[mask, j]`` is the shortest path from the start
    through the goals of ``mask`` ending at ``j``; ``parent`` the previous goal (``-1`` at the first).

    Examples
    --------
    >>> dp, _ = held_karp_table(np.array([1.0, 2.0]), np.array([[0, 1.0], [1.0, 0]]))
    >>> dp[0b11].tolist()
    [3.0, 2.0]
    """
    n = start_dist.size
    full = 1 << n
    dp = np.full((full, n), np.inf)
    parent = np.full((full, n), -1, dtype=np.int64)
    bits = 1 << np.arange(n)
    dp[bits, np.arange(n)] = start_dist
    for mask in range(1, full):
        members = np.flatnonzero(mask & bits)
        if members.size < 2:
            continue
        prev = mask ^ bits[members]                    # mask without j, for each j
        cand = dp[prev] + goal_dist[:, members].T     # (k, n): from i to j
        best = np.argmin(cand, axis=1)
        dp[mask, members] = cand[np.arange(members.size), best]
        parent[mask, members] = best
    return dp, parent


def held_karp_path(parent: np.ndarray, mask: int, last: int) -> list[int]:
    """The goal order ending at ``last`` through ``mask``, read from a Held–Karp ``parent`` table."""
    order = []
    j = int(last)
    while j >= 0:
        order.append(j)
        mask, j = mask ^ (1 << j), int(parent[mask, j])
    return order[::-1]


def _held_karp(start_dist: np.ndarray, goal_dist: np.ndarray) -> list[int]:
    dp, parent = held_karp_table(start_dist, goal_dist)
    full = (1 << start_dist.size) - 1
    return held_karp_path(parent, full, int(np.argmin(dp[full])))


def _lkh_open_path(start_dist: np.ndarray, goal_dist: np.ndarray, seed: int | None, runs: int) -> list[int]:
    from elkai import _elkai

    n = start_dist.size
    # LKH works on integers (times its PRECISION, 100): keep every weight below ~2^31 / 100 / n
    top = max(float(np.max(start_dist, initial=0.0)), float(np.max(goal_dist, initial=0.0)), 1e-9)
    scale = min(1000.0, 20000.0 / top)
    d = np.zeros((n + 2, n + 2))
    d[0, 1:n + 1] = d[1:n + 1, 0] = start_dist
    d[1:n + 1, 1:n + 1] = goal_dist
    d = np.rint(d * scale)
    omega = float((n + 1) * d.max() + 1.0)        # longer than any path through the goals
    d[n + 1, 1:n + 1] = d[1:n + 1, n + 1] = omega     # the virtual vertex s_inf
    d[n + 1, 0] = d[0, n + 1] = 0.0
    np.fill_diagonal(d, 0.0)
    d = np.maximum(d, d.T)
    rows = "\n".join(" ".join(str(int(v)) for v in row) for row in d)
    problem = (f"TYPE : TSP\nDIMENSION : {n + 2}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
               f"EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n{rows}\n")
    params = f"RUNS = {runs}\nSEED = {1 if seed is None else int(seed) + 1}\nPROBLEM_FILE = :stdin:\n"
    tour = [t - 1 for t in _elkai.solve_problem(params, problem)]
    k = tour.index(0)
    tour = tour[k:] + tour[:k]
    if tour[1] == n + 1:          # walk away from the virtual vertex
        tour = [0] + tour[1:][::-1]
    return [t - 1 for t in tour[1:] if t != n + 1]


def open_path_order(start_dist, goal_dist, *, seed: int | None = None, tour_method: str = "auto",
                    runs: int = 1) -> list[int]:
    """The order of the goals on a shortest open path from the robot through all of them.

    Parameters
    ----------
    start_dist : array_like, shape (n,)
        ``d(s0, s_i)`` from the robot to each goal.
    goal_dist : array_like, shape (n, n)
        ``d(s_i, s_j)`` between goals (symmetric).
    seed : int, optional
        LKH's seed.
    tour_method : str
        ``"auto"``: exact Held–Karp up to ``EXACT_PATH_LIMIT`` goals, LKH (elkai) with the virtual
        vertex ``s_∞`` above; ``"exact"`` or ``"lkh"`` to force one; any other name is passed to
        ``solvers.solve(TourProblem(..., closed=False, start=0), tour_method)``.
    runs : int
        LKH runs.

    Examples
    --------
    >>> goal = np.array([[0, 1, 2], [1, 0, 1], [2, 1, 0]], dtype=float)
    >>> open_path_order([2.0, 1.5, 1.0], goal)     # from the robot near goal 2: 2, 1, 0
    [2, 1, 0]
    """
    s = np.asarray(start_dist, dtype=float).ravel()
    g = np.asarray(goal_dist, dtype=float)
    n = s.size
    if n <= 1:
        return list(range(n))
    if tour_method == "exact" or (tour_method == "auto" and n <= EXACT_PATH_LIMIT):
        return _held_karp(s, g)
    if tour_method in ("auto", "lkh"):
        return _lkh_open_path(s, g, seed, runs)

    full = np.zeros((n + 1, n + 1))
    full[0, 1:] = full[1:, 0] = s
    full[1:, 1:] = g
    res = solve(TourProblem(full, closed=False, start=0), tour_method, seed=seed)
    order = [int(v) for v in res.solution]
    k = order.index(0)
    order = order[k:] + order[:k]
    return [v - 1 for v in order[1:]]


def greedy_assignment(cost: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Yamauchi's greedy: robots in a random order each take their nearest unassigned goal.

    Returns the goal index per robot (``-1`` where none is left).

    Examples
    --------
    >>> greedy_assignment(np.array([[1.0, 2.0], [1.5, 9.0]]), np.random.default_rng(0)).tolist()
    [0, 1]
    """
    m, n = cost.shape
    out = np.full(m, -1, dtype=np.int64)
    free = np.ones(n, dtype=bool)
    for r in rng.permutation(m):
        row = np.where(free, cost[r], np.inf)
        if free.any() and np.isfinite(row).any():
            out[r] = int(np.argmin(row))
            free[out[r]] = False
    return out


def iterative_assignment(cost: np.ndarray) -> np.ndarray:
    """BLE's iterative assignment: walk all (robot, goal) pairs by increasing cost, assigning an unused
    goal to a robot without one.

    Examples
    --------
    >>> iterative_assignment(np.array([[1.0, 2.0], [1.5, 9.0]])).tolist()
    [0, 1]
    """
    m, n = cost.shape
    out = np.full(m, -1, dtype=np.int64)
    used = np.zeros(n, dtype=bool)
    order = np.argsort(cost, axis=None, kind="stable")
    for flat in order:
        r, g = divmod(int(flat), n)
        if not np.isfinite(cost[r, g]):
            break
        if out[r] < 0 and not used[g]:
            out[r] = g
            used[g] = True
    return out


def hungarian_assignment(cost: np.ndarray) -> np.ndarray:
    """The optimal (min-sum) assignment of distinct goals to robots (``linear_sum_assignment``);
    with fewer goals than robots some robots get ``-1``.

    Examples
    --------
    >>> hungarian_assignment(np.array([[1.0, 2.0], [1.5, 9.0]])).tolist()
    [1, 0]
    """
    m, n = cost.shape
    out = np.full(m, -1, dtype=np.int64)
    if n == 0:
        return out
    big = np.nanmax(np.where(np.isfinite(cost), cost, np.nan), initial=0.0) * (m + n) + 1.0
    rows, cols = linear_sum_assignment(np.where(np.isfinite(cost), cost, big))
    ok = np.isfinite(cost[rows, cols])
    out[rows[ok]] = cols[ok]
    return out


def fix_assignment(cost: np.ndarray, assignment: np.ndarray) -> np.ndarray:
    """A robot left without a goal takes its closest reachable goal (A10's ``fix_assignment``)."""
    out = assignment.copy()
    for r in np.flatnonzero(out < 0):
        if cost.shape[1] and np.isfinite(cost[r]).any():
            out[r] = int(np.argmin(cost[r]))
    return out


def smacof(D: np.ndarray, dim: int = 2, iterations: int = 100, tol: float = 1e-6) -> np.ndarray:
    """Metric multidimensional scaling of a distance matrix by SMACOF (Guttman transforms),
    started from classical (Torgerson) scaling; deterministic.

    Examples
    --------
    >>> P = np.array([[0, 0], [3, 0], [0, 4]], dtype=float)
    >>> D = np.linalg.norm(P[:, None] - P[None], axis=2)
    >>> X = smacof(D)
    >>> bool(np.allclose(np.linalg.norm(X[:, None] - X[None], axis=2), D, atol=1e-3))
    True
    """
    D = np.asarray(D, dtype=float)
    n = D.shape[0]
    if n == 1:
        return np.zeros((1, dim))
    J = np.eye(n) - 1.0 / n
    B = -0.5 * J @ (D ** 2) @ J
    w, V = np.linalg.eigh(B)
    top = np.argsort(w)[::-1][:dim]
    X = V[:, top] * np.sqrt(np.maximum(w[top], 0.0))
    X = X * np.where(np.abs(X).sum(axis=0) > 0, np.sign(X[np.argmax(np.abs(X), axis=0), range(dim)]), 1.0)
    stress = np.inf
    for _ in range(iterations):
        E = np.linalg.norm(X[:, None, :] - X[None, :, :], axis=2)
        with np.errstate(divide="ignore", invalid="ignore"):
            Bx = np.where(E > 1e-12, -D / E, 0.0)
        np.fill_diagonal(Bx, 0.0)
        np.fill_diagonal(Bx, -Bx.sum(axis=1))
        X = Bx @ X / n
        E = np.linalg.norm(X[:, None, :] - X[None, :, :], axis=2)
        new = float(((E - D) ** 2).sum()) / 2
        if stress - new < tol * max(stress if np.isfinite(stress) else new, 1e-12):
            break
        stress = new
    return X


def _finite(D: np.ndarray) -> np.ndarray:
    fin = np.isfinite(D)
    if fin.all():
        return D
    return np.where(fin, D, 2.0 * np.max(D[fin], initial=1.0))


def mtsp_routes(robot_goal: np.ndarray, goal_goal: np.ndarray, robot_robot: np.ndarray | None = None, *,
                seed: int | None = None, tour_method: str = "auto", fix_empty: bool = True) -> list[list[int]]:
    """A10's MTSP assignment: one open route of goals per robot, cluster first, route second.

    1. Embed the robots and goals by SMACOF of their geodesic distances; run K-means on the goals
       with the centroids initialised at the robots, so cluster ``C_i`` belongs to robot ``r_i``.
    2. For each ``⟨C_i, r_i⟩`` solve the open-path TSP (the TSP distance cost of A9).
    3. The first goal of each route is that robot's goal.
    4. Robots with empty clusters (when ``fix_empty``): sort the goals by expected visit time (the
       path length along their robot's route) and give the latest ones, in order, to the idle robots
       (a goal is taken from a route that keeps at least one goal).

    Returns the routes as lists of goal indices (a robot's list may be empty).

    Examples
    --------
    >>> rg = np.array([[1.0, 2.0, 9.0], [9.0, 8.0, 1.0]])
    >>> gg = np.array([[0, 1, 8], [1, 0, 7], [8, 7, 0]], dtype=float)
    >>> mtsp_routes(rg, gg, np.array([[0, 10.0], [10.0, 0]]), seed=0)
    [[0, 1], [2]]
    """
    robot_goal = np.asarray(robot_goal, dtype=float)
    goal_goal = np.asarray(goal_goal, dtype=float)
    m, n = robot_goal.shape
    if n == 0:
        return [[] for _ in range(m)]
    if robot_robot is None:  # triangle-inequality estimate through the closest goal
        robot_robot = np.min(robot_goal[:, None, :] + robot_goal[None, :, :], axis=2)
        np.fill_diagonal(robot_robot, 0.0)
    full = np.block([[np.asarray(robot_robot, dtype=float), robot_goal], [robot_goal.T, goal_goal]])
    X = smacof(_finite(full))
    init = X[:m].copy()
    if m > 1 and np.unique(np.round(init, 9), axis=0).shape[0] < m:  # robots at one place: spread
        rng = np.random.default_rng(seed)
        init = init + rng.normal(scale=1e-3 * (np.ptp(X, axis=0).max() + 1.0), size=init.shape)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if m == 1:
            labels = np.zeros(n, dtype=np.int64)
        else:
            _, labels = kmeans2(X[m:], init, minit="matrix", iter=20)
    routes = []
    for r in range(m):
        members = np.flatnonzero(labels == r)
        members = members[np.isfinite(robot_goal[r, members])]
        if members.size == 0:
            routes.append([])
            continue
        order = open_path_order(robot_goal[r, members], goal_goal[np.ix_(members, members)], seed=seed,
                                tour_method=tour_method)
        routes.append([int(members[i]) for i in order])
    # goals no robot could reach from its cluster go to the closest robot that reaches them
    placed = {g for route in routes for g in route}
    for g in range(n):
        if g not in placed and np.isfinite(robot_goal[:, g]).any():
            routes[int(np.argmin(robot_goal[:, g]))].append(g)
    if fix_empty:
        idle = [r for r in range(m) if not routes[r]]
        if idle:
            visits = []
            for r, route in enumerate(routes):
                t = 0.0
                prev = None
                for g in route:
                    t += robot_goal[r, g] if prev is None else goal_goal[prev, g]
                    visits.append((t, r, g))
                    prev = g
            visits.sort(key=lambda v: -v[0])
            for t, owner, g in visits:
                if not idle:
                    break
                if len(routes[owner]) <= 1:
                    continue
                r = idle[0]
                if not np.isfinite(robot_goal[r, g]):
                    continue
                idle.pop(0)
                routes[owner].remove(g)
                routes[r].append(g)
    return routes
