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
    ``simplify``, ``max_epochs``, ``patch``; see :func:`_wrp_som`).  ``coverage="cover-set"`` is
    A2's coverage rule verbatim; the default ``"reach"`` is a sound, much less conservative rule
    (:func:`_reach_pairs`) with which the SOM's routes are as much shorter than the reference as
    A2 Table 4 reports (``benchmarks/results/watchman.md``).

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
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp
import shapely
import shapely.affinity
from shapely.geometry import LineString, Point

from solvers import Model, Result, Status, Verdict, method

from .geometry.polygon_map import PolygonMap

__all__ = ["WatchmanRoute", "WatchmanTour", "WatchmanBound", "WRP_SOM_PARAMETERS"]

#: A2 §4.4 and §3 (digest §3): parameters of the d-WRP SOM
WRP_SOM_PARAMETERS = dict(
    sigma0=10.0,            # σ, the neighbourhood gain
    learning_rate=0.6,      # μ (fixed)
    neighbouring_factor=8.0,  # f: neighbourhood limit δ = m/f (A2 prints "δ = mf", digest §13 item 4)
    alpha=0.1,              # listed by A2 §4.4; the per-epoch rule it gives is σ ← σ(1 − 0.001k), so unused
    deletion_steps=8,       # s: nodes that did not win in the last s epochs are deleted (phase 1)
    max_epochs=180,         # termination: all triangles covered, or 180 steps
    initial_nodes=0.1,      # initial m = 0.1 × number of triangles
    phase_one=0.85,         # creation and deletion until 85 % of the triangles are covered
    phase_two=0.95,         # creation without deletion until 95 %
    beta_min=1e-5,          # β-condition: neighbours move only when β > 10⁻⁵
)


def _closed(poly: np.ndarray) -> np.ndarray:
    """Close a polyline (append its first point unless it already ends there)."""
    poly = np.asarray(poly, dtype=float).reshape(-1, 2)
    if len(poly) > 1 and not np.array_equal(poly[0], poly[-1]):
        poly = np.vstack([poly, poly[:1]])
    return poly


def _drop_repeats(poly: np.ndarray) -> np.ndarray:
    """Remove consecutive duplicate vertices (keeps at least one)."""
    poly = np.asarray(poly, dtype=float).reshape(-1, 2)
    if len(poly) < 2:
        return poly
    keep = np.r_[True, np.any(np.diff(poly, axis=0) != 0, axis=1)]
    return poly[keep]


def _polyline_length(poly: np.ndarray) -> float:
    poly = np.asarray(poly, dtype=float).reshape(-1, 2)
    return float(np.linalg.norm(np.diff(poly, axis=0), axis=1).sum()) if len(poly) > 1 else 0.0


def _samples_along(poly: np.ndarray, spacing: float) -> np.ndarray:
    """The vertices of a polyline plus points on every segment at most ``spacing`` apart."""
    poly = np.asarray(poly, dtype=float).reshape(-1, 2)
    if len(poly) < 2:
        return poly.copy()
    a, b = poly[:-1], poly[1:]
    seg = np.linalg.norm(b - a, axis=1)
    k = np.maximum(1, np.ceil(seg / spacing).astype(np.int64))
    owner = np.repeat(np.arange(len(seg)), k)
    start = np.repeat(np.cumsum(k) - k, k)
    t = (np.arange(owner.size) - start) / k[owner]
    pts = a[owner] + t[:, None] * (b[owner] - a[owner])
    return np.vstack([pts, poly[-1:]])


@dataclass
class WatchmanTour:
    """A watchman route: a closed polyline in the free space.

    Attributes
    ----------
    polyline : ndarray, shape (k, 2)
        The route; first and last points coincide (a single point is the degenerate closed route
        of a robot that sees everything from where it stands).
    map : PolygonMap
    visibility_range : float
        The sensing range ``d`` the route was planned for (used to draw its covered area).
    nodes : ndarray, optional
        Points to draw on the route (sensing locations of ``"decoupled"``, SOM ring nodes, ...).
    coverage : shapely geometry, optional
        The covered area measured by :meth:`WatchmanRoute.verify` (filled in by it).
    """

    polyline: np.ndarray
    map: PolygonMap | None = field(default=None, repr=False)
    visibility_range: float = math.inf
    nodes: np.ndarray | None = field(default=None, repr=False)
    coverage: Any = field(default=None, repr=False)

    @property
    def length(self) -> float:
        """Euclidean length of the polyline."""
        return _polyline_length(self.polyline)

    def plot(self, ax=None, coverage: bool = True, *, color="C0"):
        """Draw the map, the covered area (translucent, when ``coverage``) and the route; returns
        the axes."""
        import matplotlib.pyplot as plt

        if self.map is not None:
            ax = self.map.plot(ax)
        elif ax is None:
            _, ax = plt.subplots(figsize=(5, 5))
            ax.set_aspect("equal")
        if coverage and self.map is not None:
            cov = self.coverage
            if cov is None:
                from .geometry.mesh import covered_region

                spacing = _default_spacing(self.map, self.visibility_range)
                cov = covered_region(self.map, _samples_along(self.polyline, spacing), self.visibility_range)
            _fill(ax, cov, color="C2", alpha=0.3, zorder=1.5)
            _fill(ax, shapely.difference(self.map.free_space, cov), color="C3", alpha=0.5, zorder=1.6)
        p = np.asarray(self.polyline)
        ax.plot(p[:, 0], p[:, 1], "-" if len(p) > 1 else "o", color=color, lw=1.5, zorder=3)
        if self.nodes is not None and len(self.nodes):
            ax.plot(self.nodes[:, 0], self.nodes[:, 1], ".", color="C3", ms=3, zorder=4)
        d = "∞" if not math.isfinite(self.visibility_range) else f"{self.visibility_range:g}"
        ax.set_title(f"watchman route, d = {d}: length {self.length:.2f}")
        return ax


def _fill(ax, geom, **kw) -> None:
    """Fill a shapely (multi)polygon with its holes left open."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    for g in getattr(geom, "geoms", [geom]):
        if g.is_empty or g.geom_type != "Polygon" or g.area <= 0:
            continue
        g = shapely.geometry.polygon.orient(g, 1.0)
        rings = [np.asarray(g.exterior.coords)] + [np.asarray(r.coords) for r in g.interiors]
        path = Path.make_compound_path(*[Path(r, closed=True) for r in rings])
        ax.add_patch(PathPatch(path, lw=0, **kw))


def _default_spacing(map: PolygonMap, d: float) -> float:
    """Sampling step along a route for the coverage check: ``min(d, √A / 4) / 8``."""
    return min(d, math.sqrt(map.area) / 4.0) / 8.0


@dataclass
class WatchmanBound:
    """A proven lower bound on the d-WRP optimum (see :meth:`WatchmanRoute.lower_bound`).

    Attributes
    ----------
    value : float
        Every feasible route is at least this long.
    status : str
        Status of the exact TSPN behind it (``"OPTIMAL"``: the witness TSPN was solved exactly;
        ``"FEASIBLE"``: its time limit stopped it and ``value`` is its proven bound).
    witnesses : ndarray, shape (k, 2)
    regions : tuple of shapely.Polygon
        The (enlarged) convex hulls of the witnesses' d-visibility regions.
    message : str
    """

    value: float
    status: str
    witnesses: np.ndarray
    regions: tuple = field(repr=False)
    message: str = ""

    def plot(self, ax=None, map: PolygonMap | None = None):
        """Draw the witness points and their hulls (over ``map`` when given); returns the axes."""
        import matplotlib.pyplot as plt

        if map is not None:
            ax = map.plot(ax)
        elif ax is None:
            _, ax = plt.subplots(figsize=(5, 5))
        for g in self.regions:
            x, y = g.exterior.xy
            ax.fill(x, y, color="C1", alpha=0.25, lw=0.8, ec="C1", zorder=2)
        if len(self.witnesses):
            ax.plot(self.witnesses[:, 0], self.witnesses[:, 1], "x", color="C1", ms=5, zorder=4)
        ax.set_aspect("equal")
        ax.set_title(f"lower bound {self.value:.2f} from {len(self.regions)} witnesses")
        return ax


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
        object.__setattr__(self, "visibility_range", float(d))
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
        return _default_spacing(self.map, self.visibility_range)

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
        from .geometry.visibility_graph import VisibilityGraph

        return self._cached("vg", lambda: VisibilityGraph(self.map))

    def mesh(self, max_edge: float | None = None):
        """The triangular mesh of the free space (cached per ``max_edge``; default: ``d`` for a
        finite range, the constrained Delaunay triangles for ``d = inf``)."""
        from .geometry.mesh import triangulate

        if max_edge is None and math.isfinite(self.visibility_range):
            max_edge = self.visibility_range
        return self._cached(("mesh", max_edge), lambda: triangulate(self.map, max_edge))

    def cover_set(self, max_edge: float | None = None):
        """The convex cover set of diameter ``d`` on :meth:`mesh` (cached)."""
        from .geometry.mesh import convex_cover_set

        mesh = self.mesh(max_edge)
        return self._cached(("cover", id(mesh)), lambda: convex_cover_set(mesh, self.visibility_range))

    # ---- verification ------------------------------------------------------------------------
    def uncovered_region(self, polyline):
        """The part of ``W`` not d-visible from the sampled route, and the covered part.

        The route's vertices and points on each segment at most :attr:`spacing` apart are the
        sample points; the covered part is the union of their d-visibility polygons (shapely,
        :func:`~formulations.geometry.mesh.visibility_polygon`; the range disk is an inscribed
        256-gon), the uncovered part is ``W`` minus it.  Both sampling and the inscribed disk only
        shrink the covered set, so the sampled union is a subset of the truly covered set and the
        uncovered area reported is never smaller than the true one.

        Returns
        -------
        (uncovered, covered) : shapely geometries
        """
        from .geometry.mesh import visibility_polygon

        d = self.visibility_range
        pts = _samples_along(_drop_repeats(polyline), self.spacing)
        key = pts.tobytes()
        hit = self._cache.get("uncovered")
        if hit is not None and hit[0] == key:
            return hit[1]
        free = self.map.free_space
        uncovered = shapely.Polygon(free.exterior, [r for r in free.interiors]) if free.geom_type == "Polygon" \
            else shapely.MultiPolygon(list(free.geoms))
        # one sample point at a time: the uncovered part shrinks fast, and a point farther than d
        # from all of it needs no visibility polygon
        for x in pts:
            if uncovered.is_empty or uncovered.area <= 0:
                break
            if math.isfinite(d) and not shapely.dwithin(uncovered, shapely.Point(x), d):
                continue
            uncovered = shapely.difference(uncovered, visibility_polygon(self.map, x, d))
        covered = shapely.difference(free, uncovered)
        self._cache["uncovered"] = (key, (uncovered, covered))
        return uncovered, covered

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
        viol = []
        poly = np.asarray(getattr(solution, "polyline", np.empty((0, 2))), dtype=float)
        if poly.ndim != 2 or poly.shape[1:] != (2,) or len(poly) == 0:
            return Verdict(False, None, (f"polyline must be a non-empty (k, 2) array, got shape {poly.shape}",))
        if not np.isfinite(poly).all():
            return Verdict(False, None, ("polyline has a coordinate that is not finite",))
        length = _polyline_length(poly)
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

    # ---- shared pieces of the methods -------------------------------------------------------------
    def tour(self, polyline, nodes=None) -> WatchmanTour:
        """A :class:`WatchmanTour` of this instance from a closed polyline."""
        poly = _drop_repeats(_closed(polyline))
        if len(poly) == 2 and np.array_equal(poly[0], poly[1]):
            poly = poly[:1]
        return WatchmanTour(poly, self.map, self.visibility_range,
                            None if nodes is None else np.asarray(nodes, dtype=float).reshape(-1, 2))

    def _geodesics(self, points):
        return self.visibility_graph.point_paths(np.asarray(points, dtype=float).reshape(-1, 2))

    def _with_detours(self, polyline: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Insert an out-and-back shortest-path detour to each target from the route vertex
        geodesically nearest to it (coverage can only grow).

        Geodesic distances from the few targets to the many route vertices come from the
        visibility graph (target → graph node, then node → vertex when visible, or target → vertex
        directly), without the all-pairs matrix of the route vertices."""
        from .geometry.visibility_graph import _minplus, _pairwise

        route = _drop_repeats(_closed(polyline))
        body = route[:-1] if len(route) > 1 else route
        targets = np.asarray(targets, dtype=float).reshape(-1, 2)
        if not len(targets):
            return route
        vg = self.visibility_graph
        nt, nb = len(targets), len(body)
        direct = self.map.segment_free(np.repeat(targets, nb, axis=0), np.tile(body, (nt, 1))).reshape(nt, nb)
        dist = np.where(direct, _pairwise(targets, body), np.inf)
        if vg.n_nodes:
            to_nodes = vg.point_paths(targets).to_nodes                      # (nt, K)
            e_bn = np.where(vg.visible(body), _pairwise(body, vg.nodes), np.inf)  # (nb, K)
            dist = np.minimum(dist, _minplus(to_nodes, e_bn.T)[0])
        at = dist.argmin(axis=1)
        pieces = []
        for v in range(nb):
            pieces.append(body[v:v + 1])
            for k in np.flatnonzero(at == v):
                out = vg.shortest_path(body[v], targets[k])[1]
                pieces.append(out[1:])
                pieces.append(out[::-1][1:])
        new = np.vstack(pieces)
        return _drop_repeats(_closed(new))

    def _rotate_to_start(self, polyline: np.ndarray) -> np.ndarray:
        """Make the route begin at ``start`` (rotating it, or with a detour to the start)."""
        route = _drop_repeats(_closed(polyline))
        if self.start is None:
            return route
        s = self.start_point
        hit = np.flatnonzero(np.all(route == s, axis=1))
        if not hit.size:
            route = self._with_detours(route, s[None])
            hit = np.flatnonzero(np.all(route == s, axis=1))
        body = route[:-1] if len(route) > 1 else route
        k = int(hit[0]) % len(body)
        body = np.roll(body, -k, axis=0)
        return _closed(body) if len(body) > 1 else body

    def _patch(self, tour: WatchmanTour, max_rounds: int = 4) -> tuple[WatchmanTour, str]:
        """Detour to the cover polygon of every uncovered piece until the route verifies.

        For each uncovered piece (largest first, until the rest is below half the tolerance) the
        target is a point inside a convex cover polygon (diameter ``≤ d``) of a mesh triangle the
        piece overlaps most: from that point the whole polygon is d-visible.
        """
        cover = self.cover_set()
        mesh = cover.mesh
        polys = cover.polygons
        added = 0
        for _ in range(max_rounds):
            uncovered, _ = self.uncovered_region(tour.polyline)
            allowed = self.coverage_tolerance * self.map.area
            if uncovered.area <= allowed:
                break
            pieces = sorted([g for g in getattr(uncovered, "geoms", [uncovered]) if g.area > 0],
                            key=lambda g: -g.area)
            rest = float(uncovered.area)
            targets = []
            for g in pieces:
                if rest <= 0.5 * allowed:
                    break
                rest -= g.area
                tri_idx = mesh._tree().query(g, predicate="intersects")
                if not len(tri_idx):
                    continue
                ov = shapely.area(shapely.intersection(shapely.polygons(mesh.triangles[tri_idx]), g))
                t = int(tri_idx[int(np.argmax(ov))])
                j = int(cover.covering[t][0])
                c = np.asarray(polys[j].centroid.coords[0])  # inside: the polygon is convex
                targets.append(c)
            if not targets:
                break
            added += len(targets)
            tour = self.tour(self._rotate_to_start(self._with_detours(tour.polyline, np.array(targets))), tour.nodes)
        return tour, (f"; patched with {added} detour(s) to cover polygons of uncovered triangles" if added else "")

    def _repair_free(self, polyline: np.ndarray) -> tuple[np.ndarray, int]:
        """Replace every segment that is not collision-free (a rounding error at an obstacle
        corner) by the exact shortest path between its end points."""
        route = _drop_repeats(polyline)
        if len(route) < 2:
            return route, 0
        ok = self.map.segment_free(route[:-1], route[1:])
        if ok.all():
            return route, 0
        pieces = [route[:1]]
        for i in range(len(route) - 1):
            if ok[i]:
                pieces.append(route[i + 1:i + 2])
            else:
                pieces.append(self._geodesics(route[i:i + 2]).path(0, 1)[1:])
        return np.vstack(pieces), int((~ok).sum())

    def _finish(self, polyline, nodes, message: str, bound=None, raw=None, patch: bool = True) -> Result:
        polyline, repaired = self._repair_free(_closed(polyline))
        if repaired:
            message += f"; {repaired} segment(s) replaced by exact shortest paths"
        tour = self.tour(self._rotate_to_start(polyline), nodes)
        if patch:
            tour, note = self._patch(tour)
            message += note
        return Result(Status.FEASIBLE, solution=tour, bound=bound, message=message, raw=raw)

    # ---- methods ---------------------------------------------------------------------------------
    @method("decoupled", kind="heuristic")
    def _method_decoupled(self, *, time_limit=None, seed=None, threads=None, tsp_method: str = "highs-bc",
                          placement: str = "ka", **options):
        """A2's reference: sensing locations for range d, then the optimal TSP through them.

        ``placement="ka"`` (default) is Kazazakis & Argyros's placement as A2 uses it, one location
        per piece of the split convex partition; ``"set-cover"`` keeps a greedy set cover of them
        (fewer locations, a shorter reference; see
        :func:`~formulations.geometry.partition.sensing_locations`).
        """
        from solvers import solve

        from .geometry.partition import sensing_locations
        from .multigoal import MultiGoalTour

        if placement not in ("ka", "set-cover"):
            raise ValueError(f"placement must be 'ka' or 'set-cover', got {placement!r}")
        goals = sensing_locations(self.map, self.visibility_range, reduce=placement == "set-cover")
        start = self.start_point
        if start is not None:
            goals = np.vstack([start, goals[~np.all(goals == start, axis=1)]])
        if len(goals) == 1:
            return self._finish(goals[:1], goals, "decoupled: one sensing location (no TSP needed)")
        tsp = MultiGoalTour(self.map, goals, start=0 if start is not None else None)
        r = solve(tsp, tsp_method, time_limit=time_limit, seed=seed, threads=threads, **options)
        if not r.status.has_solution:
            return Result(Status.NO_SOLUTION if r.status is not Status.ERROR else Status.ERROR,
                          message=f"decoupled: the TSP through {len(goals)} sensing locations ended "
                                  f"{r.status.name}: {r.message}", raw=r)
        gap = r.gap
        msg = (f"decoupled: {len(goals)} sensing locations, TSP by {tsp_method} {r.status.name} "
               f"length {r.objective:.6g}, TSP bound {r.bound if r.bound is None else round(r.bound, 6)}"
               f"{'' if gap is None else f', TSP gap {100 * gap:.3g} %'} (a bound for that TSP only, "
               f"not for the watchman route)")
        # the TSP's bound is not a bound of the d-WRP: Result.bound stays None
        return self._finish(r.solution.polyline, goals, msg, raw=r)

    @method("cover-tspn", kind="heuristic")
    def _method_cover_tspn(self, *, time_limit=None, seed=None, threads=None, max_edge=None, shrink: float = 0.9,
                           resolution=None, **options):
        """A4's reduction: a convex cover set of diameter d as TSPN goals, sampled GTSP by LKH."""
        from solvers import solve

        from .tspn import TSPN

        cover = self.cover_set(max_edge)
        # each convex polygon is replaced by the hull of at most four of its vertices (the extreme
        # ones in x and y), shrunk about its centroid: still convex and inside the polygon, so any
        # point of it sees the whole polygon; its samples (its vertices) stay off the map boundary
        regions = tuple(_visiting_region(p, shrink) for p in cover.polygons)
        if len(regions) == 1:
            c = np.asarray(regions[0].centroid.coords[0])
            return self._finish(c[None], c[None], "cover-tspn: one convex cover polygon, visited at its centroid")
        if resolution is None:
            resolution = 2.0 * max(float(max(shapely.length(regions))), 1e-9)  # vertices of each polygon only
        p = TSPN(self.map, regions, start=self.start)
        options.setdefault("runs", 1)         # LKH's RUNS and MAX_TRIALS: one run of 100 trials keeps
        options.setdefault("max_trials", 100)  # the Noon–Bean ATSP of ~10^3 nodes at seconds
        r = solve(p, "gtsp-lkh", time_limit=time_limit, seed=seed, threads=threads, resolution=resolution, **options)
        if not r.status.has_solution:
            return Result(r.status, message=f"cover-tspn: the TSPN of {len(regions)} cover polygons ended "
                                            f"{r.status.name}: {r.message}", raw=r)
        msg = f"cover-tspn: {len(regions)} convex cover polygons on {cover.mesh.n_triangles} triangles; {r.message}"
        return self._finish(r.solution.path, r.solution.points, msg, raw=r)

    @method("som-wrp", kind="heuristic")
    def _method_som_wrp(self, *, time_limit=None, seed=None, threads=None, max_edge=None, max_epochs=None,
                        patch: bool = True, simplify: bool = True, coverage: str = "reach",
                        probe_edge: float | None = None, **options):
        """A2's d-WRP SOM: visible-area initialisation, three-phase adaptation; ring coverage by the
        sound probe-mesh rule (``coverage="reach"``, default) or A2's cover set (``"cover-set"``)."""
        if options:
            raise TypeError(f"unknown option(s) for som-wrp: {', '.join(sorted(options))}")
        if coverage not in ("cover-set", "visibility", "reach"):
            raise ValueError(f"coverage must be 'cover-set', 'visibility' or 'reach', got {coverage!r}")
        return _wrp_som(self, time_limit=time_limit, seed=seed, max_edge=max_edge, max_epochs=max_epochs,
                        patch=patch, simplify=simplify, coverage=coverage, probe_edge=probe_edge)

    # ---- a proven lower bound ----------------------------------------------------------------
    def lower_bound(self, n_witnesses: int = 12, *, candidates=None, time_limit: float | None = 30.0,
                    seed: int | None = 0) -> "WatchmanBound":
        r"""A proven lower bound on the length of every feasible route, from *witness* points.

        d-visibility is symmetric, so a route sees a point ``q`` only if it passes through
        :math:`V_d(q)`, and then through its convex hull :math:`H(q)`.  Every feasible route is
        therefore a closed curve meeting :math:`H(q_1), \dots, H(q_k)` (and through ``start``), and
        no shorter than the optimal obstacle-free TSP with neighbourhoods of those convex regions,
        which :class:`~formulations.tspn.TSPN`'s exact ``"bnb"`` bounds from below (its proven
        bound also when its time limit stops it).  Each hull is enlarged by the error of the
        computed visibility polygon (the inscribed disk polygon, the ±10⁻⁹ rad rays), so the value
        stays a bound of the true problem.

        Witnesses: the candidates (default: the mesh's triangle centroids and 200 random free
        points drawn with ``seed``) in increasing order of hull area, each kept if its hull is
        disjoint from the hulls kept so far, up to ``n_witnesses`` (small hulls deep in corners
        and dead ends make strong bounds; the choice only affects the strength, never validity).

        Parameters
        ----------
        n_witnesses : int
            At most this many witnesses (the exact TSPN behind the bound is exponential in it).
        candidates : array_like, shape (c, 2), optional
            Candidate witness points in the free space.
        time_limit : float, optional
            Seconds for ``"bnb"``.
        seed : int, optional
            For the random candidates.

        Returns
        -------
        WatchmanBound

        Examples
        --------
        >>> from formulations.geometry import PolygonMap
        >>> m = PolygonMap.rectangle(10, 6, holes=[[(3, 2), (4, 2), (4, 4), (3, 4)], [(6, 2), (7, 2), (7, 4), (6, 4)]])
        >>> p = WatchmanRoute(m, visibility_range=4.0)
        >>> lb = p.lower_bound(6)
        >>> r = p.solve("decoupled")
        >>> 0 < lb.value <= r.objective
        True

        References
        ----------
        The witness-set bound of watchman-route lower bounds (e.g. Carlsson, Jonsson, Nilsson,
        "Finding the shortest watchman route in a simple polygon", 1999: a route must visit the
        visibility region of every point); the TSPN bound: this package's ``TSPN`` ``"bnb"``.
        """
        from .geometry.mesh import visibility_polygon
        from .tspn import TSPN

        from .validation import check_int

        check_int("n_witnesses", n_witnesses, minimum=1)
        d = self.visibility_range
        if candidates is None:
            cand = np.vstack([self.mesh().centroids, self.map.random_free_points(200, seed=seed)])
        else:
            cand = np.asarray(candidates, dtype=float).reshape(-1, 2)
            inside = self.map.contains(cand)
            if not inside.all():
                raise ValueError(f"candidates[{int(np.flatnonzero(~inside)[0])}] is not in the free space")
        scale = max(1.0, float(np.ptp(self.map.vertices, axis=0).max()))
        grow = 1e-6 * scale + (d * (1 - math.cos(math.pi / 256)) if math.isfinite(d) else 0.0)
        hulls = [visibility_polygon(self.map, q, d).convex_hull for q in cand]
        area = np.array([h.area for h in hulls])
        chosen: list[int] = []
        for i in np.argsort(area, kind="stable"):
            if area[i] <= 0:
                continue
            if all(not hulls[i].intersects(hulls[j]) for j in chosen):
                chosen.append(int(i))
                if len(chosen) >= n_witnesses:
                    break
        regions = tuple(shapely.geometry.polygon.orient(hulls[i].buffer(grow, quad_segs=4).convex_hull)
                        for i in chosen)
        witnesses = cand[chosen]
        if not regions:
            return WatchmanBound(0.0, "trivial", witnesses, regions, "no witness with a visibility region")
        if self.start is None and len(regions) == 1:
            return WatchmanBound(0.0, "OPTIMAL", witnesses, regions, "one witness: a single point can see it")
        r = TSPN(regions=regions, start=self.start).solve("bnb", time_limit=time_limit)
        value = float(r.bound) if r.bound is not None else 0.0
        return WatchmanBound(max(value, 0.0), r.status.name, witnesses, regions,
                             f"obstacle-free TSPN of {len(regions)} witness hulls by bnb: {r.status.name}; {r.message}")


# ---------------------------------------------------------------------------------------------------
# A2's d-WRP self-organising map


class _Coverage:
    """Which triangles the ring covers, kept per ring segment (A2 §3.5).

    The ring's segments pass through *cells*; a cell covers a set of goal triangles.  A2's rule
    (``reach=None``): the cells are the cover polygons, a segment through mesh triangle ``t``
    visits every cover polygon containing ``t``, and a polygon covers the triangles inside it
    (diameter ``≤ d``: every point of it d-sees all of it).  With ``reach`` (``coverage="reach"``,
    :func:`_reach_pairs`) the cells are the triangles of a finer probe mesh, and a probe triangle
    covers every goal triangle that each of its points d-sees whole.  The coverage of the ring is
    the union over its segments; ``seg_polys[i]`` holds the cells visited by segment ``i -> i+1``.
    """

    def __init__(self, cover, oracle, seen=None, reach=None):
        self.cover = cover
        self.oracle = oracle
        mesh = cover.mesh
        T, P = mesh.n_triangles, len(cover.polygons)
        rows = np.concatenate([np.full(len(m), j) for j, m in enumerate(cover.members)])
        cols = np.concatenate(cover.members)
        #: (T, P): triangle t lies in polygon j (A2's cover-set relation)
        in_poly = sp.csr_matrix((np.ones(len(rows), dtype=np.int32), (cols, rows)), shape=(T, P))
        self.in_poly = in_poly
        if reach is None:
            # cells = the cover polygons; a segment through triangle t visits every polygon holding t
            self.tree = mesh._tree()
            #: (triangles of ``tree``, cells): a segment through the triangle visits the cell
            self.contains = in_poly
            #: (T, cells): a segment visiting the cell d-sees all of goal triangle t (A2: t lies in
            #: the polygon; with ``seen``, also the pairs of :func:`_seen_pairs`)
            self.tri_poly = in_poly if seen is None else ((in_poly + seen) > 0).astype(np.int32).tocsr()
            #: (T, cells): the cells holding goal triangle t (A2's "incident polygons")
            self.goal_cells = in_poly
            self.cell_geoms = list(cover.polygons)
        else:
            # cells = the triangles of a finer probe mesh (:func:`_reach_pairs`)
            probe, rel, inside = reach
            U = probe.n_triangles
            self.tree = probe._tree()
            self.contains = sp.identity(U, dtype=np.int32, format="csr")
            self.tri_poly = rel
            self.goal_cells = inside
            self.cell_geoms = probe.polygons()
        self.n_cells = self.contains.shape[1]
        self.poly_count = np.zeros(self.n_cells, dtype=np.int64)
        self.seg_polys: list[np.ndarray] = []
        self.seg_paths: list[np.ndarray] = []

    def paths_of(self, ring, idx) -> list[np.ndarray]:
        """Point–point paths of the ring segments ``idx`` (straight when visible, vectorised test)."""
        from .som.inspection import _segment_path

        idx = np.asarray(list(idx), dtype=np.int64)
        if not idx.size:
            return []
        j = (idx + 1) % ring.m
        a, b = ring.nodes[idx], ring.nodes[j]
        vis = self.oracle.map.segment_free(a, b)
        out = []
        for k in range(idx.size):
            if vis[k]:
                out.append(np.array([a[k], b[k]]))
            else:
                out.append(_segment_path(self.oracle, a[k], ring.cells[idx[k]], b[k], ring.cells[j[k]]))
        return out

    def polys_of(self, paths) -> list[np.ndarray]:
        geoms = np.empty(len(paths), dtype=object)
        two = np.array([len(p) == 2 for p in paths], dtype=bool)
        if two.any():
            ends = np.array([p for p, t in zip(paths, two) if t])
            same = np.all(ends[:, 0] == ends[:, 1], axis=1)
            g2 = np.empty(len(ends), dtype=object)
            g2[~same] = shapely.linestrings(ends[~same])
            g2[same] = shapely.points(ends[same, 0])
            geoms[two] = g2
        for k in np.flatnonzero(~two):
            p = paths[k]
            geoms[k] = LineString(p) if len(p) > 1 else Point(p[0])
        si, ti = self.tree.query(geoms, predicate="intersects")
        if not si.size:
            return [np.empty(0, dtype=np.int64) for _ in paths]
        inc = sp.csr_matrix((np.ones(si.size, dtype=np.int32), (si, ti)), shape=(len(paths), self.contains.shape[0]))
        sp_ = (inc @ self.contains).tocsr()
        return [sp_.indices[sp_.indptr[k]:sp_.indptr[k + 1]].astype(np.int64) for k in range(len(paths))]

    def rebuild(self, ring) -> None:
        self.seg_paths = self.paths_of(ring, range(ring.m))
        self.seg_polys = self.polys_of(self.seg_paths)
        self.poly_count[:] = 0
        for p in self.seg_polys:
            np.add.at(self.poly_count, p, 1)

    def insert(self, pos: int) -> None:
        """A node was inserted before index ``pos``: split segment ``pos-1`` (its old coverage is
        kept until :meth:`update` recomputes both halves)."""
        self.seg_paths.insert(pos, self.seg_paths[pos - 1] if pos > 0 else self.seg_paths[-1])
        p = self.seg_polys[pos - 1] if pos > 0 else self.seg_polys[-1]
        self.seg_polys.insert(pos, p)
        np.add.at(self.poly_count, p, 1)

    def update(self, ring, idx) -> None:
        idx = sorted({int(i) % ring.m for i in idx})
        if not idx:
            return
        paths = self.paths_of(ring, idx)
        polys = self.polys_of(paths)
        for i, path, p in zip(idx, paths, polys):
            np.add.at(self.poly_count, self.seg_polys[i], -1)
            np.add.at(self.poly_count, p, 1)
            self.seg_polys[i], self.seg_paths[i] = p, path

    def simplify(self, ring, max_passes: int = 3) -> int:
        """Delete ring nodes whose removal keeps every triangle covered and shortens the ring (the
        two segments at the node replaced by the path between its neighbours); returns the number
        of nodes removed.  Not part of A2: a coverage-preserving clean-up of the final ring."""
        removed = 0
        T = self.tri_poly.shape[0]
        lengths = [_polyline_length(p) for p in self.seg_paths]
        for _ in range(max_passes):
            before = removed
            i = 0
            while i < ring.m and ring.m > 3:
                m = ring.m
                prev, nxt = (i - 1) % m, (i + 1) % m
                from .som.inspection import _segment_path

                a, b = ring.nodes[prev], ring.nodes[nxt]
                path = (np.array([a, b]) if self.oracle.map.segment_free(a[None], b[None])[0] else
                        _segment_path(self.oracle, a, ring.cells[prev], b, ring.cells[nxt]))
                new_len = _polyline_length(path)
                if new_len >= lengths[prev] + lengths[i] - 1e-12:
                    i += 1
                    continue
                polys = self.polys_of([path])[0]
                count = self.poly_count.copy()
                np.add.at(count, self.seg_polys[prev], -1)
                np.add.at(count, self.seg_polys[i], -1)
                np.add.at(count, polys, 1)
                if (np.asarray(self.tri_poly @ (count > 0).astype(np.int32)).ravel() > 0).sum() < T:
                    i += 1
                    continue
                self.poly_count = count
                self.seg_paths[prev], self.seg_polys[prev], lengths[prev] = path, polys, new_len
                del self.seg_paths[i], self.seg_polys[i], lengths[i]
                mask = np.zeros(m, dtype=bool)
                mask[i] = True
                ring.delete(mask)
                removed += 1
            if removed == before:
                break
        return removed

    def covered(self) -> np.ndarray:
        return np.asarray(self.tri_poly @ (self.poly_count > 0).astype(np.int32)).ravel() > 0

    def route(self) -> np.ndarray:
        if not self.seg_paths:
            return np.empty((0, 2))
        return np.vstack([p[:-1] for p in self.seg_paths] + [self.seg_paths[-1][-1:]])


def _seen_pairs(problem: WatchmanRoute, cover) -> sp.csr_matrix:
    """``(T, P)`` pairs (triangle t, cover polygon j) such that every point of j d-sees all of t:
    the farthest pair of their vertices is at most ``d`` apart (the farthest points of two convex
    polygons are vertices) and the convex hull of both lies in ``W`` (so every segment between
    them does).  A sound extension of A2's coverage, which counts only the triangles inside j."""
    mesh = cover.mesh
    tri = mesh.triangles
    T, P = len(tri), len(cover.polygons)
    verts = [np.asarray(p.exterior.coords)[:-1] for p in cover.polygons]
    kmax = max(len(v) for v in verts)
    pv = np.stack([np.vstack([v, np.repeat(v[:1], kmax - len(v), axis=0)]) for v in verts])  # (P, k, 2)
    d = problem.visibility_range
    rows, cols = [], []
    for s in range(0, P, 64):
        block = pv[s:s + 64]
        far = np.sqrt(((block[:, None, :, None, :] - tri[None, :, None, :, :]) ** 2).sum(-1)).max(axis=(2, 3))
        j, t = np.nonzero(far <= d) if math.isfinite(d) else np.nonzero(np.ones_like(far, dtype=bool))
        rows.append(t)
        cols.append(j + s)
    t, j = np.concatenate(rows), np.concatenate(cols)
    if t.size:
        pts = np.concatenate([pv[j], tri[t]], axis=1)
        hulls = shapely.convex_hull(shapely.multipoints(pts))
        ok = shapely.covers(problem.map.free_space, hulls)
        t, j = t[ok], j[ok]
    return sp.csr_matrix((np.ones(t.size, dtype=np.int32), (t, j)), shape=(T, P))


def _probe_edge(problem: WatchmanRoute, probe_edge) -> float:
    """The probe mesh's longest edge: ``probe_edge``, by default ``min(d, √A/4)/3``."""
    if probe_edge is None:
        return _default_spacing(problem.map, problem.visibility_range) * 8.0 / 3.0
    if isinstance(probe_edge, bool) or not isinstance(probe_edge, (int, float, np.integer, np.floating)) \
            or not (probe_edge > 0 and math.isfinite(probe_edge)):
        raise ValueError(f"probe_edge must be a positive finite number of metres, got {probe_edge!r}")
    return float(probe_edge)


def _reach_pairs(problem: WatchmanRoute, mesh, probe_edge: float):
    r"""The sound segment-coverage relation of ``coverage="reach"`` (not in A2).

    A probe mesh of the free space (:func:`~formulations.geometry.mesh.triangulate` with
    ``max_edge = probe_edge``) and the pairs (goal triangle ``t``, probe triangle ``u``) such that
    **every point of u d-sees all of t**: the farthest pair of their vertices is at most
    ``d cos(π/256)`` apart (the farthest points of two convex polygons are vertices; the factor is
    the inscribed 256-gon :meth:`WatchmanRoute.verify` uses for the range disk) and the convex hull
    of both lies in ``W`` (so does every segment between them).  A ring segment that passes through
    ``u`` (a point of it lies in ``u``) therefore d-sees all of ``t``.  A2's convex cover set is the
    special case of cells of diameter ``≤ d`` covering only the triangles inside them; here a probe
    triangle of diameter ``h`` covers the goal triangles up to about ``d − h − diam(t)`` away in
    every visible direction, close to the true range for a fine probe mesh.

    Returns
    -------
    (probe, rel, inside)
        The probe mesh, the ``(T, U)`` relation and the ``(T, U)`` matrix of probe triangles whose
        centroid lies in goal triangle ``t`` (the cells "incident with" the goal).
    """
    from scipy.spatial import cKDTree

    from .geometry.mesh import triangulate

    d = problem.visibility_range
    probe = triangulate(problem.map, probe_edge)
    tri, ptri = mesh.triangles, probe.triangles
    T, U = len(tri), len(ptri)
    if math.isfinite(d):
        lim = d * math.cos(math.pi / 256)
        # a pair within range has its centroids within range too
        pairs = cKDTree(mesh.centroids).query_ball_tree(cKDTree(probe.centroids), lim)
        t = np.repeat(np.arange(T), [len(p) for p in pairs])
        u = np.fromiter((x for p in pairs for x in p), dtype=np.int64, count=t.size)
        far = np.sqrt(((tri[t][:, :, None, :] - ptri[u][:, None, :, :]) ** 2).sum(-1)).max(axis=(1, 2))
        keep = far <= lim
        t, u = t[keep], u[keep]
    else:
        t, u = np.repeat(np.arange(T), U), np.tile(np.arange(U), T)
    if t.size:
        # necessary for the hull test (the hull holds the centroids' segment), and much cheaper
        vis = problem.map.segment_free(mesh.centroids[t], probe.centroids[u])
        t, u = t[vis], u[vis]
    if t.size:
        hulls = shapely.convex_hull(shapely.multipoints(np.concatenate([tri[t], ptri[u]], axis=1)))
        free = problem.map.free_space
        shapely.prepare(free)
        ok = shapely.covers(free, hulls)
        t, u = t[ok], u[ok]
    rel = sp.csr_matrix((np.ones(t.size, dtype=np.int32), (t, u)), shape=(T, U))
    loc = mesh.locate(probe.centroids)
    good = loc >= 0
    inside = sp.csr_matrix((np.ones(int(good.sum()), dtype=np.int32), (loc[good], np.flatnonzero(good))),
                           shape=(T, U))
    return probe, rel, inside


def _visiting_region(poly, shrink: float):
    """The hull of the (at most four) extreme vertices of a convex polygon, scaled by ``shrink``
    about the polygon's centroid."""
    xy = np.asarray(poly.exterior.coords)[:-1]
    pick = np.unique([xy[:, 0].argmin(), xy[:, 1].argmin(), xy[:, 0].argmax(), xy[:, 1].argmax()])
    sub = shapely.Polygon(xy[np.sort(pick)]) if len(pick) >= 3 else poly
    if not sub.is_valid or sub.area <= 1e-9 * poly.area:
        sub = poly
    c = poly.centroid
    return shapely.affinity.scale(sub, shrink, shrink, origin=c)


def _wrp_ring_class():
    from .som.ring import Ring

    class _WrpRing(Ring):
        """The shared SOM ring, with nodes kept inside ``W``: a node that moved along an obstacle
        edge can land a rounding error inside the obstacle; it is nudged towards the centre of its
        convex cell (by 10⁻⁷ of the distance), so the ring's segments stay collision-free."""

        def _nudge(self, idx) -> None:
            idx = np.asarray(idx, dtype=np.int64)
            if not idx.size:
                return
            out = idx[~self.oracle.map.contains(self.nodes[idx])]
            if not out.size:
                return
            centres = self.oracle._wrp_cell_centres
            for _ in range(12):
                c = centres[np.maximum(self.cells[out], 0)]
                self.nodes[out] += 1e-7 * (c - self.nodes[out])
                out = out[~self.oracle.map.contains(self.nodes[out])]
                if not out.size:
                    break

        def adapt(self, winner, g, gains) -> None:
            super().adapt(winner, g, gains)
            self._nudge(np.flatnonzero(np.asarray(gains) > 0))

        def insert(self, position, point, cell=None) -> None:
            super().insert(position, point, cell)
            self._nudge([position])

    return _WrpRing


def _closest_ring_point(oracle, ring, cov, cand: int, g: int, dist: float):
    """A2 Algorithm 1 steps 2–4: on the ring segments from ``cand`` to its two neighbours, the
    point closest (Euclidean) to goal ``g``; returns ``(point, path length, insert position)`` when
    its path to the goal is shorter than ``dist`` (a new node goes there), else ``(None, dist, None)``."""
    from .som.inspection import _closest_on_polyline

    m = ring.m
    found = (None, dist, None)
    for nb, seg, pos in (((cand + 1) % m, cand, cand + 1), ((cand - 1) % m, (cand - 1) % m, cand)):
        q = _closest_on_polyline(cov.seg_paths[seg], oracle.goals[g])
        cell = oracle.locate(q[None])
        if cell[0] >= 0:
            length = float(oracle.node_goal_distance(q[None], cell, g)[0])
            if length < found[1] - 1e-12:
                found = (q, length, pos)
    return found


def _alternate_fraction(path: np.ndarray, region) -> float:
    """Fraction of the path's length at which it first enters ``region`` (A2's alternate goal: the
    intersection of the node→centroid path with the polygons holding the goal triangle), moved a
    quarter of the remaining way towards the centroid."""
    total = _polyline_length(path)
    if total <= 0:
        return 1.0
    line = LineString(path)
    inter = line.intersection(region)
    if inter.is_empty:
        return 1.0
    coords = shapely.get_coordinates(inter)
    s = float(shapely.line_locate_point(line, shapely.points(coords)).min())
    # a quarter of the way on from the entry point towards the centroid: a target strictly inside,
    # so the winner (moving a fraction mu of the way at each step) does enter the polygon
    s += 0.25 * (total - s)
    return min(1.0, max(0.0, s / total))


def _hull_closed_path(problem: WatchmanRoute, points: np.ndarray) -> np.ndarray:
    """The convex hull of ``points`` (ignoring obstacles), its vertices joined by shortest paths."""
    from scipy.spatial import ConvexHull, QhullError

    pts = np.unique(points, axis=0)
    if len(pts) >= 3:
        try:
            hull = pts[ConvexHull(pts).vertices]
        except QhullError:
            o = np.lexsort((pts[:, 1], pts[:, 0]))
            hull = pts[[o[0], o[-1]]]
    elif len(pts) == 2:
        hull = pts
    else:
        return pts[:1]
    pp = problem._geodesics(hull)
    return pp.tour_polyline(list(range(len(hull))))


def _place_on(poly: np.ndarray, m: int, rng) -> np.ndarray:
    """``m`` points equidistant along a closed polyline, starting at a random point."""
    seg = np.linalg.norm(np.diff(poly, axis=0), axis=1) if len(poly) > 1 else np.zeros(0)
    total = float(seg.sum())
    if total <= 0:
        return np.repeat(poly[:1], m, axis=0)
    cum = np.r_[0.0, np.cumsum(seg)]
    s = (rng.uniform(0, total) + np.arange(m) * total / m) % total
    k = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1)
    t = np.where(seg[k] > 0, (s - cum[k]) / np.maximum(seg[k], 1e-300), 0.0)
    return poly[k] + t[:, None] * (poly[k + 1] - poly[k])


def _wrp_som(problem: WatchmanRoute, *, time_limit=None, seed=None, max_edge=None, max_epochs=None,
             patch: bool = True, simplify: bool = True, coverage: str = "reach",
             probe_edge: float | None = None) -> Result:
    r"""A2's SOM for the d-WRP (A2 §3.5 and Algorithm 1 with the d-WRP changes; digest §3).

    * **Supporting structures**: the triangular mesh (:meth:`WatchmanRoute.mesh`, longest edge
      ``≤ d``: our stand-in for *triangle*'s area limit of Table A1) and the convex cover set of
      diameter ``d``.  Goals are the triangle centroids; node→goal paths are the ``pa``-refined
      approximate shortest paths (digest §1.3), ring segments the point–point approximate paths.
    * **Coverage** of the ring: from the cells its segments pass through (:class:`_Coverage`;
      A2: the cover polygons; default: the probe triangles of ``coverage="reach"``, below),
      recomputed at the start of every epoch and updated after every adaptation (for the segments
      next to moved nodes).
    * **Initialisation**: visible area ``a_i`` of each triangle = total area of the triangles of
      the polygons holding it (each triangle counted once); the triangles with
      ``a_i ≥ a_max − median(a)``; the convex hull of their centroids joined by shortest paths;
      ``m = 0.1 × n_triangles`` nodes placed equidistantly from a random point (``seed``).
    * **Epoch**: the centroids of the triangles uncovered at its start, in random order; a goal
      covered meanwhile is skipped, and so is a goal whose triangle lies in a polygon holding an
      earlier goal of the epoch (A2 §3.5: "the coverage is updated by adding all triangles
      associated to the convex polygons that are incident with the presented triangle after the
      winner node adaptation").  Winner: A2 Algorithm 1 (regular candidate by node–goal
      distance, the closest points on the paths to its two ring neighbours may create a new node,
      an inhibited candidate is duplicated).  *Alternate goal*: the first point where the winner's
      path to the centroid enters a cover polygon holding the goal triangle; the winner moves
      ``β`` of the way to it along the path, ``β = μ f(σ, l)``; the neighbours move along their own
      paths to the centroid by ``β_l`` times the same fraction (the digest is silent on the
      neighbours' target: this choice needs no path per neighbour).  β-condition: neighbours move
      only when ``β > 10⁻⁵``.
    * **Three phases** by the share of covered triangles at the start of an epoch: (1) below
      85 %: creation and deletion (a node that has not *won* in the last ``s = 8`` epochs is
      deleted, as in :mod:`formulations.som.inspection`), ``δ = 0.99^k m/f``; (2) below 95 %:
      creation without deletion, ``δ = 0.99^k m_l/f`` with ``m_l`` the node count after the last
      deletion; (3) the winner only adapts, no node creation (the winner is the nearest node not
      yet a winner in the epoch).  Phases never go back.
    * ``σ ← σ(1 − 0.001k)`` after epoch ``k`` (A2 §4.4; the ``α = 0.1`` listed there is not used by
      this rule), ``μ = 0.6``, ``f = 8``.
    * ``coverage="visibility"`` (not in A2): a cover polygon also covers every triangle it fully
      d-sees (:func:`_seen_pairs`), a sound and larger coverage relation.
    * ``coverage="reach"`` (not in A2; the default): the ring's segments are located in a finer
      *probe* mesh (longest edge ``probe_edge``, default ``min(d, √A/4)/3``) and a probe triangle
      covers every goal triangle all of whose points each of its points d-sees
      (:func:`_reach_pairs`): sound, and close to the sensor's real reach.  Why: A2's rule only
      credits a segment with the cover polygons it passes through, of diameter ``≤ d``; on
      potholes at d = 3 m they hold 2.9 triangles (1.9 m²) on average, so a goal triangle counts
      as covered only from a few m² around it while the sensor sees a disk of 28 m²; the ring
      must then wind through nearly every polygon, and the SOM's routes came out 3 % (d = 3) and
      13.5 % (d = 2) *longer* than the decoupled reference, where A2 reports 5–18 % and up to
      7.5 % shorter.  With ``"reach"`` they are 20–30 % and ~15 % shorter.  The visible-area
      initialisation, the goals, the phases and the alternate goal (the entry of the winner's path
      into the union of the cells covering the goal) are A2's in every mode; the cells "incident
      with the presented triangle" of the epoch bookkeeping are the probe triangles inside it.
    * ``simplify=True`` (not in A2): after full coverage, ring nodes whose removal keeps every
      triangle covered and shortens the ring are deleted (the raw ring's length is in the message
      and in ``Result.raw["ring_length"]``).
    * **Termination**: every triangle covered, 180 epochs, or ``time_limit`` (checked per goal).
      A ring that still leaves triangles uncovered is patched with detours to their cover polygons
      (said in the message), so the route always verifies.

    References
    ----------
    Faigl & Přeučil 2011 (A2) §3.5, §4.4, Table 4; Faigl 2010 (IEEE TNN 21(10)); digest_003.md §3,
    §13 item 4 (``δ = m/f``).
    """
    from .geometry.partition import ApproximatePaths, ConvexPartition
    from .som.ring import EpochClock, adaptation_gains

    P = WRP_SOM_PARAMETERS
    rng = np.random.default_rng(seed)
    clock = EpochClock(time_limit)
    t0 = time.perf_counter()
    cover = problem.cover_set(max_edge)
    mesh = cover.mesh
    T = mesh.n_triangles
    centroids = mesh.centroids
    partition = problem._cached("partition", lambda: ConvexPartition(problem.map))
    oracle = problem._cached(("wrp-oracle", id(mesh)), lambda: ApproximatePaths(
        problem.map, centroids, refinement="pa", partition=partition, graph=problem.visibility_graph))
    seen = reach_rel = None
    if coverage == "visibility":
        seen = problem._cached(("wrp-seen", id(mesh)), lambda: _seen_pairs(problem, cover))
    elif coverage == "reach":
        h = _probe_edge(problem, probe_edge)
        reach_rel = problem._cached(("wrp-reach", id(mesh), h), lambda: _reach_pairs(problem, mesh, h))
    elif coverage != "cover-set":
        raise ValueError(f"coverage must be 'cover-set', 'visibility' or 'reach', got {coverage!r}")
    t_init = time.perf_counter() - t0
    cov = _Coverage(cover, oracle, seen, reach_rel)
    # visible area a_i: the triangles of the polygons holding triangle i (each counted once); A2's
    # cover-set relation in every coverage mode
    reach = (cov.in_poly @ (cov.tri_poly if reach_rel is None else cov.in_poly).T).tocsr()
    reach.data[:] = 1
    a = np.asarray(reach @ mesh.areas).ravel()
    chosen = np.flatnonzero(a >= a.max() - np.median(a) - 1e-12 * a.max())
    init_path = _hull_closed_path(problem, centroids[chosen])
    m0 = max(3, int(round(P["initial_nodes"] * T)))
    if not hasattr(oracle, "_wrp_cell_centres"):
        oracle._wrp_cell_centres = np.array([c.centroid.coords[0] for c in partition.cell_polygons()])
    ring = _wrp_ring_class()(_place_on(init_path, m0, rng), oracle)
    ring._nudge(np.arange(ring.m))
    cov.rebuild(ring)
    f, mu, sigma = P["neighbouring_factor"], P["learning_rate"], P["sigma0"]
    last_won = np.zeros(ring.m, dtype=np.int64)
    m_last_deletion = ring.m
    phase = 1
    k = 0
    stop = "epoch limit"
    union_cache: dict[int, Any] = {}

    def seers_of(t):
        return cov.tri_poly.indices[cov.tri_poly.indptr[t]:cov.tri_poly.indptr[t + 1]]

    def cells_in(t):
        return cov.goal_cells.indices[cov.goal_cells.indptr[t]:cov.goal_cells.indptr[t + 1]]

    epochs = max_epochs if max_epochs is not None else P["max_epochs"]
    covered = cov.covered()
    expired = False
    for k in range(1, epochs + 1):
        cov.rebuild(ring)
        covered = cov.covered()
        share = covered.mean()
        if covered.all():
            stop = "all triangles covered"
            break
        phase = max(phase, 1 if share < P["phase_one"] else 2 if share < P["phase_two"] else 3)
        m_ref = ring.m if phase == 1 else m_last_deletion
        limit = 0.99 ** k * m_ref / f
        inhibited = np.zeros(ring.m, dtype=bool)
        assumed = np.zeros(cov.n_cells, dtype=bool)  # cells reached by a winner in this epoch
        for g in rng.permutation(np.flatnonzero(~covered)):
            if clock.expired:
                expired = True
                break
            if cov.covered()[g]:
                continue
            if assumed[seers_of(g)].any():
                continue
            excluded = inhibited if phase == 3 and not inhibited.all() else None
            cand, dist = ring.select_winner(int(g), excluded=excluded)
            if cand < 0:
                continue
            w = cand
            if phase < 3:
                best_new, best_d, best_pos = _closest_ring_point(oracle, ring, cov, cand, int(g), dist)
                if best_new is not None or inhibited[cand]:
                    point = best_new if best_new is not None else ring.nodes[cand].copy()
                    pos = best_pos if best_new is not None else cand + 1
                    ring.insert(pos, point)
                    cov.insert(pos)
                    inhibited = np.insert(inhibited, pos, False)
                    last_won = np.insert(last_won, pos, k)
                    w, dist = pos, best_d
                    cov.update(ring, [pos - 1, pos])
            # alternate goal: where the winner's path first enters a polygon holding triangle g
            if g not in union_cache:
                union_cache[g] = shapely.union_all([cov.cell_geoms[j] for j in seers_of(g)])
            path = oracle.node_goal_path(ring.nodes[w], ring.cells[w], int(g))
            frac = _alternate_fraction(path, union_cache[g])
            if phase == 3:  # winner only
                gains = np.zeros(ring.m)
                gains[w] = mu
            else:
                gains = adaptation_gains(ring.m, w, mu, sigma, limit, P["beta_min"])
            ring.adapt(w, int(g), gains * frac)
            moved = np.flatnonzero(gains > 0)
            cov.update(ring, np.r_[moved - 1, moved])
            last_won[w] = k
            inhibited[w] = True
            assumed[cells_in(g)] = True
        if expired:
            stop = "time limit"
            break
        if phase == 1:
            stale = last_won <= k - P["deletion_steps"]
            if stale.any() and ring.m - stale.sum() >= 3:
                ring.delete(stale)
                last_won = last_won[~stale]
                m_last_deletion = ring.m
        sigma *= 1.0 - 0.001 * k
    else:
        cov.rebuild(ring)
        covered = cov.covered()
        if covered.all():
            stop = "all triangles covered"
    if expired or not covered.all():
        cov.rebuild(ring)
        covered = cov.covered()
    ring_length = _polyline_length(cov.route())
    n_removed = cov.simplify(ring) if simplify and covered.all() else 0
    route = cov.route()
    n_unc = int((~covered).sum())
    msg = (f"som-wrp: {stop} after {k} epoch(s), phase {phase}, m = {ring.m} nodes, {T} triangles, "
           f"{len(cover.polygons)} cover polygons, coverage {coverage!r}"
           + (f" ({cov.n_cells} probe triangles)" if reach_rel is not None else "")
           + f", {n_unc} triangle(s) uncovered by the ring; "
           f"T_init {t_init:.2f} s; ring length {ring_length:.6g}"
           + (f", {n_removed} redundant node(s) removed -> {_polyline_length(route):.6g}" if simplify else ""))
    if n_unc and patch:
        cent = np.array([cover.polygons[int(cover.covering[t][0])].centroid.coords[0]
                         for t in np.flatnonzero(~covered)])
        route = problem._with_detours(route, np.unique(cent, axis=0))
        msg += f"; patched with detours to the cover polygons of the {n_unc} uncovered triangle(s)"
    return problem._finish(route, ring.nodes.copy(), msg, patch=patch,
                           raw={"ring_length": ring_length, "epochs": k, "phase": phase, "nodes": ring.m,
                                "triangles": T, "cover_polygons": len(cover.polygons), "cells": cov.n_cells,
                                "t_init": t_init})
