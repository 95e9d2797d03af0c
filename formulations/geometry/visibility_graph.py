r"""Visibility graphs and exact Euclidean shortest paths among polygonal obstacles.

A shortest collision-free path between two points of a polygonal domain ``W`` is a polyline whose
interior vertices are reflex vertices of ``W`` (convex corners of obstacles, reflex corners of the
border).  So the exact geodesic distance is a shortest path in the *visibility graph* on the
reflex vertices plus the two end points, with edges between mutually visible points weighted by
their Euclidean length.

Everything is vectorised: visibility is tested for all pairs at once
(:meth:`PolygonMap.segment_free`), vertex-to-vertex distances come from Dijkstra
(:func:`scipy.sparse.csgraph.dijkstra`), and point-to-point distances from min-plus products

.. math::  d(p, v) = \min_u |p u| + d_G(u, v), \qquad d(p, q) = \min(|pq|\,[p \sim q],\ \min_v d(p, v) + |v q|).

References
----------
Faigl 2013, A1 §4.3 and A2 §3.3 (digest §1.3 steps 2–3): complete visibility graph, Dijkstra from
every map vertex, shortest paths between all vertices and from all vertices to all goals.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from solvers.timebound import timed_chunks

from .polygon_map import PolygonMap

__all__ = ["VisibilityGraph", "PointPaths", "shortest_path", "geodesic_distance_matrix"]


def pairwise(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(-1))


def minplus(A: np.ndarray, B: np.ndarray, chunk: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """``C[i, j] = min_k A[i, k] + B[k, j]`` and its argmin, in row chunks."""
    n, m = A.shape[0], B.shape[1]
    C = np.full((n, m), np.inf)
    arg = np.full((n, m), -1, dtype=np.int64)
    if A.shape[1] == 0:
        return C, arg
    for s in range(0, n, chunk):
        T = A[s:s + chunk, :, None] + B[None, :, :]
        arg[s:s + chunk] = T.argmin(axis=1)
        C[s:s + chunk] = np.take_along_axis(T, arg[s:s + chunk, None, :], axis=1)[:, 0, :]
    return C, arg


class VisibilityGraph:
    r"""The visibility graph of the reflex vertices of a polygonal map, with all-pairs shortest paths.

    Parameters
    ----------
    map : PolygonMap or None
        The domain; None means the obstacle-free plane (every path is a straight segment).

    Attributes
    ----------
    nodes : ndarray, shape (K, 2)
        The reflex vertices of ``W`` (the graph's nodes).
    adjacency : scipy.sparse.csr_matrix, shape (K, K)
        Euclidean lengths of the visible pairs.
    distances : ndarray, shape (K, K)
        Geodesic distances between the nodes (inf between components).

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]])
    >>> vg = VisibilityGraph(m)
    >>> length, path = vg.shortest_path((2, 5), (8, 5))
    >>> round(length, 4), path.tolist()
    (9.2111, [[2.0, 5.0], [4.0, 2.0], [6.0, 2.0], [8.0, 5.0]])

    References
    ----------
    Faigl 2013, A1 §4.3 (digest §1.3, precomputation steps 2 and 3).
    """

    def __init__(self, map: PolygonMap | None):
        self.map = map
        if map is None:
            self.nodes = np.empty((0, 2))
        else:
            self.nodes = map.vertices[map.reflex_vertices()]
        K = len(self.nodes)
        if K:
            iu, ju = np.triu_indices(K, 1)
            vis = map.segment_free(self.nodes[iu], self.nodes[ju])
            iu, ju = iu[vis], ju[vis]
            w = np.linalg.norm(self.nodes[iu] - self.nodes[ju], axis=1)
            self.adjacency = csr_matrix((np.r_[w, w], (np.r_[iu, ju], np.r_[ju, iu])), shape=(K, K))
            self.distances, self._pred = dijkstra(self.adjacency, directed=False, return_predecessors=True)
        else:
            self.adjacency = csr_matrix((0, 0))
            self.distances = np.empty((0, 0))
            self._pred = np.empty((0, 0), dtype=np.int64)

    @property
    def n_nodes(self) -> int:
        """Number of graph nodes (reflex vertices)."""
        return len(self.nodes)

    def visible(self, points, targets=None) -> np.ndarray:
        """Boolean matrix ``V[i, j]``: the segment ``points[i] -> targets[j]`` lies in ``W``
        (``targets`` defaults to the graph nodes)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        t = self.nodes if targets is None else np.asarray(targets, dtype=float).reshape(-1, 2)
        if self.map is None:
            return np.ones((len(p), len(t)), dtype=bool)
        if len(p) == 0 or len(t) == 0:
            return np.zeros((len(p), len(t)), dtype=bool)
        a = np.repeat(p, len(t), axis=0)
        b = np.tile(t, (len(p), 1))
        return self.map.segment_free(a, b).reshape(len(p), len(t))

    def node_path(self, u: int, v: int) -> list[int]:
        """Node indices of the shortest graph path ``u -> v`` (both included)."""
        out = [v]
        while out[-1] != u:
            prev = self._pred[u, out[-1]]
            if prev < 0:
                raise ValueError(f"graph nodes {u} and {v} are not connected")
            out.append(int(prev))
        return out[::-1]

    def point_paths(self, points) -> "PointPaths":
        """Exact shortest paths between every pair of ``points`` (see :class:`PointPaths`)."""
        return PointPaths(self, points)

    @property
    def vertex_paths(self) -> "PointPaths":
        """Exact shortest paths between all map vertices (computed once per graph and shared by
        every :class:`~formulations.geometry.partition.ApproximatePaths` and
        :class:`~formulations.geometry.map_paths.MapPaths` on this graph: a map-only cost).

        Examples
        --------
        >>> from formulations.geometry import PolygonMap
        >>> vg = VisibilityGraph(PolygonMap.rectangle(4, 4, holes=[[(1, 1), (3, 1), (3, 3), (1, 3)]]))
        >>> vg.vertex_paths.lengths.shape, vg.vertex_paths is vg.vertex_paths
        ((8, 8), True)
        """
        if "_vertex_paths" not in self.__dict__:
            if self.map is None:
                self._vertex_paths = PointPaths(self, np.empty((0, 2)))
            else:  # the nodes are the reflex vertices: their visibility is part of the vertex pairs' test
                self._vertex_paths = PointPaths(self, self.map.vertices, node_index=self.map.reflex_vertices())
        return self._vertex_paths

    def shortest_path(self, p, q) -> tuple[float, np.ndarray]:
        """Length and polyline (shape (k, 2), from ``p`` to ``q``) of the shortest path in ``W``;
        ``(inf, empty)`` when ``q`` cannot be reached from ``p``."""
        pp = self.point_paths(np.array([p, q], dtype=float))
        return float(pp.lengths[0, 1]), pp.path(0, 1)


class PointPaths:
    r"""Exact shortest paths among obstacles between every pair of a set of points.

    Attributes
    ----------
    points : ndarray, shape (n, 2)
    lengths : ndarray, shape (n, n)
        Geodesic distances (symmetric; inf between free-space components).
    to_nodes : ndarray, shape (n, K)
        Geodesic distance from each point to each visibility-graph node.
    direct : ndarray of bool, shape (n, n)
        Pairs joined by a straight segment in ``W``.

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]])
    >>> pp = VisibilityGraph(m).point_paths([(2, 5), (8, 5), (2, 9)])
    >>> pp.lengths.round(3).tolist()
    [[0.0, 9.211, 4.0], [9.211, 0.0, 7.729], [4.0, 7.729, 0.0]]
    >>> pp.path(1, 2).tolist()
    [[8.0, 5.0], [6.0, 8.0], [2.0, 9.0]]
    """

    def __init__(self, graph: VisibilityGraph, points, node_index=None):
        """``node_index``: positions of the graph's nodes among ``points`` (``points[node_index]``
        are ``graph.nodes``), whose visibility from every point the pairwise test already holds."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        self.graph = graph
        self.points = pts
        self._node_index = None if node_index is None else np.asarray(node_index, dtype=np.int64)
        n, K = len(pts), graph.n_nodes
        euclid = pairwise(pts, pts)
        if graph.map is None:
            self.direct = np.ones((n, n), dtype=bool)
        else:  # the upper triangle's pairs in blocks of rows (memory, and the call's time bound between them)
            self.direct = np.eye(n, dtype=bool)
            rows = max(1, (1 << 18) // max(n, 1))
            for k in timed_chunks(n - 1, rows, f"the visibility of {n * (n - 1) // 2} point pairs"):
                r = np.arange(n - 1)[k]
                cnt = n - 1 - r
                iu = np.repeat(r, cnt)
                ju = np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt) + np.repeat(r + 1, cnt)
                vis = graph.map.segment_free(pts[iu], pts[ju])
                self.direct[iu[vis], ju[vis]] = True
                self.direct[ju[vis], iu[vis]] = True
        if not K:
            e_pn = np.empty((n, 0))
        else:
            seen = graph.visible(pts) if node_index is None else self.direct[:, node_index]
            e_pn = np.where(seen, pairwise(pts, graph.nodes), np.inf)
        self._e_pn = e_pn
        # point -> node geodesic, through the first node u on the path
        self.to_nodes, self._first = minplus(e_pn, graph.distances)
        # point -> point: direct, or via the last node v before the target
        via, self._last = minplus(self.to_nodes, e_pn.T)
        direct_len = np.where(self.direct, euclid, np.inf)
        self.lengths = np.minimum(direct_len, via)
        self._use_direct = direct_len <= via
        np.fill_diagonal(self.lengths, 0.0)

    @classmethod
    def concatenate(cls, first: "PointPaths", second: "PointPaths") -> "PointPaths":
        """The paths among ``first.points`` followed by ``second.points`` (both on one graph),
        reusing what each already holds: only the visibility and the lengths *between* the two
        sets are computed.  Every entry equals, to the last bit, the one computed from scratch
        (each is an elementwise test or a min-plus over the same values with the same ties).

        Examples
        --------
        >>> from formulations.geometry import PolygonMap
        >>> vg = VisibilityGraph(PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]]))
        >>> a, b = vg.point_paths([(2, 5)]), vg.point_paths([(8, 5), (2, 9)])
        >>> both = PointPaths.concatenate(a, b)
        >>> bool((both.lengths == vg.point_paths([(2, 5), (8, 5), (2, 9)]).lengths).all())
        True
        """
        graph = first.graph
        if second.graph is not graph:
            raise ValueError("PointPaths.concatenate: the two path sets belong to different visibility graphs")
        out = cls.__new__(cls)
        p, q = first.points, second.points
        n1, n2 = len(p), len(q)
        out.graph, out.points = graph, np.vstack([p, q])
        cross = np.ones((n1, n2), dtype=bool)
        out._node_index = first._node_index if first._node_index is not None else \
            None if second._node_index is None else n1 + second._node_index
        if graph.map is not None:  # the pairs (i of first, j of second), i before j as in __init__'s upper triangle
            cols = np.arange(n2)
            if second._node_index is not None and graph.n_nodes:
                # second holds the graph's nodes: first's point -> node visibility is known already
                cross[:, second._node_index] = np.isfinite(first._e_pn)
                cols = np.setdiff1d(cols, second._node_index)
            if cols.size:
                cross[:, cols] = graph.map.segment_free(np.repeat(p, cols.size, axis=0),
                                                        np.tile(q[cols], (n1, 1))).reshape(n1, cols.size)
        out.direct = np.block([[first.direct, cross], [cross.T, second.direct]])
        out._e_pn = np.vstack([first._e_pn, second._e_pn])
        out.to_nodes = np.vstack([first.to_nodes, second.to_nodes])
        out._first = np.vstack([first._first, second._first])
        # the two off-diagonal blocks of the point -> point min-plus; the diagonal ones are the parts'
        via12, last12 = minplus(first.to_nodes, second._e_pn.T)
        via21, last21 = minplus(second.to_nodes, first._e_pn.T)
        euclid = pairwise(p, q)
        d12 = np.where(cross, euclid, np.inf)
        d21 = np.where(cross.T, euclid.T, np.inf)
        out._last = np.block([[first._last, last12], [last21, second._last]])
        out.lengths = np.block([[first.lengths, np.minimum(d12, via12)], [np.minimum(d21, via21), second.lengths]])
        out._use_direct = np.block([[first._use_direct, d12 <= via12], [d21 <= via21, second._use_direct]])
        return out

    def path_nodes(self, i: int, j: int) -> list[int]:
        """Visibility-graph node indices visited by the shortest path ``points[i] -> points[j]``."""
        if i == j or self._use_direct[i, j]:
            return []
        if not np.isfinite(self.lengths[i, j]):
            raise ValueError(f"point {j} cannot be reached from point {i} (different free-space components)")
        v = int(self._last[i, j])
        u = int(self._first[i, v])
        return self.graph.node_path(u, v)

    def path(self, i: int, j: int) -> np.ndarray:
        """Polyline (k, 2) of the shortest path from ``points[i]`` to ``points[j]``."""
        nodes = self.path_nodes(i, j)
        pts = [self.points[i]] + [self.graph.nodes[k] for k in nodes] + [self.points[j]]
        return np.array(pts)

    def tour_polyline(self, order) -> np.ndarray:
        """The closed polyline through ``points[order[0]], points[order[1]], ...`` and back."""
        order = list(order)
        pieces = [self.path(a, b)[:-1] for a, b in zip(order, order[1:] + order[:1])]
        return np.vstack(pieces + [self.points[order[:1]]])


def shortest_path(map: PolygonMap | None, p, q) -> tuple[float, np.ndarray]:
    """Length and polyline of the exact shortest path from ``p`` to ``q`` in ``map``.

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(4, 4, holes=[[(1, 1), (3, 1), (3, 3), (1, 3)]])
    >>> L, path = shortest_path(m, (0.5, 2), (3.5, 2))
    >>> round(L, 4), len(path)
    (4.2361, 4)
    """
    return VisibilityGraph(map).shortest_path(p, q)


def geodesic_distance_matrix(map: PolygonMap | None, points) -> np.ndarray:
    """The (n, n) matrix of exact shortest-path lengths among obstacles between ``points``.

    Examples
    --------
    >>> geodesic_distance_matrix(None, [(0, 0), (3, 4)]).tolist()
    [[0.0, 5.0], [5.0, 0.0]]
    """
    return VisibilityGraph(map).point_paths(points).lengths
