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

from instances.tsplib import read_tsplib_coordinates
from solvers import LinearProgram, Model, Result, Status, TourProblem, Verdict, method
from solvers.result import relative_gap

from ..common.validation import as_float_array, as_indices, check_bool, check_int, check_memory, check_name
from . import exact, formulation, heuristics, search
from .solution import OBJECTIVES, SUBSET_DP_LIMIT, TeamRoutes

__all__ = ["MultiRobotAssignment"]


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
        d = as_float_array("distances", self.distances, finite=False)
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
        robots = tuple(int(v) for v in as_indices("robots", np.atleast_1d(self.robots)))
        goals = tuple(int(v) for v in as_indices("goals", np.atleast_1d(self.goals)))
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
        check_name(self.name)
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {self.objective!r}")
        if self.coordinates is not None:
            c = as_float_array("coordinates", self.coordinates)
            if c.shape != (N, 2):
                raise ValueError(f"coordinates must have shape ({N}, 2), got {c.shape}")
            object.__setattr__(self, "coordinates", c)
        object.__setattr__(self, "distances", d)
        object.__setattr__(self, "robots", robots)
        object.__setattr__(self, "goals", goals)
        object.__setattr__(self, "closed", check_bool("closed", self.closed))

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
        salesmen = check_int("salesmen", salesmen, minimum=1)
        if distances is None:
            P = as_float_array("coordinates", coordinates, shape=(None, 2))
            check_memory("MultiRobotAssignment.with_depot (distance matrix)", len(P), 3 * 8.0 * len(P) ** 2)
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

    _compile_tour = formulation.compile_tour
    _compile_milp = formulation.compile_milp

    _big_m = formulation.big_m

    def verify(self, solution) -> Verdict:
        """Every goal on exactly one route, one route per robot, every leg with a path; the objective
        is recomputed from ``distances``."""
        routes = getattr(solution, "routes", solution)
        v = []
        try:
            routes = [tuple(int(g) for g in as_indices(f"route {r}", route, size=self.distances.shape[0]))
                      for r, route in enumerate(routes)]
        except (TypeError, ValueError) as exc:
            return Verdict(False, None, (str(exc),))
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

    _rounds = heuristics.rounds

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

    _greedy = method("greedy", kind="heuristic")(heuristics.greedy)
    _iterative = method("iterative", kind="heuristic")(heuristics.iterative)
    _hungarian = method("hungarian", kind="heuristic")(heuristics.hungarian)
    _mtsp = method("mtsp", kind="heuristic", applies=lambda p: not p.closed)(heuristics.mtsp)
    _ortools = method("ortools", kind="heuristic", applies=lambda p: TourProblem in p.forms())(heuristics.ortools)
    _subset_dp = method("subset-dp", kind="exact", applies=lambda p: p.n <= SUBSET_DP_LIMIT)(exact.subset_dp)

    _local_search = method("local-search", kind="heuristic")(search.local_search)
    _polish_route = search.polish_route

    _single = search.single
    _relocate = search.relocate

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


