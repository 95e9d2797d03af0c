r"""Shortest paths inside a simple polygon: the shortest-path tree from a vertex by the funnel algorithm.

The polygon is triangulated (GEOS's constrained Delaunay triangulation); the tree is grown over the
dual tree of the triangulation, one triangle at a time, carrying for every diagonal ``(a, b)`` its
*funnel*: the apex ``p`` where the shortest paths to ``a`` and ``b`` part, and the two concave chains
``p .. a`` and ``p .. b``.  Entering the triangle ``(a, b, w)`` the parent of ``w`` is the funnel vertex
whose wedge (between the extensions of its two chain edges) contains ``w`` — found by binary search,
since the chain edges turn monotonically — and the funnel splits into those of ``(a, w)`` and
``(w, b)`` (Lee & Preparata 1984; Guibas, Hershberger, Leven, Sharir, Tarjan 1987).  Funnels are copied
when they split, so the running time is :math:`O(n \log n)` plus the total length of the copied
chains (linear-time variants share them; for the polygons of this package the copies are short).

Examples
--------
>>> sq = [(0, 0), (4, 0), (4, 4), (2, 1), (0, 4)]        # a notch at (2, 1): (0, 4) hides (4, 4)
>>> tree = shortest_path_tree(sq, 4)
>>> tree.parent.tolist(), [round(float(d), 4) for d in tree.distance]
([4, 3, 3, 4, -1], [4.0, 5.8416, 7.2111, 3.6056, 0.0])
>>> tree.path_to(1)                                       # around the notch's tip
[4, 3, 1]

References
----------
D. T. Lee, F. P. Preparata, "Euclidean shortest paths in the presence of rectilinear barriers",
Networks 14 (1984) (the funnel); L. Guibas et al., "Linear-time algorithms for visibility and shortest
path problems inside triangulated simple polygons", Algorithmica 2 (1987); used by seed 000, Appendix B
(the trees T(s), T(t)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

__all__ = ["ShortestPathTree", "shortest_path_tree", "simple_polygon_vertices", "triangulate_simple_polygon"]


@dataclass(frozen=True, eq=False)
class ShortestPathTree:
    """Shortest paths inside a simple polygon from one vertex to every vertex.

    Attributes
    ----------
    vertices : ndarray, shape (n, 2)
        The polygon's vertices (counter-clockwise).
    source : int
        The root vertex.
    parent : ndarray of int, shape (n,)
        The predecessor of each vertex on its shortest path (``-1`` at the source).
    distance : ndarray, shape (n,)
        Geodesic distance from the source.
    """

    vertices: np.ndarray
    source: int
    parent: np.ndarray
    distance: np.ndarray

    def path_to(self, v: int) -> list[int]:
        """The vertex indices of the shortest path from the source to ``v``."""
        out = [int(v)]
        while self.parent[out[-1]] >= 0:
            out.append(int(self.parent[out[-1]]))
        return out[::-1]


def simple_polygon_vertices(polygon) -> np.ndarray:
    """The vertices of a simple polygon (a shapely Polygon without holes, or a vertex sequence) as a
    counter-clockwise ``(n, 2)`` array without the closing repeat.

    Raises
    ------
    ValueError
        Fewer than three vertices, holes, a non-simple ring, repeated vertices, or non-finite coordinates.
    """
    if isinstance(polygon, Polygon):
        if len(polygon.interiors):
            raise ValueError(f"polygon must be simple (no holes), got {len(polygon.interiors)} hole(s)")
        v = np.asarray(polygon.exterior.coords, dtype=float)[:-1]
    else:
        v = np.asarray(polygon, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2:
            raise ValueError(f"polygon vertices must have shape (n, 2), got {v.shape}")
        if len(v) > 1 and np.array_equal(v[0], v[-1]):
            v = v[:-1]
    if len(v) < 3:
        raise ValueError(f"a polygon needs at least 3 vertices, got {len(v)}")
    if not np.isfinite(v).all():
        i = int(np.flatnonzero(~np.isfinite(v).all(axis=1))[0])
        raise ValueError(f"polygon vertex {i} = {v[i].tolist()} is not finite")
    _, first = np.unique(v, axis=0, return_index=True)
    if len(first) < len(v):
        dup = sorted(set(range(len(v))) - set(first.tolist()))[0]
        raise ValueError(f"polygon vertex {dup} = {v[dup].tolist()} repeats an earlier vertex")
    poly = Polygon(v)
    if not poly.is_valid:
        raise ValueError(f"polygon is not simple: {shapely.is_valid_reason(poly)}")
    area2 = float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))
    return v if area2 > 0 else v[::-1].copy()


def triangulate_simple_polygon(vertices: np.ndarray) -> np.ndarray:
    """``(n - 2, 3)`` vertex indices of a triangulation of the simple polygon ``vertices`` (GEOS's
    constrained Delaunay triangulation), each triangle counter-clockwise."""
    tris = shapely.constrained_delaunay_triangles(Polygon(vertices))
    index = {(float(x), float(y)): i for i, (x, y) in enumerate(vertices)}
    out = np.array([[index[c] for c in t.exterior.coords[:3]] for t in tris.geoms], dtype=np.int64)
    if len(out) != len(vertices) - 2:
        raise ValueError(f"the triangulation has {len(out)} triangles, expected {len(vertices) - 2}")
    a, b, c = (vertices[out[:, k]] for k in range(3))
    cw = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]) < 0
    out[cw] = out[cw][:, [0, 2, 1]]
    return out


def _cross(o, p, q) -> float:
    return (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])


def _count_prefix(chain, V, w, sign) -> int:
    """The number of leading edges ``chain[j] -> chain[j+1]`` with ``w`` strictly on their ``sign`` side
    (+1 left, -1 right); the edges turn monotonically, so the sides form a prefix: binary search."""
    lo, hi = 0, len(chain) - 1  # answer in [0, len - 1]
    while lo < hi:
        mid = (lo + hi) // 2
        if sign * _cross(V[chain[mid]], V[chain[mid + 1]], w) > 0:
            lo = mid + 1
        else:
            hi = mid
    return lo


def shortest_path_tree(polygon, source: int) -> ShortestPathTree:
    """The shortest-path tree inside a simple polygon from vertex ``source`` to every vertex.

    Parameters
    ----------
    polygon : shapely Polygon or array_like, shape (n, 2)
        A simple polygon (no holes); vertices in either orientation (indices refer to the order given,
        after dropping a closing repeat).
    source : int
        The root vertex.

    Returns
    -------
    ShortestPathTree
    """
    given = np.asarray(polygon.exterior.coords, float)[:-1] if isinstance(polygon, Polygon) else \
        np.asarray(polygon, float)
    if len(given) > 1 and np.array_equal(given[0], given[-1]):
        given = given[:-1]
    V = simple_polygon_vertices(given)
    n = len(V)
    flipped = not np.array_equal(V, given)
    if isinstance(source, (bool, np.bool_)) or not isinstance(source, (int, np.integer)) or not 0 <= source < n:
        raise ValueError(f"source = {source!r} is not a vertex index in 0..{n - 1}")
    src = (n - 1 - int(source)) if flipped else int(source)
    tris = triangulate_simple_polygon(V)
    edge_tris: dict[tuple[int, int], list[int]] = {}
    for t, (a, b, c) in enumerate(tris.tolist()):
        for u, v in ((a, b), (b, c), (c, a)):
            edge_tris.setdefault((min(u, v), max(u, v)), []).append(t)
    parent = np.full(n, -2, dtype=np.int64)
    dist = np.full(n, np.inf)
    parent[src], dist[src] = -1, 0.0
    seen_tri = np.zeros(len(tris), dtype=bool)
    stack = []  # (triangle to enter, a, b, left chain, right chain): chains start at the apex
    for t in np.flatnonzero((tris == src).any(axis=1)):
        seen_tri[t] = True
        a, b = [int(v) for v in tris[t] if v != src]
        if _cross(V[src], V[a], V[b]) > 0:  # a must be left of b as seen from the apex
            a, b = b, a
        for v in (a, b):
            if parent[v] == -2:
                parent[v], dist[v] = src, float(np.hypot(*(V[v] - V[src])))
        for nt in edge_tris[(min(a, b), max(a, b))]:
            if not seen_tri[nt]:
                stack.append((nt, a, b, [src, a], [src, b]))
    while stack:
        t, a, b, L, R = stack.pop()
        if seen_tri[t]:
            continue
        seen_tri[t] = True
        w = next(int(v) for v in tris[t] if v != a and v != b)
        J = _count_prefix(L, V, V[w], +1)
        K = _count_prefix(R, V, V[w], -1) if J == 0 else 0
        if J > 0:
            f = L[J]
            left_aw, right_aw = L[J:], [f, w]
            left_wb, right_wb = L[:J + 1] + [w], R
        elif K > 0:
            f = R[K]
            left_aw, right_aw = L, R[:K + 1] + [w]
            left_wb, right_wb = [f, w], R[K:]
        else:
            f = L[0]
            left_aw, right_aw = L, [f, w]
            left_wb, right_wb = [f, w], R
        if parent[w] == -2:
            parent[w], dist[w] = f, dist[f] + float(np.hypot(*(V[w] - V[f])))
        for (u, v), chains in (((a, w), (left_aw, right_aw)), ((w, b), (left_wb, right_wb))):
            for nt in edge_tris.get((min(u, v), max(u, v)), ()):
                if not seen_tri[nt]:
                    stack.append((nt, u, v, *chains))
    if (parent == -2).any():  # pragma: no cover - a connected triangulation reaches every vertex
        raise RuntimeError("the triangulation did not reach every vertex")
    if flipped:  # back to the caller's vertex order
        order = n - 1 - np.arange(n)
        p = parent[order]
        parent = np.where(p >= 0, n - 1 - p, -1)
        dist = dist[order]
        V = V[order]
    return ShortestPathTree(V, int(source), parent, dist)
