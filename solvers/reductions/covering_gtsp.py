r"""Covering tour with disjoint groups that partition the nodes → generalised TSP.

When the groups are pairwise disjoint and every node lies in one of them, every GTSP tour (exactly one
node per cluster, :class:`~solvers.forms.TourProblem` with ``clusters``) is a covering tour, so the
GTSP optimum bounds the covering optimum from above; when the distances satisfy the triangle
inequality a second node of a group can be shortcut without lengthening the tour, and the two optima
are equal.

A depot ``r`` is kept by removing the other nodes of its group: the cluster of ``r`` becomes ``{r}``
and the GTSP is posed on the remaining nodes, whose indices ``invert`` maps back.

======================  ==========================================================
covering tour            GTSP ``TourProblem``
======================  ==========================================================
distances ``D``          ``D`` restricted to the kept nodes
groups (a partition)     ``clusters`` (the depot's cluster is ``{depot}``)
depot                    its own cluster
node order               node order (indices mapped back by ``invert``)
======================  ==========================================================
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from ..forms import CoveringTourProblem, TourProblem

__all__ = ["apply", "is_partition"]


def is_partition(cp: CoveringTourProblem) -> bool:
    """True when the groups of ``cp`` are disjoint and cover every node.

    Examples
    --------
    >>> is_partition(CoveringTourProblem(np.zeros((3, 3)), groups=[[0, 2], [1]]))
    True
    >>> is_partition(CoveringTourProblem(np.zeros((3, 3)), groups=[[0, 2], [1, 2]]))
    False
    """
    if not cp.groups:
        return False
    allnodes = np.concatenate(cp.groups)
    return allnodes.size == cp.n and np.unique(allnodes).size == cp.n


class _KeptNodes:
    """Picklable map from GTSP node orders (indices of the kept nodes) to covering tour orders."""

    def __init__(self, kept: np.ndarray):
        self.kept = np.asarray(kept, dtype=np.int64)

    def __call__(self, order: Sequence[int]) -> list[int]:
        return [int(self.kept[int(v)]) for v in order]


def apply(cp: CoveringTourProblem) -> tuple[TourProblem, Callable[[Sequence[int]], list[int]]]:
    """``(gtsp, invert)``: the closed single-salesman GTSP :class:`TourProblem` of a covering tour
    problem whose groups partition the nodes, and the map from its node orders to orders of ``cp``.

    The optimum of the GTSP equals the covering optimum when the distances satisfy the triangle
    inequality (visiting a second node of a group is then never shorter); otherwise it is an upper
    bound (``invert`` still gives a feasible covering tour).

    Raises
    ------
    ValueError
        The groups overlap or leave a node out, or (with a depot) only the depot would be left.

    Examples
    --------
    >>> d = np.array([[0, 1, 4, 6], [1, 0, 3, 2], [4, 3, 0, 5], [6, 2, 5, 0]], float)
    >>> tp, invert = apply(CoveringTourProblem(d, groups=[[0, 1], [2], [3]], depot=1))
    >>> tp.n, [c.tolist() for c in tp.clusters], invert([0, 1, 2])
    (3, [[0], [1], [2]], [1, 2, 3])
    """
    if not is_partition(cp):
        allnodes = np.concatenate(cp.groups) if cp.groups else np.zeros(0, dtype=np.int64)
        counts = np.bincount(allnodes, minlength=cp.n)
        if (counts > 1).any():
            why = f"node {int(np.argmax(counts > 1))} is in {int(counts.max())} groups"
        else:
            why = f"node {int(np.argmax(counts == 0))} is in no group"
        raise ValueError(f"covering_gtsp applies to groups that partition the nodes: {why}")
    keep = np.ones(cp.n, dtype=bool)
    if cp.depot is not None:
        own = next(g for g in cp.groups if cp.depot in set(g.tolist()))
        keep[own] = False
        keep[cp.depot] = True
    kept = np.flatnonzero(keep)
    if kept.size < 2:
        raise ValueError("covering_gtsp: only the depot is left (one group holding it): the tour is [depot], "
                         "no tour problem to pose")
    new_index = np.full(cp.n, -1)
    new_index[kept] = np.arange(kept.size)
    clusters = [new_index[g[keep[g]]] for g in cp.groups]
    tp = TourProblem(cp.distances[np.ix_(kept, kept)], clusters=clusters)
    return tp, _KeptNodes(kept)
