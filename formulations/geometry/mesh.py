r"""Triangular meshes of a polygonal map, convex cover sets and exact visibility polygons.

These are the supporting structures of the thesis's continuous-sensing problems (digest_003.md
§3, A2's d-WRP SOM, and §5, A4's convex goals):

* :func:`triangulate` — a triangular mesh of the free space ``W``: the constrained Delaunay
  triangulation (shapely/GEOS) refined by longest-edge bisection until no edge is longer than
  ``max_edge`` (the thesis uses Shewchuk's *triangle* with a minimum angle; bisection keeps the
  shapes of the Delaunay triangles and needs no extra dependency).  The refinement is
  *non-conforming* (a bisected edge may leave a hanging vertex on its neighbour); the triangles
  still partition ``W`` exactly, which is all the coverage bookkeeping needs, and two triangles are
  adjacent when their boundaries share a piece of positive length.
* :func:`convex_cover_set` — A2's *convex cover set*: convex polygons made of mesh triangles, each
  of diameter at most ``d``, together containing every triangle.  They may overlap and the set need
  not be minimal.  A point of a convex polygon of diameter ``≤ d`` inside ``W`` sees every point of
  the polygon within range ``d``, so a path that visits every polygon covers ``W`` (A4: "the WRP
  with range d is included by taking a convex cover set as the goal set").
* :func:`visibility_polygon` — the exact visibility polygon of a point in ``W``, intersected with
  the disk of the sensing range: the set of points that are *d-visible* from it (A2 §2: the segment
  lies in ``W`` and is at most ``d`` long).

References
----------
J. Faigl, "Approximate solution of the multiple watchman routes problem with restricted visibility
range", IEEE Trans. Neural Networks 21(10), 2010, and thesis papers A2 §3.5 and A4 §1
(digest_003.md §3, §5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import shapely
from shapely.geometry import Polygon

from solvers.timebound import timed_chunks

from .polygon_map import PolygonMap

__all__ = ["TriangleMesh", "triangulate", "ConvexCoverSet", "convex_cover_set", "visibility_polygon",
           "covered_region"]


@dataclass(frozen=True, eq=False)
class TriangleMesh:
    """A triangulation of a map's free space (see :func:`triangulate`).

    Attributes
    ----------
    map : PolygonMap
        The map.
    triangles : ndarray, shape (T, 3, 2)
        Vertex coordinates of each triangle, counter-clockwise.
    adjacency : scipy.sparse.csr_matrix, shape (T, T)
        ``adjacency[i, j] = 1`` when triangles ``i`` and ``j`` share a boundary piece of positive
        length.
    """
    map: PolygonMap
    triangles: np.ndarray
    adjacency: sp.csr_matrix = field(repr=False)

    @property
    def n_triangles(self) -> int:
        """Number of triangles ``T``."""
        return int(self.triangles.shape[0])

    @property
    def centroids(self) -> np.ndarray:
        """``(T, 2)`` triangle centroids."""
        return self.triangles.mean(axis=1)

    @property
    def areas(self) -> np.ndarray:
        """``(T,)`` triangle areas."""
        a, b, c = self.triangles[:, 0], self.triangles[:, 1], self.triangles[:, 2]
        return 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))

    @property
    def longest_edges(self) -> np.ndarray:
        """``(T,)`` length of each triangle's longest edge (its diameter)."""
        return _edge_lengths(self.triangles).max(axis=1)

    def polygon(self, i: int) -> Polygon:
        """Triangle ``i`` as a shapely Polygon."""
        return Polygon(self.triangles[int(i)])

    def polygons(self) -> list:
        """Every triangle as a shapely Polygon."""
        return list(shapely.polygons(self.triangles))

    def locate(self, points) -> np.ndarray:
        """Index of a triangle containing each point, ``-1`` outside ``W``.

        Examples
        --------
        >>> mesh = triangulate(PolygonMap.rectangle(2, 1))
        >>> mesh.locate([(0.5, 0.5), (3, 3)]).tolist()[1]
        -1
        """
        pts = shapely.points(np.asarray(points, dtype=float).reshape(-1, 2))
        tree = self._tree()
        pi, ti = tree.query(pts, predicate="intersects")
        out = np.full(len(pts), -1, dtype=np.int64)
        # the first triangle found for each point (query returns pairs sorted by input index)
        first = np.unique(pi, return_index=True)[1]
        out[pi[first]] = ti[first]
        return out

    def _tree(self):
        tree = self.__dict__.get("_strtree")
        if tree is None:
            tree = shapely.STRtree(self.polygons())
            object.__setattr__(self, "_strtree", tree)
        return tree

    def plot(self, ax=None, *, color="#999999", linewidth=0.3, map: bool = True):
        """Draw the map and the triangle edges; returns the axes."""
        import matplotlib.pyplot as plt
        from matplotlib.collections import PolyCollection

        if ax is None:
            _, ax = plt.subplots()
        if map:
            self.map.plot(ax)
        ax.add_collection(PolyCollection(self.triangles, facecolors="none", edgecolors=color, linewidths=linewidth))
        ax.set_aspect("equal")
        return ax


def _edge_lengths(tri: np.ndarray) -> np.ndarray:
    return np.linalg.norm(np.roll(tri, -1, axis=1) - tri, axis=2)  # edge k = (v_k, v_{k+1})


def _bisect(tri: np.ndarray, max_edge: float) -> np.ndarray:
    """Longest-edge bisection of every triangle whose longest edge exceeds ``max_edge``."""
    done = []
    while tri.shape[0]:
        lengths = _edge_lengths(tri)
        k = lengths.argmax(axis=1)
        big = lengths[np.arange(len(tri)), k] > max_edge
        done.append(tri[~big])
        tri, k = tri[big], k[big]
        if not tri.shape[0]:
            break
        idx = np.arange(len(tri))
        a = tri[idx, k]                 # the longest edge is (a, b); c is the opposite vertex
        b = tri[idx, (k + 1) % 3]
        c = tri[idx, (k + 2) % 3]
        mid = 0.5 * (a + b)
        tri = np.concatenate([np.stack([a, mid, c], axis=1), np.stack([mid, b, c], axis=1)])
    return np.concatenate(done) if done else np.zeros((0, 3, 2))


def _adjacency(tri: np.ndarray, tol: float) -> sp.csr_matrix:
    """Triangles whose boundaries share a piece longer than ``tol``."""
    polys = shapely.polygons(tri)
    tree = shapely.STRtree(polys)
    i, j = tree.query(polys, predicate="intersects")
    keep = i < j
    i, j = i[keep], j[keep]
    if i.size:
        ok = np.zeros(i.size, dtype=bool)
        for k in timed_chunks(i.size, 16384, f"the adjacency of a mesh of {len(tri)} triangles"):
            ok[k] = shapely.length(shapely.intersection(shapely.boundary(polys[i[k]]),
                                                        shapely.boundary(polys[j[k]]))) > tol
        i, j = i[ok], j[ok]
    n = len(tri)
    a = sp.coo_matrix((np.ones(2 * i.size), (np.r_[i, j], np.r_[j, i])), shape=(n, n))
    return a.tocsr()


def triangulate(map: PolygonMap, max_edge: float | None = None) -> TriangleMesh:
    """A triangular mesh of the free space of ``map``.

    Parameters
    ----------
    map : PolygonMap
        The map ``W``.
    max_edge : float, optional
        Longest allowed triangle edge (the triangle's diameter); triangles of the constrained
        Delaunay triangulation with a longer edge are bisected until none is left.  ``None`` (or
        ``inf``) keeps the Delaunay triangles.

    Returns
    -------
    TriangleMesh

    Raises
    ------
    ValueError
        ``max_edge`` not positive, or a non-PolygonMap ``map``.

    Examples
    --------
    >>> m = PolygonMap.rectangle(4, 2, holes=[[(1, 0.5), (2, 0.5), (2, 1.5), (1, 1.5)]])
    >>> mesh = triangulate(m, max_edge=1.0)
    >>> bool(abs(mesh.areas.sum() - m.area) < 1e-9), bool(mesh.longest_edges.max() <= 1.0)
    (True, True)

    References
    ----------
    A2 §3.5 and Table A1 (digest_003.md §3): the WRP mesh, triangle size set from ``d``.
    """
    if not isinstance(map, PolygonMap):
        raise ValueError(f"map must be a PolygonMap, got {type(map).__name__}")
    if max_edge is not None:
        if not (isinstance(max_edge, (int, float, np.floating, np.integer)) and max_edge > 0):
            raise ValueError(f"max_edge must be a positive number or None, got {max_edge!r}")
    tris = []
    for comp in map.components:
        cdt = shapely.constrained_delaunay_triangles(comp)
        for g in cdt.geoms:
            c = np.asarray(g.exterior.coords, dtype=float)[:3]
            tris.append(c)
    tri = np.asarray(tris, dtype=float).reshape(-1, 3, 2)
    # counter-clockwise, drop slivers of zero area
    cross = ((tri[:, 1, 0] - tri[:, 0, 0]) * (tri[:, 2, 1] - tri[:, 0, 1])
             - (tri[:, 1, 1] - tri[:, 0, 1]) * (tri[:, 2, 0] - tri[:, 0, 0]))
    tri[cross < 0] = tri[cross < 0][:, ::-1]
    scale = max(1.0, float(np.ptp(map.vertices, axis=0).max()))
    tri = tri[np.abs(cross) > 1e-14 * scale ** 2]
    if max_edge is not None and math.isfinite(max_edge):
        tri = _bisect(tri, float(max_edge))
    tri = np.ascontiguousarray(tri)
    tri.setflags(write=False)
    return TriangleMesh(map, tri, _adjacency(tri, 1e-9 * scale))


@dataclass(frozen=True, eq=False)
class ConvexCoverSet:
    """Convex polygons made of mesh triangles that together contain every triangle (A2 §3.5).

    Attributes
    ----------
    mesh : TriangleMesh
    polygons : tuple of shapely.Polygon
        The convex polygons, each a union of mesh triangles of diameter ``≤ diameter``.
    members : tuple of ndarray
        ``members[j]``: the triangles lying in polygon ``j``.
    covering : tuple of ndarray
        ``covering[t]``: the polygons containing triangle ``t`` (never empty).
    diameter : float
        The size limit ``d``.
    """
    mesh: TriangleMesh
    polygons: tuple
    members: tuple = field(repr=False)
    covering: tuple = field(repr=False)
    diameter: float = math.inf

    def __len__(self) -> int:
        return len(self.polygons)

    def plot(self, ax=None, *, alpha: float = 0.25, edgecolor="C0", map: bool = True):
        """Draw the map and the polygons (translucent, so overlaps show); returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        if map:
            self.mesh.map.plot(ax)
        for j, p in enumerate(self.polygons):
            x, y = p.exterior.xy
            ax.fill(x, y, alpha=alpha, color=f"C{j % 10}", ec=edgecolor, lw=0.5)
        ax.set_aspect("equal")
        return ax


def _diameter(points: np.ndarray) -> float:
    if len(points) < 2:
        return 0.0
    d = points[:, None, :] - points[None, :, :]
    return float(np.sqrt((d ** 2).sum(axis=2)).max())


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull vertices (monotone chain), counter-clockwise from the lexicographically smallest.

    Not GEOS's hull: on the 1e-12-rounded points this drops nearly collinear vertices, which GEOS
    keeps and which made degenerate border segments for the TSPN methods downstream (a singular
    touring system on the potholes A4 goals)."""
    pts = np.unique(np.round(points, 12), axis=0)
    if len(pts) < 3:
        return pts

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.asarray(lower[:-1] + upper[:-1])


def _area(h: np.ndarray) -> float:
    if len(h) < 3:
        return 0.0
    x, y = h[:, 0], h[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def convex_cover_set(mesh: TriangleMesh, diameter: float = math.inf) -> ConvexCoverSet:
    """A2's convex cover set: convex unions of mesh triangles of diameter ``≤ diameter``.

    Greedy growth: every triangle not yet in a polygon seeds one, which then absorbs adjacent
    triangles (breadth first, in index order; already covered ones too, so polygons may overlap) for
    as long as the union stays convex (the hull's area equals the sum of the triangle areas) and
    its diameter stays within the limit.

    Parameters
    ----------
    mesh : TriangleMesh
        From :func:`triangulate`; with a finite ``diameter`` use ``max_edge <= diameter``.
    diameter : float
        The size limit ``d`` (``inf``: the polygons are a convex cover of ``W`` by unions of
        triangles, like a convex partition).

    Raises
    ------
    ValueError
        ``diameter`` not positive, or a triangle longer than ``diameter`` (the message names the
        ``max_edge`` to triangulate with).

    Examples
    --------
    >>> mesh = triangulate(PolygonMap.rectangle(4, 1), max_edge=1.0)
    >>> cover = convex_cover_set(mesh, diameter=2.0)
    >>> all(p.area > 0 for p in cover.polygons), all(len(c) > 0 for c in cover.covering)
    (True, True)

    References
    ----------
    A2 §3.5 (convex cover set of the d-WRP SOM), A4 §1 (digest_003.md §3, §5).
    """
    if not (isinstance(diameter, (int, float, np.floating, np.integer)) and diameter > 0):
        raise ValueError(f"diameter must be a positive number or inf, got {diameter!r}")
    tri = mesh.triangles
    longest = mesh.longest_edges
    if longest.size and longest.max() > diameter * (1 + 1e-12):
        raise ValueError(f"diameter = {diameter}: the mesh has a triangle of diameter {longest.max():.6g}; "
                         f"triangulate with max_edge <= {diameter}")
    areas = mesh.areas
    adj = mesh.adjacency
    indptr, indices = adj.indptr, adj.indices
    T = len(tri)
    covered = np.zeros(T, dtype=bool)
    polys, members = [], []
    # seed from large triangles first: they are the hardest to fit into a polygon later
    for seed in np.argsort(-areas, kind="stable"):
        if covered[seed]:
            continue
        member = [int(seed)]
        inside = {int(seed)}
        pts = tri[seed].copy()
        area = float(areas[seed])
        frontier = list(indices[indptr[seed]:indptr[seed + 1]])
        rejected: set[int] = set()
        while frontier:
            t = int(frontier.pop(0))
            if t in inside or t in rejected:
                continue
            cand = np.vstack([pts, tri[t]])
            h = _hull(cand)
            new_area = area + float(areas[t])
            if abs(_area(h) - new_area) > 1e-9 * max(new_area, 1e-12) + 1e-12 or \
                    (math.isfinite(diameter) and _diameter(h) > diameter):
                rejected.add(t)
                continue
            member.append(t)
            inside.add(t)
            pts, area = h, new_area
            rejected.clear()  # a larger polygon may now accept a triangle it refused before
            frontier.extend(int(u) for u in indices[indptr[t]:indptr[t + 1]] if int(u) not in inside)
        m = np.array(sorted(member))
        covered[m] = True
        members.append(m)
        polys.append(Polygon(_hull(pts)))
    cov: list[list[int]] = [[] for _ in range(T)]
    for j, m in enumerate(members):
        for t in m:
            cov[int(t)].append(j)
    return ConvexCoverSet(mesh, tuple(polys), tuple(members), tuple(np.array(c) for c in cov), float(diameter))


def visibility_polygon(map: PolygonMap, point, radius: float = math.inf, *, disk_segments: int = 256):
    """The points of ``W`` that are d-visible from ``point`` (segment in ``W``, length ``≤ radius``).

    Exact visibility polygon by ray casting: one ray towards every map vertex and one on either
    side of it (±1e-9 rad), each stopped at its first boundary crossing; the hits sorted by angle
    bound the visibility region, which is then intersected with ``W`` (this removes the inside of an
    obstacle that a ray from a point *on* its boundary passes through) and with the range disk
    (an inscribed ``disk_segments``-gon, so never larger than the true disk).

    Parameters
    ----------
    map : PolygonMap
    point : (x, y)
        A point of the free space (on the boundary is allowed).
    radius : float
        The sensing range ``d`` (``inf``: unrestricted).

    Returns
    -------
    shapely.Polygon or MultiPolygon
        Empty when ``point`` is outside ``W``.

    Raises
    ------
    ValueError
        ``radius`` not a positive number (NaN included).

    Examples
    --------
    >>> m = PolygonMap.rectangle(10, 10, holes=[[(4, 4), (6, 4), (6, 6), (4, 6)]])
    >>> v = visibility_polygon(m, (1, 5))
    >>> 50 < v.area < 96, bool(v.covers(shapely.Point(9, 5)))
    (True, False)
    >>> round(visibility_polygon(m, (1, 1), radius=0.5).area, 2)
    0.79

    References
    ----------
    A2 §2 (d-visibility), digest_003.md §3.
    """
    if isinstance(radius, bool) or not isinstance(radius, (int, float, np.integer, np.floating)) \
            or not radius > 0:
        raise ValueError(f"radius must be a positive number or math.inf, got {radius!r}")
    p = np.asarray(point, dtype=float).reshape(2)
    free = map.free_space
    if not free.covers(shapely.Point(p)):
        return Polygon()
    edges = map.edges
    a, e = edges[:, 0], edges[:, 1] - edges[:, 0]
    v = map.vertices - p
    ang = np.arctan2(v[:, 1], v[:, 0])
    eps = 1e-9
    ang = np.unique(np.concatenate([ang - eps, ang, ang + eps]))
    u = np.stack([np.cos(ang), np.sin(ang)], axis=1)          # (R, 2)
    # ray p + t u meets edge a + s e:  t u - s e = a - p
    w = a - p                                                  # (E, 2)
    den = u[:, None, 0] * (-e[None, :, 1]) - u[:, None, 1] * (-e[None, :, 0])   # det[u, -e]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[None, :, 0] * (-e[None, :, 1]) - w[None, :, 1] * (-e[None, :, 0])) / den
        s = (u[:, None, 0] * w[None, :, 1] - u[:, None, 1] * w[None, :, 0]) / den
    scale = max(1.0, float(np.ptp(map.vertices, axis=0).max()))
    ok = np.isfinite(t) & (t > 1e-10 * scale) & (s >= -1e-12) & (s <= 1 + 1e-12)
    t = np.where(ok, t, np.inf).min(axis=1)
    t = np.where(np.isfinite(t), t, 4 * scale)
    hits = p + t[:, None] * u
    vis = shapely.make_valid(Polygon(hits))
    vis = shapely.intersection(vis, free)
    if math.isfinite(radius):
        vis = shapely.intersection(vis, shapely.Point(p).buffer(radius, quad_segs=max(4, disk_segments // 4)))
    return _polygonal(vis)


def _polygonal(g):
    """The polygonal part of a shapely geometry (drops stray points and lines)."""
    if g.geom_type in ("Polygon", "MultiPolygon"):
        return g
    parts = [q for q in getattr(g, "geoms", []) if q.geom_type in ("Polygon", "MultiPolygon")]
    return shapely.union_all(parts) if parts else Polygon()


def covered_region(map: PolygonMap, points, radius: float = math.inf):
    """Union of the d-visible regions of ``points`` (see :func:`visibility_polygon`).

    Examples
    --------
    >>> m = PolygonMap.rectangle(10, 10, holes=[[(4, 4), (6, 4), (6, 6), (4, 6)]])
    >>> round(covered_region(m, [(1, 1), (9, 9)]).area, 6) == m.area
    True
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    return _polygonal(shapely.union_all([visibility_polygon(map, q, radius) for q in pts]))
