r"""Surveillance tours under SURFNav localisation uncertainty (thesis A7, A8): :class:`SurveillanceTour`.

A robot taught a closed route replays it with bearing-only navigation; its position covariance
evolves segment by segment by :mod:`.covariance` (``A = 0`` at the start goal).  A route visits every
goal; A7/A8 reach each goal through one **auxiliary waypoint** on a perimeter of radius ``d_p``
around it (in a polygon map: waypoints inside ``W``, several perimeters allowed, paths among
obstacles).  Two criteria:

.. math::  L = |\text{route}|, \qquad E_{max} = \max_g \sqrt{λ_{max}(A_g)}.

For single-objective solvers ``criterion`` picks ``"e_max"`` (default; with ``length_budget`` the
ε-constrained problem ``min E_max s.t. L ≤ budget``), ``"length"`` or ``"weighted"``
(``L + weight · E_max``); the Pareto front over waypoint choices is
:func:`formulations.surveillance.exact.pareto_front`.

Methods: ``simple`` (the TSP, no waypoints), ``single-perim`` (TSP + Thales-circle waypoints),
``dadapt-ring`` / ``dadapt-perim`` (A7's SOM, A8's in a map), ``exact`` (labels with Loewner
dominance over waypoint choices, every goal order for n ≤ 7).

Examples
--------
>>> p = SurveillanceTour([(0, 0), (50, 0), (50, 50), (0, 50)], 0, 19.0, waypoints_per_goal=8)
>>> r = p.solve("simple")
>>> round(r.solution.length, 3), round(r.solution.e_max, 3)
(200.0, 0.717)

References
----------
Faigl et al., 3rd Israeli Conf. on Robotics 2010 (A7) §III–V; ICRA 2012 (A8) §II–IV;
digest_003.md §8–§9.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from solvers import Model, Verdict, method

from ..common.polylines import polyline_length
from ..common.validation import as_float_array, check_choice, check_int, check_number
from ..geometry.polygon_map import PolygonMap
from ..geometry.visibility_graph import VisibilityGraph
from . import dadapt, exact, methods
from .covariance import LandmarkMap, NoiseModel, compose, localisation_error, propagate, segment_transfer
from .solution import SurveillanceRoute

__all__ = ["SurveillanceTour"]


@dataclass(frozen=True, eq=False)
class SurveillanceTour(Model):
    r"""Visit every goal on a closed route from ``start``, each through a perimeter waypoint.

    Parameters
    ----------
    goals : (n, 2) array, n ≥ 2
    start : int
        Index of the start goal (``A = 0`` there; the route starts and ends at it).
    perimeter_radius : float or sequence of float
        ``d_p`` > 0 (several radii: A8's multiple perimeters).
    waypoints_per_goal : int
        Equidistant points per perimeter (A7: 48).
    noise : NoiseModel
        η, τ, ρ and the ``S_11`` exponent (:class:`~.covariance.NoiseModel`).
    landmarks : LandmarkMap, optional
        A8's local landmark model; None: the global model ``exp(-s/ρ)``.
    map : PolygonMap, optional
        The domain ``W`` (None: the obstacle-free plane).
    criterion : {"e_max", "length", "weighted"}
    weight : float
        ``L + weight · E_max`` for ``criterion="weighted"``.
    length_budget : float, optional
        Routes longer than this are infeasible (the ε-constraint).

    Raises
    ------
    ValueError
        Fewer than two goals; a non-finite goal; negative or non-finite noise, radius or ρ; a goal
        outside ``W`` or unreachable from the start; a perimeter with no waypoint inside ``W``; a bad
        criterion, weight or budget.
    TypeError
        ``noise``, ``landmarks`` or ``map`` of the wrong type.

    Examples
    --------
    >>> SurveillanceTour([(0, 0)], 0, 5.0)
    Traceback (most recent call last):
    ...
    ValueError: goals: a surveillance tour needs at least 2 goals, got 1
    >>> SurveillanceTour([(0, 0), (9, 0)], 0, -1.0)
    Traceback (most recent call last):
    ...
    ValueError: perimeter_radius[0] must be > 0.0, got perimeter_radius[0] = -1.0
    """

    goals: np.ndarray
    start: int = 0
    perimeter_radius: float | tuple = 5.0
    waypoints_per_goal: int = 48
    noise: NoiseModel = field(default_factory=NoiseModel)
    landmarks: LandmarkMap | None = None
    map: PolygonMap | None = None
    criterion: str = "e_max"
    weight: float = 1.0
    length_budget: float | None = None
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        g = as_float_array("goals", self.goals, shape=(None, 2))
        if len(g) < 2:
            raise ValueError(f"goals: a surveillance tour needs at least 2 goals, got {len(g)}")
        object.__setattr__(self, "goals", g)
        object.__setattr__(self, "start", check_int("start", self.start, 0, len(g) - 1))
        radii = self.perimeter_radius
        radii = (radii,) if np.ndim(radii) == 0 else tuple(radii)
        if not radii:
            raise ValueError("perimeter_radius: at least one radius is needed")
        object.__setattr__(self, "perimeter_radius", tuple(
            check_number(f"perimeter_radius[{i}]", r, minimum=0.0, strict_minimum=True) for i, r in enumerate(radii)))
        object.__setattr__(self, "waypoints_per_goal", check_int("waypoints_per_goal", self.waypoints_per_goal, 1))
        if not isinstance(self.noise, NoiseModel):
            raise TypeError(f"noise must be a NoiseModel, got {type(self.noise).__name__}")
        if self.landmarks is not None and not isinstance(self.landmarks, LandmarkMap):
            raise TypeError(f"landmarks must be a LandmarkMap or None, got {type(self.landmarks).__name__}")
        if self.map is not None and not isinstance(self.map, PolygonMap):
            raise TypeError(f"map must be a PolygonMap or None, got {type(self.map).__name__}")
        check_choice("criterion", self.criterion, ("e_max", "length", "weighted"))
        object.__setattr__(self, "weight", check_number("weight", self.weight, minimum=0.0))
        if self.length_budget is not None:
            object.__setattr__(self, "length_budget",
                               check_number("length_budget", self.length_budget, minimum=0.0, strict_minimum=True))
        if np.unique(g, axis=0).shape[0] != len(g):
            raise ValueError("goals: two goals coincide")
        if self.map is not None:
            inside = self.map.contains(g)
            if not inside.all():
                k = int(np.flatnonzero(~inside)[0])
                raise ValueError(f"goals[{k}] = {g[k].tolist()} is not in the free space of the map")
            comp = self.map.component_of(g)
            if (comp != comp[self.start]).any():
                k = int(np.flatnonzero(comp != comp[self.start])[0])
                raise ValueError(f"goals[{k}] = {g[k].tolist()} cannot be reached from the start goal")
        for k, w in enumerate(self.waypoints):
            if len(w) == 0:
                raise ValueError(f"perimeter_radius {self.perimeter_radius}: goal {k} at {g[k].tolist()} has "
                                 f"no waypoint inside the map")

    # ---- data ------------------------------------------------------------------------------
    @property
    def n(self) -> int:
        return len(self.goals)

    @property
    def waypoints(self) -> list:
        """``P_g`` per goal: equidistant points on every perimeter, those inside ``W`` and in the
        start goal's component (A8)."""
        if "waypoints" not in self._cache:
            k = self.waypoints_per_goal
            t = 2 * np.pi * np.arange(k) / k
            ring = np.vstack([r * np.column_stack([np.cos(t), np.sin(t)]) for r in self.perimeter_radius])
            out = []
            for c in self.goals:
                pts = c + ring
                if self.map is not None:
                    ok = self.map.contains(pts)
                    ok[ok] = self.map.component_of(pts[ok]) == self.map.component_of(self.goals[[self.start]])[0]
                    pts = pts[ok]
                out.append(pts)
            self._cache["waypoints"] = out
        return self._cache["waypoints"]

    @property
    def point_paths(self):
        """Exact shortest paths among obstacles between all goals and waypoints (map only; goals first)."""
        if "paths" not in self._cache:
            pts = np.vstack([self.goals] + self.waypoints)
            self._cache["paths"] = VisibilityGraph(self.map).point_paths(pts)
        return self._cache["paths"]

    def point_index(self, goal: int, waypoint: int | None = None) -> int:
        """Index in :attr:`point_paths` of a goal (``waypoint`` None) or of one of its waypoints."""
        if waypoint is None:
            return goal
        return self.n + sum(len(w) for w in self.waypoints[:goal]) + waypoint

    def leg(self, p, q, ip: int | None = None, iq: int | None = None) -> np.ndarray:
        """The path polyline from ``p`` to ``q``: straight in the plane, the exact shortest path in
        the map (through :attr:`point_paths` when both indices are given)."""
        p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
        if self.map is None:
            return np.array([p, q])
        if ip is not None and iq is not None:
            return self.point_paths.path(ip, iq)
        if "graph" not in self._cache:
            self._cache["graph"] = VisibilityGraph(self.map)
        return self._cache["graph"].shortest_path(p, q)[1]

    def leg_transfer(self, p, q, ip=None, iq=None):
        """``(Φ, Q, length)`` of the leg ``p → q`` (:func:`~.covariance.compose` of its segments)."""
        poly = self.leg(p, q, ip, iq)
        N, T, s = segment_transfer(poly[:-1], poly[1:], self.noise, self.landmarks)
        Phi, Q = compose(N, T)
        return Phi, Q, float(s.sum())

    def route(self, order, choice, label: str = "") -> SurveillanceRoute:
        """The route visiting goals ``order`` (starting with ``start``; the start is visited again at
        the end), each goal after its waypoint ``choice[k]`` (an index into ``waypoints[g]``, a point
        ``(x, y)``, or None/-1: straight to the goal); ``choice`` has one entry per goal in
        ``order`` and the last entry of ``order``'s rotation is the start's return."""
        order = [int(g) for g in order]
        if order[0] != self.start or sorted(order) != list(range(self.n)):
            raise ValueError(f"order must be a permutation of the goals starting with start = {self.start}, got {order}")
        seq = order[1:] + [order[0]]
        pts, idx, wps = [self.goals[self.start]], [self.start], np.full((self.n, 2), np.nan)
        names = []
        for g, c in zip(seq, choice):
            if c is not None and not (np.ndim(c) == 0 and int(c) < 0):
                if np.ndim(c) == 0:
                    w, iw = self.waypoints[g][int(c)], self.point_index(g, int(c))
                else:
                    w, iw = np.asarray(c, dtype=float), None
                pts.append(w), idx.append(iw)
                wps[g] = w
            pts.append(self.goals[g]), idx.append(g)
            names.append(g)
        poly = [pts[0][None]]
        visits = np.zeros(self.n, dtype=np.int64)
        for k in range(1, len(pts)):
            piece = self.leg(pts[k - 1], pts[k], idx[k - 1], idx[k])
            poly.append(piece[1:])
            if idx[k] is not None and idx[k] < self.n and np.array_equal(pts[k], self.goals[idx[k]]):
                visits[idx[k]] = sum(len(x) for x in poly) - 1
        return SurveillanceRoute(np.vstack(poly), visits, wps, self.goals, self.map, self.perimeter_radius, label)

    # ---- verification ------------------------------------------------------------------------
    def evaluate(self, polyline, visits):
        """``(L, goal covariances, goal errors)`` of a route (no feasibility checks)."""
        poly = np.asarray(polyline, dtype=float)
        A = propagate(poly, self.noise, landmarks=self.landmarks)
        Ag = A[np.asarray(visits, dtype=np.int64)]
        return polyline_length(poly), Ag, localisation_error(Ag)

    def objective_of(self, length: float, e_max: float) -> float:
        """The single objective of :attr:`criterion`."""
        return {"e_max": e_max, "length": length, "weighted": length + self.weight * e_max}[self.criterion]

    def verify(self, solution: SurveillanceRoute) -> Verdict:
        """Recompute ``L`` and ``E_max`` from the route itself and check it.

        * the polyline is a finite (k, 2) array, starts and ends at the start goal, and lies in ``W``;
        * ``visits`` names, for every goal, a vertex equal to it (the start's is the last vertex);
        * ``L ≤ length_budget`` when a budget is set.

        The covariances are propagated along the polyline from ``A = 0`` (:func:`~.covariance.propagate`);
        ``solution.length``, ``e_max``, ``goal_errors`` and ``goal_covariances`` are filled in.
        """
        poly = np.asarray(getattr(solution, "polyline", np.empty((0, 2))), dtype=float)
        if poly.ndim != 2 or poly.shape[1:] != (2,) or len(poly) < 2:
            return Verdict(False, None, (f"polyline must be a (k, 2) array with k >= 2, got shape {poly.shape}",))
        if not np.isfinite(poly).all():
            return Verdict(False, None, ("polyline has a coordinate that is not finite",))
        visits = np.asarray(getattr(solution, "visits", ()), dtype=float)
        viol = []
        scale = 1e-7 * max(1.0, float(np.abs(self.goals).max()))
        s = self.goals[self.start]
        if not (np.allclose(poly[0], s, atol=scale, rtol=0) and np.allclose(poly[-1], s, atol=scale, rtol=0)):
            viol.append(f"the route must start and end at the start goal {s.tolist()}")
        if visits.shape != (self.n,) or not np.all(visits == np.round(visits)) or \
                (visits < 0).any() or (visits >= len(poly)).any():
            return Verdict(False, polyline_length(poly), tuple(viol + [f"visits must be {self.n} vertex indices"]))
        visits = visits.astype(np.int64)
        off = np.linalg.norm(poly[visits] - self.goals, axis=1) > scale
        for g in np.flatnonzero(off)[:3]:
            viol.append(f"goal {g} at {self.goals[g].tolist()} is not at route vertex {visits[g]}")
        if visits[self.start] != len(poly) - 1:
            viol.append("the start goal's visit must be the route's last vertex (its return)")
        if self.map is not None and not self.map.polyline_free(poly):
            viol.append("the route leaves the free space of the map")
        length, Ag, err = self.evaluate(poly, visits)
        e_max = float(err.max())
        solution.length, solution.e_max, solution.goal_errors, solution.goal_covariances = length, e_max, err, Ag
        if self.length_budget is not None and length > self.length_budget * (1 + 1e-9):
            viol.append(f"route length {length:.6g} exceeds length_budget = {self.length_budget:.6g}")
        return Verdict(not viol, self.objective_of(length, e_max), tuple(viol))

    def forms(self):
        """No intermediate form: the methods are the model's own (inner TSPs take ``tour_method``)."""
        return ()

    def tour_distances(self) -> np.ndarray:
        """Goal-to-goal path lengths (Euclidean, or geodesic in the map)."""
        if self.map is None:
            return np.linalg.norm(self.goals[:, None] - self.goals[None], axis=2)
        return self.point_paths.lengths[:self.n, :self.n]

    _method_simple = method("simple", kind="heuristic")(methods.method_simple)
    _method_single_perim = method("single-perim", kind="heuristic")(methods.method_single_perim)
    _method_dadapt_ring = method("dadapt-ring", kind="heuristic")(dadapt.method_dadapt_ring)
    _method_dadapt_perim = method("dadapt-perim", kind="heuristic")(dadapt.method_dadapt_perim)
    _method_exact = method("exact", kind="exact", applies=lambda p: p.n <= 7)(exact.method_exact)
