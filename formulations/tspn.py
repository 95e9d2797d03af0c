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

In a polygon map with obstacles (:class:`formulations.geometry.PolygonMap`) the path is made of
exact shortest paths among obstacles (visibility graph) and the sampled GTSP methods apply; the
touring SOCP, ``bnb`` and the SOM rules are for the obstacle-free plane.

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

__all__ = ["TSPN", "Disk", "TSPNTour", "sample_region", "random_regions_in_map"]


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

    @method("bnb", kind="exact", applies=lambda m: m.all_convex and m.map is None)
    def _method_bnb(self, *, time_limit=None, seed=None, threads=None, upper_bound_tour=None, **options):
        """Exact branch-and-bound over visiting orders with the touring SOCP as node bound."""
        return _branch_and_bound(self, time_limit, upper_bound_tour)

    # SOM rules (thesis A3/A4), implemented in formulations.som_regions
    @method("som-interior", kind="heuristic", applies=lambda m: m.map is None)
    def _som_interior(self, *, time_limit=None, seed=None, threads=None, **options):
        """A4's goal-interior rule: adapt towards the centroid unless the winner is inside."""
        from .som_regions import som_regions

        return som_regions(self, "interior", seed=seed, **options)

    @method("som-attraction", kind="heuristic", applies=lambda m: m.map is None)
    def _som_attraction(self, *, time_limit=None, seed=None, threads=None, **options):
        """A4's attraction rule: winner by centroid distance, adapt towards the border crossing."""
        from .som_regions import som_regions

        return som_regions(self, "attraction", seed=seed, **options)

    @method("som-alternate", kind="heuristic", applies=lambda m: m.map is None)
    def _som_alternate(self, *, time_limit=None, seed=None, threads=None, **options):
        """A4's alternate-goal rule: winner and target by the nearest point of the region."""
        from .som_regions import som_regions

        return som_regions(self, "alternate", seed=seed, **options)

    @method("som-polygonal", kind="heuristic", applies=lambda m: m.map is None)
    def _som_polygonal(self, *, time_limit=None, seed=None, threads=None, **options):
        """A3's segment–segment winner selection with node creation and ring regeneration."""
        from .som_regions import som_regions

        return som_regions(self, "polygonal", seed=seed, **options)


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
