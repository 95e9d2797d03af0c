r"""The covering tour form: a shortest closed tour that visits at least one node of every group.

Given a distance matrix :math:`D` on nodes :math:`0..n-1`, groups :math:`G_1, \dots, G_m \subseteq V`
(non-empty, possibly overlapping) and an optional depot :math:`r`, find a subset :math:`T \subseteq V`
with :math:`r \in T` and :math:`T \cap G_k \ne \emptyset` for every :math:`k`, and an order
:math:`\pi` of :math:`T`, minimising the closed length :math:`\sum_i d_{\pi_i \pi_{i+1}}` (indices mod
:math:`|T|`).  With disjoint groups that partition the nodes and no depot it is the generalised TSP
(:mod:`solvers.reductions.covering_gtsp`); with one-node groups it is the TSP on those nodes.

It is the optimal verification tour of a robot localisation hypothesis (Dudek, Romanik & Whitesides,
Def. 2.1: groups = the points that tell each other hypothesis apart) and the exact inspection tour
over covering spaces (thesis A5: groups = the roadmap nodes from which an object is seen).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .base import Form, distance_matrix

__all__ = ["CoveringTourProblem"]


def _node_index(field: str, value, n: int) -> int:
    """``value`` as a node index in ``0..n-1``; a non-integral or out-of-range value is a ValueError
    (a non-number a TypeError) naming ``field``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, np.integer, np.floating)):
        raise TypeError(f"{field} = {value!r} is not a node index (an integer)")
    if not float(value).is_integer():
        raise ValueError(f"{field} = {value!r} is not an integral node index")
    v = int(value)
    if not 0 <= v < n:
        raise ValueError(f"{field} = {v} is not a node in 0..{n - 1}")
    return v


def _group(k: int, group, n: int) -> np.ndarray:
    """Group ``k`` as a sorted array of distinct node indices, validated."""
    raw = np.asarray(group).ravel() if not np.isscalar(group) else np.asarray([group])
    if raw.size == 0:
        raise ValueError(f"groups[{k}] is empty: every group needs at least one node")
    if raw.dtype == bool or not (np.issubdtype(raw.dtype, np.integer) or np.issubdtype(raw.dtype, np.floating)):
        raise TypeError(f"groups[{k}] = {raw.tolist()[:10]} must hold integer node indices, got dtype {raw.dtype}")
    vals = raw.astype(float)
    bad = ~np.isfinite(vals) | (vals != np.round(vals))
    if bad.any():
        raise ValueError(f"groups[{k}] holds {raw[bad][0].item()!r}, not an integral node index")
    idx = vals.astype(np.int64)
    out = (idx < 0) | (idx >= n)
    if out.any():
        raise ValueError(f"groups[{k}] holds node {int(idx[out][0])}, not a node in 0..{n - 1}")
    g = np.unique(idx)
    g.setflags(write=False)
    return g


@dataclass(frozen=True, eq=False)
class CoveringTourProblem(Form):
    r"""A covering tour problem: the shortest closed tour through the depot and a node of every group.

    .. math::

        \min_{T, \pi} \sum_{i=0}^{|T|-1} d_{\pi_i \pi_{(i+1) \bmod |T|}}
        \quad\text{s.t.}\quad r \in T,\qquad T \cap G_k \ne \emptyset \;\; (k = 1..m),

    over node subsets :math:`T` and orders :math:`\pi` of :math:`T` (each node at most once).  A tour
    of one node has length 0; a tour of two nodes ``a, b`` has length :math:`d_{ab} + d_{ba}`.

    Parameters
    ----------
    distances : array_like, shape (n, n)
        Non-negative, finite distances; the diagonal is ignored (set to 0).  Asymmetric matrices
        are valid data, but the exact back-end ``"highs-cover"`` takes symmetric ones only (it
        refuses the others with the reason); ``"cover-local"`` takes both.
    groups : sequence of array_like of int
        The node groups (``m >= 1``, or ``m = 0`` with a depot); each non-empty, duplicates inside
        a group are merged; groups may overlap and need not cover every node.
    depot : int, optional
        A node every tour must contain (the robot's origin); ``None`` leaves the tour free.

    Attributes
    ----------
    n : int
        Number of nodes.
    num_groups : int
        Number of groups ``m``.
    is_symmetric : bool
        True when the distance matrix is symmetric.

    Raises
    ------
    ValueError
        A non-square, NaN, infinite or negative distance matrix; an empty group; a node index out of
        range or not integral; a depot out of range; no group and no depot.
    TypeError
        A group or depot that is not made of numbers.

    Notes
    -----
    The raw solution of this form is the node order (a list of node indices), the tour closing from
    the last node back to the first.  Back-ends: ``"highs-cover"`` (exact branch-and-cut on HiGHS,
    :mod:`solvers.backends.highs_covering`) and ``"cover-local"`` (greedy covering + local search,
    :mod:`solvers.backends.covering_local`).

    References
    ----------
    G. Dudek, K. Romanik, S. Whitesides, "Localizing a robot with minimum travel", SIAM J. Comput.
    27(2), 1998, Def. 2.1 (verification tours); M. Gendreau, G. Laporte, F. Semet, "The covering tour
    problem", Oper. Res. 45(4), 1997; M. Fischetti, J. J. Salazar González, P. Toth, Oper. Res. 45(3),
    1997 (the generalised subtour cuts).

    Examples
    --------
    >>> d = [[0, 1, 2, 2], [1, 0, 1, 2], [2, 1, 0, 1], [2, 2, 1, 0]]
    >>> cp = CoveringTourProblem(d, groups=[[1, 2], [3]], depot=0)
    >>> cp.n, cp.num_groups, cp.is_symmetric
    (4, 2, True)
    >>> cp.length([0, 2, 3]), cp.violations([0, 2, 3])
    (5.0, [])
    >>> cp.violations([1, 3])
    ['the depot 0 is not in the tour']
    >>> CoveringTourProblem(d, groups=[[1, 7]])
    Traceback (most recent call last):
    ...
    ValueError: groups[0] holds node 7, not a node in 0..3
    """

    distances: np.ndarray
    groups: Sequence[np.ndarray]
    depot: int | None = None

    form_name = "covering_tour"

    def __post_init__(self) -> None:
        d = distance_matrix("distances", self.distances)
        n = d.shape[0]
        object.__setattr__(self, "distances", d)
        if self.groups is None or isinstance(self.groups, (str, bytes)):
            raise TypeError(f"groups must be a sequence of node-index arrays, got {self.groups!r}")
        groups = tuple(_group(k, g, n) for k, g in enumerate(self.groups))
        object.__setattr__(self, "groups", groups)
        if self.depot is not None:
            object.__setattr__(self, "depot", _node_index("depot", self.depot, n))
        if not groups and self.depot is None:
            raise ValueError("groups is empty and there is no depot: the tour would visit nothing")

    # ------------------------------------------------------------------ properties

    @property
    def n(self) -> int:
        """Number of nodes."""
        return int(self.distances.shape[0])

    @property
    def num_groups(self) -> int:
        """Number of groups."""
        return len(self.groups)

    @property
    def is_symmetric(self) -> bool:
        """True when the distance matrix is symmetric (to ``numpy.allclose``)."""
        return bool(np.allclose(self.distances, self.distances.T))

    def membership(self) -> np.ndarray:
        """The ``(n, m)`` boolean matrix: ``membership()[v, k]`` is True when node ``v`` is in group ``k``.

        Examples
        --------
        >>> CoveringTourProblem([[0, 1], [1, 0]], groups=[[0], [0, 1]]).membership().astype(int).tolist()
        [[1, 1], [0, 1]]
        """
        M = np.zeros((self.n, self.num_groups), dtype=bool)
        for k, g in enumerate(self.groups):
            M[g, k] = True
        return M

    def required_nodes(self) -> np.ndarray:
        """The nodes a tour must contain: the depot (if any) and the node of every one-node group."""
        req = {int(g[0]) for g in self.groups if g.size == 1}
        if self.depot is not None:
            req.add(self.depot)
        return np.array(sorted(req), dtype=np.int64)

    # ------------------------------------------------------------------ solutions

    def length(self, order: Sequence[int]) -> float:
        """Length of the closed tour through ``order`` (0 for fewer than two nodes).

        Examples
        --------
        >>> CoveringTourProblem([[0, 2], [3, 0]], groups=[[1]]).length([0, 1])
        5.0
        """
        o = np.asarray(order, dtype=np.int64).ravel()
        if o.size < 2:
            return 0.0
        return float(self.distances[o, np.roll(o, -1)].sum())

    def violations(self, order: Sequence[int]) -> list[str]:
        """What is wrong with a node order (empty when it is a feasible covering tour): indices that
        are not nodes, repeated nodes, the depot missing, groups with no node in the tour.

        Examples
        --------
        >>> cp = CoveringTourProblem([[0, 1, 1], [1, 0, 1], [1, 1, 0]], groups=[[0], [1, 2]])
        >>> cp.violations([0, 0, 5, 1])
        ['index 5 is not a node in 0..2', 'node 0 appears 2 times']
        >>> cp.violations([1])
        ['group 0 (nodes [0]) has no node in the tour']
        """
        try:
            raw = np.asarray(order).ravel()
            o = raw.astype(np.int64)
        except (TypeError, ValueError):
            return [f"the order {order!r} is not a sequence of node indices"]
        if raw.size and (raw.dtype == bool or (np.issubdtype(raw.dtype, np.floating)
                                               and not np.array_equal(raw, np.round(raw)))):
            return [f"the order {raw.tolist()[:10]} holds non-integral indices"]
        out = []
        bad = (o < 0) | (o >= self.n)
        out += [f"index {int(v)} is not a node in 0..{self.n - 1}" for v in np.unique(o[bad])[:5]]
        o = o[~bad]
        vals, counts = np.unique(o, return_counts=True)
        out += [f"node {int(v)} appears {int(c)} times" for v, c in zip(vals[counts > 1][:5], counts[counts > 1][:5])]
        if self.depot is not None and self.depot not in set(vals.tolist()):
            out.append(f"the depot {self.depot} is not in the tour")
        if self.groups:
            seen = np.zeros(self.n, dtype=bool)
            seen[vals] = True
            missed = [k for k, g in enumerate(self.groups) if not seen[g].any()]
            out += [f"group {k} (nodes {self.groups[k].tolist()[:8]}{'...' if self.groups[k].size > 8 else ''}) "
                    "has no node in the tour" for k in missed[:5]]
            if len(missed) > 5:
                out.append(f"... and {len(missed) - 5} more groups have no node in the tour")
        return out

    def solution_objective(self, solution: Sequence[int]) -> float:
        """Objective of a raw solution (a node order): its closed length, :meth:`length`."""
        return self.length(solution)
