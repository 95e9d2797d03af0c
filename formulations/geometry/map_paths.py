"""Approximate shortest paths in a polygon map between moving points (digest §1.3): the path oracle the
SOMs of regions use, walks along those paths, and the border segments of goal regions."""

from __future__ import annotations

import numpy as np

from ..common.regions import Disk
from .partition import ConvexPartition
from .visibility_graph import VisibilityGraph

__all__ = ["MapPaths", "border_segments"]


class MapPaths:
    r"""Approximate point–point shortest paths in a polygonal map through its convex partition.

    The thesis's point–point query (digest §1.3; A4 §5 "approximate node–point path"): for a node
    ``p`` in convex cell ``C_p`` and an arbitrary target ``q`` in cell ``C_q``

    .. math:: |S(p, q)| \approx \min_{w \in C_p,\ u \in C_q} |p w| + |S(w, u)| + |u q|,

    with :math:`|S(w, u)|` the exact geodesics between map vertices (visibility graph), replaced by
    the straight segment when ``pq`` lies in ``W`` (same cell, or a direct visibility test).  The
    path that nodes follow is this primal path, its first vertex skipped when the node sees the
    second (the ``va-1`` refinement).  Everything is vectorised over many (node, target) pairs.  Lengths are never below the exact geodesic.

    Parameters
    ----------
    map : PolygonMap
    partition : ConvexPartition, optional
    graph : VisibilityGraph, optional

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(8, 6, holes=[[(3, 1), (5, 1), (5, 5), (3, 5)]])
    >>> mp = MapPaths(m)
    >>> nodes = np.array([[1.0, 3.0], [4.0, 5.5]])
    >>> mp.distance(nodes, mp.locate(nodes), np.array([7.0, 3.0])).round(4).tolist()
    [7.6569, 3.9465]

    References
    ----------
    Faigl 2013, A1 §4.3, A4 §2.1 and §5 (digest §1.3: point–point and point–segment queries).
    """

    def __init__(self, map, partition=None, graph=None):

        self.map = map
        self.partition = partition if partition is not None else ConvexPartition(map)
        self.graph = graph if graph is not None else VisibilityGraph(map)
        self.V = map.vertices
        self.vertex_paths = self.graph.vertex_paths  # shared by every path oracle on this graph
        self.D = self.vertex_paths.lengths

    def locate(self, points) -> np.ndarray:
        """Convex cell of each point (-1 outside ``W``)."""
        return self.partition.locate(points)

    def _primal(self, nodes, cells, q, qcells):
        """Row-wise primal path: length and the cell vertices ``w`` (node side), ``u`` (target side)."""
        V, cv_all = self.V, self.partition.cell_vertices
        b = len(nodes)
        cv, qv = cv_all[np.maximum(cells, 0)], cv_all[np.maximum(qcells, 0)]
        cv[cells < 0], qv[qcells < 0] = -1, -1  # a point outside W (by more than rounding): no path
        cvv, qvv = np.maximum(cv, 0), np.maximum(qv, 0)
        head = np.linalg.norm(nodes[:, None, :] - V[cvv], axis=2)
        head[cv < 0] = np.inf
        tail = np.linalg.norm(V[qvv] - q[:, None, :], axis=2)
        tail[qv < 0] = np.inf
        tot = head[:, :, None] + self.D[cvv[:, :, None], qvv[:, None, :]] + tail[:, None, :]
        flat = tot.reshape(b, -1)
        j = flat.argmin(axis=1)
        r = np.arange(b)
        k2 = qv.shape[1]
        return flat[r, j], cvv[r, j // k2], qvv[r, j % k2]

    def _prepare(self, nodes, cells, q, qcells, test_direct: bool = True):
        nodes = np.asarray(nodes, dtype=float).reshape(-1, 2)
        q = np.broadcast_to(np.asarray(q, dtype=float), nodes.shape)
        if qcells is None:
            qcells = self.locate(q[:1])[0] if q.ndim == 2 and np.all(q == q[:1]) else self.locate(q)
        qcells = np.broadcast_to(np.asarray(qcells, dtype=np.int64), (len(nodes),))
        cells = np.asarray(cells, dtype=np.int64)
        direct = np.linalg.norm(nodes - q, axis=1)
        # straight when in one convex cell, else a visibility test; the primal path otherwise
        straight = (cells == qcells) & (cells >= 0)
        rest = np.flatnonzero(~straight)
        if rest.size and test_direct:
            straight[rest] = self.map.segment_free(nodes[rest], q[rest])
        return nodes, cells, q, qcells, direct, straight

    def distance(self, nodes, cells, q, qcells=None) -> np.ndarray:
        """Approximate path lengths from ``nodes`` (in ``cells``) to target(s) ``q`` — one point
        for all, or one per node."""
        nodes, cells, q, qcells, out, straight = self._prepare(nodes, cells, q, qcells)
        hard = np.flatnonzero(~straight)
        if hard.size:
            out = out.copy()
            out[hard] = self._primal(nodes[hard], cells[hard], q[hard], qcells[hard])[0]
        return out

    def paths(self, nodes, cells, q, qcells=None) -> list:
        """The refined path polyline from every node to its target (a list of (k, 2) arrays)."""
        prepared = self._prepare(nodes, cells, q, qcells, test_direct=False)
        nodes, q = prepared[0], prepared[2]
        out = [np.array([nodes[i], q[i]]) for i in range(len(nodes))]
        out, _ = self._refined(prepared, out)
        return out

    def _refined(self, prepared, out):
        """Paths of the nodes not in the target's cell: straight when the node sees the target,
        else the primal path, skipping its first vertex when the node sees the second (va-1);
        one visibility call for all."""
        nodes, cells, q, qcells, _, straight = prepared
        cand = np.flatnonzero(~straight)
        if cand.size == 0:
            return out, cand
        length, w, u = self._primal(nodes[cand], cells[cand], q[cand], qcells[cand])
        polys = [np.vstack([self.vertex_paths.path(int(a), int(c)) if a != c else self.V[a][None], q[i][None]])
                 if np.isfinite(L) else np.vstack([nodes[i], nodes[i]])  # no path known: stay
                 for i, a, c, L in zip(cand, w, u, length)]
        second = np.asarray([p[1] if len(p) > 2 else p[-1] for p in polys]).reshape(-1, 2)
        h = cand.size
        vis = self.map.segment_free(np.vstack([nodes[cand], nodes[cand]]), np.vstack([q[cand], second]))
        hard = []
        for k, i in enumerate(cand):
            if vis[k]:
                straight[i] = True  # the node sees the target
                continue
            hard.append(i)
            out[i] = np.vstack([nodes[i][None], polys[k][1:] if vis[h + k] else polys[k]])
        return out, np.asarray(hard, dtype=np.int64)

    def move_towards(self, nodes, cells, q, fraction, qcells=None):
        """Move every node along its path to ``q`` by ``fraction`` of the path length; returns the
        new positions and their cells."""
        fraction = np.minimum(np.asarray(fraction, dtype=float), 1.0)
        prepared = self._prepare(nodes, cells, q, qcells, test_direct=False)
        nodes, q = prepared[0], prepared[2]
        new = nodes + fraction[:, None] * (q - nodes)  # straight moves, vectorised
        polys, hard = self._refined(prepared, [None] * len(nodes))
        if hard.size:
            new[hard] = _walk([polys[i] for i in hard], fraction[hard])
        cells_new = self.locate(new)
        lost = cells_new < 0  # never leave W (a rounding error at an obstacle's corner): stay
        new[lost], cells_new[lost] = nodes[lost], np.asarray(prepared[1])[lost]
        return new, cells_new


def _walk(polys: list, fraction: np.ndarray) -> np.ndarray:
    """The point at ``fraction[i]`` of the length of polyline ``polys[i]``, for every i at once."""
    sizes = np.array([len(p) for p in polys])
    P = np.vstack(polys)
    first = np.r_[0, np.cumsum(sizes)[:-1]]
    seg = np.linalg.norm(P[1:] - P[:-1], axis=1)
    seg[(first + sizes - 1)[:-1]] = 0.0  # no segment from one polyline to the next
    seg = np.r_[seg, 0.0]
    cum = np.r_[0.0, np.cumsum(seg)]  # cum[i]: length from P[0] to P[i]
    last = first + sizes - 1
    base, total = cum[first], cum[last] - cum[first]
    goal = base + np.clip(fraction, 0.0, 1.0) * total
    k = np.searchsorted(cum, goal, side="right") - 1
    k = np.clip(k, first, np.maximum(last - 1, first))
    t = np.where(seg[k] > 0, (goal - cum[k]) / np.where(seg[k] > 0, seg[k], 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    out = P[k] + t[:, None] * (P[np.minimum(k + 1, last)] - P[k])
    done = fraction >= 1.0
    out[done] = P[last[done]]
    return out


def border_segments(region, map=None) -> tuple[np.ndarray, np.ndarray]:
    """A4 §5.3 / §4.2: the border segments ``S_g`` of a goal region that lie inside the free space
    of ``map``: segments on an obstacle's or the map border's boundary are left out (all are kept
    if every one is); a disk's border is its inscribed 16-gon.  Returns the end points ``(a, b)``.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> a, b = border_segments(box(0, 0, 1, 2))
    >>> a.shape, float(np.linalg.norm(b - a, axis=1).sum())
    ((4, 2), 6.0)
    """
    import shapely


    if isinstance(region, Disk):
        ring = np.asarray(region.to_shapely(4).exterior.coords)
    else:
        ring = np.asarray(region.exterior.coords)
    a, b = ring[:-1], ring[1:]
    keep = np.linalg.norm(b - a, axis=1) > 0
    a, b = a[keep], b[keep]
    if map is None:
        return a, b
    mid = 0.5 * (a + b)
    scale = max(1.0, float(np.ptp(map.vertices, axis=0).max()))
    on_boundary = shapely.distance(shapely.points(mid), map.free_space.boundary) <= 1e-9 * scale
    if on_boundary.all():
        return a, b
    return a[~on_boundary], b[~on_boundary]
