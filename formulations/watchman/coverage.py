"""The sampled-visibility step of :meth:`WatchmanRoute.uncovered_region
<formulations.watchman.WatchmanRoute.uncovered_region>`, written once: what a route d-sees of a
region, removed from it in batches.

Two sound removals, each a subset of what the route truly d-sees:

* **clear segments** (finite ``d``): for a route segment whose ``d``-neighbourhood lies in the free
  space, every point within ``d`` of the segment is d-visible from its nearest point on the segment
  (the neighbourhood is convex, so that straight line stays in it); the buffer shapely builds is
  inscribed in the true neighbourhood (its arcs are chords) and is taken at ``d (1 - 10⁻⁹)``;
* **sampled visibility** for the rest: the d-visibility polygon of each sample point
  (:func:`~formulations.geometry.mesh.visibility_polygon`), :data:`SAMPLE_BATCH` at a time — one
  union, one overlay — skipping the samples farther than ``d`` from what is left.

Where GEOS's floating overlay fails, a snap-rounded one on :func:`snap_grid` is used.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from ..geometry.mesh import visibility_polygon
from ..geometry.polygon_map import PolygonMap

__all__ = ["SAMPLE_BATCH", "snap_grid", "remove_seen", "remove_clear_segments", "remove_sampled"]

#: sample points whose visibility polygons are removed from the uncovered region in one overlay
SAMPLE_BATCH = 32


def snap_grid(map: PolygonMap) -> float:
    """Grid of the snap-rounded overlay used when GEOS's floating overlay fails (10⁻⁹ of the map)."""
    return 1e-9 * max(1.0, float(np.ptp(map.vertices, axis=0).max()))


def remove_seen(map: PolygonMap, uncovered, seen):
    """``uncovered`` minus the union of the polygons ``seen`` (one overlay; where it fails,
    snap-rounded, one polygon at a time).

    Examples
    --------
    >>> m = PolygonMap.rectangle(4, 2)
    >>> round(remove_seen(m, m.free_space, [shapely.box(0, 0, 1, 2), shapely.box(1, 0, 2, 2)]).area, 9)
    4.0
    """
    try:
        return shapely.difference(uncovered, shapely.union_all(list(seen)))
    except shapely.errors.GEOSException:  # a topology failure of the overlay
        pass
    grid = snap_grid(map)
    for poly in seen:
        try:
            uncovered = shapely.difference(uncovered, poly)
        except shapely.errors.GEOSException:
            uncovered = shapely.difference(uncovered, poly, grid_size=grid)
    return uncovered


def remove_clear_segments(map: PolygonMap, uncovered, route: np.ndarray, d: float):
    """``uncovered`` minus the ``d``-neighbourhoods of the route's segments that lie in the free
    space (see the module doc); ``(uncovered, mask of the clear segments)``.

    Examples
    --------
    >>> m = PolygonMap.rectangle(10, 4)
    >>> left, clear = remove_clear_segments(m, m.free_space, np.array([[2., 2.], [8., 2.]]), 1.0)
    >>> clear.tolist(), round(m.free_space.area - left.area, 2)   # 6 x 2 + a disk of radius 1
    ([True], 15.14)
    """
    if not math.isfinite(d) or len(route) < 2:
        return uncovered, np.zeros(max(len(route) - 1, 0), dtype=bool)
    segs = shapely.linestrings(np.stack([route[:-1], route[1:]], axis=1))
    hoods = shapely.buffer(segs, d * (1 - 1e-9), quad_segs=16)
    free = map.free_space
    shapely.prepare(free)
    clear = shapely.contains(free, hoods)
    if clear.any():
        uncovered = remove_seen(map, uncovered, hoods[clear])
    return uncovered, clear


def remove_sampled(map: PolygonMap, uncovered, pts: np.ndarray, d: float, deadline=None, stop_area: float = 0.0):
    """``uncovered`` minus the d-visibility polygons of the sample points ``pts`` (skipping those
    farther than ``d`` from what is left), batch by batch, until at most ``stop_area`` is left;
    ``(uncovered, cut)``, ``cut`` when the ``deadline`` stopped it early.  What is left is an
    over-statement of what the samples leave uncovered (still sound), by at most ``stop_area``
    when it stopped there."""
    if math.isfinite(d) and len(pts):
        pts = pts[shapely.dwithin(uncovered, shapely.points(pts), d)]  # uncovered only shrinks: stays far
    for s in range(0, len(pts), SAMPLE_BATCH):
        if uncovered.is_empty or uncovered.area <= stop_area:
            break
        if deadline is not None and deadline.passed():
            return uncovered, True
        batch = pts[s:s + SAMPLE_BATCH]
        if math.isfinite(d):
            batch = batch[shapely.dwithin(uncovered, shapely.points(batch), d)]
        if len(batch):
            uncovered = remove_seen(map, uncovered, [visibility_polygon(map, x, d) for x in batch])
    return uncovered, False
