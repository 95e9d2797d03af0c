r"""Minimum ``s``–``t`` cuts on one fixed capacitated digraph, many times, and Gomory–Hu trees: the
maximum flows of the ``"gtsp"`` back-end's generalised subtour separation (one flow per cluster pair)
and of the Gomory–Hu trees of the exact blossom separation (``"highs-bc"``) and of ``"gtsp"``.

Each call of :func:`scipy.sparse.csgraph.maximum_flow` validates and transposes its matrix again
(about 1.3 ms on a 200-node support graph, most of the separation's time); OR-Tools'
``SimpleMaxFlow`` (push–relabel, in C++) keeps its graph, so a call costs only the flow itself
(about 0.1 ms there).  :class:`CutGraph` uses it when OR-Tools is installed and SciPy otherwise; both
return the same source side (the nodes reachable from ``s`` in the residual graph of a maximum flow,
the same set for every maximum flow).

References
----------
D. Gusfield, "Very simple methods for all pairs network flow analysis", SIAM J. Computing
19(1):143–155, 1990 (the Gomory–Hu tree by ``n - 1`` flows on the original graph).
"""

from __future__ import annotations

import importlib.util

import numpy as np
import scipy.sparse as sp

__all__ = ["SCALE", "CutGraph", "gomory_hu_tree_cuts"]

#: fractional capacities are scaled to integers by this factor (both flow codes take integers).
SCALE = 1_000_000

_HAVE_ORTOOLS = importlib.util.find_spec("ortools") is not None


class CutGraph:
    """A digraph on ``n`` nodes with arcs ``tails -> heads`` of integer capacities ``caps`` whose
    capacities can be changed (:meth:`set_capacities`) between minimum-cut calls (:meth:`min_cut`).

    Examples
    --------
    >>> g = CutGraph(3, np.array([0, 1, 1, 2]), np.array([1, 0, 2, 1]), np.array([3, 3, 1, 1]))
    >>> value, side = g.min_cut(0, 2)
    >>> int(value), side.tolist()
    (1, [True, True, False])
    >>> g.set_capacities(np.array([2, 3]), np.array([5, 5]))
    >>> int(g.min_cut(0, 2)[0])
    3
    """

    def __init__(self, n: int, tails, heads, caps, use_ortools: bool | None = None):
        self.n = int(n)
        self.tails = np.asarray(tails, dtype=np.int64)
        self.heads = np.asarray(heads, dtype=np.int64)
        self.caps = np.asarray(caps, dtype=np.int64).copy()
        self.ortools = _HAVE_ORTOOLS if use_ortools is None else bool(use_ortools)
        if self.ortools:
            from ortools.graph.python import max_flow

            self.flow = max_flow.SimpleMaxFlow()
            self.arcs = self.flow.add_arcs_with_capacity(self.tails.astype(np.int32), self.heads.astype(np.int32),
                                                         self.caps)
            if self.n:  # (the node count follows the largest node index named by an arc)
                self.flow.add_arc_with_capacity(self.n - 1, self.n - 1, 0)
        else:
            self._csr = sp.csr_matrix((np.arange(1, self.tails.size + 1, dtype=np.float64),
                                       (self.tails, self.heads)), shape=(self.n, self.n))
            # position of every arc in the CSR data (parallel arcs are summed by SciPy: one slot each)
            self._slot = np.empty(self.tails.size, dtype=np.int64)
            order = self._csr.data.astype(np.int64) - 1
            self._slot[order] = np.arange(order.size)
            if order.size != self.tails.size:
                raise ValueError("CutGraph without OR-Tools needs arcs without duplicates")

    def set_capacities(self, arcs, caps) -> None:
        """New integer capacities ``caps`` of the arcs numbered ``arcs`` (positions in ``tails``)."""
        arcs = np.asarray(arcs, dtype=np.int64)
        caps = np.asarray(caps, dtype=np.int64)
        self.caps[arcs] = caps
        if self.ortools and arcs.size:
            self.flow.set_arcs_capacity(self.arcs[arcs], caps)

    def min_cut(self, s: int, t: int) -> tuple[int, np.ndarray]:
        """The maximum flow value from ``s`` to ``t`` and the source side of a minimum cut (mask)."""
        side = np.zeros(self.n, dtype=bool)
        if self.ortools:
            self.flow.solve(int(s), int(t))
            side[self.flow.get_source_side_min_cut()] = True
            return int(self.flow.optimal_flow()), side
        from scipy.sparse.csgraph import breadth_first_order, maximum_flow

        C = self._csr.copy()
        C.data = np.zeros(C.data.size, dtype=np.int32)
        C.data[self._slot] = self.caps
        res = maximum_flow(C, int(s), int(t))
        R = (C - res.flow).tocsr()
        R.data[R.data < 0] = 0
        R.eliminate_zeros()
        side[breadth_first_order(R, int(s), directed=True, return_predecessors=False)] = True
        return int(res.flow_value), side


def gomory_hu_tree_cuts(n: int, u, v, w) -> list[tuple[float, np.ndarray]]:
    """The ``n - 1`` fundamental cuts of a Gomory–Hu tree of the undirected graph with edges
    ``u``–``v`` of capacities ``w`` (Gusfield 1990), as ``(cut value, node mask of the child's side)``.

    Examples
    --------
    >>> # a path 0 - 1 - 2 with capacities 3 and 1: the cuts between {0} and {1, 2} (3) and {0, 1} and {2} (1)
    >>> sorted((float(c), m.nonzero()[0].tolist()) for c, m in gomory_hu_tree_cuts(3, np.array([0, 1]),
    ...                                                                            np.array([1, 2]), np.array([3., 1.])))
    [(1.0, [2]), (3.0, [1, 2])]
    """
    cap = np.rint(np.asarray(w, float) * SCALE).astype(np.int64)
    u, v = np.asarray(u, dtype=np.int64), np.asarray(v, dtype=np.int64)
    keep = cap > 0
    W = sp.coo_matrix((cap[keep], (np.minimum(u, v)[keep], np.maximum(u, v)[keep])), shape=(n, n)).tocsr().tocoo()
    g = CutGraph(n, np.concatenate([W.row, W.col]), np.concatenate([W.col, W.row]), np.concatenate([W.data, W.data]))
    parent = np.zeros(n, dtype=np.int64)
    later = np.arange(n)
    cuts = []
    for s in range(1, n):
        t = int(parent[s])
        value, side = g.min_cut(s, t)
        cuts.append((value / SCALE, side))
        parent[(later > s) & side & (parent == t)] = s
    return cuts
