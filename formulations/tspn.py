r"""The TSP with neighbourhoods (TSPN): visit a polygon or disk goal region at least once and return.

The robot need not reach a goal point: touching each region is enough, and *where* to touch it is
part of the problem (thesis A3/A4, digest_003.md §4–§5; the close-enough TSP when every region is
a disk).  A solution is the visiting order, one visiting point per region and the closed polyline
through them (from ``start`` when given); its length is

.. math::  L = \sum_k \| p_{\pi_{k+1}} - p_{\pi_k} \|_2 .

Methods (see :meth:`TSPN.methods`):

``"gtsp"`` / ``"gtsp-lkh"``
    sample every region (boundary at spacing ``resolution``, interior on a grid) and solve the
    generalised TSP exactly by branch-and-cut on HiGHS / by LKH after the Noon–Bean transformation:
    exact for the samples, hence an upper bound of the true optimum.
``"touring"``
    A4's reference: the optimal TSP of the region centroids gives the order, the touring SOCP
    (:mod:`formulations.touring`) the optimal points for it; with ``order=`` it polishes any order.
``"bnb"``
    exact branch-and-bound over visiting orders with the touring SOCP as node bound (Coutinho et al.
    2016), for convex regions; reports bound and gap when the time limit stops it.
``"som-interior"``, ``"som-attraction"``, ``"som-alternate"``, ``"som-polygonal"``
    the thesis's self-organising-map rules (:mod:`formulations.som_regions`).

``"reference"``
    A4's deterministic TSP + TPP reference (§4): optimal geodesic TSP of the centroids, then one
    border sample per region chosen by the refinement loop (sampling step ``spacing``).

In a polygon map with obstacles (:class:`formulations.geometry.PolygonMap`) the path is made of
exact shortest paths among obstacles (visibility graph); the sampled GTSP methods, ``"reference"``
and the four SOM rules apply (the SOMs move along approximate shortest paths, digest §1.3); the
touring SOCP and ``bnb`` are for the obstacle-free plane, where ``bnb`` of the same regions gives a
proven lower bound of the map problem (geodesics are never shorter).
:func:`a4_goals` builds A4-style convex goals on a triangular mesh of a map and
:func:`a4_potholes_2a` a ``potholes_2-A``-like problem.

Examples
--------
>>> p = TSPN(regions=(Disk((4, 0), 1), Disk((4, 3), 1), Disk((0, 3), 1)), start=(0, 0))
>>> r = p.solve("bnb")
>>> r.status.name, round(r.objective, 3)
('OPTIMAL', 9.923)

References
----------
J. Faigl, V. Vonásek, L. Přeučil, "Visiting convex regions in a polygonal map", Robotics and
Autonomous Systems 61(10), 2013 (thesis A4); J. Faigl, L. Přeučil, "Self-organizing map for the
multi-goal path planning with polygonal goals", ICANN 2011 (thesis A3).
W. P. Coutinho et al., "A branch-and-bound algorithm for the close-enough traveling salesman
problem", INFORMS J. Computing 28(4), 2016.
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from dataclasses import dataclass, field

import numpy as np

from solvers import Model, Result, Status, Verdict, method
from solvers.forms import TourProblem

from .touring import Stop, touring_points

__all__ = ["TSPN", "Disk", "TSPNTour", "sample_region", "random_regions_in_map", "border_samples", "a4_goals",
           "a4_potholes_2a", "map_structures", "snap_into_free_space"]


@dataclass(frozen=True)
class Disk:
    """A closed disk region: ``center`` (x, y) and ``radius`` > 0.

    Examples
    --------
    >>> Disk((0, 0), 2).area > 12
    True
    """

    center: tuple
    radius: float

    @property
    def area(self) -> float:
        """π r²."""
        return math.pi * self.radius ** 2

    @property
    def centroid(self) -> np.ndarray:
        """The centre."""
        return np.asarray(self.center, dtype=float)

    def to_shapely(self, resolution: int = 64):
        """A polygon approximating the disk (for drawing only)."""
        from shapely.geometry import Point

        return Point(self.center).buffer(self.radius, resolution)


def _is_convex(poly) -> bool:
    return len(poly.interiors) == 0 and poly.convex_hull.area - poly.area <= 1e-9 * max(poly.area, 1.0)


@dataclass
class TSPNTour:
    """A TSPN solution.

    Attributes
    ----------
    order : tuple of int
        Region indices in visiting order.
    points : numpy.ndarray, shape (n, 2)
        ``points[i]`` is the visiting point of region ``i``.
    start : numpy.ndarray or None
        The start point the closed path leaves from and returns to.
    """

    order: tuple
    points: np.ndarray
    start: np.ndarray | None = None
    regions: tuple = field(default=(), repr=False)
    polyline: np.ndarray | None = field(default=None, repr=False)
    map: object = field(default=None, repr=False)

    @property
    def path(self) -> np.ndarray:
        """The closed polyline: start (if any), the visiting points in order, back to the first
        (in a map: the shortest paths among obstacles between them)."""
        if self.polyline is not None:
            return np.asarray(self.polyline, dtype=float)
        pts = [self.points[i] for i in self.order]
        if self.start is not None:
            pts = [self.start] + pts
        pts = np.asarray(pts, dtype=float).reshape(-1, 2)
        return np.vstack([pts, pts[:1]]) if len(pts) else pts

    @property
    def length(self) -> float:
        """Length of :attr:`path`."""
        p = self.path
        return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0

    def plot(self, ax=None, title: str | None = None):
        """Draw the regions, the path and the visiting points; returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(5, 5))
        if self.map is not None:
            self.map.plot(ax=ax)
        for reg in self.regions:
            geom = reg.to_shapely() if isinstance(reg, Disk) else reg
            xs, ys = geom.exterior.xy
            ax.fill(xs, ys, alpha=0.25, color="tab:orange", lw=0.8, ec="tab:orange")
        p = self.path
        ax.plot(p[:, 0], p[:, 1], "-", color="tab:blue", lw=1.2)
        ax.plot(self.points[:, 0], self.points[:, 1], ".", color="tab:blue", ms=5)
        if self.start is not None:
            ax.plot(*self.start, "k^", ms=7)
        ax.set_aspect("equal")
        if title:
            ax.set_title(title, fontsize=9)
        return ax


def sample_region(region, resolution: float, interior: bool = True) -> np.ndarray:
    """Sample points of a region: its boundary every ``resolution`` (vertices included) and, with
    ``interior``, the grid of spacing ``resolution`` inside it.

    Raises
    ------
    ValueError
        ``resolution`` is not positive.

    Examples
    --------
    >>> sample_region(Disk((0, 0), 1), 0.5, interior=False).shape
    (13, 2)
    """
    if not resolution > 0:
        raise ValueError(f"resolution must be positive, got {resolution}")
    if isinstance(region, Disk):
        k = max(4, int(math.ceil(2 * math.pi * region.radius / resolution)))
        a = np.linspace(0, 2 * math.pi, k, endpoint=False)
        pts = [region.centroid + region.radius * np.column_stack([np.cos(a), np.sin(a)])]
        if interior:
            r = region.radius
            g = np.arange(-r, r + 1e-12, resolution)
            gx, gy = np.meshgrid(g, g)
            grid = np.column_stack([gx.ravel(), gy.ravel()])
            grid = grid[np.hypot(grid[:, 0], grid[:, 1]) < r] + region.centroid
            pts.append(grid)
        pts = np.vstack(pts)
    else:
        import shapely

        ring = np.asarray(region.exterior.coords)
        out = []
        for a, b in zip(ring[:-1], ring[1:]):
            seg = float(np.hypot(*(b - a)))
            k = max(1, int(math.ceil(seg / resolution)))
            t = np.arange(k) / k
            out.append(a + t[:, None] * (b - a))
        pts = np.vstack(out)
        if interior:
            x0, y0, x1, y1 = region.bounds
            gx, gy = np.meshgrid(np.arange(x0, x1 + 1e-12, resolution), np.arange(y0, y1 + 1e-12, resolution))
            grid = np.column_stack([gx.ravel(), gy.ravel()])
            if len(grid):
                inside = shapely.contains_xy(region, grid[:, 0], grid[:, 1])
                pts = np.vstack([pts, grid[inside]])
    return pts


class _MapStructures(dict):
    """Lazily built supporting structures of one map (see :func:`map_structures`)."""

    def __init__(self, map):
        super().__init__()
        self.map = map

    def __missing__(self, key):
        if key == "graph":
            from .geometry.visibility_graph import VisibilityGraph

            value = VisibilityGraph(self.map)
        elif key == "partition":
            from .geometry.partition import ConvexPartition

            value = ConvexPartition(self.map)
        elif key == "paths":
            from .som_regions import MapPaths

            value = MapPaths(self.map, self["partition"], self["graph"])
        else:
            raise KeyError(key)
        self[key] = value
        return value


_STRUCTURES: dict = {}


def map_structures(map) -> dict:
    """The supporting structures of a polygon map, built on first use and shared by every TSPN on
    the same map object: ``"graph"`` (:class:`~formulations.geometry.VisibilityGraph`),
    ``"partition"`` (:class:`~formulations.geometry.ConvexPartition`), ``"paths"``
    (:class:`~formulations.som_regions.MapPaths`).  The last 8 maps are kept.

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(4, 4, holes=[[(1, 1), (3, 1), (3, 3), (1, 3)]])
    >>> map_structures(m)["graph"] is map_structures(m)["graph"]
    True
    """
    hit = _STRUCTURES.get(id(map))
    if hit is None or hit.map is not map:
        if len(_STRUCTURES) >= 8:
            _STRUCTURES.pop(next(iter(_STRUCTURES)))
        hit = _STRUCTURES[id(map)] = _MapStructures(map)
    return hit


def snap_into_free_space(map, points, towards) -> np.ndarray:
    """Points of a region's border that rounding put a hair outside the free space (on an
    obstacle's edge), moved the smallest step (1e-12 … 1e-6 of the map size) towards ``towards``
    (an interior point of the same region, one per point or one for all) until they are inside.

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(2, 2)
    >>> snap_into_free_space(m, [(2 + 1e-15, 1.0)], (1.0, 1.0)).tolist()[0][0] <= 2
    True
    """
    pts = np.array(points, dtype=float).reshape(-1, 2)
    if map is None or len(pts) == 0:
        return pts
    towards = np.broadcast_to(np.asarray(towards, dtype=float), pts.shape)
    scale = max(1.0, float(np.ptp(map.vertices, axis=0).max()))
    bad = np.flatnonzero(~map.contains(pts))
    for step in (1e-12, 1e-10, 1e-8, 1e-6):
        if bad.size == 0:
            break
        v = towards[bad] - pts[bad]
        norm = np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-300)
        moved = pts[bad] + np.minimum(step * scale / norm, 1.0) * v
        ok = map.contains(moved)
        pts[bad[ok]] = moved[ok]
        bad = bad[~ok]
    return pts


def border_samples(region, spacing: float, map=None) -> np.ndarray:
    r"""A4's sampling of a goal's border (§4.2): every border segment lying inside the free space
    (:func:`~formulations.som_regions.border_segments`) gives its end points; a segment shorter
    than :math:`2\rho` adds its midpoint, a longer one points every :math:`\rho` along it.

    Parameters
    ----------
    region : shapely Polygon or Disk
    spacing : float
        The sampling distance :math:`\rho` > 0.
    map : PolygonMap, optional

    Raises
    ------
    ValueError
        ``spacing`` is not positive.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> len(border_samples(box(0, 0, 1, 0.1), 0.5))   # 4 corners, 2 + 2 points on the long sides
    8
    """
    from .som_regions import border_segments

    if not (isinstance(spacing, (int, float, np.floating, np.integer)) and spacing > 0):
        raise ValueError(f"spacing must be positive, got {spacing!r}")
    a, b = border_segments(region, map)
    out = []
    for p, q in zip(a, b):
        length = float(np.hypot(*(q - p)))
        if length < 2 * spacing:
            t = np.array([0.0, 0.5])
        else:
            t = np.arange(0.0, length - 1e-12 * max(1.0, length), spacing) / length
        out.append(p + t[:, None] * (q - p))
        out.append(q[None])
    pts = np.vstack(out)
    _, first = np.unique(np.round(pts, 12), axis=0, return_index=True)
    pts = pts[np.sort(first)]
    if map is not None:
        inner = region.centroid if isinstance(region, Disk) else np.asarray(region.representative_point().coords[0])
        pts = snap_into_free_space(map, pts, inner)
        inside = map.contains(pts)
        pts = pts[inside] if inside.any() else np.asarray(inner, dtype=float).reshape(1, 2)
    return pts


_COVERS: dict = {}


def a4_goals(map, n: int, diameter: float = 2.0, seed: int | None = None, overlapping: float = 0.15,
             max_edge: float | None = None) -> tuple:
    r"""``n`` convex goal regions built on a triangular mesh of ``map``, as A4 builds its problems.

    The candidates are the polygons of the convex cover set (:func:`~formulations.geometry.mesh.
    convex_cover_set`) of a mesh of ``W`` with triangle edges ``≤ max_edge`` (default ``d / 2``):
    convex unions of mesh triangles whose vertices are all closer than ``d = diameter`` (A4 §6.1:
    "map_d-variant means all vertices of each goal are closer than d").  The large, fat ones are
    kept (diameter ``≥ d/2`` and area ``≥ D²/4`` for the enclosing circle's diameter ``D``; no
    slivers); a random first goal, then the candidate farthest from the
    goals chosen so far (distance scaled by a random factor in [0.8, 1]), spread the goals over
    the map; the last ``round(overlapping · n)`` goals overlap an earlier goal (A4's goals "may
    overlap").  Every goal lies in the free space.  Seeded: the same seed gives the same goals.

    Parameters
    ----------
    map : PolygonMap
    n : int
        Number of goals (≥ 1).
    diameter : float
        ``d`` in map units (metres), > 0.
    seed : int, optional
    overlapping : float
        Fraction of goals that overlap another goal, in [0, 1).
    max_edge : float, optional
        Longest mesh edge (default ``d / 2``).

    Returns
    -------
    tuple of shapely Polygon

    Raises
    ------
    ValueError
        ``n < 1``, a non-positive ``diameter``, ``overlapping`` outside [0, 1), or fewer candidate
        polygons than ``n``.

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(6, 6, holes=[[(2, 2), (4, 2), (4, 4), (2, 4)]])
    >>> goals = a4_goals(m, 4, diameter=2.0, seed=1)
    >>> len(goals), all(m.free_space.buffer(1e-9).covers(g) for g in goals)
    (4, True)

    References
    ----------
    J. Faigl, V. Vonásek, L. Přeučil, RAS 2013 (A4) §6.1 and Fig. 7; the cover set of A2 §3.5
    (digest_003.md §5, §3).
    """
    import shapely

    from .geometry.mesh import convex_cover_set, triangulate

    if not (isinstance(n, (int, np.integer)) and n >= 1):
        raise ValueError(f"n must be an integer >= 1, got {n!r}")
    if not (isinstance(diameter, (int, float, np.floating, np.integer)) and diameter > 0):
        raise ValueError(f"diameter must be positive, got {diameter!r}")
    if not 0 <= overlapping < 1:
        raise ValueError(f"overlapping must be in [0, 1), got {overlapping!r}")
    edge = diameter / 2.0 if max_edge is None else max_edge
    key = (id(map), float(diameter), float(edge))
    hit = _COVERS.get(key)
    if hit is None or hit[0] is not map:
        if len(_COVERS) >= 8:
            _COVERS.pop(next(iter(_COVERS)))
        hit = _COVERS[key] = (map, convex_cover_set(triangulate(map, max_edge=edge), diameter))
    polys = list(hit[1].polygons)
    verts = [np.asarray(p.exterior.coords) for p in polys]
    diam = np.array([np.linalg.norm(v[:, None] - v[None], axis=2).max() for v in verts])
    # fat goals (area / (enclosing circle diameter)^2 >= 0.25: a square is 0.5, a sliver near 0)
    fat = shapely.area(np.array(polys, dtype=object)) / (2 * shapely.minimum_bounding_radius(np.array(polys, dtype=object))) ** 2
    cand = np.flatnonzero((diam >= diameter / 2.0) & (fat >= 0.25))
    if len(cand) < 2 * n:
        cand = np.flatnonzero(diam >= diameter / 2.0)
    if len(cand) < 2 * n:
        cand = np.arange(len(polys))
    if len(cand) < n:
        raise ValueError(f"the cover set has {len(cand)} polygons, fewer than n = {n}")
    rng = np.random.default_rng(seed)
    cents = np.asarray([polys[i].centroid.coords[0] for i in cand])
    n_over = int(round(overlapping * n)) if n >= 4 else 0
    chosen = [int(rng.integers(len(cand)))]
    while len(chosen) < n - n_over:
        d = np.linalg.norm(cents[:, None, :] - cents[chosen][None], axis=2).min(axis=1)
        score = d * rng.uniform(0.8, 1.0, len(cand))
        score[chosen] = -np.inf
        chosen.append(int(np.argmax(score)))
    goals = [int(cand[i]) for i in chosen]
    # the overlapping goals: any polygon of the cover set of diameter >= d/2 sharing 10-60 % of
    # the smaller one's area with a goal chosen above (else any overlap, else any polygon)
    pool = np.flatnonzero(diam >= diameter / 2.0)
    geoms = np.array(polys, dtype=object)
    areas = shapely.area(geoms)
    while len(goals) < n:
        base = goals[int(rng.integers(n - n_over))]
        share = shapely.area(shapely.intersection(geoms[pool], geoms[base])) / np.minimum(areas[pool], areas[base])
        fresh = ~np.isin(pool, goals)
        ok = pool[fresh & (share > 0.1) & (share < 0.6)]
        if ok.size == 0:
            ok = pool[fresh & (share > 1e-9) & (share < 1 - 1e-9)]
        if ok.size == 0:
            ok = np.setdiff1d(np.arange(len(polys)), goals)
        goals.append(int(rng.choice(ok)))
    return tuple(polys[i] for i in goals)


def a4_potholes_2a(map) -> "TSPN":
    """A deterministic ``potholes_2-A``-like problem (A4 Table 2: n = 13 convex goals of diameter
    below d = 2 m in the potholes map, no start): :func:`a4_goals` with seed 2.

    The thesis's goal files are not published with it (its URL is dead), so the goals differ from
    A4's; the map, n and d are the same.

    Examples
    --------
    Building the mesh and its cover set takes about 2 s, so this example is not run as a doctest
    (``tests/formulations/test_tspn.py`` runs it):

    >>> from instances import shared_instances_dir                            # doctest: +SKIP
    >>> from formulations.geometry import PolygonMap                          # doctest: +SKIP
    >>> p = a4_potholes_2a(PolygonMap.read(shared_instances_dir() / "polygon_maps" / "potholes.txt"))  # doctest: +SKIP
    >>> p.n, p.all_convex                                                      # doctest: +SKIP
    (13, True)
    >>> r = p.solve("som-alternate", seed=1)                                   # doctest: +SKIP
    """
    return TSPN(map=map, regions=a4_goals(map, 13, diameter=2.0, seed=2))


def random_regions_in_map(map, n: int, size: float = 1.0, seed: int | None = None, max_tries: int = 10_000):
    """``n`` random convex goal regions (boxes and triangles of diameter about ``size``) lying in the
    free space of ``map`` (A4-style safari goals), seeded.

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> regs = random_regions_in_map(PolygonMap.rectangle(10, 10), 4, seed=1)
    >>> len(regs), all(r.area > 0 for r in regs)
    (4, True)
    """
    from shapely.geometry import Polygon, box

    rng = np.random.default_rng(seed)
    out = []
    for _ in range(max_tries):
        if len(out) == n:
            break
        (x, y), = map.random_free_points(1, seed=int(rng.integers(2 ** 31)))
        a, b = rng.uniform(0.25, 0.5, 2) * size
        if len(out) % 3 == 2:
            t = rng.uniform(0, 2 * np.pi)
            reg = Polygon([(x + a * np.cos(t + k * 2.1), y + a * np.sin(t + k * 2.1)) for k in range(3)])
        else:
            reg = box(x - a, y - b, x + a, y + b)
        if map.free_space.covers(reg):
            out.append(reg)
    if len(out) < n:
        raise ValueError(f"could not place {n} regions of size {size} in the map")
    return tuple(out)


@dataclass(frozen=True, eq=False)
class TSPN(Model):
    """The TSP with neighbourhoods (see the module docstring).

    Parameters
    ----------
    map : PolygonMap, optional
        The map ``W`` with obstacles; every region must lie in its free space and be reachable from
        the start (the same free-space component).
    regions : sequence of shapely Polygon or Disk
        The goal regions (convex or not, possibly overlapping); each of positive area.
    start : (x, y), optional
        The point the closed path starts and ends at.

    Raises
    ------
    ValueError
        A region of zero area, invalid or with a non-finite coordinate; a non-positive radius; fewer
        than one region; a non-finite start; a region outside the map's free space or unreachable
        from the start; a start outside the free space.
    TypeError
        A region that is neither a shapely Polygon nor a Disk.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> p = TSPN(regions=(box(0, 0, 1, 1), box(3, 0, 4, 1), Disk((2, 3), 0.5)))
    >>> p.n, p.all_convex
    (3, True)
    """

    map: object = None
    regions: tuple = ()
    start: tuple | None = None

    def __post_init__(self) -> None:
        from shapely.geometry import Polygon

        if self.map is not None:
            from .geometry.polygon_map import PolygonMap

            if not isinstance(self.map, PolygonMap):
                raise ValueError(f"map must be a PolygonMap or None, got {type(self.map).__name__}")
        regs = tuple(self.regions)
        if len(regs) < 1:
            raise ValueError("regions: at least one region is required")
        for i, r in enumerate(regs):
            if isinstance(r, Disk):
                c = np.asarray(r.center, dtype=float)
                if c.shape != (2,) or not np.isfinite(c).all():
                    raise ValueError(f"regions[{i}]: disk center {r.center!r} is not a finite (x, y)")
                if not (np.isfinite(r.radius) and r.radius > 0):
                    raise ValueError(f"regions[{i}]: disk radius {r.radius!r} must be positive (zero area)")
            elif isinstance(r, Polygon):
                if r.is_empty or not r.is_valid:
                    raise ValueError(f"regions[{i}]: polygon is empty or invalid (self-intersecting?)")
                if not np.isfinite(np.asarray(r.exterior.coords)).all():
                    raise ValueError(f"regions[{i}]: polygon has a non-finite coordinate")
                if not r.area > 0:
                    raise ValueError(f"regions[{i}]: polygon has zero area")
            else:
                raise TypeError(f"regions[{i}] must be a shapely Polygon or a Disk, got {type(r).__name__}")
        object.__setattr__(self, "regions", regs)
        if self.start is not None:
            s = np.asarray(self.start, dtype=float)
            if s.shape != (2,) or not np.isfinite(s).all():
                raise ValueError(f"start = {self.start!r} is not a finite (x, y) point")
            object.__setattr__(self, "start", (float(s[0]), float(s[1])))
        if self.map is not None:
            self._check_in_map()

    def _check_in_map(self) -> None:
        free = self.map.free_space.buffer(1e-9 * max(1.0, float(np.ptp(self.map.vertices, axis=0).max())))
        reps = []
        for i, r in enumerate(self.regions):
            geom = r.to_shapely() if isinstance(r, Disk) else r
            if not free.covers(geom):
                raise ValueError(f"regions[{i}] does not lie in the map's free space")
            reps.append(geom.representative_point().coords[0])
        comps = self.map.component_of(np.asarray(reps))
        if self.start is not None:
            c0 = self.map.component_of([self.start])[0]
            if c0 < 0:
                raise ValueError(f"start = {self.start} is not in the map's free space")
        else:
            c0 = comps[0]
        bad = np.flatnonzero(comps != c0)
        if bad.size:
            raise ValueError(f"regions[{int(bad[0])}] cannot be reached from "
                             f"{'the start' if self.start is not None else 'regions[0]'} (another free-space component)")

    # --- data ----------------------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of regions."""
        return len(self.regions)

    @property
    def all_convex(self) -> bool:
        """True when every region is a disk or a convex polygon without holes."""
        return all(isinstance(r, Disk) or _is_convex(r) for r in self.regions)

    @property
    def start_point(self) -> np.ndarray | None:
        """The start as an array (None without one)."""
        return None if self.start is None else np.asarray(self.start, dtype=float)

    def centroids(self) -> np.ndarray:
        """Region centroids, shape (n, 2)."""
        return np.asarray([r.centroid if isinstance(r, Disk) else np.asarray(r.centroid.coords[0])
                           for r in self.regions])

    def stops(self) -> list[Stop]:
        """The regions as touring stops (convex regions only)."""
        out = []
        for r in self.regions:
            if isinstance(r, Disk):
                out.append(Stop.disk(r.center, r.radius))
            else:
                out.append(Stop.polygon(np.asarray(r.exterior.coords)))
        return out

    def distance_to_path(self, path: np.ndarray) -> np.ndarray:
        """Distance of every region to a polyline (0 when the polyline touches it), exactly:
        point–segment distances for disks, shapely distances for polygons."""
        from shapely.geometry import LineString, Point

        path = np.asarray(path, dtype=float)
        out = np.zeros(self.n)
        a, b = (path[:-1], path[1:]) if len(path) > 1 else (path, path)
        ab = b - a
        L2 = np.einsum("ij,ij->i", ab, ab)
        geom = LineString(path) if len(path) > 1 else Point(path[0])
        for i, r in enumerate(self.regions):
            if isinstance(r, Disk):
                c = r.centroid
                t = np.where(L2 > 0, np.clip(np.einsum("ij,ij->i", c - a, ab) / np.where(L2 > 0, L2, 1), 0, 1), 0)
                dist = np.hypot(*(a + t[:, None] * ab - c).T).min()
                out[i] = max(0.0, dist - r.radius)
            else:
                out[i] = r.distance(geom)
        return out

    # --- the model contract ----------------------------------------------------------------------
    def forms(self):
        return ()

    def verify(self, solution: TSPNTour) -> Verdict:
        """Check the order is a permutation, every region is touched by the closed path (against the
        exact geometry, tolerance 1e-6 of the instance's scale) and recompute the length."""
        viol = []
        order = list(solution.order)
        if sorted(order) != list(range(self.n)):
            viol.append(f"order {order} is not a permutation of the {self.n} regions")
            return Verdict(False, None, tuple(viol))
        pts = np.asarray(solution.points, dtype=float)
        if pts.shape != (self.n, 2) or not np.isfinite(pts).all():
            return Verdict(False, None, (f"points must be a finite array of shape ({self.n}, 2)",))
        start = self.start_point
        if (start is None) != (solution.start is None) or (start is not None and
                                                            not np.allclose(start, solution.start)):
            viol.append(f"the path must start at {self.start}")
        tour = TSPNTour(tuple(order), pts, start, polyline=solution.polyline)
        path = tour.path
        if self.map is not None:
            if solution.polyline is None:
                return Verdict(False, None, ("in a map the solution must carry its polyline",))
            if not np.allclose(path[0], path[-1]):
                viol.append("the polyline is not closed")
            if start is not None and not np.allclose(path[0], start):
                viol.append(f"the polyline must start at {self.start}")
            if not self.map.polyline_free(path):
                viol.append("the polyline leaves the free space")
        scale = max(1.0, float(np.ptp(np.vstack([path, self.centroids()]), axis=0).max()))
        dist = self.distance_to_path(path)
        for i in np.flatnonzero(dist > 1e-6 * scale):
            viol.append(f"region {i} is not touched by the path (distance {dist[i]:.3g})")
        return Verdict(not viol, tour.length, tuple(viol))

    def to_dict(self) -> dict:
        """Plain JSON data."""
        regs = []
        for r in self.regions:
            if isinstance(r, Disk):
                regs.append({"disk": [list(map(float, r.center)), float(r.radius)]})
            else:
                regs.append({"polygon": [list(map(float, xy)) for xy in r.exterior.coords]})
        out = {"regions": regs, "start": None if self.start is None else list(self.start)}
        if self.map is not None:
            out["map"] = self.map.to_dict()
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "TSPN":
        """Inverse of :meth:`to_dict`."""
        from shapely.geometry import Polygon

        regs = [Disk(tuple(r["disk"][0]), r["disk"][1]) if "disk" in r else Polygon(r["polygon"])
                for r in data["regions"]]
        wmap = None
        if data.get("map") is not None:
            from .geometry.polygon_map import PolygonMap

            wmap = PolygonMap.from_dict(data["map"])
        return cls(map=wmap, regions=tuple(regs), start=None if data.get("start") is None else tuple(data["start"]))

    # --- shared pieces of the methods ---------------------------------------------------------------
    def tour_of(self, order, points, polyline=None) -> TSPNTour:
        """A :class:`TSPNTour` of this instance."""
        return TSPNTour(tuple(int(i) for i in order), np.asarray(points, dtype=float), self.start_point,
                        self.regions, polyline, self.map)

    def polish(self, tour: TSPNTour) -> TSPNTour:
        """The optimal visiting points for the order of ``tour`` (touring SOCP; convex regions)."""
        stops = self.stops()
        seq = [stops[i] for i in tour.order]
        if self.start is not None:
            seq = [Stop.point(self.start)] + seq
        res = touring_points(seq)
        pts = res.points[1:] if self.start is not None else res.points
        points = np.array(tour.points, dtype=float)
        points[list(tour.order)] = pts
        better = self.tour_of(tour.order, points)
        return better if better.length <= tour.length + 1e-12 else tour

    def _gtsp(self, backend: str, time_limit, seed, threads, resolution, interior, polish, options):
        from solvers import solve

        if resolution is None:
            ext = np.ptp(np.vstack([self.centroids()] + ([self.start_point[None]] if self.start else [])), axis=0)
            resolution = max(float(ext.max()), 1e-9) / 25.0
        samples = []
        for i, r in enumerate(self.regions):
            s = sample_region(r, resolution, interior=interior)
            if self.map is not None and len(s):
                s = s[self.map.contains(s)]
            if len(s) == 0:
                raise ValueError(f"resolution = {resolution} leaves region {i} without samples")
            samples.append(s)
        nodes = ([self.start_point[None]] if self.start is not None else []) + samples
        pts = np.vstack(nodes)
        sizes = [len(s) for s in nodes]
        bounds = np.cumsum([0] + sizes)
        clusters = [np.arange(bounds[k], bounds[k + 1]) for k in range(len(sizes))]
        if len(clusters) == 1:
            tour = self.tour_of([0], samples[0][:1])
            return Result(Status.FEASIBLE, solution=tour, message="one region")
        paths = None
        if self.map is None:
            d = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=-1)
        else:
            from .geometry.visibility_graph import VisibilityGraph

            paths = VisibilityGraph(self.map).point_paths(pts)
            d = paths.lengths
        tp = TourProblem(d, clusters=clusters)
        res = solve(tp, backend, time_limit=time_limit, seed=seed, threads=threads, **options)
        if not res.status.has_solution:
            return Result(res.status, bound=None, message=res.message)
        offset = 1 if self.start is not None else 0
        owner = np.concatenate([np.full(s, k) for k, s in enumerate(sizes)])
        seq = list(res.solution)
        if self.start is not None:
            k0 = seq.index(0)
            seq = seq[k0 + 1:] + seq[:k0]
        order = [int(owner[v]) - offset for v in seq]
        points = np.zeros((self.n, 2))
        for v in seq:
            points[int(owner[v]) - offset] = pts[v]
        polyline = None
        if paths is not None:
            seq_nodes = ([0] if self.start is not None else []) + seq
            polyline = paths.tour_polyline(seq_nodes)
        tour = self.tour_of(order, points, polyline)
        if polish and self.all_convex and self.map is None:
            tour = self.polish(tour)
        return Result(Status.FEASIBLE, solution=tour, raw=res,
                      message=f"{backend} on {len(pts)} samples (resolution {resolution:.4g}): "
                              f"sampled optimum {res.objective:.6g} [{res.status.name}]; {res.message}")

    # --- methods ----------------------------------------------------------------------------------
    @method("gtsp", kind="heuristic")
    def _method_gtsp(self, *, time_limit=None, seed=None, threads=None, resolution=None, interior=False,
                     polish=False, **options):
        """Sample the regions and solve the generalised TSP exactly by branch-and-cut on HiGHS."""
        return self._gtsp("gtsp", time_limit, seed, threads, resolution, interior, polish, options)

    @method("gtsp-lkh", kind="heuristic")
    def _method_gtsp_lkh(self, *, time_limit=None, seed=None, threads=None, resolution=None, interior=False,
                         polish=False, **options):
        """Sample the regions and solve the generalised TSP by Noon–Bean + LKH."""
        return self._gtsp("gtsp-lkh", time_limit, seed, threads, resolution, interior, polish, options)

    @method("touring", kind="heuristic", applies=lambda m: m.all_convex and m.map is None)
    def _method_touring(self, *, time_limit=None, seed=None, threads=None, order=None, **options):
        """Centroid TSP order (exact) then the optimal visiting points of that order (touring SOCP)."""
        from solvers import solve

        if order is None:
            c = self.centroids()
            if self.start is not None:
                c = np.vstack([self.start_point, c])
            if len(c) <= 3:
                seq = list(range(len(c)))
            else:
                d = np.linalg.norm(c[:, None, :] - c[None, :, :], axis=-1)
                r = solve(TourProblem(d), "gtsp", time_limit=time_limit, threads=threads)
                if not r.status.has_solution:
                    return Result(r.status, message=f"centroid TSP: {r.message}")
                seq = list(r.solution)
            if self.start is not None:
                k0 = seq.index(0)
                seq = [v - 1 for v in seq[k0 + 1:] + seq[:k0]]
            order = seq
        tour = self.polish(self.tour_of(order, self.centroids()))
        return Result(Status.FEASIBLE, solution=tour, message="centroid TSP + touring SOCP (Clarabel)")

    def anchors(self) -> np.ndarray:
        """The point representative of each region (A4 §4.1): its centroid, or an interior point
        when the centroid of a non-convex region lies outside it.  Shape (n, 2)."""
        from shapely.geometry import Point

        out = self.centroids()
        for i, r in enumerate(self.regions):
            if not isinstance(r, Disk) and not r.covers(Point(out[i])):
                out[i] = r.representative_point().coords[0]
        return out

    @method("reference", kind="heuristic")
    def _method_reference(self, *, time_limit=None, seed=None, threads=None, spacing=None, order=None,
                          epsilon=0.0, max_rounds=10_000, **options):
        """A4's deterministic reference (TSP + TPP): the optimal geodesic TSP of the region
        centroids gives the order; each region's border is sampled every ``spacing`` and the
        refinement loop picks one sample per region.

        Steps (A4 §4, digest §5): (1) exact shortest paths among obstacles between the centroids
        (visibility graph) and the optimal TSP on them (``"highs-bc"`` branch-and-cut instead of
        Concorde; ``order=`` skips it); (2) border samples :func:`border_samples` with step
        ``spacing`` (default: the map's larger side / 200, 0.1 m on a 20 m map as in A4 Table 6);
        (3) the first sample of each region; (4) for each region in turn, the sample minimising
        ``d(p_{i-1}, p*) + d(p*, p_{i+1})`` with geodesic ``d`` replaces ``p_i`` when shorter; rounds
        repeat while the length decreases by more than ``epsilon`` (A4 prints "stop if L_new − L <
        ε" with ε = 0, evidently meaning the decrease); (5) the path joins the points by exact
        shortest paths.  Works with or without a map, for any region (the representative is an
        interior point when the centroid is outside a non-convex region); the start, when given, is
        a fixed point of the sequence.
        """
        from solvers import solve

        if options:
            raise TypeError(f"unknown option(s) for reference: {', '.join(sorted(options))}")
        t0 = time.perf_counter()
        graph = map_structures(self.map)["graph"] if self.map is not None else None
        reps = self.anchors()
        head = [self.start_point] if self.start is not None else []
        if order is None:
            pts = np.vstack(head + [reps])
            d = graph.point_paths(pts).lengths if graph is not None else \
                np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=-1)
            tsp_msg = "trivial"
            seq = list(range(len(pts)))
            if len(pts) > 3:
                r = solve(TourProblem(d), "highs-bc", time_limit=time_limit, threads=threads)
                if not r.status.has_solution:
                    return Result(r.status, message=f"centroid TSP: {r.message}")
                seq, tsp_msg = list(r.solution), f"centroid TSP {r.status.name} {r.objective:.6g}"
            if self.start is not None:
                k0 = seq.index(0)
                seq = [v - 1 for v in seq[k0 + 1:] + seq[:k0]]
            order = seq
        else:
            order = [int(i) for i in order]
            if sorted(order) != list(range(self.n)):
                raise ValueError(f"order must be a permutation of range({self.n}), got {order!r}")
            tsp_msg = "given order"
        if spacing is None:
            box_pts = self.map.vertices if self.map is not None else np.vstack(head + [reps])
            spacing = max(float(np.ptp(box_pts, axis=0).max()), 1e-9) / 200.0
        samples = [p[None] for p in head] + [border_samples(self.regions[i], spacing, self.map) for i in order]
        N = len(samples)
        if N == 1:
            tour = self.tour_of(order, samples[0][:1], None if graph is None else np.vstack([samples[0][:1]] * 2))
            return Result(Status.FEASIBLE, solution=tour, message="one region")
        blocks = []
        for k in range(N):
            a, b = samples[k], samples[(k + 1) % N]
            if graph is None:
                blocks.append(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1))
            else:
                blocks.append(graph.point_paths(np.vstack([a, b])).lengths[:len(a), len(a):])
        idx = np.zeros(N, dtype=np.int64)

        def total(ix):
            return float(sum(blocks[k][ix[k], ix[(k + 1) % N]] for k in range(N)))

        length, rounds = total(idx), 0
        while rounds < max_rounds:
            rounds += 1
            for k in range(N):
                if len(samples[k]) == 1:
                    continue
                prev, nxt = (k - 1) % N, (k + 1) % N
                cost = blocks[prev][idx[prev], :] + blocks[k][:, idx[nxt]]
                j = int(np.argmin(cost))
                if cost[j] < cost[idx[k]]:
                    idx[k] = j
            new = total(idx)
            done = length - new <= epsilon
            length = new
            if done:
                break
        chosen = np.asarray([samples[k][idx[k]] for k in range(N)])
        offset = len(head)
        points = np.zeros((self.n, 2))
        points[order] = chosen[offset:]
        polyline = None
        if graph is not None:
            polyline = graph.point_paths(chosen).tour_polyline(list(range(N)))
        tour = self.tour_of(order, points, polyline)
        n_p = sum(len(s) for s in samples) - offset
        return Result(Status.FEASIBLE, solution=tour,
                      message=f"reference (A4 §4): {tsp_msg}; {n_p} border samples (spacing {spacing:.3g}), "
                              f"{rounds} refinement rounds, {time.perf_counter() - t0:.3g} s")

    @method("bnb", kind="exact", applies=lambda m: m.all_convex and m.map is None)
    def _method_bnb(self, *, time_limit=None, seed=None, threads=None, upper_bound_tour=None, **options):
        """Exact branch-and-bound over visiting orders with the touring SOCP as node bound."""
        return _branch_and_bound(self, time_limit, upper_bound_tour)

    # SOM rules (thesis A3/A4), implemented in formulations.som_regions
    @method("som-interior", kind="heuristic")
    def _som_interior(self, *, time_limit=None, seed=None, threads=None, **options):
        """A4's goal-interior rule: adapt towards the centroid unless the winner is inside."""
        from .som_regions import som_regions

        return som_regions(self, "interior", seed=seed, time_limit=time_limit, **options)

    @method("som-attraction", kind="heuristic")
    def _som_attraction(self, *, time_limit=None, seed=None, threads=None, **options):
        """A4's attraction rule: winner by centroid distance, adapt towards the border crossing."""
        from .som_regions import som_regions

        return som_regions(self, "attraction", seed=seed, time_limit=time_limit, **options)

    @method("som-alternate", kind="heuristic")
    def _som_alternate(self, *, time_limit=None, seed=None, threads=None, **options):
        """A4's alternate-goal rule: winner and target by the nearest point of the region."""
        from .som_regions import som_regions

        return som_regions(self, "alternate", seed=seed, time_limit=time_limit, **options)

    @method("som-polygonal", kind="heuristic")
    def _som_polygonal(self, *, time_limit=None, seed=None, threads=None, **options):
        """A3's segment–segment winner selection with node creation and ring regeneration."""
        from .som_regions import som_regions

        return som_regions(self, "polygonal", seed=seed, time_limit=time_limit, **options)


def _branch_and_bound(p: TSPN, time_limit, upper_bound_tour) -> Result:
    """Best-first branch-and-bound over insertion sequences (see the module docstring)."""
    t0 = time.perf_counter()
    stops = p.stops()
    start = p.start_point
    n = p.n
    counter = itertools.count()
    nsolved = 0

    def evaluate(seq):
        nonlocal nsolved
        nsolved += 1
        stop_seq = ([Stop.point(start)] if start is not None else []) + [stops[i] for i in seq]
        res = touring_points(stop_seq)
        pts = res.points[1:] if start is not None else res.points
        path = np.vstack(([start] if start is not None else []) + [pts] + [pts[:1] if start is None else [start]])
        dist = p.distance_to_path(path)
        return res.length, pts, dist

    # incumbent: the touring heuristic, or a given tour
    best_tour = upper_bound_tour
    if best_tour is None:
        best_tour = p._method_touring().solution
    best = best_tour.length
    # root: the sequence of the regions farthest apart (at most 3 regions give a single cycle)
    c = p.centroids()
    if start is not None:
        first = [int(np.argmax(np.linalg.norm(c - start, axis=1)))]
    else:
        i0 = int(np.argmax(np.linalg.norm(c - c.mean(axis=0), axis=1)))
        first = [i0, int(np.argmax(np.linalg.norm(c - c[i0], axis=1)))] if n > 1 else [i0]
    heap = []
    length, pts, dist = evaluate(first)
    heapq.heappush(heap, (length, next(counter), first, pts, dist))
    limit_hit = False
    while heap:
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            limit_hit = True
            break
        bound, _, seq, pts, dist = heapq.heappop(heap)
        if bound >= best - 1e-9 * max(1.0, best):
            heap = [(bound, 0, seq, pts, dist)]  # every open node is at least as long: done
            break
        uncovered = [i for i in range(n) if i not in seq and dist[i] > 1e-7 * max(1.0, best)]
        if not uncovered:
            points = np.zeros((n, 2))
            points[seq] = pts
            # regions touched in passing get the nearest point of the path as visiting point
            tour = _complete(p, seq, points)
            if tour.length < best:
                best, best_tour = tour.length, tour
            continue
        r = max(uncovered, key=lambda i: dist[i])
        k = len(seq)
        # without a start, two or three regions make one cycle; with one, the start is position 0
        positions = [k] if (start is None and k <= 2) else range(1 if start is None else 0, k + 1)
        for pos in positions:
            child = seq[:pos] + [r] + seq[pos:]
            clen, cpts, cdist = evaluate(child)
            if clen < best - 1e-9 * max(1.0, best):
                heapq.heappush(heap, (clen, next(counter), child, cpts, cdist))
    lower = min([h[0] for h in heap], default=best) if limit_hit else best
    lower = min(lower, best)
    status = Status.FEASIBLE if limit_hit else Status.OPTIMAL
    msg = f"bnb: {nsolved} touring SOCPs, {len(heap)} open nodes" + (" (time limit)" if limit_hit else "")
    return Result(status, solution=best_tour, bound=lower, message=msg)


def _complete(p: TSPN, seq, points) -> TSPNTour:
    """A full tour from a node sequence whose path touches every region: the regions not in the
    sequence are inserted where the path touches them (their visiting point is the touching point)."""
    start = p.start_point
    stops_pts = ([start] if start is not None else []) + [points[i] for i in seq]
    path = np.vstack(stops_pts + [stops_pts[0]])
    missing = [i for i in range(p.n) if i not in seq]
    where = []
    for i in missing:
        reg = p.regions[i]
        best = (np.inf, 0, 0.0, None)
        for s in range(len(path) - 1):
            a, b = path[s], path[s + 1]
            q, d = _touch_point(reg, a, b)
            if d < best[0] - 1e-12:
                tpar = float(np.dot(q - a, b - a) / max(np.dot(b - a, b - a), 1e-300))
                best = (d, s, tpar, q)
        points[i] = best[3]
        where.append((best[1], best[2], i))
    # rebuild the order along the path
    legs = {}
    for s, tpar, i in where:
        legs.setdefault(s, []).append((tpar, i))
    order = []
    offset = 1 if start is not None else 0
    for s in range(len(path) - 1):
        if s >= offset:
            order.append(seq[s - offset])
        order += [i for _, i in sorted(legs.get(s, []))]
    return p.tour_of(order, points)


def _touch_point(region, a: np.ndarray, b: np.ndarray):
    """The point of segment ab nearest to the region and its distance (0 when it touches)."""
    from shapely.geometry import LineString, Point
    from shapely.ops import nearest_points

    if isinstance(region, Disk):
        c = region.centroid
        ab = b - a
        L2 = float(np.dot(ab, ab))
        t = 0.0 if L2 == 0 else float(np.clip(np.dot(c - a, ab) / L2, 0, 1))
        q = a + t * ab
        return q, max(0.0, float(np.hypot(*(q - c))) - region.radius)
    seg = LineString([a, b]) if not np.allclose(a, b) else Point(a)
    q = np.asarray(nearest_points(seg, region)[0].coords[0])
    return q, float(region.distance(seg))
