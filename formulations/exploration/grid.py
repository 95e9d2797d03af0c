"""Shortest paths on the known free space of an occupancy grid: the 8-connected cell graph.

A move to one of the 8 neighbours costs 1 (straight) or √2 (diagonal); a diagonal move is allowed
only when both cells it passes between are free (no corner cutting), as in the Moving AI benchmark
scenarios.  Distances are computed with Dijkstra (``scipy.sparse.csgraph``), one run per source, as
A9 does ("n Dijkstra runs") and A10's Distance Transform does in effect.

References
----------
Faigl, thesis, A9 §III-B (digest §10: edges are shortest paths on the cell-adjacency graph) and A10
§III (digest §11: grid shortest paths by the Distance Transform).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

__all__ = ["NEIGHBOUR_OFFSETS", "free_space_graph", "geodesic_distances", "path_from_predecessors"]

#: the 8 neighbour offsets (row, col)
NEIGHBOUR_OFFSETS = np.array([(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)])
SQRT2 = float(np.sqrt(2.0))


def free_space_graph(free: np.ndarray, compact: bool = False):
    """The 8-connected graph of the ``True`` cells of ``free`` (nodes are flat indices ``r*W + c``).

    With ``compact=True`` the nodes are the free cells only, numbered in row-major order, and the
    result is ``(graph, cells)`` with ``cells`` the flat index of each node (faster Dijkstra).

    Examples
    --------
    >>> free = np.array([[True, True], [False, True]])
    >>> g = free_space_graph(free)
    >>> g.shape, g.nnz          # (0,0)-(0,1), (0,1)-(1,1); the diagonal cuts the corner at (1,0)
    ((4, 4), 4)
    """
    free = np.asarray(free, dtype=bool)
    H, W = free.shape
    idx = np.arange(H * W).reshape(H, W)
    tails, heads, weights = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        r0, r1 = max(0, -dr), H - max(0, dr)
        c0, c1 = max(0, -dc), W - max(0, dc)
        a = free[r0:r1, c0:c1] & free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        if dr and dc:  # no corner cutting: both orthogonal cells must be free
            a &= free[r0 + dr:r1 + dr, c0:c1] & free[r0:r1, c0 + dc:c1 + dc]
        t = idx[r0:r1, c0:c1][a]
        h = idx[r0 + dr:r1 + dr, c0 + dc:c1 + dc][a]
        tails += [t, h]
        heads += [h, t]
        weights.append(np.full(2 * t.size, SQRT2 if dr and dc else 1.0))
    tails = np.concatenate(tails)
    heads = np.concatenate(heads)
    if compact:
        cells = np.flatnonzero(free.ravel())
        label = np.full(H * W, -1, dtype=np.int64)
        label[cells] = np.arange(cells.size)
        g = sp.csr_matrix((np.concatenate(weights), (label[tails], label[heads])), shape=(cells.size, cells.size))
        return g, cells
    return sp.csr_matrix((np.concatenate(weights), (tails, heads)), shape=(H * W, H * W))


def geodesic_distances(graph: sp.csr_matrix, sources, return_predecessors: bool = False):
    """Shortest-path lengths from each flat source cell to every cell (``inf`` where unreachable).

    Examples
    --------
    >>> free = np.ones((3, 3), dtype=bool)
    >>> d = geodesic_distances(free_space_graph(free), [0])
    >>> round(float(d[0, 8]), 4)     # two diagonal moves
    2.8284
    """
    sources = np.atleast_1d(np.asarray(sources, dtype=np.int64))
    return dijkstra(graph, directed=False, indices=sources, return_predecessors=return_predecessors)


def path_from_predecessors(predecessors: np.ndarray, source: int, target: int) -> list[int]:
    """The flat cells of the shortest path ``source → target`` (both included; ``[]`` if unreachable)
    from one row of Dijkstra predecessors computed from ``source``."""
    if source == target:
        return [int(source)]
    if predecessors[target] < 0:
        return []
    path = [int(target)]
    while path[-1] != source:
        path.append(int(predecessors[path[-1]]))
    return path[::-1]
