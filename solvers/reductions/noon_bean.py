r"""GTSP -> asymmetric TSP by the Noon–Bean transformation.

Order the nodes of every cluster in a cycle :math:`v_1 \to \dots \to v_k \to v_1`; the transformed ATSP
has the zero-cost intra-cluster arcs :math:`v_i \to v_{i+1}`, and every arc :math:`v_i \to w` leaving the
cluster costs :math:`d(v_{i+1}, w) + M` (the tour enters a cluster at the node it visits, walks the whole
intra-cluster cycle and leaves from the predecessor of its entry node, paying the distance from the entry
node); other arcs are forbidden.  With :math:`M` larger than any tour, an optimal ATSP tour enters every
cluster once and its cost is the GTSP cost plus :math:`mM`.  Distances are scaled to integers (LKH
takes integers); lengths are recomputed from the unrounded matrix after decoding.

References
----------
C. E. Noon, J. C. Bean, "An efficient transformation of the generalized traveling salesman
problem", INFOR 31(1):39–44, 1993.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from ..forms import TourProblem

__all__ = ["noon_bean_matrix", "decode_atsp_order", "apply"]


#: bound on the total scaled cost of a tour (LKH multiplies costs by its PRECISION = 100 in 32 bits)
_TOUR_BUDGET = 10_000_000


def noon_bean_matrix(distances: np.ndarray, clusters) -> tuple[np.ndarray, float]:
    """The integer ATSP matrix of the Noon–Bean transformation and the scale applied to distances.

    Returns ``(matrix, scale)``: ``matrix[a, b]`` for the transformed arcs, with forbidden arcs set to
    a value larger than any tour using allowed arcs only.

    Examples
    --------
    >>> d = np.array([[0, 1, 4], [1, 0, 3], [4, 3, 0]], float)
    >>> mat, scale = noon_bean_matrix(d, [np.array([0, 1]), np.array([2])])
    >>> int(mat[0, 1]), int(mat[1, 0])     # the intra-cluster cycle 0 -> 1 -> 0 costs nothing
    (0, 0)
    >>> bool(mat[0, 2] - mat[1, 2] == round((d[1, 2] - d[0, 2]) * scale))   # leaving 0: entered at 1
    True
    """
    d = np.asarray(distances, dtype=float)
    n = d.shape[0]
    m = len(clusters)
    cluster_of = np.empty(n, dtype=np.int64)
    succ = np.empty(n, dtype=np.int64)
    for k, c in enumerate(clusters):
        c = np.asarray(c)
        cluster_of[c] = k
        succ[c] = np.roll(c, -1)
    same = cluster_of[:, None] == cluster_of[None, :]
    # the scale comes from the arcs a tour can use (between clusters): GTSPLIB files put huge
    # values between nodes of one cluster, which would otherwise round every real distance away
    finite = d[np.isfinite(d) & ~same]
    dmax = float(finite.max()) if finite.size else 1.0
    resolution = max(100.0, min(10_000.0, _TOUR_BUDGET / (5.0 * max(m, 1))))
    scale = resolution / dmax if dmax > 0 else 1.0
    ds = np.round(np.minimum(d, dmax) * scale).astype(np.int64)
    big_m = int(4 * resolution) + 1     # a cluster entered twice pays M once more
    forbidden = 20 * big_m
    mat = ds[succ, :] + big_m  # leaving from v costs the distance from its successor (the entry node)
    mat[same] = forbidden
    sizes = np.bincount(cluster_of, minlength=m)
    multi = sizes[cluster_of] > 1
    mat[np.flatnonzero(multi), succ[multi]] = 0
    np.fill_diagonal(mat, 0)
    return mat, scale


def decode_atsp_order(order: list[int], clusters, n: int) -> list[int]:
    """The GTSP node order of an ATSP tour: the node where the tour enters each cluster."""
    cluster_of = np.empty(n, dtype=np.int64)
    for k, c in enumerate(clusters):
        cluster_of[np.asarray(c)] = k
    tour = []
    L = len(order)
    for p in range(L):
        v, nxt = order[p], order[(p + 1) % L]
        if cluster_of[v] != cluster_of[nxt]:
            tour.append(int(nxt))
    return tour


class _Decoder:
    """Picklable map from an ATSP tour to the GTSP node order (the entry node of each cluster)."""

    def __init__(self, clusters, n):
        self.clusters, self.n = tuple(np.asarray(c) for c in clusters), int(n)

    def __call__(self, order: Sequence[int]) -> list[int]:
        return decode_atsp_order([int(v) for v in order], self.clusters, self.n)


def apply(tp: TourProblem) -> tuple[TourProblem, Callable[[Sequence[int]], list[int]]]:
    """``(atsp, invert)``: the closed asymmetric :class:`TourProblem` of the Noon–Bean matrix of a closed
    single-salesman GTSP ``tp`` and the map from its tours to GTSP node orders of ``tp``.

    Examples
    --------
    >>> d = np.array([[0, 1, 4], [1, 0, 3], [4, 3, 0]], float)
    >>> atsp, invert = apply(TourProblem(d, clusters=[np.array([0, 1]), np.array([2])]))
    >>> atsp.n, atsp.is_symmetric, invert([0, 1, 2])
    (3, False, [2, 0])
    """
    if not tp.closed or tp.salesmen != 1:
        raise ValueError("the Noon–Bean transformation applies to closed single-salesman tours")
    clusters = tp.clusters if tp.clusters is not None else tuple(np.array([v]) for v in range(tp.n))
    mat, _ = noon_bean_matrix(tp.distances, clusters)
    return TourProblem(mat.astype(float)), _Decoder(clusters, tp.n)
