"""Multi-robot goal assignment as a multiple TSP: one replanning snapshot of a team exploration.

Given robots at start nodes, goal candidates and their (geodesic) distances, find one route per
robot so that every goal is visited by exactly one robot, minimising the longest route
(``"minmax"``, A10's exploration-time proxy ``L = max_i l_i``) or the sum (``"minsum"``).  Routes
are open (a robot stays at its last goal) or, for the mTSP benchmarks, closed (back to the start;
all robots at one depot).

.. math::

    \\min\\; \\max_r \\Big( d(s_r, g_{r,1}) + \\sum_k d(g_{r,k}, g_{r,k+1}) \\;[+\\, d(g_{r,\\mathrm{last}}, s_r)] \\Big)

The exact method is a MILP compiled to :class:`solvers.LinearProgram` (any MILP back-end): start
arcs ``s[r,g]``, goal arcs ``x[g,h]``, end arcs ``e[r,g]``, ownership ``a[r,g]``, Miller–Tucker–
Zemlin orders ``u[g]`` (subtour elimination) and, for min-max, arrival times ``t[g]`` with a
big-M equal to the longest route of a heuristic solution (a valid upper bound on the optimum).
The paper's assignment strategies are heuristics on the same model: ``"greedy"``, ``"iterative"``
and ``"hungarian"`` are applied round after round from the robots' latest goals until every goal
is assigned (the assignment a team would repeat if the map did not change), and ``"mtsp"`` is A10's
cluster-first route-second method.  ``"ortools"`` (routing with a global span cost) and the other
tour back-ends solve the :class:`solvers.TourProblem` compile.  ``"local-search"`` is an iterated
inter-route local search (relocate / or-opt, exchange, 2-opt*, intra-route 2-opt / Or-opt,
ruin-and-recreate) from the iterative rounds and OR-Tools.

References
----------
Faigl, thesis, A10 §III (digest §11); LKH-3 mTSP benchmark (best-known values in
``../shared/instances/known_values.csv``, ``dataset = mtsp``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from solvers import LinearProgram, Model, Result, Status, TourProblem, Verdict, method
from solvers.result import relative_gap

from .exploration.strategies import (greedy_assignment, held_karp_path, held_karp_table,
                                     hungarian_assignment, iterative_assignment, mtsp_routes)

#: the exact subset dynamic programme takes snapshots of at most this many goals
SUBSET_DP_LIMIT = 13

__all__ = ["MultiRobotAssignment", "TeamRoutes", "read_tsplib_coordinates", "mtsp_known_values"]

OBJECTIVES = ("minmax", "minsum")


@dataclass(frozen=True)
class TeamRoutes:
    """One route of goal nodes per robot.

    Attributes
    ----------
    routes : tuple of tuple of int
        ``routes[r]`` is the ordered goal nodes of robot ``r`` (may be empty).
    starts : tuple of int
        The start node of each robot.
    closed : bool
        True when routes return to their start.
    coordinates : ndarray, optional
        Node coordinates, for plotting.
    """

    routes: tuple
    starts: tuple
    closed: bool = False
    coordinates: np.ndarray | None = None

    @property
    def first_goals(self) -> tuple:
        """The goal each robot heads to now (``None`` for an empty route): the assignment."""
        return tuple(r[0] if r else None for r in self.routes)

    def plot(self, ax=None):
        """Draw the routes (needs coordinates); returns the axes."""
        import matplotlib.pyplot as plt

        ax = ax or plt.gca()
        if self.coordinates is None:
            ax.set_title("no coordinates to draw")
            return ax
        P = np.asarray(self.coordinates, dtype=float)
        for r, (s, route) in enumerate(zip(self.starts, self.routes)):
            seq = [s, *route] + ([s] if self.closed and route else [])
            ax.plot(P[seq, 0], P[seq, 1], "-o", ms=3, lw=1.2, label=f"robot {r + 1}")
            ax.plot(P[s, 0], P[s, 1], "ks", ms=6)
        ax.set_aspect("equal")
        return ax


@dataclass(frozen=True, eq=False)
class MultiRobotAssignment(Model):
    """Assign goals to robots as open (or closed) routes, minimising the longest or the total length.

    Parameters
    ----------
    distances : array_like, shape (N, N)
        Non-negative distances between all nodes; ``inf`` marks a pair with no path.
    robots : sequence of int
        Start node of each robot (repeat a node for robots at one depot).
    goals : sequence of int
        Goal nodes (distinct, none of them a start).
    objective : {"minmax", "minsum"}
        Minimise the longest route (A10) or the sum of the routes.
    closed : bool
        Routes return to their start (the mTSP benchmarks); default open, as in exploration.
    coordinates : array_like, shape (N, 2), optional
        For plotting.
    name : str
        Label for tables.

    Examples
    --------
    >>> P = np.array([[0, 0], [10, 0], [1, 0], [2, 0], [9, 0], [8, 0]], dtype=float)
    >>> D = np.abs(P[:, None, 0] - P[None, :, 0])
    >>> p = MultiRobotAssignment(D, robots=[0, 1], goals=[2, 3, 4, 5])
    >>> r = p.solve("highs")
    >>> r.status.name, r.objective, r.solution.routes
    ('OPTIMAL', 2.0, ((2, 3), (4, 5)))
    >>> p.solve("hungarian").objective
    2.0
    """

    distances: np.ndarray
    robots: tuple
    goals: tuple
    objective: str = "minmax"
    closed: bool = False
    coordinates: np.ndarray | None = None
    name: str = ""

    def __post_init__(self) -> None:
        d = np.array(self.distances, dtype=float)
        if d.ndim != 2 or d.shape[0] != d.shape[1]:
            raise ValueError(f"distances must be a square matrix, got shape {d.shape}")
        N = d.shape[0]
        if np.isnan(d).any():
            i, j = np.argwhere(np.isnan(d))[0]
            raise ValueError(f"distances[{i}, {j}] is NaN")
        if (d < 0).any():
            i, j = np.argwhere(d < 0)[0]
            raise ValueError(f"distances[{i}, {j}] = {d[i, j]} is negative")
        np.fill_diagonal(d, 0.0)
        d.setflags(write=False)
        robots = tuple(int(v) for v in np.atleast_1d(self.robots))
        goals = tuple(int(v) for v in np.atleast_1d(self.goals))
        if not robots:
            raise ValueError("robots: at least one robot is needed, got zero robots")
        for name, seq in (("robots", robots), ("goals", goals)):
            bad = [v for v in seq if not 0 <= v < N]
            if bad:
                raise ValueError(f"{name}: node {bad[0]} is not in 0..{N - 1}")
        if len(set(goals)) != len(goals):
            raise ValueError(f"goals must be distinct, got {list(goals)}")
        clash = set(goals) & set(robots)
        if clash:
            raise ValueError(f"goals: node {min(clash)} is also a robot's start")
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {self.objective!r}")
        if self.coordinates is not None:
            c = np.asarray(self.coordinates, dtype=float)
            if c.shape != (N, 2):
                raise ValueError(f"coordinates must have shape ({N}, 2), got {c.shape}")
            object.__setattr__(self, "coordinates", c)
        object.__setattr__(self, "distances", d)
        object.__setattr__(self, "robots", robots)
        object.__setattr__(self, "goals", goals)
        object.__setattr__(self, "closed", bool(self.closed))

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_snapshot(cls, snapshot, objective: str = "minmax", name: str = "") -> "MultiRobotAssignment":
        """The model of one replanning decision recorded by ``explore(..., record_snapshots=True)``:
        nodes ``0..m-1`` are the robots, ``m..m+n-1`` the goal candidates."""
        m, n = snapshot.robot_goal.shape
        D = np.block([[snapshot.robot_robot, snapshot.robot_goal], [snapshot.robot_goal.T, snapshot.goal_goal]])
        cells = np.vstack([snapshot.robot_cells, snapshot.goal_cells]).astype(float)
        coords = np.stack([cells[:, 1], -cells[:, 0]], axis=1)
        return cls(D, tuple(range(m)), tuple(range(m, m + n)), objective, False, coords,
                   name or f"step{snapshot.step}-m{m}-n{n}")

    @classmethod
    def with_depot(cls, coordinates=None, salesmen: int = 2, depot: int = 0, objective: str = "minmax",
                   distances=None, name: str = "") -> "MultiRobotAssignment":
        """The mTSP: ``salesmen`` closed routes from one ``depot`` through every other node (Euclidean
        distances of ``coordinates``, unrounded, unless ``distances`` is given)."""
        if salesmen < 1:
            raise ValueError(f"salesmen must be >= 1, got {salesmen}")
        if distances is None:
            P = np.asarray(coordinates, dtype=float)
            distances = np.linalg.norm(P[:, None, :] - P[None, :, :], axis=2)
        N = np.asarray(distances).shape[0]
        goals = tuple(v for v in range(N) if v != depot)
        return cls(distances, (int(depot),) * int(salesmen), goals, objective, True, coordinates, name)

    @classmethod
    def from_tsplib(cls, path, salesmen: int, objective: str = "minmax") -> "MultiRobotAssignment":
        """The mTSP benchmark of a TSPLIB ``EUC_2D`` file: depot = node 1, unrounded distances."""
        name, P = read_tsplib_coordinates(path)
        return cls.with_depot(P, salesmen, 0, objective, name=f"{name}-m{salesmen}")

    # ------------------------------------------------------------------ data views
    @property
    def m(self) -> int:
        """Number of robots."""
        return len(self.robots)

    @property
    def n(self) -> int:
        """Number of goals."""
        return len(self.goals)

    def _blocks(self):
        R, G = np.asarray(self.robots), np.asarray(self.goals)
        D = self.distances
        RG = D[np.ix_(R, G)]
        GG = D[np.ix_(G, G)]
        GR = D[np.ix_(G, R)].T if self.closed else np.zeros_like(RG)
        return RG, GG, GR

    def route_lengths(self, routes) -> np.ndarray:
        """Length of each robot's route (``inf`` if a leg has no path)."""
        D = self.distances
        out = np.zeros(self.m)
        for r, route in enumerate(routes):
            seq = [self.robots[r], *route]
            if self.closed and route:
                seq.append(self.robots[r])
            s = np.asarray(seq, dtype=np.int64)
            out[r] = float(D[s[:-1], s[1:]].sum()) if s.size > 1 else 0.0
        return out

    def lower_bound(self) -> float:
        """A bound every solution respects: for min-max the farthest goal from its nearest robot
        (``2 · max_i d(depot, i)`` for the symmetric mTSP), for min-sum the sum over goals of the
        cheapest arc into each goal."""
        RG, GG, GR = self._blocks()
        if self.n == 0:
            return 0.0
        if self.objective == "minmax":
            return float(np.max(np.min(RG + GR, axis=0)))
        into = np.minimum(RG.min(axis=0), np.where(np.eye(self.n, dtype=bool), np.inf, GG).min(axis=0)
                          if self.n > 1 else np.inf)
        return float(into.sum())

    def _solution(self, routes) -> TeamRoutes:
        return TeamRoutes(tuple(tuple(int(g) for g in r) for r in routes), self.robots, self.closed,
                          self.coordinates)

    # ------------------------------------------------------------------ the model contract
    def forms(self):
        """``LinearProgram`` (the exact MILP); ``TourProblem`` when the nodes are exactly the robots
        and the goals (so every tour back-end applies)."""
        nodes = set(self.robots) | set(self.goals)
        if nodes == set(range(self.distances.shape[0])) and (
                len(set(self.robots)) == self.m or len(set(self.robots)) == 1):
            return (LinearProgram, TourProblem)
        return (LinearProgram,)

    def compile(self, form):
        """Compile to the MILP (``LinearProgram``) or to the mTSP (``TourProblem``)."""
        if form is TourProblem:
            return self._compile_tour()
        if form is not LinearProgram:
            raise TypeError(f"MultiRobotAssignment compiles to LinearProgram or TourProblem, not {form}")
        return self._compile_milp()

    def _compile_tour(self):
        D = self.distances.copy()
        fin = np.isfinite(D)
        D[~fin] = 10.0 * (D[fin].sum() + 1.0)
        tp = TourProblem(D, closed=self.closed, salesmen=self.m, depots=list(self.robots),
                         minmax=self.objective == "minmax")
        robots = self.robots

        def decode(raw):
            routes = raw if self.m > 1 else [raw]
            out = []
            for r, route in enumerate(routes):
                route = [int(v) for v in route]
                if route and route[0] == robots[r]:
                    route = route[1:]
                if route and self.closed and route[-1] == robots[r]:
                    route = route[:-1]
                out.append([v for v in route if v not in robots])
            return self._solution(out)

        return tp, decode

    def _compile_milp(self):
        m, n = self.m, self.n
        RG, GG, GR = self._blocks()
        minmax = self.objective == "minmax"
        own = minmax or (self.closed and len(set(self.robots)) > 1)
        mn, nn = m * n, n * n
        o_s, o_x, o_e = 0, mn, mn + nn
        o_a = o_e + mn
        o_u = o_a + (mn if own else 0)
        o_t = o_u + n
        ncol = o_t + (n + 1 if minmax else 0)
        lo = np.zeros(ncol)
        hi = np.ones(ncol)
        integ = np.zeros(ncol, dtype=bool)
        integ[:o_u] = True
        lo[o_u:o_u + n], hi[o_u:o_u + n] = 1.0, max(n, 1)
        gi, hj = np.divmod(np.arange(nn), n)  # x[g, h] at o_x + g*n + h
        hi[o_x + np.flatnonzero(gi == hj)] = 0.0
        hi[o_s + np.flatnonzero(~np.isfinite(RG).ravel())] = 0.0
        hi[o_x + np.flatnonzero(~np.isfinite(GG).ravel())] = 0.0
        hi[o_e + np.flatnonzero(~np.isfinite(GR).ravel())] = 0.0
        RGf, GGf, GRf = (np.where(np.isfinite(A), A, 0.0) for A in (RG, GG, GR))
        c = np.zeros(ncol)
        rows, cols, vals, rlo, rhi = [], [], [], [], []
        nrow = [0]

        def add(r_idx, c_idx, v):
            rows.append(np.asarray(r_idx) + nrow[0])
            cols.append(np.asarray(c_idx))
            vals.append(np.broadcast_to(np.asarray(v, dtype=float), np.shape(c_idx)))

        def block(count, lower, upper, name):
            start = nrow[0]
            rlo.append(np.broadcast_to(np.asarray(lower, dtype=float), (count,)))
            rhi.append(np.broadcast_to(np.asarray(upper, dtype=float), (count,)))
            nrow[0] += count
            row_blocks[name] = slice(start, nrow[0])

        row_blocks: dict[str, slice] = {}
        r_of, g_of = np.divmod(np.arange(mn), n)
        # in-degree of each goal: sum_r s[r,g] + sum_h x[h,g] = 1
        add(g_of, o_s + np.arange(mn), 1.0)
        add(hj, o_x + np.arange(nn), 1.0)
        block(n, 1.0, 1.0, "in_degree")
        # out-degree: sum_h x[g,h] + sum_r e[r,g] = 1
        add(gi, o_x + np.arange(nn), 1.0)
        add(g_of, o_e + np.arange(mn), 1.0)
        block(n, 1.0, 1.0, "out_degree")
        # one start per robot, and as many ends as starts
        add(r_of, o_s + np.arange(mn), 1.0)
        block(m, -np.inf, 1.0, "one_start")
        add(r_of, o_s + np.arange(mn), 1.0)
        add(r_of, o_e + np.arange(mn), -1.0)
        block(m, 0.0, 0.0, "start_end_balance")
        off = np.flatnonzero(gi != hj)
        g_off, h_off = gi[off], hj[off]
        if own:
            k = np.arange(mn)
            add(k, o_s + k, 1.0)
            add(k, o_a + k, -1.0)
            block(mn, -np.inf, 0.0, "start_owned")
            add(k, o_e + k, 1.0)
            add(k, o_a + k, -1.0)
            block(mn, -np.inf, 0.0, "end_owned")
            add(g_of, o_a + k, 1.0)
            block(n, 1.0, 1.0, "one_owner")
            # x[g,h] + a[r,g] - a[r,h] <= 1 for every robot r and g != h
            q = off.size
            rr = np.repeat(np.arange(m), q)
            gg = np.tile(g_off, m)
            hh = np.tile(h_off, m)
            ridx = np.arange(m * q)
            add(ridx, o_x + gg * n + hh, 1.0)
            add(ridx, o_a + rr * n + gg, 1.0)
            add(ridx, o_a + rr * n + hh, -1.0)
            block(m * q, -np.inf, 1.0, "same_owner")
        # MTZ: u[g] - u[h] + n x[g,h] <= n - 1
        q = off.size
        ridx = np.arange(q)
        add(ridx, o_u + g_off, 1.0)
        add(ridx, o_u + h_off, -1.0)
        add(ridx, o_x + off, float(n))
        block(q, -np.inf, n - 1.0, "mtz")
        if minmax:
            M = self._big_m()
            hi[o_t:o_t + n] = M
            lo[o_t + n], hi[o_t + n] = 0.0, np.inf
            c[o_t + n] = 1.0
            k = np.arange(mn)
            add(k, o_s + k, RGf.ravel())
            add(k, o_t + g_of, -1.0)
            block(mn, -np.inf, 0.0, "arrival_start")
            add(ridx, o_t + g_off, 1.0)
            add(ridx, o_t + h_off, -1.0)
            add(ridx, o_x + off, GGf.ravel()[off] + M)
            block(q, -np.inf, M, "arrival_chain")
            if self.closed:
                add(k, o_t + g_of, 1.0)
                add(k, o_e + k, GRf.ravel() + M)
                add(k, np.full(mn, o_t + n), -1.0)
                block(mn, -np.inf, M, "longest_route")
            else:
                add(np.arange(n), o_t + np.arange(n), 1.0)
                add(np.arange(n), np.full(n, o_t + n), -1.0)
                block(n, -np.inf, 0.0, "longest_route")
        else:
            c[o_s:o_s + mn] = RGf.ravel()
            c[o_x:o_x + nn] = GGf.ravel()
            c[o_e:o_e + mn] = GRf.ravel()
        A = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nrow[0], ncol))
        col_blocks = {"start": slice(o_s, o_s + mn), "next": slice(o_x, o_x + nn), "end": slice(o_e, o_e + mn),
                      "order": slice(o_u, o_u + n)}
        if own:
            col_blocks["owner"] = slice(o_a, o_a + mn)
        if minmax:
            col_blocks["arrival"] = slice(o_t, o_t + n)
            col_blocks["longest"] = slice(o_t + n, o_t + n + 1)
        lp = LinearProgram(c, A, np.concatenate(rlo), np.concatenate(rhi), lo, hi, integ, 0.0, col_blocks, row_blocks)
        goals = self.goals

        def decode(x):
            s = x[o_s:o_s + mn].reshape(m, n) > 0.5
            nxt = x[o_x:o_x + nn].reshape(n, n) > 0.5
            routes = []
            for r in range(m):
                route = []
                g = int(np.argmax(s[r])) if s[r].any() else -1
                while g >= 0 and len(route) <= n:
                    route.append(goals[g])
                    g = int(np.argmax(nxt[g])) if nxt[g].any() else -1
                routes.append(route)
            return self._solution(routes)

        return lp, decode

    def _big_m(self) -> float:
        """An upper bound on the optimal longest route: the best of the round-based heuristics."""
        best = np.inf
        for fn in (iterative_assignment, hungarian_assignment):
            routes = self._rounds(fn)
            if routes is not None:
                best = min(best, float(self.route_lengths(routes).max()))
        if not np.isfinite(best):
            RG, GG, GR = self._blocks()
            fin = np.concatenate([RG[np.isfinite(RG)], GG[np.isfinite(GG)], GR[np.isfinite(GR)]])
            best = float(fin.max(initial=0.0)) * (self.n + 2)
        return best + 1e-6 * max(1.0, best)

    def verify(self, solution) -> Verdict:
        """Every goal on exactly one route, one route per robot, every leg with a path; the objective
        is recomputed from ``distances``."""
        routes = getattr(solution, "routes", solution)
        v = []
        if len(routes) != self.m:
            return Verdict(False, None, (f"{len(routes)} routes for {self.m} robots",))
        seen: dict[int, int] = {}
        goalset = set(self.goals)
        for r, route in enumerate(routes):
            for g in route:
                if g not in goalset:
                    v.append(f"route {r} visits node {g}, which is not a goal")
                elif g in seen:
                    v.append(f"goal {g} is visited by routes {seen[g]} and {r}")
                else:
                    seen[g] = r
        missing = goalset - set(seen)
        if missing:
            v.append(f"{len(missing)} goals are not visited, e.g. {min(missing)}")
        if v:
            return Verdict(False, None, tuple(v))
        lengths = self.route_lengths(routes)
        bad = np.flatnonzero(~np.isfinite(lengths))
        if bad.size:
            return Verdict(False, None, tuple(f"route {r} has a leg with no path" for r in bad))
        obj = float(lengths.max()) if self.objective == "minmax" else float(lengths.sum())
        return Verdict(True, obj, ())

    # ------------------------------------------------------------------ heuristics
    def _rounds(self, assign, rng=None):
        """Repeat an assignment strategy from the robots' latest goals until every goal is assigned."""
        D = self.distances
        ends = list(self.robots)
        remaining = list(self.goals)
        routes: list[list[int]] = [[] for _ in range(self.m)]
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

    def _result(self, routes, message: str) -> Result:
        if routes is None:
            return Result(Status.NO_SOLUTION, message=f"{message}: some goal is unreachable")
        sol = self._solution(routes)
        lb = self.lower_bound()
        verdict = self.verify(sol)
        status = Status.FEASIBLE
        if verdict.feasible and relative_gap(verdict.objective, lb) is not None and \
                relative_gap(verdict.objective, lb) <= 1e-9:
            status = Status.OPTIMAL  # equals a lower bound: optimal
        return Result(status, solution=sol, bound=lb, message=message)

    @method("greedy", kind="heuristic")
    def _greedy(self, *, time_limit=None, seed=None, threads=None, **options):
        """Yamauchi's greedy assignment (robots in random order), repeated round after round."""
        rng = np.random.default_rng(seed)
        return self._result(self._rounds(greedy_assignment, rng), "greedy rounds")

    @method("iterative", kind="heuristic")
    def _iterative(self, *, time_limit=None, seed=None, threads=None, **options):
        """BLE's iterative assignment (pairs by increasing cost), repeated round after round."""
        return self._result(self._rounds(iterative_assignment), "iterative rounds")

    @method("hungarian", kind="heuristic")
    def _hungarian(self, *, time_limit=None, seed=None, threads=None, **options):
        """The Hungarian method (min-sum assignment), repeated round after round."""
        return self._result(self._rounds(hungarian_assignment), "hungarian rounds")

    @method("mtsp", kind="heuristic", applies=lambda p: not p.closed)
    def _mtsp(self, *, time_limit=None, seed=None, threads=None, tour_method: str = "auto", **options):
        """A10's cluster-first route-second MTSP assignment (open routes)."""
        RG, GG, _ = self._blocks()
        R = np.asarray(self.robots)
        RR = self.distances[np.ix_(R, R)]
        routes = mtsp_routes(RG, GG, RR, seed=seed, tour_method=tour_method)
        return self._result([[self.goals[g] for g in r] for r in routes], "mtsp (SMACOF + K-means + TSP)")

    @method("ortools", kind="heuristic", applies=lambda p: TourProblem in p.forms())
    def _ortools(self, *, time_limit=None, seed=None, threads=None, **options):
        """OR-Tools routing on the :class:`TourProblem` compile (a global span cost for min-max).

        Registered on the model so that ``"ortools"`` means routing here, not OR-Tools' MILP
        back-end on the :class:`LinearProgram` compile (``"ortools:SCIP"`` still reaches that one).
        """
        from solvers import solve

        tp, decode = self._compile_tour()
        r = solve(tp, "ortools", time_limit=time_limit, seed=seed, threads=threads, **options)
        if not r.status.has_solution:
            return Result(r.status, message=r.message)
        return Result(Status.FEASIBLE, solution=decode(r.solution), message=r.message, raw=r.raw)

    @method("subset-dp", kind="exact", applies=lambda p: p.n <= SUBSET_DP_LIMIT)
    def _subset_dp(self, *, time_limit=None, seed=None, threads=None, **options):
        """Exact dynamic programme: Held–Karp per robot, then the best split of the goal set.

        ``f_r(S)`` is robot ``r``'s shortest route through the goal set ``S`` (Held–Karp);
        ``G_k(S) = min_{T ⊆ S} max(G_{k-1}(S \\ T), f_k(T))`` (``+`` for min-sum) over the robots.
        ``O(m·n·3^n)`` with vectorised submask enumeration; for small snapshots (``n ≤ 13``).
        """
        import time

        t0 = time.perf_counter()
        m, n = self.m, self.n
        RG, GG, GR = self._blocks()
        full = 1 << n
        allm = np.arange(full)
        f = np.zeros((m, full))
        tables = []
        for r in range(m):
            if n == 0:
                tables.append(None)
                continue
            dp, parent = held_karp_table(RG[r], GG)
            tot = dp + GR[r][None, :]
            f[r, 1:] = tot[1:].min(axis=1)
            tables.append((tot, parent))
        combine = np.maximum if self.objective == "minmax" else np.add
        G = f[0].copy()
        choice = np.zeros((m, full), dtype=np.int64)
        choice[0] = allm
        bits = [1 << b for b in range(n)]
        for k in range(1, m):
            newG = G.copy()          # T = empty: robot k stays idle
            ck = np.zeros(full, dtype=np.int64)
            for T in range(1, full):
                if time_limit is not None and time.perf_counter() - t0 > time_limit:
                    return Result(Status.NO_SOLUTION, message="subset-dp: time limit reached")
                comp_bits = [b for b in bits if not T & b]
                U = np.zeros(1 << len(comp_bits), dtype=np.int64)
                idx = np.arange(U.size)
                for i, b in enumerate(comp_bits):
                    U |= ((idx >> i) & 1) * b
                cand = combine(G[U], f[k, T])
                S = U | T
                better = cand < newG[S]
                newG[S[better]] = cand[better]
                ck[S[better]] = T
            G = newG
            choice[k] = ck
        # read the split back
        S = full - 1
        sets = [0] * m
        for k in range(m - 1, 0, -1):
            sets[k] = int(choice[k, S])
            S ^= sets[k]
        sets[0] = S
        routes = []
        for r in range(m):
            T = sets[r]
            if T == 0:
                routes.append([])
                continue
            tot, parent = tables[r]
            last = int(np.argmin(tot[T]))
            routes.append([self.goals[g] for g in held_karp_path(parent, T, last)])
        value = float(G[full - 1])
        return Result(Status.OPTIMAL, solution=self._solution(routes), bound=value,
                      message=f"subset-dp: optimum {value:.6g}")

    @method("local-search", kind="heuristic")
    def _local_search(self, *, time_limit=None, seed=None, threads=None, start: str | None = None,
                      start_share: float = 0.5, perturbations: int | None = None, stall: int | None = None,
                      threshold: float = 0.03, **options):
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
        from solvers import solve

        deadline = None if time_limit is None else t0 + time_limit
        portfolio = start is None and importlib.util.find_spec("ortools") is not None and TourProblem in self.forms()
        if start is None:
            start = "ortools" if portfolio else "iterative"
        if perturbations is None:
            perturbations = 50 if deadline is None else 10 ** 9
        stall = max(100, 10 * self.n) if stall is None else int(stall)
        lb = self.lower_bound() if self.objective == "minmax" else None
        rng = np.random.default_rng(seed)
        search = None
        starts, found, rounds = [], [], 0

        def ils(routes, until, budget):
            nonlocal search, rounds
            if search is None:
                search = _RouteSearch(self, float(self.route_lengths(routes).max(initial=0.0)))
            out, _, done = search.iterated(routes, until, rng, budget, stall, stop_at=lb, threshold=float(threshold))
            rounds += done
            found.append(out)
            return out

        def key(routes):
            return search.key(self.route_lengths(routes))

        if portfolio:   # phase 1: from the (instant) iterative rounds, for 30 % of the time
            first = solve(self, "iterative")
            if first.status.has_solution:
                starts.append(("iterative", first.objective))
                r1 = ils([list(r) for r in first.solution.routes],
                         None if deadline is None else t0 + 0.3 * time_limit, min(15, max(1, int(perturbations) // 2)))
                if lb is not None and key(r1)[0] <= lb + search.tol:
                    return self._result(r1, f"local-search from 'iterative' ({first.objective:.6g}), "
                                            f"{rounds} ruin-and-recreate rounds: at the lower bound")
        if start == "ortools":
            share = None if time_limit is None else max((0.25 if portfolio else start_share) * time_limit, 0.1)
            from solvers import VerificationError

            try:
                first = solve(self, "ortools", seed=seed, time_limit=share if share is not None else max(1.0, self.n / 25))
            except VerificationError:     # routing's penalised legs: some goal has no path
                first = Result(Status.NO_SOLUTION, message="ortools: no routes with a path for every leg")
        else:
            first = solve(self, start, seed=seed)
        if not first.status.has_solution and start != "iterative":  # e.g. no routing solution in time
            start, first = "iterative", solve(self, "iterative")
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
        return self._result(best, f"local-search from {names}, {rounds} ruin-and-recreate rounds")

    def _polish_route(self, r: int, route: list[int]) -> list[int]:
        from solvers.tours import two_opt

        if len(route) < 3:
            return route
        s = self.robots[r]
        nodes = [s, *route]
        d = self.distances[np.ix_(nodes, nodes)]
        fin = np.isfinite(d)
        big = 10.0 * (d[fin].sum() + 1.0)
        d = np.where(fin, d, big)
        if not self.closed:  # an end node: 0 to the start, `big` to every goal (so it sits beside the start)
            k = len(nodes)
            e = np.full((k + 1, k + 1), big)
            e[:k, :k] = d
            e[k, 0] = e[0, k] = 0.0
            e[k, k] = 0.0
            d = e
        order = two_opt(d, list(range(d.shape[0])))
        i = order.index(0)
        order = order[i:] + order[:i]
        if not self.closed:
            if order[1] == len(nodes):
                order = [0] + order[1:][::-1]
            order = [v for v in order if v != len(nodes)]
        new = [nodes[v] for v in order[1:]]
        old_len = self.route_lengths(self._single(r, route))[r]
        return new if self.route_lengths(self._single(r, new))[r] < old_len - 1e-12 else route

    def _single(self, r: int, route):
        routes = [[] for _ in range(self.m)]
        routes[r] = route
        return routes

    def _relocate(self, routes: list[list[int]], deadline) -> list[list[int]]:
        """Move single goals between routes (best insertion, then 2-opt of both routes) while it pays.

        Min-sum: accept a move that shortens the two routes together.  Min-max: accept a move out of
        a longest route that leaves both routes shorter than it was; the longest route never grows.
        At most ``100 (n + 1)`` moves.
        """
        import time

        D = self.distances
        minmax = self.objective == "minmax"
        lengths = self.route_lengths(routes)
        tol = 1e-9 * max(1.0, float(lengths.max(initial=0.0)))

        def nodes(k):
            s = self.robots[k]
            return np.asarray([s, *routes[k]] + ([s] if self.closed else []), dtype=np.int64)

        improved = True
        moves = 0
        while improved and moves < 100 * (self.n + 1) and (deadline is None or time.perf_counter() < deadline):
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
                ok = np.zeros((len(g), self.m), dtype=bool)
                score = np.full((len(g), self.m), np.inf)
                where = np.zeros((len(g), self.m), dtype=np.int64)
                for k in range(self.m):
                    if k == L:
                        continue
                    sk = nodes(k)
                    a, b = sk[:-1], sk[1:]
                    add = D[np.ix_(a, g)].T + D[np.ix_(g, b)] - D[a, b][None, :]       # (len g, positions)
                    if not self.closed:                                                # or at the end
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
                    routes[L] = self._polish_route(L, without)
                    routes[k] = self._polish_route(k, routes[k][:at] + [goal] + routes[k][at:])
                    lengths = self.route_lengths(routes)
                    improved = True
                if improved:
                    break
        return routes

    # ------------------------------------------------------------------ serialisation
    def to_dict(self) -> dict:
        """Plain JSON data (``inf`` distances written as ``None``)."""
        D = self.distances
        return {"distances": [[None if not np.isfinite(v) else float(v) for v in row] for row in D],
                "robots": list(self.robots), "goals": list(self.goals), "objective": self.objective,
                "closed": self.closed, "name": self.name,
                "coordinates": None if self.coordinates is None else self.coordinates.tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> "MultiRobotAssignment":
        """Inverse of :meth:`to_dict`."""
        D = np.array([[np.inf if v is None else v for v in row] for row in data["distances"]], dtype=float)
        return cls(D, tuple(data["robots"]), tuple(data["goals"]), data.get("objective", "minmax"),
                   data.get("closed", False), data.get("coordinates"), data.get("name", ""))


class _RouteSearch:
    """Inter-route local search and iterated local search on the routes of a
    :class:`MultiRobotAssignment` (private machinery of its ``"local-search"`` method).

    Every route is held as a node sequence ``[start, g_1, ..., g_k, end]`` over an extended distance
    matrix: ``end`` is the start for closed routes and a sentinel node at distance 0 from every node
    for open routes, so one formula prices moves of both kinds.  Missing paths (``inf``) get a large
    finite penalty; the model's :meth:`~MultiRobotAssignment.verify` judges the final routes.

    Neighbourhoods between two routes ``A`` and ``B`` (all candidates of a pair priced at once with
    numpy): *relocate / or-opt* (a segment of 1–3 goals of ``A``, either direction, to its best
    position in ``B``), *exchange* (one goal of ``A`` against one of ``B``, each at its best position
    in the other route) and *2-opt\\** (swap the tails of ``A`` and ``B``).  A changed route is then
    improved by 2-opt and Or-opt.  Min-max accepts a move when the pair's (longer route, sum)
    decreases lexicographically — the longest route never grows and plateaus of equal maxima are
    crossed by shortening the sum; min-sum accepts a shorter pair.
    """

    def __init__(self, model, tol_scale: float):
        D = np.array(model.distances, dtype=float)
        fin = np.isfinite(D)
        big = 10.0 * (float(D[fin].sum()) + 1.0)
        N = D.shape[0]
        X = np.zeros((N + 1, N + 1))
        X[:N, :N] = np.where(fin, D, big)
        self.D = X
        self.sentinel = N
        self.starts = list(model.robots)
        self.ends = list(model.robots) if model.closed else [N] * model.m
        self.m = model.m
        self.minmax = model.objective == "minmax"
        self.tol = 1e-9 * max(1.0, tol_scale)
        self.big = big

    # ---------------------------------------------------------------- basics
    def seq(self, r, route):
        return np.asarray([self.starts[r], *route, self.ends[r]], dtype=np.int64)

    def length(self, r, route) -> float:
        s = self.seq(r, route)
        return float(self.D[s[:-1], s[1:]].sum())

    def key(self, lengths):
        return (float(lengths.max()), float(lengths.sum())) if self.minmax else (float(lengths.sum()), 0.0)

    def better(self, a, b) -> bool:
        """Key ``a`` strictly better than ``b`` (lexicographic with tolerance)."""
        return a[0] < b[0] - self.tol or (a[0] <= b[0] + self.tol and a[1] < b[1] - self.tol)

    def _pick(self, nA, nB, la, lb):
        """The best candidate by the pair rule, or None: flat index into ``nA``/``nB``."""
        if self.minmax:
            prim, sec = np.maximum(nA, nB), nA + nB
            cp, cs = max(la, lb), la + lb
            ok = (prim < cp - self.tol) | ((prim <= cp + self.tol) & (sec < cs - self.tol))
        else:
            prim = sec = nA + nB
            cp = cs = la + lb
            ok = prim < cp - self.tol
        if not ok.any():
            return None
        idx = np.flatnonzero(ok.ravel())
        p, s = prim.ravel()[idx], sec.ravel()[idx]
        return int(idx[np.lexsort((s, p))[0]])

    def insertion(self, r, route, nodes):
        """Best insertion position and cost of each node of ``nodes`` into ``route``."""
        D = self.D
        s = self.seq(r, route)
        a, b = s[:-1], s[1:]
        nodes = np.asarray(nodes, dtype=np.int64)
        cost = D[a[None, :], nodes[:, None]] + D[nodes[:, None], b[None, :]] - D[a, b][None, :]
        pos = np.argmin(cost, axis=1)
        return pos, cost[np.arange(nodes.size), pos]

    # ---------------------------------------------------------------- intra-route
    def polish(self, r, route, oropt: bool = False):
        """2-opt (then Or-opt) of one route (kept only if shorter)."""
        from solvers.tours import or_opt, two_opt

        if len(route) < 3:
            return list(route)
        s, e = self.starts[r], self.ends[r]
        nodes = [s, *route] + ([e] if e == self.sentinel else [])
        d = self.D[np.ix_(nodes, nodes)].copy()
        if e == self.sentinel:  # the sentinel comes after the goals and before the start
            k = len(nodes) - 1
            d[k, 1:k] = self.big
            d[0, k] = self.big
            d[k, 0] = 0.0
        order = list(range(len(nodes)))
        best = float(d[order, np.roll(order, -1)].sum())
        while True:
            order = two_opt(d, order)
            if oropt:
                order = or_opt(d, order)
            c = float(d[order, np.roll(order, -1)].sum())
            if c >= best - 1e-12 or not oropt:
                break
            best = c
        i = order.index(0)
        order = order[i:] + order[:i]
        new = [nodes[v] for v in order[1:] if v < len(route) + 1]
        return new if self.length(r, new) < self.length(r, route) - 1e-12 else list(route)

    # ---------------------------------------------------------------- inter-route moves
    def relocate(self, A, B, routes, lengths):
        """Best segment (1–3 goals, either direction) of route A moved into route B."""
        D = self.D
        rA = routes[A]
        kA = len(rA)
        if kA == 0:
            return None
        sA, sB = self.seq(A, rA), self.seq(B, routes[B])
        a, b = sB[:-1], sB[1:]
        ab = D[a, b]
        best = None
        for L in (1, 2, 3):
            if L > kA:
                break
            i = np.arange(1, kA - L + 2)                       # segment sA[i .. i+L-1]
            first, last = sA[i], sA[i + L - 1]
            prev, nxt = sA[i - 1], sA[i + L]
            seg = np.stack([sA[i + t] for t in range(L)], axis=1)
            inner_f = D[seg[:, :-1], seg[:, 1:]].sum(axis=1) if L > 1 else np.zeros(i.size)
            inner_b = D[seg[:, 1:], seg[:, :-1]].sum(axis=1) if L > 1 else np.zeros(i.size)
            newA = lengths[A] - (D[prev, first] + inner_f + D[last, nxt] - D[prev, nxt])
            ins_f = D[a[None, :], first[:, None]] + inner_f[:, None] + D[last[:, None], b[None, :]] - ab
            ins_b = D[a[None, :], last[:, None]] + inner_b[:, None] + D[first[:, None], b[None, :]] - ab
            rev = ins_b < ins_f
            ins = np.where(rev, ins_b, ins_f)
            nA = np.broadcast_to(newA[:, None], ins.shape)
            nB = lengths[B] + ins
            k = self._pick(nA, nB, lengths[A], lengths[B])
            if k is None:
                continue
            si, e = divmod(k, ins.shape[1])
            cand = (float(max(nA.flat[k], nB.flat[k])), float(nA.flat[k] + nB.flat[k]))
            if best is None or cand < best[0]:
                piece = [int(v) for v in seg[si]]
                if rev[si, e]:
                    piece = piece[::-1]
                start = int(i[si]) - 1
                newA_route = rA[:start] + rA[start + L:]
                newB_route = routes[B][:e] + piece + routes[B][e:]
                best = (cand, newA_route, newB_route)
        return None if best is None else (best[1], best[2])

    def exchange(self, A, B, routes, lengths):
        """Best swap of one goal of A with one goal of B, each at its best position in the other route."""
        D = self.D
        rA, rB = routes[A], routes[B]
        if not rA or not rB:
            return None
        sA, sB = self.seq(A, rA), self.seq(B, rB)

        def after_swap(s, length, incoming):
            k = s.size - 2
            g = s[1:k + 1]
            p, q = s[:k], s[2:k + 2]
            rem = D[p, g] + D[g, q] - D[p, q]                                        # (k,)
            a, b = s[:-1], s[1:]
            ins = D[a[None, :], incoming[:, None]] + D[incoming[:, None], b[None, :]] - D[a, b][None, :]
            edges = np.arange(k + 1)
            adj = (edges[None, :] == np.arange(k)[:, None]) | (edges[None, :] == np.arange(1, k + 1)[:, None])
            masked = np.where(adj[:, None, :], np.inf, ins[None, :, :]).min(axis=2)     # (k, len incoming)
            repl = D[p[:, None], incoming[None, :]] + D[incoming[None, :], q[:, None]] - D[p, q][:, None]
            return length - rem[:, None] + np.minimum(masked, repl)                  # (k, len incoming)

        nA = after_swap(sA, lengths[A], sB[1:-1])            # (kA, kB): A without g_i, with h_j
        nB = after_swap(sB, lengths[B], sA[1:-1]).T          # (kA, kB)
        k = self._pick(nA, nB, lengths[A], lengths[B])
        if k is None:
            return None
        i, j = divmod(k, len(rB))
        g, h = rA[i], rB[j]
        a_wo = rA[:i] + rA[i + 1:]
        b_wo = rB[:j] + rB[j + 1:]
        pa, _ = self.insertion(A, a_wo, [h])
        pb, _ = self.insertion(B, b_wo, [g])
        return a_wo[:int(pa[0])] + [h] + a_wo[int(pa[0]):], b_wo[:int(pb[0])] + [g] + b_wo[int(pb[0]):]

    def two_opt_star(self, A, B, routes, lengths):
        """Best exchange of the tails of A and B (cut after position i of A and j of B)."""
        D = self.D
        rA, rB = routes[A], routes[B]
        sA, sB = self.seq(A, rA), self.seq(B, rB)
        kA, kB = len(rA), len(rB)
        pA = np.concatenate([[0.0], np.cumsum(D[sA[:-1], sA[1:]])])
        pB = np.concatenate([[0.0], np.cumsum(D[sB[:-1], sB[1:]])])

        def joined(sX, pX, sY, pY, kY, endX):
            # head sX[0..i] + tail sY[j+1..kY] + endX, for i in 0..kX, j in 0..kY
            i = np.arange(sX.size - 1)
            j = np.arange(kY + 1)
            head = pX[i][:, None]
            t0 = np.minimum(j + 1, kY)            # first goal of the tail (when non-empty)
            tail = D[sX[i][:, None], sY[t0][None, :]] + (pY[kY] - pY[t0])[None, :] + D[sY[kY], endX]
            empty = D[sX[i], endX][:, None]
            return head + np.where((j < kY)[None, :], tail, empty)

        nA = joined(sA, pA, sB, pB, kB, self.ends[A])                 # (kA+1, kB+1)
        nB = joined(sB, pB, sA, pA, kA, self.ends[B]).T               # (kA+1, kB+1)
        k = self._pick(nA, nB, lengths[A], lengths[B])
        if k is None:
            return None
        i, j = divmod(k, kB + 1)
        return rA[:i] + rB[j:], rB[:j] + rA[i:]

    # ---------------------------------------------------------------- drivers
    def local_search(self, routes, deadline, max_moves=None, settled=()):
        """Apply improving inter-route moves (2-opt of the two changed routes after each, Or-opt of
        every changed route at each local optimum) until none improves or the deadline passes.  A pair
        of routes found without an improving move is not priced again until one of them changes;
        ``settled`` routes are known to be a local optimum among themselves (unchanged routes of a
        previous local optimum)."""
        import time

        routes = [list(r) for r in routes]
        lengths = np.array([self.length(r, x) for r, x in enumerate(routes)])
        version = [0] * self.m
        checked = {(A, B): (0, 0) for A in settled for B in settled if A != B}   # fruitless pricings
        oropted = [0 if r in settled else -1 for r in range(self.m)]           # version at the last Or-opt
        moves = 0
        limit = max_moves if max_moves is not None else 200 * (sum(map(len, routes)) + 1)
        improved = True
        while improved and moves < limit:
            improved = False
            if deadline is not None and time.perf_counter() > deadline:
                break
            order = [int(v) for v in np.argsort(-lengths, kind="stable")]
            for A in order:
                for B in order:
                    if A == B or checked.get((A, B)) == (version[A], version[B]):
                        continue
                    if deadline is not None and time.perf_counter() > deadline:
                        return routes, lengths
                    ops = (self.relocate, self.exchange, self.two_opt_star) if A < B else (self.relocate,)
                    for op in ops:
                        mv = op(A, B, routes, lengths)
                        if mv is None:
                            continue
                        routes[A] = self.polish(A, mv[0])
                        routes[B] = self.polish(B, mv[1])
                        lengths[A] = self.length(A, routes[A])
                        lengths[B] = self.length(B, routes[B])
                        version[A] += 1
                        version[B] += 1
                        moves += 1
                        improved = True
                        break
                    if improved:
                        break
                    checked[(A, B)] = (version[A], version[B])
                if improved:
                    break
            if not improved:              # a local optimum of the inter-route moves: Or-opt changed routes
                for r in range(self.m):
                    if oropted[r] == version[r]:
                        continue
                    new = self.polish(r, routes[r], oropt=True)
                    if new != routes[r]:
                        routes[r] = new
                        lengths[r] = self.length(r, new)
                        version[r] += 1
                        improved = True
                    oropted[r] = version[r]
        return routes, lengths

    def recreate(self, routes, lengths, goals, rng):
        """Insert ``goals`` one by one (random order): min-max at the cheapest position that does not
        raise the longest route (else the one that raises it least), min-sum at the cheapest one."""
        for g in rng.permutation(np.asarray(goals, dtype=np.int64)):
            top = float(lengths.max())
            best = None
            for r in range(self.m):
                pos, cost = self.insertion(r, routes[r], [int(g)])
                new = lengths[r] + float(cost[0])
                cand = (max(new, top), float(cost[0])) if self.minmax else (float(cost[0]), 0.0)
                if best is None or cand < best[0]:
                    best = (cand, r, int(pos[0]), new)
            _, r, p, new = best
            routes[r].insert(p, int(g))
            lengths[r] = new
        return routes, lengths

    def ruin(self, routes, lengths, rng, goal_list):
        """Remove a seeded random part: the goals nearest to a random goal (radial ruin), or a random
        half of the longest route's goals."""
        routes = [list(r) for r in routes]
        n = len(goal_list)
        if rng.random() < 0.5 or not self.minmax:
            c = goal_list[int(rng.integers(n))]
            q = int(rng.integers(2, max(3, min(n, 4 + n // 4)) + 1))
            near = np.asarray(goal_list)[np.argsort(self.D[c, goal_list], kind="stable")[:q]]
            out = set(int(v) for v in near)
        else:
            L = int(np.argmax(lengths))
            mine = routes[L]
            q = max(1, int(np.ceil(len(mine) * rng.uniform(0.3, 0.7))))
            out = set(int(v) for v in rng.choice(mine, size=min(q, len(mine)), replace=False)) if mine else set()
        routes = [[v for v in r if v not in out] for r in routes]
        lengths = np.array([self.length(r, x) for r, x in enumerate(routes)])
        return routes, lengths, sorted(out)

    def iterated(self, routes, deadline, rng, perturbations, stall, stop_at=None, threshold=0.0):
        """Local search, then ruin-and-recreate + local search from the current routes while time and
        the perturbation budget remain; the best routes seen are returned.  The current routes move to
        a new local optimum that is better than them or within ``threshold`` (relative) of the best
        objective (record-to-record travel); ``threshold = 0`` always restarts from the best."""
        import time

        best, blen = self.local_search(routes, deadline)
        bkey = self.key(blen)
        cur_r, cur_l, ckey = best, blen, bkey
        goal_list = [g for r in best for g in r]
        done = idle = 0
        while goal_list and done < perturbations and idle < stall and (
                deadline is None or time.perf_counter() < deadline):
            if stop_at is not None and bkey[0] <= stop_at + self.tol:
                break
            done += 1
            idle += 1
            cur, clen, out = self.ruin(cur_r, cur_l, rng, goal_list)
            cur, clen = self.recreate(cur, clen, out, rng)
            same = {r for r in range(self.m) if cur[r] == cur_r[r]}
            cur, clen = self.local_search(cur, deadline, settled=same)
            k = self.key(clen)
            if self.better(k, ckey) or k[0] <= bkey[0] * (1.0 + threshold):
                cur_r, cur_l, ckey = cur, clen, k
            if self.better(k, bkey):
                best, blen, bkey, idle = cur, clen, k, 0
        return best, blen, done


def read_tsplib_coordinates(path) -> tuple[str, np.ndarray]:
    """``(name, coordinates)`` of a TSPLIB ``EUC_2D`` file (the mTSP benchmarks use unrounded
    Euclidean distances of these coordinates), read by :func:`instances.tsplib.read_tsplib`.

    Raises
    ------
    instances.ParseError
        A malformed file, or one that is not ``EUC_2D``.
    """
    from instances import ParseError
    from instances.tsplib import read_tsplib

    inst = read_tsplib(path)
    if inst.edge_weight_type != "EUC_2D" or inst.coordinates is None:
        raise ParseError(path, None, f"EDGE_WEIGHT_TYPE {inst.edge_weight_type} is not supported (only EUC_2D)")
    return inst.name, np.asarray(inst.coordinates, dtype=float)[:, :2]


def mtsp_known_values(path) -> list[dict]:
    """Rows of ``known_values.csv`` with ``dataset = mtsp``: instance, salesmen, objective, value,
    optimal (True where the best-known value is proven optimal)."""
    import csv

    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if row["dataset"] != "mtsp":
                continue
            inst, _, msal = row["instance"].rpartition("-m")
            objective = "minmax" if row["variant"].startswith("MINMAX") else "minsum"
            out.append({"instance": inst, "salesmen": int(msal), "objective": objective,
                        "variant": row["variant"], "value": float(row["value"]),
                        "optimal": row["status"].startswith("optimal")})
    return out
