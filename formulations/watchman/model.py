r"""The watchman route problem with a restricted visibility range (A2's d-WRP, continuous sensing).

A point robot carries an omnidirectional sensor of range ``d``.  Two points are *d-visible* when the
segment between them lies in the free space ``W`` and is at most ``d`` long.  The **d-WRP** asks
for the shortest closed path in ``W`` from which every point of ``W`` is d-visible from some point
of the path:

.. math::  \min_{\gamma \text{ closed in } W} |\gamma| \quad\text{s.t.}\quad
           W = \bigcup_{p \in \gamma} V_d(p),

with :math:`V_d(p)` the visibility polygon of ``p`` clipped to the disk of radius ``d``
(:func:`formulations.geometry.mesh.visibility_polygon`).  ``d = inf`` is the classic watchman
route problem.

Methods (all take ``seed``; see :meth:`WatchmanRoute.methods`):

``"decoupled"``
    A2's reference: sensing locations for range ``d`` (Kazazakis–Argyros placement,
    :func:`~formulations.geometry.partition.sensing_locations`), then the optimal TSP through them
    on geodesic distances (``"highs-bc"`` branch-and-cut, the thesis uses Concorde), then the closed
    route of shortest paths.
``"cover-tspn"``
    A4's view: a convex cover set of the free space (convex unions of mesh triangles of diameter
    ``≤ d``) is the goal set of a TSP with neighbourhoods, solved by the sampled GTSP (Noon–Bean +
    LKH) in the map.  Visiting any point of a convex polygon of diameter ``≤ d`` inside ``W`` sees
    all of it, so the route covers ``W``.
``"som-wrp"``
    A2's self-organising map for the d-WRP with its initialisation by visible areas and its
    three-phase adaptation (options ``coverage="reach"|"cover-set"|"visibility"``, ``probe_edge``,
    ``simplify``, ``max_epochs``, ``patch``; see :func:`wrp_som`).  ``coverage="cover-set"`` is
    A2's coverage rule verbatim.  The default ``"reach"`` is **this project's own rule, not A2's**
    (:func:`~formulations.som.wrp_coverage.reach_pairs`: sound, and much less conservative).
    Measured on potholes (``benchmarks/results/watchman.md``; 20 runs per problem as A2): with
    A2's own rule the routes are shorter than the decoupled reference at d = inf and 5 m (PDM
    −37.9 %, −19.9 %) but *longer* at d = 3 and 2 m (+2.7 %, +13.7 %; +13.8 % on the generated
    hall at 3 m) — the opposite sign to A2 Table 4, whose SOM is shorter than the reference at
    every d ≥ 1.5 m on two or three of its maps: not reproduced.  With ``"reach"`` they are
    shorter at every d measured (−48.0, −39.8, −28.0, −16.9 %).

Time limits: every method keeps ``time_limit`` for the whole call by stages (see
:mod:`.methods`); an answer the limit cut has termination ``"time_limit"`` and says so, and is a
route that verifies or NO_SOLUTION.  :meth:`verify` itself is not cut.

No method here is exact (the d-WRP is NP-hard for finite ``d``); the decoupled route is **not** a
lower bound: A2 reports d-WRP routes up to 50 % shorter than it (Table 4).

Examples
--------
>>> from formulations.geometry import PolygonMap
>>> m = PolygonMap.rectangle(10, 6, holes=[[(3, 2), (4, 2), (4, 4), (3, 4)], [(6, 2), (7, 2), (7, 4), (6, 4)]])
>>> p = WatchmanRoute(m, visibility_range=4.0)
>>> r = p.solve("cover-tspn", seed=1)
>>> r.status.name, r.verdict.feasible
('FEASIBLE', True)
>>> ax = r.solution.plot()          # the map, the route and its covered area

References
----------
J. Faigl, L. Přeučil, "Inspection planning in the polygonal domain by self-organizing map",
Applied Soft Computing 11(8), 2011 (thesis paper A2), §2–§4, Algorithm 1, Tables 4 and A1
(digest_003.md §3, §1.3–1.4); J. Faigl, "Approximate solution of the multiple watchman routes
problem with restricted visibility range", IEEE TNN 21(10), 2010; J. Faigl, V. Vonásek, L. Přeučil,
"Visiting convex regions in a polygonal map", RAS 61(10), 2013 (A4) §1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
import shapely.affinity

from solvers import Model, Verdict, method

from ..common.polylines import drop_repeats, polyline_length, samples_along
from ..common.validation import point_violations
from ..geometry.mesh import convex_cover_set, triangulate
from ..geometry.polygon_map import PolygonMap
from ..geometry.visibility_graph import VisibilityGraph
from ..som.wrp_coverage import default_spacing
from . import bound, methods, routes
from .coverage import remove_clear_segments, remove_sampled
from .solution import WatchmanTour

__all__ = ["WatchmanRoute"]


#: a range beyond this many map diameters is stored as ``math.inf`` (equal visibility; 1e155 would
#: overflow the range polygons into empty ones)
RANGE_AS_INFINITE = 1e6
#: triangles of the free-space mesh per ``area / d²`` (measured on the generated maps: ≈ 11)
MESH_TRIANGLES_PER_CELL = 12.0
#: the methods build a mesh of diameter-``d`` triangles; beyond this many they would not finish
MAX_MESH_TRIANGLES = 50_000


@dataclass(frozen=True, eq=False)
class WatchmanRoute(Model):
    r"""The d-watchman route problem: the shortest closed path from which all of ``W`` is d-visible.

    Parameters
    ----------
    map : PolygonMap
        The domain ``W`` (its free space must be connected: one closed route cannot cover two
        components).
    visibility_range : float
        The sensing range ``d`` > 0 in metres, or ``math.inf`` (unrestricted visibility).
    start : (x, y), optional
        A point of the free space the route must pass through (it becomes the route's first point).
    coverage_tolerance : float
        Largest uncovered fraction of the free area :meth:`verify` accepts (default 10⁻³, see there).
    coverage_spacing : float, optional
        Sampling step along the route used by :meth:`verify` (default ``min(d, √A/4)/8`` with ``A``
        the free area).

    Raises
    ------
    TypeError
        ``map`` is not a PolygonMap; a non-numeric range, tolerance or spacing.
    ValueError
        ``visibility_range`` ≤ 0 or NaN; ``start`` not a finite point of the free space; a free space
        of several components; ``coverage_tolerance`` outside [0, 1); ``coverage_spacing`` ≤ 0.

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> p = WatchmanRoute(PolygonMap.rectangle(4, 3), visibility_range=math.inf)
    >>> p.verify(WatchmanTour(np.array([[2.0, 1.5]]))).feasible      # one point sees a convex room
    True
    >>> WatchmanRoute(PolygonMap.rectangle(4, 3), visibility_range=0)
    Traceback (most recent call last):
    ...
    ValueError: visibility_range must be a positive number of metres or math.inf, got 0

    References
    ----------
    A2 §2 (d-visibility, continuous sensing), digest_003.md §3.
    """

    map: PolygonMap
    visibility_range: float
    start: tuple | None = None
    coverage_tolerance: float = 1e-3
    coverage_spacing: float | None = None
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.map, PolygonMap):
            raise TypeError(f"map must be a PolygonMap, got {type(self.map).__name__}")
        d = self.visibility_range
        if isinstance(d, bool) or not isinstance(d, (int, float, np.integer, np.floating)):
            raise TypeError(f"visibility_range must be a number (metres) or math.inf, got {d!r}")
        if math.isnan(d) or not d > 0:
            raise ValueError(f"visibility_range must be a positive number of metres or math.inf, got {d!r}")
        d = float(d)
        diameter = float(np.hypot(*np.ptp(self.map.vertices, axis=0)))
        if math.isfinite(d) and d > RANGE_AS_INFINITE * diameter:
            d = math.inf  # sees the whole map from anywhere it sees: the same model, without overflow
        if math.isfinite(d):
            triangles = MESH_TRIANGLES_PER_CELL * self.map.area / d ** 2
            if triangles > MAX_MESH_TRIANGLES:
                raise ValueError(f"visibility_range = {d:g} m is too small for this map (free area "
                                 f"{self.map.area:.4g} m²): too large for these methods: n ≈ {triangles:.3g} mesh "
                                 f"triangles of diameter <= d, limit {MAX_MESH_TRIANGLES:,} (needs d >= "
                                 f"{math.sqrt(MESH_TRIANGLES_PER_CELL * self.map.area / MAX_MESH_TRIANGLES):.3g} m)")
        object.__setattr__(self, "visibility_range", d)
        if self.map.n_components != 1:
            raise ValueError(f"map: the free space has {self.map.n_components} components; one closed "
                             f"route cannot cover them all")
        if self.start is not None:
            try:
                s = np.asarray(self.start, dtype=float)
            except (TypeError, ValueError):
                raise TypeError(f"start must be an (x, y) point, got {self.start!r}") from None
            if s.shape != (2,) or not np.isfinite(s).all():
                raise ValueError(f"start = {self.start!r} is not a finite (x, y) point")
            if not self.map.contains(s[None])[0]:
                raise ValueError(f"start = {tuple(s.tolist())} is not in the free space of the map")
            object.__setattr__(self, "start", (float(s[0]), float(s[1])))
        tol = self.coverage_tolerance
        if isinstance(tol, bool) or not isinstance(tol, (int, float, np.integer, np.floating)):
            raise TypeError(f"coverage_tolerance must be a number, got {tol!r}")
        if not 0 <= tol < 1:
            raise ValueError(f"coverage_tolerance must lie in [0, 1), got {tol!r}")
        object.__setattr__(self, "coverage_tolerance", float(tol))
        h = self.coverage_spacing
        if h is not None:
            if isinstance(h, bool) or not isinstance(h, (int, float, np.integer, np.floating)):
                raise TypeError(f"coverage_spacing must be a number, got {h!r}")
            if not (h > 0 and math.isfinite(h)):
                raise ValueError(f"coverage_spacing must be a positive finite number, got {h!r}")
            object.__setattr__(self, "coverage_spacing", float(h))

    # ---- data ------------------------------------------------------------------------------
    @property
    def spacing(self) -> float:
        """The sampling step along a route used by :meth:`verify`."""
        if self.coverage_spacing is not None:
            return self.coverage_spacing
        return default_spacing(self.map, self.visibility_range)

    @property
    def start_point(self) -> np.ndarray | None:
        """The start as an array (None without one)."""
        return None if self.start is None else np.asarray(self.start, dtype=float)

    def _cached(self, key, make):
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    @property
    def visibility_graph(self):
        """The map's visibility graph (computed once)."""
        return self._cached("vg", lambda: VisibilityGraph(self.map))

    def mesh(self, max_edge: float | None = None):
        """The triangular mesh of the free space (cached per ``max_edge``; default: ``d`` for a
        finite range, the constrained Delaunay triangles for ``d = inf``)."""
        if max_edge is None and math.isfinite(self.visibility_range):
            max_edge = self.visibility_range
        return self._cached(("mesh", max_edge), lambda: triangulate(self.map, max_edge))

    def cover_set(self, max_edge: float | None = None):
        """The convex cover set of diameter ``d`` on :meth:`mesh` (cached)."""
        mesh = self.mesh(max_edge)
        return self._cached(("cover", id(mesh)), lambda: convex_cover_set(mesh, self.visibility_range))

    # ---- verification ------------------------------------------------------------------------
    def uncovered_region(self, polyline, deadline=None):
        """The part of ``W`` not d-visible from the route, and the covered part.

        Three sound steps, each of which can only under-state what the route covers:

        1. **Cover polygons the route passes through.**  Every polygon of the convex cover set
           (:meth:`cover_set`: convex unions of mesh triangles of diameter ``≤ d``, inside ``W``)
           that the route meets — shrunk by 10⁻⁹ of the map's size against rounding — is d-visible
           as a whole from the point where the route meets it (the segment between two points of a
           convex subset of ``W`` of diameter ``≤ d`` lies in ``W`` and is at most ``d`` long);
           what is left is the union of the mesh triangles in no such polygon (the mesh
           triangulates ``W``).
        2. **Clear segments** (finite ``d``): a route segment whose ``d``-neighbourhood lies in
           the free space d-sees all of it; those neighbourhoods (inscribed buffers) are removed
           (:func:`~formulations.watchman.coverage.remove_clear_segments`).
        3. **Sampled visibility.**  For what remains, the route's vertices and points on each
           segment at most :attr:`spacing` apart are the sample points, the vertices first; the
           d-visibility polygon of each (shapely,
           :func:`~formulations.geometry.mesh.visibility_polygon`; the range disk is an inscribed
           256-gon) is removed from it, a batch at a time, skipping the samples farther than ``d``
           from all of it, until the uncovered area is within the tolerance
           (:func:`~formulations.watchman.coverage.remove_sampled`; where GEOS's floating overlay
           fails, a snap-rounded one on a 10⁻⁹-of-the-map grid).

        The covered part is ``W`` minus the uncovered part, so the uncovered area reported is never
        smaller than the true one.  The sampling stops once the uncovered area is at most
        ``coverage_tolerance × area(W)``: the verdict of :meth:`verify` is the one of the full
        sampling, and the region reported may hold up to that much more than the full sampling
        leaves.  (A route's vertices are where its methods put their sensing locations; on a
        decoupled route at d = 0.5 m, 149 of 1777 samples reach the tolerance, 0.09 s against
        0.61 s for all of them.)

        Parameters
        ----------
        polyline : array_like, shape (k, 2)
        deadline : solvers.Deadline, optional
            When it passes, the sampling stops and the rest is reported as uncovered (still sound;
            the result is then not cached).

        Returns
        -------
        (uncovered, covered) : shapely geometries
        """
        d = self.visibility_range
        route = drop_repeats(np.asarray(polyline, dtype=float).reshape(-1, 2))
        pts = samples_along(route, self.spacing, vertices_first=True)
        key = pts.tobytes()
        hit = self._cache.get("uncovered")
        if hit is not None and hit[0] == key:
            return hit[1]
        uncovered = self._unvisited_triangles(route)
        uncovered, _ = remove_clear_segments(self.map, uncovered, route, d)
        uncovered, cut = remove_sampled(self.map, uncovered, pts, d, deadline,
                                        stop_area=self.coverage_tolerance * self.map.area)
        covered = shapely.difference(self.map.free_space, uncovered)
        if not cut:
            self._cache["uncovered"] = (key, (uncovered, covered))
        return uncovered, covered

    def _unvisited_triangles(self, route: np.ndarray):
        """The union of the mesh triangles (:meth:`mesh`, a triangulation of ``W``) that lie in no
        convex cover polygon ``route`` meets (each polygon shrunk by 10⁻⁹ of the map's size for
        the test, against rounding: a polygon the route only grazes counts as not met)."""
        cover = self.cover_set()
        key = ("cover-shrunk", id(cover))
        if key not in self._cache:
            scale = max(1.0, float(np.ptp(self.map.vertices, axis=0).max()))
            self._cache[key] = shapely.buffer(np.asarray(cover.polygons, dtype=object), -1e-9 * scale)
        line = shapely.Point(route[0]) if len(route) == 1 else shapely.LineString(route)
        hit = np.flatnonzero(shapely.intersects(self._cache[key], line))
        seen = np.zeros(cover.mesh.n_triangles, dtype=bool)
        for j in hit:
            seen[cover.members[j]] = True
        if seen.all():
            return shapely.Polygon()
        return shapely.union_all(shapely.polygons(cover.mesh.triangles[~seen]))

    def verify(self, solution: WatchmanTour) -> Verdict:
        """Check a route independently of any solver.

        * the polyline is finite, closed (first point = last point; a single point is a closed
          route) and lies in the free space (:meth:`PolygonMap.polyline_free`, exact);
        * it starts at ``start`` when one is set;
        * coverage: the uncovered area of :meth:`uncovered_region` is at most
          ``coverage_tolerance × area(W)``.  The sampled union of visibility polygons is a subset of
          the truly covered set, so a route that passes never covers less than reported (the
          tolerance absorbs the slivers between samples and the inscribed range polygon).

        The objective is the polyline's length; the uncovered area is named in the violations.
        """
        poly = np.asarray(getattr(solution, "polyline", np.empty((0, 2))), dtype=float)
        if poly.ndim != 2 or poly.shape[1:] != (2,) or len(poly) == 0:
            return Verdict(False, None, (f"polyline must be a non-empty (k, 2) array, got shape {poly.shape}",))
        if not np.isfinite(poly).all():
            return Verdict(False, None, ("polyline has a coordinate that is not finite",))
        bad = point_violations("polyline", poly)
        if bad:
            return Verdict(False, None, tuple(bad))
        try:
            return self._verify_geometry(solution, poly)
        except (shapely.errors.GEOSException, ValueError, FloatingPointError) as exc:
            return Verdict(False, None, (f"the geometry check failed on the polyline: {type(exc).__name__}: {exc}",))

    def _verify_geometry(self, solution, poly: np.ndarray) -> Verdict:
        viol = []
        length = polyline_length(poly)
        scale = max(1.0, float(np.ptp(self.map.vertices, axis=0).max()))
        if len(poly) > 1 and not np.allclose(poly[0], poly[-1], atol=1e-9 * scale, rtol=0):
            viol.append(f"polyline is not closed (starts at {poly[0].tolist()}, ends at {poly[-1].tolist()})")
        if not self.map.polyline_free(poly):
            viol.append("polyline leaves the free space (crosses an obstacle or the border)")
        if self.start is not None and not np.allclose(poly[0], self.start_point, atol=1e-9 * scale, rtol=0):
            viol.append(f"route must start at start = {self.start}, starts at {poly[0].tolist()}")
        if viol:
            return Verdict(False, length, tuple(viol))
        uncovered, covered = self.uncovered_region(poly)
        solution.coverage = covered
        area = float(uncovered.area)
        allowed = self.coverage_tolerance * self.map.area
        if area > allowed:
            viol.append(f"uncovered area {area:.6g} m² ({100 * area / self.map.area:.3g} % of the free area) "
                        f"exceeds the tolerance {allowed:.3g} m²")
        return Verdict(not viol, length, tuple(viol))

    # ---- the model contract --------------------------------------------------------------------
    def forms(self):
        """No intermediate form: the methods are the model's own."""
        return ()

    def to_dict(self) -> dict:
        """Plain JSON data (an infinite range is written as the string ``"inf"``)."""
        d = self.visibility_range
        return {"map": self.map.to_dict(), "visibility_range": d if math.isfinite(d) else "inf",
                "start": None if self.start is None else list(self.start),
                "coverage_tolerance": self.coverage_tolerance, "coverage_spacing": self.coverage_spacing}

    @classmethod
    def from_dict(cls, data: dict) -> "WatchmanRoute":
        """Inverse of :meth:`to_dict`."""
        d = data["visibility_range"]
        d = math.inf if d == "inf" else d
        start = data.get("start")
        return cls(PolygonMap.from_dict(data["map"]), d, None if start is None else tuple(start),
                   data.get("coverage_tolerance", 1e-3), data.get("coverage_spacing"))

    tour = routes.tour
    _geodesics = routes.geodesics

    _with_detours = routes.with_detours
    _rotate_to_start = routes.rotate_to_start

    _patch = routes.patch
    _repair_free = routes.repair_free

    _finish = routes.finish
    _method_decoupled = method("decoupled", kind="heuristic")(methods.method_decoupled)
    _method_cover_tspn = method("cover-tspn", kind="heuristic")(methods.method_cover_tspn)
    _method_som_wrp = method("som-wrp", kind="heuristic")(methods.method_som_wrp)
    lower_bound = bound.lower_bound


# ---------------------------------------------------------------------------------------------------
# A2's d-WRP self-organising map


