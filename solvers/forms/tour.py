"""The tour form: travelling-salesman-type problems on a distance matrix (TSP, open paths, GTSP, mTSP)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .base import Form, distance_matrix

__all__ = ["TourProblem"]


@dataclass(frozen=True, eq=False)
class TourProblem(Form):
    r"""A travelling-salesman-type problem on a distance matrix.

    Minimise the length of a closed tour (or an open path) through all nodes,
    :math:`\sum_{i} d_{\pi_i \pi_{i+1}}`.  Variants set by the fields:

    Parameters
    ----------
    distances : array_like, shape (n, n)
        Non-negative, finite distances (asymmetric allowed); the diagonal is ignored.
    closed : bool
        True for a tour returning to its first node; False for an open Hamiltonian path.
    start : int, optional
        Node the tour or path must start at (for open paths); None leaves it free.
    end : int, optional
        Node an open path must end at; None leaves it free.
    clusters : sequence of array_like of int, optional
        For the generalised TSP: a partition of the nodes; visit exactly one node of each cluster.
    salesmen : int
        Number of salesmen (mTSP), each route starting and ending at a depot.
    depots : sequence of int, optional
        Depot node per salesman (default node 0 for all).
    minmax : bool
        For several salesmen: minimise the longest route instead of the sum.
    fixed_edges : sequence of (int, int), optional
        Edges every tour must use (TSPLIB's ``FIXED_EDGES_SECTION``, e.g. ``linhp318``); for an
        asymmetric matrix they are arcs ``i -> j``.

    Back-ends for this form: ``"highs-bc"`` (exact branch-and-cut), ``"mtz"`` / ``"highs"`` (the
    Miller–Tucker–Zemlin MILP on any LP back-end), ``"lkh"`` (elkai), ``"ortools"`` (routing with
    guided local search), ``"2opt"`` and ``"oropt"`` (local search); see :mod:`solvers.tours` for the
    shared machinery (open-path reduction, subtour separation, 2-opt, Or-opt).

    The raw solution is the node order (a list of node indices) for one salesman, or a list of routes.

    Examples
    --------
    >>> tp = TourProblem([[0, 1, 2], [1, 0, 1], [2, 1, 0]])
    >>> tp.n, tp.is_symmetric
    (3, True)
    >>> tp.length([0, 1, 2])
    4.0
    """

    distances: np.ndarray
    closed: bool = True
    start: int | None = None
    end: int | None = None
    clusters: Sequence[np.ndarray] | None = None
    salesmen: int = 1
    depots: Sequence[int] | None = None
    minmax: bool = False
    fixed_edges: Sequence[tuple[int, int]] | None = None

    form_name = "tour"

    def __post_init__(self) -> None:
        d = distance_matrix("distances", self.distances)
        n = d.shape[0]
        if n < 2:
            raise ValueError(f"a tour needs at least 2 nodes, got n = {n}")
        object.__setattr__(self, "distances", d)
        for name in ("start", "end"):
            v = getattr(self, name)
            if v is not None and not (0 <= int(v) < n):
                raise ValueError(f"{name} = {v} is not a node in 0..{n - 1}")
        if self.salesmen < 1:
            raise ValueError(f"salesmen must be >= 1, got {self.salesmen}")
        if not self.closed and self.start is not None and self.end is not None and int(self.start) == int(self.end):
            raise ValueError(f"an open path cannot start and end at the same node, got start = end = {self.start}")
        if self.closed and self.end is not None:
            raise ValueError(f"end = {self.end} applies to open paths only (closed = True)")
        if self.depots is not None:
            dep = tuple(int(v) for v in self.depots)
            if len(dep) != self.salesmen:
                raise ValueError(f"depots must give one node per salesman ({self.salesmen}), got {len(dep)}")
            for v in dep:
                if not 0 <= v < n:
                    raise ValueError(f"depots: {v} is not a node in 0..{n - 1}")
            object.__setattr__(self, "depots", dep)
        if self.fixed_edges is not None:
            fe = np.asarray(self.fixed_edges, dtype=np.int64).reshape(-1, 2)
            if fe.size and (fe.min() < 0 or fe.max() >= n):
                raise ValueError(f"fixed_edges: {fe[(fe.min(axis=1) < 0) | (fe.max(axis=1) >= n)][0].tolist()} "
                                 f"is not an edge of nodes 0..{n - 1}")
            if (fe[:, 0] == fe[:, 1]).any():
                raise ValueError(f"fixed_edges: {fe[fe[:, 0] == fe[:, 1]][0].tolist()} is a loop")
            deg = np.bincount(fe.ravel(), minlength=n)
            if (deg > 2).any():
                raise ValueError(f"fixed_edges: node {int(np.argmax(deg > 2))} is in more than 2 fixed edges")
            object.__setattr__(self, "fixed_edges", tuple((int(a), int(b)) for a, b in fe))
        if self.clusters is not None:
            cl = [np.asarray(c, dtype=np.int64).ravel() for c in self.clusters]
            allnodes = np.concatenate(cl) if cl else np.array([], dtype=np.int64)
            if any(c.size == 0 for c in cl):
                raise ValueError("clusters: a cluster is empty")
            if allnodes.size != n or np.unique(allnodes).size != n or allnodes.min() < 0 or allnodes.max() >= n:
                raise ValueError("clusters must partition the nodes 0..n-1")
            object.__setattr__(self, "clusters", tuple(cl))

    @property
    def n(self) -> int:
        """Number of nodes."""
        return int(self.distances.shape[0])

    @property
    def is_symmetric(self) -> bool:
        """True when the distance matrix is symmetric."""
        return bool(np.allclose(self.distances, self.distances.T))

    @property
    def is_single_tour(self) -> bool:
        """True for one salesman and no clusters: the plain TSP or Hamiltonian path."""
        return self.salesmen == 1 and self.clusters is None

    def violations(self, order: Sequence[int]) -> list[str]:
        """What is wrong with a node order for the single-salesman problem (empty when feasible):
        not a permutation of all nodes, wrong start or end, a fixed edge missing.

        Examples
        --------
        >>> TourProblem([[0, 1], [1, 0]], closed=False, start=1).violations([0, 1])
        ['the path starts at 0, not at start = 1']
        """
        o = np.asarray(order, dtype=np.int64).ravel()
        out = []
        if o.size != self.n or np.unique(o).size != self.n or (o.size and (o.min() < 0 or o.max() >= self.n)):
            return [f"the order {o.tolist()[:10]}{'...' if o.size > 10 else ''} is not a permutation of 0..{self.n - 1}"]
        if self.start is not None and not self.closed and o[0] != self.start:
            out.append(f"the path starts at {o[0]}, not at start = {self.start}")
        if self.end is not None and o[-1] != self.end:
            out.append(f"the path ends at {o[-1]}, not at end = {self.end}")
        if self.fixed_edges:
            pairs = set(zip(o[:-1].tolist(), o[1:].tolist()))
            if self.closed:
                pairs.add((int(o[-1]), int(o[0])))
            sym = self.is_symmetric
            for a, b in self.fixed_edges:
                if (a, b) not in pairs and not (sym and (b, a) in pairs):
                    out.append(f"fixed edge ({a}, {b}) is not in the tour")
        return out

    def length(self, order: Sequence[int]) -> float:
        """Length of a node order: closed if ``self.closed``, else open."""
        o = np.asarray(order, dtype=np.int64)
        if o.size < 2:
            return 0.0
        total = float(self.distances[o[:-1], o[1:]].sum())
        if self.closed:
            total += float(self.distances[o[-1], o[0]])
        return total

    def solution_objective(self, solution) -> float:
        """Objective of a raw solution: the length of an order, or for several salesmen the sum (or
        the maximum, when ``minmax``) of the route lengths."""
        if self.salesmen > 1 or (len(solution) and isinstance(solution[0], (list, tuple, np.ndarray))):
            lengths = [self.length(r) for r in solution]
            return max(lengths) if self.minmax else sum(lengths)
        return self.length(solution)
