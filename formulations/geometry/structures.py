"""The supporting structures of a polygon map built once per map: visibility graph, convex partition,
path oracle; snapping points into free space; samples on the borders of regions (A4 §4)."""

from __future__ import annotations

import numpy as np

from ..common.regions import Disk
from .map_paths import MapPaths, border_segments
from .partition import ConvexPartition
from .visibility_graph import VisibilityGraph

_STRUCTURES: dict = {}

__all__ = ["MapStructures", "map_structures", "snap_into_free_space", "border_samples"]


class MapStructures(dict):
    """Lazily built supporting structures of one map (see :func:`map_structures`)."""

    def __init__(self, map):
        super().__init__()
        self.map = map

    def __missing__(self, key):
        if key == "graph":

            value = VisibilityGraph(self.map)
        elif key == "partition":

            value = ConvexPartition(self.map)
        elif key == "paths":

            value = MapPaths(self.map, self["partition"], self["graph"])
        else:
            raise KeyError(key)
        self[key] = value
        return value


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
        hit = _STRUCTURES[id(map)] = MapStructures(map)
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
