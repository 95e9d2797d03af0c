"""What the robot senses: visibility polygons in the robot's own frame, and when two views are equal.

The robot has a compass and a range sensor (§2.1): at a point ``p`` of ``P`` it senses the
visibility polygon ``V(p)`` (:func:`formulations.geometry.mesh.visibility_polygon`, exact ray
casting) and knows where it stands in it, so what it senses is the translate ``V(p) - p``.
Two views are *the same* when they are equal polygons up to a tolerance ``tol`` (metres): the
discrete Hausdorff distance of their vertices is at most ``tol`` **and** their symmetric difference
has area at most ``tol · diam`` (the second test catches equal vertex sets in another order).

References
----------
G. Dudek, K. Romanik, S. Whitesides, "Localizing a robot with minimum travel", SIAM J. Comput.
27(2), 1998, §2.1–§2.2 (seed 002).
"""

from __future__ import annotations

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import Polygon

from ..geometry.mesh import visibility_polygon
from ..geometry.polygon_map import PolygonMap

__all__ = ["relative_view", "same_view", "group_views", "map_scale"]


def map_scale(map: PolygonMap) -> float:
    """The map's diameter proxy: the larger side of its bounding box (at least 1 m)."""
    return max(1.0, float(np.ptp(map.vertices, axis=0).max()))


def relative_view(map: PolygonMap, point, tol: float = 0.0) -> Polygon:
    """``V(point) - point``: the visibility polygon of ``point`` in the robot's own frame.

    The ray casting leaves near-duplicate vertices (rays ±1e-9 rad beside each map vertex); with
    ``tol > 0`` the polygon is simplified (Douglas–Peucker, ``tol`` metres), which removes them and
    the collinear vertices.  Empty when ``point`` is not in ``P``.

    Examples
    --------
    >>> m = PolygonMap.rectangle(4, 2)
    >>> v = relative_view(m, (1, 1), tol=1e-7)
    >>> sorted(map(tuple, np.asarray(v.exterior.coords)[:-1].round(6).tolist()))
    [(-1.0, -1.0), (-1.0, 1.0), (3.0, -1.0), (3.0, 1.0)]
    """
    p = np.asarray(point, dtype=float).reshape(2)
    v = visibility_polygon(map, p)
    if v.is_empty:
        return Polygon()
    v = shapely.affinity.translate(v, -p[0], -p[1])
    if tol > 0:
        v = shapely.simplify(v, tol)
    return v


def same_view(a, b, tol: float) -> bool:
    """True when the views ``a`` and ``b`` (shapely polygons in the robot frame) are equal up to ``tol``.

    Both empty is equal (the point lies outside both translates); one empty is different.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> same_view(box(0, 0, 1, 1), box(0, 0, 1, 1 + 1e-12), 1e-9), same_view(box(0, 0, 1, 1), box(0, 0, 1, 1.1), 1e-9)
    (True, False)
    """
    if a.is_empty or b.is_empty:
        return a.is_empty and b.is_empty
    if shapely.hausdorff_distance(a, b) > tol:
        return False
    scale = max(1.0, float(np.sqrt(max(a.area, b.area))))
    return float(shapely.symmetric_difference(a, b).area) <= tol * scale


def group_views(views, tol: float) -> np.ndarray:
    """Label equal views alike: ``labels[i] = labels[j]`` iff ``views[i]`` and ``views[j]`` are the same.

    Labels are the index of the first member of each class (an empty view, outside its translate,
    is the class of the other empty views).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> group_views([box(0, 0, 1, 1), Polygon(), box(0, 0, 1, 1), box(0, 0, 2, 1)], 1e-9).tolist()
    [0, 1, 0, 3]
    """
    labels = np.full(len(views), -1, dtype=int)
    reps: list[int] = []
    for i, v in enumerate(views):
        for r in reps:
            if same_view(views[r], v, tol):
                labels[i] = r
                break
        else:
            reps.append(i)
            labels[i] = i
    return labels
