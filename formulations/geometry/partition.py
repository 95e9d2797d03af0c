r"""Convex partition of a polygonal map and the approximate shortest paths the SOMs use.

The self-organising maps of the thesis move nodes (arbitrary points of ``W``) towards goals along
shortest paths, millions of times.  Exact geodesics from arbitrary points are too slow for that, so
the thesis precomputes exact paths from every map vertex to every goal and answers *node–goal*
queries through the convex cell that holds the node:

* **va-0** (no refinement): the path goes through the vertex ``w`` of the node's cell minimising
  :math:`|v w| + |S(w, g)|` (straight to ``g`` when ``g`` lies in the same cell);
* **va-1**: the primal path's vertex after ``w`` is tested for direct visibility from the node and
  skipped to when visible ("refinement using only one vertex of the primal path");
* **pa**: full refinement, every further vertex of the primal path (up to the goal) is tested and
  skipped to while visible.

Both refinements only shorten the primal path and never go below the exact geodesic.

The partition here is a constrained Delaunay triangulation of ``W`` (shapely/GEOS) whose
triangles are merged greedily while the union stays convex (Hertel–Mehlhorn), so every cell is a
convex polygon of map vertices and every point of a cell sees all of the cell.  Visibility tests
for the refinement use the exact segment test of :meth:`PolygonMap.segment_free` instead of the
thesis's walk across the partition (same answers, vectorised).

References
----------
Faigl 2013, A1 §4.3, A2 §3.3, A4 §2.1 (digest §1.3); Seidel's partition in the thesis is replaced by
a triangulation merged into convex cells (the digest allows either).
"""

from __future__ import annotations

import numpy as np
import shapely
from matplotlib.tri import Triangulation

from .polygon_map import PolygonMap
from .visibility_graph import PointPaths, VisibilityGraph

__all__ = ["ConvexPartition", "ApproximatePaths", "EuclideanPaths", "REFINEMENTS", "sensing_locations"]

#: the node–goal path refinements of A1 §4.3
REFINEMENTS = ("va-0", "va-1", "pa")


def _is_convex_chain(coords: np.ndarray) -> bool:
    d1 = np.roll(coords, -1, axis=0) - coords
    d2 = np.roll(coords, -2, axis=0) - np.roll(coords, -1, axis=0)
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    return bool((cross >= -1e-12).all() or (cross <= 1e-12).all())


class ConvexPartition:
    """A partition of ``W`` into convex cells whose corners are map vertices.

    Parameters
    ----------
    map : PolygonMap
    merge : bool
        Merge triangles into larger convex cells (Hertel–Mehlhorn); False keeps the triangulation.

    Attributes
    ----------
    triangles : ndarray, shape (T, 3)
        Map-vertex indices of the constrained Delaunay triangles.
    cells : list of ndarray
        Map-vertex indices of each convex cell, counter-clockwise.
    triangle_cell : ndarray, shape (T,)
        The cell holding each triangle.

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(10, 10, holes=[[(4, 4), (6, 4), (6, 6), (4, 6)]])
    >>> cp = ConvexPartition(m)
    >>> len(cp.triangles), cp.n_cells <= 8
    (8, True)
    >>> int(cp.locate([(5, 5)])[0]), bool(cp.locate([(1, 1)])[0] >= 0)
    (-1, True)
    """

    def __init__(self, map: PolygonMap, merge: bool = True):
        self.map = map
        V = map.vertices
        key = {tuple(v): i for i, v in enumerate(V.tolist())}
        tris = shapely.constrained_delaunay_triangles(map.free_space)
        T = []
        for g in tris.geoms:
            c = np.asarray(g.exterior.coords)[:3]
            if abs(shapely.area(g)) <= 1e-14:
                continue
            ids = [key[tuple(p)] for p in c.tolist()]
            a, b, d = V[ids]
            if (b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]) < 0:
                ids = ids[::-1]
            T.append(ids)
        self.triangles = np.array(T, dtype=np.int64).reshape(-1, 3)
        self._tri = Triangulation(V[:, 0], V[:, 1], self.triangles)
        self._finder = self._tri.get_trifinder()
        cells = [list(t) for t in self.triangles]
        owner = np.arange(len(cells))
        if merge:
            cells, owner = self._merge(cells)
        self.cells = [np.array(c, dtype=np.int64) for c in cells]
        self.triangle_cell = owner
        kmax = max(len(c) for c in self.cells)
        self.cell_vertices = np.full((len(self.cells), kmax), -1, dtype=np.int64)
        for i, c in enumerate(self.cells):
            self.cell_vertices[i, :len(c)] = c
        self._tri_polys = shapely.polygons(V[self.triangles])
        self._tree = shapely.STRtree(self._tri_polys)

    def _merge(self, cells):
        V = self.map.vertices
        edge_tris: dict[tuple[int, int], list[int]] = {}
        for t, (a, b, c) in enumerate(self.triangles):
            for u, v in ((a, b), (b, c), (c, a)):
                edge_tris.setdefault((min(u, v), max(u, v)), []).append(t)
        parent = list(range(len(cells)))

        def find(i):
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        poly = {i: c for i, c in enumerate(cells)}
        # longest diagonals first: removing them makes the fewest, fattest cells
        diags = [(e, ts) for e, ts in edge_tris.items() if len(ts) == 2]
        diags.sort(key=lambda item: -np.linalg.norm(V[item[0][0]] - V[item[0][1]]))
        for (u, v), (t1, t2) in diags:
            a, b = find(t1), find(t2)
            if a == b:
                continue
            pa, pb = poly[a], poly[b]
            merged = _join(pa, pb, u, v)
            if merged is None or not _is_convex_chain(V[merged]):
                continue
            parent[b] = a
            poly[a] = merged
            del poly[b]
        roots = sorted(poly)
        index = {r: i for i, r in enumerate(roots)}
        owner = np.array([index[find(t)] for t in range(len(cells))], dtype=np.int64)
        return [poly[r] for r in roots], owner

    @property
    def n_cells(self) -> int:
        """Number of convex cells ``N_C``."""
        return len(self.cells)

    def cell_polygons(self) -> list:
        """The cells as shapely polygons."""
        V = self.map.vertices
        return [shapely.Polygon(V[c]) for c in self.cells]

    def locate(self, points) -> np.ndarray:
        """Cell index of each point (boundary points get an incident cell; -1 outside ``W`` by more
        than a rounding error)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        t = np.asarray(self._finder(p[:, 0], p[:, 1]), dtype=np.int64)
        miss = np.flatnonzero(t < 0)
        if miss.size:  # on an edge, or a rounding error away from W: the nearest triangle within tol
            tol = 1e-9 * max(1.0, float(np.abs(self.map.vertices).max()))
            for k in miss:
                hit = self._tree.query_nearest(shapely.Point(p[k]), max_distance=tol)
                if len(hit):
                    t[k] = int(hit[0])
        out = np.full(len(p), -1, dtype=np.int64)
        out[t >= 0] = self.triangle_cell[t[t >= 0]]
        return out

    def plot(self, ax=None, **kw):
        """Draw the cells over the map; returns the axes."""
        ax = self.map.plot(ax)
        V = self.map.vertices
        for c in self.cells:
            xy = V[np.r_[c, c[:1]]]
            ax.plot(xy[:, 0], xy[:, 1], color=kw.get("color", "#9bb"), lw=0.6, zorder=2)
        return ax


def _join(pa, pb, u, v):
    """Union of two cycles sharing the edge (u, v); None when they do not share it as an edge."""
    def rotate_to(cycle, first, second):
        n = len(cycle)
        for i in range(n):
            if cycle[i] == first and cycle[(i + 1) % n] == second:
                return cycle[i + 1:] + cycle[:i + 1]
        return None

    # in pa the edge runs u->v or v->u; walk pa from v round to u, then pb from u round to v
    ra = rotate_to(pa, u, v)
    if ra is not None:
        rb = rotate_to(pb, v, u)
        if rb is None:
            return None
        return ra[:-1] + rb[:-1]
    ra = rotate_to(pa, v, u)
    rb = rotate_to(pb, u, v)
    if ra is None or rb is None:
        return None
    return ra[:-1] + rb[:-1]


class EuclideanPaths:
    """The node–goal path oracle of the obstacle-free plane (the Euclidean TSP): straight lines.

    Same interface as :class:`ApproximatePaths`, so the SOM ring code is written once.
    """

    def __init__(self, goals, distances=None):
        self.goals = np.asarray(goals, dtype=float)
        self.map = None

    def locate(self, points) -> np.ndarray:
        return np.zeros(len(np.asarray(points).reshape(-1, 2)), dtype=np.int64)

    def node_goal_distance(self, nodes, cells, g: int) -> np.ndarray:
        """Length of the path from each node to goal ``g``."""
        return np.linalg.norm(nodes - self.goals[g], axis=1)

    def move_towards(self, nodes, cells, g: int, fraction) -> tuple[np.ndarray, np.ndarray]:
        """Move each node the given fraction of its path length towards goal ``g``."""
        new = nodes + np.asarray(fraction, dtype=float)[:, None] * (self.goals[g] - nodes)
        return new, np.zeros(len(new), dtype=np.int64)

    def node_goal_path(self, node, cell, g: int) -> np.ndarray:
        return np.array([node, self.goals[g]], dtype=float)


class ApproximatePaths:
    r"""Node–goal approximate shortest paths through the convex partition (digest §1.3).

    Precomputes the exact geodesics from every map vertex to every goal (the SOMs' ``T_init``), then
    answers, vectorised over many nodes at once, the length of the path from a node (in cell ``c``)
    to goal ``g``

    .. math:: |S(v, g)| \approx \min_{w \in C_v} |v w| + |S(w, g)|

    refined by ``va-1`` or ``pa`` (see the module docstring), and moves nodes along those paths.

    Parameters
    ----------
    map : PolygonMap
    goals : array_like, shape (n, 2)
    refinement : {"va-0", "va-1", "pa"}
    partition : ConvexPartition, optional
    graph : VisibilityGraph, optional
    goal_paths : PointPaths, optional
        The exact paths among the goals on ``graph`` (e.g. the goal matrix of a
        :class:`~formulations.multigoal.MultiGoalTour`, ``problem.paths``): reused, with the
        graph's :attr:`~formulations.geometry.visibility_graph.VisibilityGraph.vertex_paths`, so
        that only the goal–vertex visibility and paths are computed here (the same values).

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]])
    >>> ap = ApproximatePaths(m, [(8, 5)], refinement="pa")
    >>> nodes = np.array([[2.0, 5.0], [9.0, 9.0]])
    >>> ap.node_goal_distance(nodes, ap.locate(nodes), 0).round(4).tolist()
    [9.2111, 4.1231]

    References
    ----------
    Faigl 2013, A1 §4.3 (variants va-0, va-1, pa), A2 §3.3.
    """

    def __init__(self, map: PolygonMap, goals, refinement: str = "pa", partition: ConvexPartition | None = None,
                 graph: VisibilityGraph | None = None, goal_paths: PointPaths | None = None):
        if refinement not in REFINEMENTS:
            raise ValueError(f"refinement must be one of {REFINEMENTS}, got {refinement!r}")
        self.map = map
        self.refinement = refinement
        self.goals = np.asarray(goals, dtype=float).reshape(-1, 2)
        self.partition = partition if partition is not None else ConvexPartition(map)
        if goal_paths is not None and graph is not None and goal_paths.graph is not graph:
            raise ValueError("goal_paths belong to another visibility graph than graph")
        self.graph = graph if graph is not None else goal_paths.graph if goal_paths is not None else VisibilityGraph(map)
        V = map.vertices
        n, NV = len(self.goals), len(V)
        if goal_paths is None:
            goal_paths = self.graph.point_paths(self.goals)
        elif goal_paths.points.shape != self.goals.shape or not np.array_equal(goal_paths.points, self.goals):
            raise ValueError(f"goal_paths hold other points than goals ({len(goal_paths.points)} points, {n} goals)")
        # goals first, then the map vertices: the same arrays as point_paths(vstack([goals, V]))
        pp = PointPaths.concatenate(goal_paths, self.graph.vertex_paths)
        self.point_paths = pp
        #: (n, N_V) exact geodesic length from every goal to every map vertex
        self.vertex_goal = pp.lengths[:n, n:].copy()
        self.goal_goal = pp.lengths[:n, :n].copy()
        self.goal_cell = self.partition.locate(self.goals)
        # next hop from map vertex w towards goal g: a map vertex index, or -1 for the goal itself
        reflex = map.reflex_vertices()
        self._reflex = reflex
        nxt = np.full((n, NV), -1, dtype=np.int64)
        direct = pp._use_direct[n:, :n].T  # (n, NV): vertex sees goal directly
        last = pp._last[n:, :n].T  # last graph node before the goal
        rows, cols = np.nonzero(~direct & np.isfinite(self.vertex_goal))
        if rows.size:
            v = last[rows, cols]
            u = pp._first[n + cols, v]
            self_hop = reflex[u] == cols
            hop = reflex[u].copy()
            if self_hop.any():
                pred = self.graph._pred
                # the node after u on the graph path u -> v is pred[v, u] (the predecessor of u seen from v)
                uu, vv = u[self_hop], v[self_hop]
                second = np.where(uu == vv, -1, pred[vv, uu])
                hop[self_hop] = np.where(second < 0, -1, reflex[np.maximum(second, 0)])
            nxt[rows, cols] = hop
        self.next_vertex = nxt

    def locate(self, points) -> np.ndarray:
        """Convex cell of each point."""
        return self.partition.locate(points)

    def _primal(self, nodes, cells, g):
        """Primal path: best cell vertex w (or -1 straight to the goal) and its length."""
        V = self.map.vertices
        cv = self.partition.cell_vertices[cells]  # (m, k)
        valid = cv >= 0
        cvv = np.where(valid, cv, 0)
        d = np.linalg.norm(nodes[:, None, :] - V[cvv], axis=2) + self.vertex_goal[g, cvv]
        d[~valid] = np.inf
        j = d.argmin(axis=1)
        w = cvv[np.arange(len(nodes)), j]
        length = d[np.arange(len(nodes)), j]
        same = cells == self.goal_cell[g]
        direct = np.linalg.norm(nodes - self.goals[g], axis=1)
        w = np.where(same, -1, w)
        length = np.where(same, direct, length)
        return w, length

    def _refine(self, nodes, w, length, g):
        """Skip primal-path vertices visible from the node (va-1: one step; pa: all steps).

        Returns the first hop (map vertex or -1 for the goal) and the refined length."""
        if self.refinement == "va-0":
            return w, length
        V = self.map.vertices
        goal = self.goals[g]
        first = w.copy()
        active = np.flatnonzero(first >= 0)
        steps = 1 if self.refinement == "va-1" else 10 ** 9
        while active.size and steps > 0:
            steps -= 1
            nxt = self.next_vertex[g, first[active]]
            target = np.where((nxt >= 0)[:, None], V[np.maximum(nxt, 0)], goal)
            ok = self.map.segment_free(nodes[active], target)
            if not ok.any():
                break
            idx = active[ok]
            first[idx] = nxt[ok]
            rest = np.where(nxt[ok] >= 0, self.vertex_goal[g, np.maximum(nxt[ok], 0)], 0.0)
            length[idx] = np.linalg.norm(nodes[idx] - target[ok], axis=1) + rest
            active = idx[first[idx] >= 0]
        return first, length

    def node_goal_distance(self, nodes, cells, g: int) -> np.ndarray:
        """Approximate path length from each node to goal ``g`` (never below the geodesic)."""
        if len(nodes) == 0:
            return np.empty(0)
        w, length = self._primal(nodes, cells, g)
        return self._refine(nodes, w, length, g)[1]

    def node_goal_path(self, node, cell, g: int) -> np.ndarray:
        """Polyline of the approximate path from one node to goal ``g``."""
        node = np.asarray(node, dtype=float).reshape(1, 2)
        w, length = self._primal(node, np.array([cell]), g)
        first, _ = self._refine(node, w, length, g)
        pts, v = [node[0]], int(first[0])
        while v >= 0:
            pts.append(self.map.vertices[v])
            v = int(self.next_vertex[g, v])
        pts.append(self.goals[g])
        return np.array(pts)

    def move_towards(self, nodes, cells, g: int, fraction) -> tuple[np.ndarray, np.ndarray]:
        """Move each node along its approximate path to goal ``g`` by ``fraction`` of its length.

        Returns the new positions and their cells."""
        nodes = np.asarray(nodes, dtype=float)
        fraction = np.asarray(fraction, dtype=float)
        if len(nodes) == 0:
            return nodes.copy(), np.asarray(cells).copy()
        V = self.map.vertices
        goal = self.goals[g]
        w, length = self._primal(nodes, cells, g)
        hop, length = self._refine(nodes, w, length, g)
        remaining = fraction * length
        cur = nodes.copy()
        active = np.flatnonzero(remaining > 0)
        while active.size:
            h = hop[active]
            target = np.where((h >= 0)[:, None], V[np.maximum(h, 0)], goal)
            seg = np.linalg.norm(target - cur[active], axis=1)
            stop = remaining[active] <= seg
            a_stop = active[stop]
            t = np.where(seg[stop] > 0, remaining[a_stop] / np.maximum(seg[stop], 1e-300), 0.0)
            cur[a_stop] = cur[a_stop] + t[:, None] * (target[stop] - cur[a_stop])
            go = active[~stop]
            cur[go] = target[~stop]
            remaining[go] -= seg[~stop]
            at_goal = hop[go] < 0
            hop[go] = np.where(at_goal, -1, self.next_vertex[g, np.maximum(hop[go], 0)])
            active = go[~at_goal]
        new_cells = np.asarray(cells).copy()
        moved = np.flatnonzero(fraction > 0)
        if moved.size:
            new_cells[moved] = self.locate(cur[moved])
        return cur, new_cells


def _cover_radius(poly) -> float:
    return float(shapely.minimum_bounding_radius(poly))


def _split_cell(poly, rho: float, out: list) -> None:
    """Cut a convex cell into ``k`` equal slabs across its longest extent, with the smallest ``k``
    that makes every slab coverable at range ``rho`` (or makes the slabs thinner than they are
    long, after which each slab is cut the other way)."""
    from shapely.ops import split

    if _cover_radius(poly) <= rho or poly.area <= 1e-12:
        out.append(poly)
        return
    pts = np.asarray(poly.exterior.coords)[:-1]
    D = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    i, j = np.unravel_index(np.argmax(D), D.shape)
    axis = (pts[j] - pts[i]) / D[i, j]
    normal = np.array([-axis[1], axis[0]])
    s = pts @ axis
    lo, hi = s.min(), s.max()
    width = float((pts @ normal).max() - (pts @ normal).min())
    R = 2 * D[i, j] + 1.0
    for k in range(2, 10 ** 6):
        cuts = [lo + (hi - lo) * t / k for t in range(1, k)]
        pieces = [poly]
        for cpos in cuts:
            origin = axis * cpos
            line = shapely.LineString([origin - R * normal + normal * (pts @ normal).mean(),
                                       origin + R * normal + normal * (pts @ normal).mean()])
            pieces = [g for p in pieces for g in split(p, line).geoms if g.area > 1e-12]
        if all(_cover_radius(p) <= rho for p in pieces) or (hi - lo) / k <= width:
            break
    if len(pieces) < 2:
        out.append(poly)
        return
    for piece in pieces:
        _split_cell(shapely.orient_polygons(piece), rho, out)


def sensing_locations(map: PolygonMap, visibility_range: float, partition: ConvexPartition | None = None,
                      reduce: bool = True) -> np.ndarray:
    r"""Sensing locations covering ``W`` with an omnidirectional sensor of range ``ρ``.

    The decoupled reference of A2 (after Kazazakis & Argyros): take a convex partition of ``W`` and
    split every cell that cannot be covered from one point at range ``ρ`` (all of a convex cell is
    visible from any of its points, so a cell is covered from the centre of its minimum enclosing
    circle when that circle's radius is at most ``ρ``); a cell is cut into the fewest equal slabs
    across its longest extent that are coverable (recursively).  The circle centres of the pieces
    are the candidate goals; a greedy set cover keeps the fewest candidates such that every piece
    is covered by one (all its corners and its centre visible from the goal within ``ρ``).  This gives the ``map_ρ``
    instances of the thesis (``potholes_2``, ``potholes_1``); the goal sets are not identical to
    the thesis's, whose exact placement code is not published.  With ``reduce=False`` the set-cover
    step is skipped: one goal per piece, Kazazakis & Argyros's placement as A2 uses it (its goal
    counts grow as ``ρ`` shrinks, e.g. A2 Table 3), and the same rule as ``ρ = inf`` always uses.

    Parameters
    ----------
    map : PolygonMap
    visibility_range : float
        ``ρ`` in metres (``inf``: one goal per convex cell).
    reduce : bool
        Keep only a greedy set cover of the pieces' centres (default); ``False``: every centre.

    Returns
    -------
    ndarray, shape (n, 2)

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(4, 2)
    >>> len(sensing_locations(m, float("inf"))), len(sensing_locations(m, 1.0)) > 2
    (1, True)

    References
    ----------
    Faigl & Přeučil 2011 (A2) §2 "reference solution", step 1; A1 §5 (digest §1.5, §3).
    """
    if not visibility_range > 0:
        raise ValueError(f"visibility_range must be positive, got {visibility_range!r}")
    part = partition if partition is not None else ConvexPartition(map)
    pieces: list = []
    for cell in part.cell_polygons():
        _split_cell(shapely.orient_polygons(cell), visibility_range, pieces)
    centres = []
    for piece in pieces:
        c = np.asarray(shapely.minimum_bounding_circle(piece).centroid.coords[0])
        if not piece.covers(shapely.Point(c)):
            c = np.asarray(piece.centroid.coords[0])
        centres.append(c)
    centres = np.array(centres).reshape(-1, 2)
    if not np.isfinite(visibility_range) or len(pieces) <= 1 or not reduce:
        return centres
    # greedy set cover: a centre covers a piece when it sees all its corners and its centre within rho
    probes = [np.vstack([np.asarray(p.exterior.coords)[:-1], c]) for p, c in zip(pieces, centres)]
    owner = np.concatenate([np.full(len(q), k) for k, q in enumerate(probes)])
    P = np.vstack(probes)
    cover = np.zeros((len(centres), len(pieces)), dtype=bool)
    for a, c in enumerate(centres):
        near = np.linalg.norm(P - c, axis=1) <= visibility_range + 1e-12
        cand = np.unique(owner[near])
        full = [k for k in cand if near[owner == k].all()]
        if not full:
            continue
        idx = np.flatnonzero(np.isin(owner, full))
        vis = map.segment_free(np.repeat(c[None], len(idx), 0), P[idx])
        for k in full:
            cover[a, k] = vis[owner[idx] == k].all()
    cover[np.arange(len(centres)), np.arange(len(centres))] = True
    uncovered = np.ones(len(pieces), dtype=bool)
    chosen = []
    while uncovered.any():
        gain = (cover & uncovered).sum(axis=1)
        a = int(np.argmax(gain))
        chosen.append(a)
        uncovered &= ~cover[a]
    goals = centres[sorted(chosen)]
    return np.array(goals).reshape(-1, 2)
