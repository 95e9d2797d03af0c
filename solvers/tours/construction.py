"""Tour construction: nearest neighbour, and the penalty matrix that makes fixed edges free."""

from __future__ import annotations

import numpy as np

__all__ = ["fixed_edge_penalty", "nearest_neighbour_tour"]


def fixed_edge_penalty(d: np.ndarray, fixed_edges, symmetric: bool) -> np.ndarray:
    """``d`` with every fixed edge made cheaper by a constant ``K`` larger than any tour, so that a
    local search keeps them (tour lengths shift by ``K`` per fixed edge; recompute from ``d``)."""
    if not fixed_edges:
        return d
    d = np.array(d, dtype=float)
    K = 2.0 * (float(np.abs(d).max()) * d.shape[0] + 1.0)
    for a, b in fixed_edges:
        d[a, b] -= K
        if symmetric:
            d[b, a] -= K
    return d


def nearest_neighbour_tour(d: np.ndarray, start: int = 0, fixed_edges=()) -> list[int]:
    """The nearest-neighbour closed tour from ``start`` (follows fixed edges when it meets them).

    Examples
    --------
    >>> nearest_neighbour_tour(np.array([[0, 1, 9], [1, 0, 2], [9, 2, 0]]))
    [0, 1, 2]
    """
    d = np.asarray(d, dtype=float)
    n = d.shape[0]
    partner = [[] for _ in range(n)]
    for a, b in fixed_edges or ():
        partner[a].append(b)
        partner[b].append(a)
    fixed_deg = np.array([len(p) for p in partner])
    visited = np.zeros(n, dtype=bool)
    order = [int(start)]
    visited[start] = True
    cur = int(start)
    for _ in range(n - 1):
        nxt = next((p for p in partner[cur] if not visited[p]), None)
        if nxt is None:
            row = d[cur].copy()
            blocked = visited | (fixed_deg == 2)
            if blocked.all() or (~blocked).sum() == 0:
                blocked = visited
            row[blocked] = np.inf
            nxt = int(np.argmin(row))
        visited[nxt] = True
        order.append(nxt)
        cur = nxt
    return order
