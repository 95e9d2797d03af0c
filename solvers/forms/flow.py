"""The minimum-cost flow network form."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import scipy.sparse as sp

from .base import Form, float_vector

__all__ = ["FlowNetwork"]


@dataclass(frozen=True, eq=False)
class FlowNetwork(Form):
    r"""A minimum-cost flow network with arrays of arcs.

    .. math::

        \min \sum_a w_a f_a \quad\text{s.t.}\quad
        \sum_{a \in \delta^+(v)} f_a - \sum_{a \in \delta^-(v)} f_a = b_v,\qquad 0 \le f_a \le u_a .

    Parameters
    ----------
    num_nodes : int
        Nodes are ``0 .. num_nodes-1``.
    tail, head : array_like of int, shape (E,)
        Arc ``a`` goes from ``tail[a]`` to ``head[a]``; parallel arcs are allowed.
    capacity : array_like, shape (E,)
        Upper bounds ``u_a >= 0`` (``inf`` allowed).
    weight : array_like, shape (E,)
        Costs ``w_a`` (finite).
    supply : array_like, shape (num_nodes,)
        ``b_v``: positive at sources, negative at sinks, summing to zero.
        (networkx's ``demand`` is ``-supply``.)
    node_labels : sequence, optional
        A label for each node, for readers and decoding.

    Examples
    --------
    >>> net = FlowNetwork(3, tail=[0, 0, 1], head=[1, 2, 2], capacity=[1, 1, 1], weight=[1, 5, 1],
    ...                   supply=[2, 0, -2])
    >>> net.num_arcs
    3
    >>> from solvers.reductions import flow_to_lp
    >>> lp = flow_to_lp(net)
    >>> lp.num_rows, lp.num_cols
    (3, 3)
    """

    num_nodes: int
    tail: np.ndarray
    head: np.ndarray
    capacity: np.ndarray
    weight: np.ndarray
    supply: np.ndarray
    node_labels: Sequence[Any] | None = None

    form_name = "flow"

    def __post_init__(self) -> None:
        n = int(self.num_nodes)
        if n < 1:
            raise ValueError(f"num_nodes must be positive, got {self.num_nodes}")
        tail = np.asarray(self.tail, dtype=np.int64).ravel()
        head = np.asarray(self.head, dtype=np.int64).ravel()
        if tail.shape != head.shape:
            raise ValueError(f"tail and head differ in length: {tail.size} vs {head.size}")
        for name, arr in (("tail", tail), ("head", head)):
            bad = np.flatnonzero((arr < 0) | (arr >= n))
            if bad.size:
                raise ValueError(f"{name}[{bad[0]}] = {arr[bad[0]]} is not a node in 0..{n - 1}")
        E = tail.size
        cap = float_vector("capacity", self.capacity, E, np.inf)
        if (cap < 0).any():
            bad = int(np.flatnonzero(cap < 0)[0])
            raise ValueError(f"capacity[{bad}] = {cap[bad]} is negative")
        w = float_vector("weight", self.weight, E, 0.0)
        if not np.isfinite(w).all():
            bad = int(np.flatnonzero(~np.isfinite(w))[0])
            raise ValueError(f"weight[{bad}] = {w[bad]} is not finite")
        b = float_vector("supply", self.supply, n, 0.0)
        if not np.isfinite(b).all():
            raise ValueError("supply has a non-finite entry")
        if abs(b.sum()) > 1e-9 * max(1.0, np.abs(b).sum()):
            raise ValueError(f"supply must sum to zero, sums to {b.sum()}")
        if self.node_labels is not None and len(self.node_labels) != n:
            raise ValueError(f"node_labels has {len(self.node_labels)} entries for {n} nodes")
        object.__setattr__(self, "num_nodes", n)
        object.__setattr__(self, "tail", tail)
        object.__setattr__(self, "head", head)
        object.__setattr__(self, "capacity", cap)
        object.__setattr__(self, "weight", w)
        object.__setattr__(self, "supply", b)

    @property
    def num_arcs(self) -> int:
        """Number of arcs."""
        return int(self.tail.size)

    def incidence(self) -> sp.csr_matrix:
        """Node–arc incidence matrix: +1 at the tail, -1 at the head of every arc."""
        E = self.num_arcs
        rows = np.concatenate([self.tail, self.head])
        cols = np.concatenate([np.arange(E), np.arange(E)])
        vals = np.concatenate([np.ones(E), -np.ones(E)])
        return sp.csr_matrix((vals, (rows, cols)), shape=(self.num_nodes, E))

    def objective(self, flow: np.ndarray) -> float:
        """Total cost ``w @ flow``."""
        return float(self.weight @ np.asarray(flow, dtype=float))

    def residual(self, flow: np.ndarray) -> float:
        """Largest violation of conservation or capacity by ``flow``."""
        f = np.asarray(flow, dtype=float)
        cons = self.incidence() @ f - self.supply
        return float(max(np.abs(cons).max(initial=0), np.max(f - self.capacity, initial=0), np.max(-f, initial=0)))

    def is_integral(self) -> bool:
        """True when capacities (finite ones), supplies and weights are all integers."""
        fin = self.capacity[np.isfinite(self.capacity)]
        return bool(np.all(fin == np.round(fin)) and np.all(self.supply == np.round(self.supply))
                    and np.all(self.weight == np.round(self.weight)))

    def to_networkx(self):
        """A ``networkx.MultiDiGraph`` with ``demand``, ``capacity`` and ``weight`` attributes; arc keys
        are the arc indices."""
        import networkx as nx

        g = nx.MultiDiGraph()
        for v in range(self.num_nodes):
            g.add_node(v, demand=-self.supply[v])
        for a in range(self.num_arcs):
            attrs = {"weight": self.weight[a]}
            if np.isfinite(self.capacity[a]):
                attrs["capacity"] = self.capacity[a]
            g.add_edge(int(self.tail[a]), int(self.head[a]), key=a, **attrs)
        return g
