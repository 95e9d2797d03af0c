r"""Multi-goal path planning in a polygonal map: the non-Euclidean TSP in ``W``.

A robot must visit ``n`` goals in a map with obstacles and return, along collision-free shortest
paths.  With geodesic distances :math:`d(g_i, g_j)` (exact shortest paths among the obstacles,
:mod:`formulations.geometry.visibility_graph`) the problem is the TSP

.. math::  \min_{\pi}\ \sum_{k=1}^{n} d(g_{\pi_k}, g_{\pi_{k+1}}), \qquad \pi_{n+1} = \pi_1,

so :class:`MultiGoalTour` compiles to :class:`solvers.TourProblem` and any tour back-end
(``"highs-bc"``, ``"lkh"``, ``"ortools"``, ``"2opt"``, ...) solves it; the thesis's self-organising
maps are registered as the model's own methods (``"som"``, ``"som-modified"``, ``"coadaptive"``,
``"coadaptive-modified"``, ``"som-inspection"``; :mod:`formulations.som`).  An empty map (``map =
None``) is the Euclidean TSP.

References
----------
J. Faigl, *Multi-Goal Path Planning in Mobile Robotic Tasks*, habilitation thesis, CTU Prague 2013:
A1 (Information Sciences 2011) §2–3 and A2 (Applied Soft Computing 2011) §2 (digest §2, §3).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely

from solvers import LinearProgram, Model, Result, Status, Verdict, method
from solvers.forms import TourProblem
from solvers.reductions.mtz import tour_problem_to_mtz
from solvers.tours import polish as polish_order

from .common.validation import as_indices, check_memory, point_violations
from .geometry.polygon_map import PolygonMap
from .geometry.visibility_graph import PointPaths, VisibilityGraph
from .som import coadaptive_net, inspection_som, sme

__all__ = ["MultiGoalTour", "MultiGoalTourSolution", "UnreachableGoals"]


@dataclass
class MultiGoalTourSolution:
    """A closed multi-goal tour: the goal sequence and the obstacle-avoiding polyline.

    Attributes
    ----------
    order : list of int
        Goal indices in visiting order (the tour returns to ``order[0]``).
    polyline : ndarray, shape (k, 2)
        The full path, starting and ending at ``goals[order[0]]``.
    goals : ndarray, shape (n, 2)
    map : PolygonMap or None
    """
    order: list
    polyline: np.ndarray
    goals: np.ndarray
    map: PolygonMap | None = None
    ring: np.ndarray | None = field(default=None, repr=False)

    @property
    def length(self) -> float:
        """Euclidean length of the polyline."""
        return float(np.linalg.norm(np.diff(self.polyline, axis=0), axis=1).sum())

    def plot(self, ax=None, *, color="C0", show_ring: bool = False):
        """Draw the map, the goals and the tour; returns the axes."""
        import matplotlib.pyplot as plt

        if self.map is not None:
            ax = self.map.plot(ax)
        elif ax is None:
            _, ax = plt.subplots(figsize=(5, 5))
            ax.set_aspect("equal")
        ax.plot(self.polyline[:, 0], self.polyline[:, 1], "-", color=color, lw=1.5, zorder=3, label="tour")
        ax.plot(self.goals[:, 0], self.goals[:, 1], "o", color="C3", ms=3, zorder=4, label="goals")
        if show_ring and self.ring is not None:
            r = np.vstack([self.ring, self.ring[:1]])
            ax.plot(r[:, 0], r[:, 1], ".-", color="C2", ms=2, lw=0.6, zorder=5)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.legend(fontsize=8, loc="best")
        ax.set_title(f"multi-goal tour: length {self.length:.4g} m")
        return ax


@dataclass(frozen=True)
class UnreachableGoals:
    """Infeasibility certificate: two goals in different connected components of the free space."""
    goal: int
    other: int
    components: tuple[int, int]


@dataclass(frozen=True, eq=False)
class MultiGoalTour(Model):
    r"""Visit every goal in a polygonal map and return, along collision-free paths of least length.

    Parameters
    ----------
    map : PolygonMap or None
        The domain ``W``; None is the obstacle-free plane (the Euclidean TSP).
    goals : array_like, shape (n, 2)
        Goal positions (sensing locations), n >= 2, distinct, in the free space.
    start : int, optional
        Index of the goal the tour starts and ends at (a closed tour: it fixes only where the
        reported sequence begins).  Default: goal 0.

    Raises
    ------
    ValueError
        Fewer than 2 goals, a goal that is not finite, outside the map or inside an obstacle, two
        goals at the same position, ``start`` out of range.
    TypeError
        ``map`` is not a PolygonMap.

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]])
    >>> p = MultiGoalTour(m, [(2, 5), (8, 5), (5, 9), (5, 1)])
    >>> r = p.solve("som-modified", seed=1)
    >>> r.status.name, round(r.objective, 3)
    ('FEASIBLE', 20.079)
    >>> r.solution.order
    [0, 3, 1, 2]
    >>> r.solution.polyline[:3].tolist()
    [[2.0, 5.0], [4.0, 2.0], [5.0, 1.0]]

    References
    ----------
    Faigl 2013, A1 §2 (the non-Euclidean TSP in ``W``) and A2 §2 (discrete sensing).
    """

    map: PolygonMap | None
    goals: np.ndarray
    start: int | None = None
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.map is not None and not isinstance(self.map, PolygonMap):
            raise TypeError(f"map must be a PolygonMap or None, got {type(self.map).__name__}")
        try:
            g = np.array(self.goals, dtype=float)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"goals must be an (n, 2) array of positions: {exc}") from None
        if g.ndim != 2 or g.shape[1] != 2:
            raise ValueError(f"goals must have shape (n, 2), got {g.shape}")
        n = g.shape[0]
        if n < 2:
            raise ValueError(f"goals: a tour needs at least 2 goals, got n = {n}")
        bad = np.flatnonzero(~np.isfinite(g).all(axis=1) | (np.abs(np.nan_to_num(g)) > 1e15).any(axis=1))
        if bad.size:
            raise ValueError(f"goals[{bad[0]}] = {g[bad[0]].tolist()} is not finite (or beyond 1e15)")
        if self.map is not None:
            inside = self.map.contains(g)
            if not inside.all():
                i = int(np.flatnonzero(~inside)[0])
                in_border = shapely.intersects_xy(shapely.Polygon(self.map.border), g[i, 0], g[i, 1])
                where = "inside an obstacle" if in_border else "outside the map"
                raise ValueError(f"goals[{i}] = {g[i].tolist()} is {where}, not in the free space")
        _, first, counts = np.unique(g, axis=0, return_index=True, return_counts=True)
        if (counts > 1).any():
            k = int(np.flatnonzero(counts > 1)[0])
            i = int(first[k])
            j = int(next(j for j in range(n) if j != i and (g[j] == g[i]).all()))
            raise ValueError(f"goals[{i}] and goals[{j}] are the same position {g[i].tolist()}")
        if self.start is not None:
            if isinstance(self.start, bool) or not isinstance(self.start, (int, np.integer)):
                raise TypeError(f"start must be a goal index, got {self.start!r}")
            if not 0 <= int(self.start) < n:
                raise ValueError(f"start = {self.start} is not a goal index in 0..{n - 1}")
            object.__setattr__(self, "start", int(self.start))
        g.setflags(write=False)
        object.__setattr__(self, "goals", g)

    # ---- geometry, cached ----------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of goals."""
        return int(self.goals.shape[0])

    @property
    def visibility_graph(self) -> VisibilityGraph:
        """The map's visibility graph (computed once)."""
        if "vg" not in self._cache:
            self._cache["vg"] = VisibilityGraph(self.map)
        return self._cache["vg"]

    @property
    def paths(self) -> PointPaths:
        """Exact shortest paths between all goals (computed once)."""
        if "paths" not in self._cache:
            # the (n, n) geodesic matrix and the (n, n, 2) coordinate differences behind it
            check_memory("MultiGoalTour (all-pairs goal distances)", self.n, 3 * 8.0 * self.n ** 2)
            self._cache["paths"] = self.visibility_graph.point_paths(self.goals)
        return self._cache["paths"]

    @property
    def distances(self) -> np.ndarray:
        """The (n, n) geodesic distance matrix (inf between goals in different components)."""
        return self.paths.lengths

    def unreachable(self) -> UnreachableGoals | None:
        """The first goal that cannot be reached from goal 0 (None when all can)."""
        if self.map is None or self.map.n_components == 1:
            return None
        comp = self.map.component_of(self.goals)
        bad = np.flatnonzero(comp != comp[0])
        if bad.size == 0:
            return None
        i = int(bad[0])
        return UnreachableGoals(i, 0, (int(comp[i]), int(comp[0])))

    def infeasibility_certificate(self) -> UnreachableGoals | None:
        """Two goals in different free-space components, when there are any."""
        return self.unreachable()

    def verify_certificate(self, certificate: Any) -> Verdict:
        """Check that the two goals of the certificate lie in different components of ``W``."""
        if not isinstance(certificate, UnreachableGoals) or self.map is None:
            return Verdict(False, None, ("not an UnreachableGoals certificate for a map",))
        comp = self.map.component_of(self.goals[[certificate.goal, certificate.other]])
        if comp[0] >= 0 and comp[1] >= 0 and comp[0] != comp[1]:
            return Verdict(True, None)
        return Verdict(False, None, (f"goals {certificate.goal} and {certificate.other} are in the same component",))

    def infeasible_result(self) -> Result | None:
        """``Result(INFEASIBLE)`` naming the unreachable goal, or None when every goal is reachable."""
        u = self.unreachable()
        if u is None:
            return None
        return Result(Status.INFEASIBLE, certificate=u,
                      message=f"goal {u.goal} at {self.goals[u.goal].tolist()} cannot be reached from goal "
                              f"{u.other}: they lie in different components of the free space")

    def presolve(self) -> Result | None:
        """Back-end methods report an unreachable goal as ``INFEASIBLE`` (see :meth:`infeasible_result`)."""
        return self.infeasible_result()

    # ---- compile / decode / verify ---------------------------------------------------------------
    def forms(self):
        """``TourProblem`` (every tour back-end), then the MTZ ``LinearProgram`` for the generic
        MILP back-ends (small n: a cross-check)."""
        return (TourProblem, LinearProgram)

    def compile(self, form=TourProblem):
        """The :class:`TourProblem` on the geodesic distance matrix (or its MTZ MILP for
        ``LinearProgram``, :func:`solvers.tours.tour_problem_to_mtz`); decode builds the polyline.

        Raises
        ------
        ValueError
            When a goal is unreachable (the tour problem would have infinite distances); the model's
            own methods report this as ``Status.INFEASIBLE`` instead.
        """
        if form not in (TourProblem, LinearProgram):
            raise TypeError(f"MultiGoalTour compiles to TourProblem or LinearProgram, not "
                            f"{getattr(form, '__name__', form)}")
        bad = self.infeasible_result()
        if bad is not None:
            raise ValueError(f"the multi-goal tour is infeasible: {bad.message}")
        ir = TourProblem(self.distances, closed=True)
        if form is LinearProgram:

            lp, to_order = tour_problem_to_mtz(ir)
            return lp, lambda x: self.solution_from_order(to_order(x))
        return ir, self.solution_from_order

    def solution_from_order(self, order, ring=None) -> MultiGoalTourSolution:
        """The solution (goal sequence rotated to ``start`` and its shortest-path polyline) of a
        goal order."""
        order = [int(i) for i in np.asarray(order).ravel()]
        s = self.start if self.start is not None else 0
        if s in order:
            k = order.index(s)
            order = order[k:] + order[:k]
        return MultiGoalTourSolution(order, self.paths.tour_polyline(order), np.asarray(self.goals), self.map, ring)

    def tour_length(self, order) -> float:
        """Geodesic length of the closed tour through the goals in ``order``."""
        o = np.asarray(order, dtype=np.int64)
        return float(self.distances[o, np.roll(o, -1)].sum())

    def verify(self, solution: MultiGoalTourSolution) -> Verdict:
        """Check the tour independently of any solver, on the true geometry.

        The goal sequence must be a permutation of all goals (starting at ``start`` when set); the
        polyline must be closed, pass through the goals in that order and lie in the free space
        (shapely's exact predicates).  The objective is the polyline's Euclidean length.
        """
        violations = []
        n = self.n
        try:
            order = as_indices("order", getattr(solution, "order", []), size=n).tolist()
            poly = np.asarray(getattr(solution, "polyline", np.empty((0, 2))), dtype=float).reshape(-1, 2)
        except (TypeError, ValueError) as exc:
            return Verdict(False, None, (str(exc),))
        bad = point_violations("polyline", poly)
        if bad:
            return Verdict(False, None, tuple(bad))
        if sorted(order) != list(range(n)):
            missing = sorted(set(range(n)) - set(order))
            violations.append(f"order is not a permutation of the {n} goals (missing {missing[:5]}, "
                              f"{len(order)} entries)")
        if self.start is not None and order and order[0] != self.start:
            violations.append(f"tour starts at goal {order[0]}, not at start = {self.start}")
        if len(poly) < 2 or not np.allclose(poly[0], poly[-1]):
            violations.append("polyline is not closed")
        if not violations:
            # the goals must appear as polyline vertices, in order
            k = 0
            tol = 1e-9 * max(1.0, float(np.abs(self.goals).max()))
            for gi in order:
                hits = np.flatnonzero(np.linalg.norm(poly[k:] - self.goals[gi], axis=1) <= tol)
                if hits.size == 0:
                    violations.append(f"polyline does not pass goal {gi} in the tour order")
                    break
                k += int(hits[0])
            if self.map is not None and not _polyline_free(self.map, poly, violations):
                violations.append("polyline leaves the free space (crosses an obstacle or the border)")
        objective = float(np.linalg.norm(np.diff(poly, axis=0), axis=1).sum()) if len(poly) else None
        return Verdict(not violations, objective, tuple(violations))

    # ---- the thesis's self-organising maps (formulations.som) --------------------------------
    def _run_som(self, fn, polish: bool = False, **kw) -> Result:
        """Run a SOM; with ``polish=True`` improve its tour by 2-opt and Or-opt on the geodesic
        matrix (:func:`solvers.tours.polish`), a polish step that never lengthens the tour."""
        res = fn(self, **kw)
        if polish and res.status.has_solution:

            order = polish_order(TourProblem(self.distances), res.solution.order)
            res.solution = self.solution_from_order(order, ring=res.solution.ring)
            res.objective = self.tour_length(order)
            res.message += "; polished by 2-opt/Or-opt"
        return res

    @method("som", kind="heuristic")
    def _som(self, *, time_limit=None, seed=None, threads=None, **options):
        """Somhom's SME in W, as in the thesis's original variant (A1 §4.1, Table 9)."""
        return self._run_som(sme, variant="original", time_limit=time_limit, seed=seed, **options)

    @method("som-modified", kind="heuristic")
    def _som_modified(self, *, time_limit=None, seed=None, threads=None, **options):
        """Modified SME: hull initialisation, informed winner, beta-condition, Zhang-Bai-Hu rules (A1 Table 9)."""
        return self._run_som(sme, variant="modified", time_limit=time_limit, seed=seed, **options)

    @method("coadaptive", kind="heuristic")
    def _coadaptive(self, *, time_limit=None, seed=None, threads=None, **options):
        """Cochrane and Beasley's co-adaptive net in W, original parameters (A1 §4.2, Table 9)."""
        return self._run_som(coadaptive_net, variant="original", time_limit=time_limit, seed=seed, **options)

    @method("coadaptive-modified", kind="heuristic")
    def _coadaptive_modified(self, *, time_limit=None, seed=None, threads=None, **options):
        """Modified co-adaptive net: center init, informed winner, beta-condition, MSNF, alpha = 0.1 (A1 Table 9)."""
        return self._run_som(coadaptive_net, variant="modified", time_limit=time_limit, seed=seed, **options)

    @method("som-inspection", kind="heuristic")
    def _som_inspection(self, *, time_limit=None, seed=None, threads=None, **options):
        """A2's schema: segment-based winner selection with node creation and deletion (A2 Algorithm 1)."""
        return self._run_som(inspection_som, time_limit=time_limit, seed=seed, **options)

    # ---- serialisation -----------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {"map": None if self.map is None else self.map.to_dict(), "goals": self.goals.tolist(),
                "start": self.start}

    @classmethod
    def from_dict(cls, data: dict) -> "MultiGoalTour":
        m = data.get("map")
        return cls(None if m is None else PolygonMap.from_dict(m), data["goals"], data.get("start"))



def suite_examples(quick: bool) -> list[tuple[str, object]]:
    """Seeded generated instances of this family for :func:`solvers.compare` and ``navopt demo``
    (``quick``: fewer and smaller)."""
    m = PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]])
    out = []
    for s in range(1 if quick else 3):
        rng = np.random.default_rng(s)
        xs = np.concatenate([rng.uniform(0.5, 3.5, 3), rng.uniform(6.5, 9.5, 3)])  # both sides of the wall
        out.append((f"multigoal-s{s}", MultiGoalTour(m, [(float(x), float(y)) for x, y in
                                                         zip(xs, rng.uniform(0.5, 9.5, 6))])))
    return out


def _polyline_free(map: PolygonMap, poly: np.ndarray, violations: list) -> bool:
    """``map.polyline_free(poly)``; a geometry-library error becomes a violation, not an exception."""
    try:
        return bool(map.polyline_free(poly))
    except (shapely.errors.GEOSException, ValueError) as exc:
        violations.append(f"the free-space test failed on the polyline: {type(exc).__name__}: {exc}")
        return True
