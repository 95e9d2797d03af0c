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

from dataclasses import dataclass

import numpy as np
import shapely

from solvers import Model, Verdict, method
from solvers.forms.touring import Stop

from ..common.regions import Disk, is_convex
from ..common.validation import as_float_array, as_indices, as_sequence, point_violations
from ..geometry.polygon_map import PolygonMap
from . import methods, reference
from .solution import TSPNTour
from .touring import touring_points

__all__ = ["TSPN"]

#: coordinates beyond this magnitude make squared distances overflow (1e308 -> inf objectives)
MAX_COORDINATE = 1e15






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

            if not isinstance(self.map, PolygonMap):
                raise ValueError(f"map must be a PolygonMap or None, got {type(self.map).__name__}")
        regs = as_sequence("regions", self.regions)
        if len(regs) < 1:
            raise ValueError("regions: at least one region is required")
        for i, r in enumerate(regs):
            if isinstance(r, Disk):
                c = np.asarray(r.center, dtype=float)
                if c.shape != (2,) or not np.isfinite(c).all() or np.abs(c).max() > MAX_COORDINATE:
                    raise ValueError(f"regions[{i}]: disk center {r.center!r} is not a finite (x, y) within "
                                     f"{MAX_COORDINATE:g}")
                if not (np.isfinite(r.radius) and 0 < r.radius <= MAX_COORDINATE):
                    raise ValueError(f"regions[{i}]: disk radius {r.radius!r} must be positive (zero area)")
            elif isinstance(r, Polygon):
                if r.is_empty or not r.is_valid:
                    raise ValueError(f"regions[{i}]: polygon is empty or invalid (self-intersecting?)")
                xy = np.asarray(r.exterior.coords)
                if not np.isfinite(xy).all() or np.abs(xy).max() > MAX_COORDINATE:
                    raise ValueError(f"regions[{i}]: polygon has a non-finite coordinate or one beyond "
                                     f"{MAX_COORDINATE:g}")
                if not r.area > 0:
                    raise ValueError(f"regions[{i}]: polygon has zero area")
            else:
                raise TypeError(f"regions[{i}] must be a shapely Polygon or a Disk, got {type(r).__name__}")
        object.__setattr__(self, "regions", regs)
        if self.start is not None:
            s = as_float_array("start", self.start)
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
        return all(isinstance(r, Disk) or is_convex(r) for r in self.regions)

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

    def point_offsets(self, points: np.ndarray) -> np.ndarray:
        """Distance of ``points[i]`` from region ``i`` (0 inside it)."""
        out = np.zeros(self.n)
        for i, r in enumerate(self.regions):
            if isinstance(r, Disk):
                out[i] = max(0.0, float(np.hypot(*(np.asarray(points[i]) - r.centroid))) - r.radius)
            else:
                out[i] = float(r.distance(shapely.Point(points[i])))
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
        try:
            order = as_indices("order", getattr(solution, "order", ()), size=self.n).tolist()
            pts = np.asarray(solution.points, dtype=float)
        except (TypeError, ValueError) as exc:
            return Verdict(False, None, (str(exc),))
        if sorted(order) != list(range(self.n)):
            viol.append(f"order {order} is not a permutation of the {self.n} regions")
            return Verdict(False, None, tuple(viol))
        if pts.shape != (self.n, 2) or not np.isfinite(pts).all():
            return Verdict(False, None, (f"points must be a finite array of shape ({self.n}, 2)",))
        bad = point_violations("points", pts) + (point_violations("polyline", solution.polyline)
                                                 if solution.polyline is not None else [])
        if bad:
            return Verdict(False, None, tuple(bad))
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
            try:
                if not self.map.polyline_free(path):
                    viol.append("the polyline leaves the free space")
            except (shapely.errors.GEOSException, ValueError) as exc:
                viol.append(f"the free-space test failed on the polyline: {type(exc).__name__}: {exc}")
        scale = max(1.0, float(np.ptp(np.vstack([path, self.centroids()]), axis=0).max()))
        off = self.point_offsets(pts)
        for i in np.flatnonzero(off > 1e-6 * scale)[:5]:
            viol.append(f"points[{i}] = {pts[i].tolist()} lies {off[i]:.3g} outside region {i}")
        if self.map is not None:
            inside = self.map.free_space.buffer(1e-6 * scale).covers(shapely.points(pts))
            for i in np.flatnonzero(~np.asarray(inside, dtype=bool))[:5]:
                viol.append(f"points[{i}] = {pts[i].tolist()} is outside the map's free space")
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
    def from_cetsp(cls, instance) -> "TSPN":
        """The TSPN of a close-enough TSP instance (:class:`instances.cetsp.CETSPInstance`): its disks, the
        start at the depot, no obstacles."""
        return cls(regions=tuple(Disk(tuple(c), float(r)) for c, r in zip(instance.centers, instance.radii)),
                   start=tuple(instance.depot))

    @classmethod
    def from_dict(cls, data: dict) -> "TSPN":
        """Inverse of :meth:`to_dict`."""
        from shapely.geometry import Polygon

        regs = [Disk(tuple(r["disk"][0]), r["disk"][1]) if "disk" in r else Polygon(r["polygon"])
                for r in data["regions"]]
        wmap = None
        if data.get("map") is not None:

            wmap = PolygonMap.from_dict(data["map"])
        return cls(map=wmap, regions=tuple(regs), start=None if data.get("start") is None else tuple(data["start"]))

    # --- shared pieces of the methods ---------------------------------------------------------------
    def tour_of(self, order, points, polyline=None) -> TSPNTour:
        """A :class:`TSPNTour` of this instance."""
        return TSPNTour(tuple(int(i) for i in order), np.asarray(points, dtype=float), self.start_point,
                        self.regions, polyline, self.map)

    def polish(self, tour: TSPNTour, touring_method: str = "clarabel") -> TSPNTour:
        """The optimal visiting points for the order of ``tour`` (the touring SOCP solved by the back-end
        ``touring_method``; convex regions)."""
        stops = self.stops()
        seq = [stops[i] for i in tour.order]
        if self.start is not None:
            seq = [Stop.point(self.start)] + seq
        res = touring_points(seq, method=touring_method)
        pts = res.points[1:] if self.start is not None else res.points
        points = np.array(tour.points, dtype=float)
        points[list(tour.order)] = pts
        better = self.tour_of(tour.order, points)
        return better if better.length <= tour.length + 1e-12 else tour

    _gtsp = methods.gtsp
    _method_gtsp = method("gtsp", kind="heuristic")(methods.method_gtsp)
    _method_gtsp_lkh = method("gtsp-lkh", kind="heuristic")(methods.method_gtsp_lkh)
    _method_touring = method("touring", kind="heuristic", applies=lambda m: m.all_convex and m.map is None)(methods.method_touring)
    anchors = reference.anchors

    _method_reference = method("reference", kind="heuristic")(reference.method_reference)
    _method_bnb = method("bnb", kind="exact", applies=lambda m: m.all_convex and m.map is None)(methods.method_bnb)
    _som_interior = method("som-interior", kind="heuristic")(methods.som_interior)
    _som_attraction = method("som-attraction", kind="heuristic")(methods.som_attraction)
    _som_alternate = method("som-alternate", kind="heuristic")(methods.som_alternate)
    _som_polygonal = method("som-polygonal", kind="heuristic")(methods.som_polygonal)


