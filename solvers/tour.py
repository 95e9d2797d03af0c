"""The tour form: travelling-salesman-type problems on a distance matrix (TSP, open paths, GTSP, mTSP)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .forms import Form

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

    form_name = "tour"

    def __post_init__(self) -> None:
        d = np.array(self.distances, dtype=float)
        if d.ndim != 2 or d.shape[0] != d.shape[1]:
            raise ValueError(f"distances must be a square matrix, got shape {d.shape}")
        n = d.shape[0]
        if n < 2:
            raise ValueError(f"a tour needs at least 2 nodes, got n = {n}")
        np.fill_diagonal(d, 0.0)
        if not np.isfinite(d).all():
            i, j = np.argwhere(~np.isfinite(d))[0]
            raise ValueError(f"distances[{i}, {j}] = {d[i, j]} is not finite")
        if (d < 0).any():
            i, j = np.argwhere(d < 0)[0]
            raise ValueError(f"distances[{i}, {j}] = {d[i, j]} is negative")
        d.setflags(write=False)
        object.__setattr__(self, "distances", d)
        for name in ("start", "end"):
            v = getattr(self, name)
            if v is not None and not (0 <= int(v) < n):
                raise ValueError(f"{name} = {v} is not a node in 0..{n - 1}")
        if self.salesmen < 1:
            raise ValueError(f"salesmen must be >= 1, got {self.salesmen}")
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
