"""Open path, fixed start or fixed end -> closed tour (one salesman, no clusters).

A symmetric open path gets a dummy node at distance 0 from every node with the edges to ``start`` /
``end`` fixed; an asymmetric one needs no fixed edge (zero return arcs, a dummy node, or ``end``
contracted into ``start``).  :func:`apply` returns the closed :class:`~solvers.forms.TourProblem` and the
map of its orders back to orders of the original problem.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from ..forms import TourProblem

__all__ = ["ClosedReduction", "reduce_to_closed", "to_reduced_order", "apply"]


@dataclass(frozen=True)
class ClosedReduction:
    """A closed-tour problem equivalent to a :class:`TourProblem` (one salesman, no clusters).

    Attributes
    ----------
    distances : ndarray, shape (m, m)
        The closed-tour matrix (``m`` is ``n``, ``n + 1`` with a dummy node, or ``n - 1`` after the
        contraction of ``end`` into ``start``).
    symmetric : bool
        Whether ``distances`` is symmetric (decides the formulation).
    fixed_edges : tuple of (int, int)
        Edges (arcs when asymmetric) every tour of the reduced problem must use.
    decode : callable
        Closed order of the reduced problem (any rotation, either direction when symmetric) →
        node order of the original problem.
    """
    distances: np.ndarray
    symmetric: bool
    fixed_edges: tuple[tuple[int, int], ...]
    decode: Callable[[Sequence[int]], list[int]] = field(repr=False)

    @property
    def n(self) -> int:
        return int(self.distances.shape[0])


def _rotate(order: Sequence[int], first: int) -> list[int]:
    o = [int(v) for v in order]
    k = o.index(first)
    return o[k:] + o[:k]


def reduce_to_closed(tp: TourProblem, fixed_dummy_edges: bool = True) -> ClosedReduction:
    """The closed-tour problem equivalent to ``tp`` (one salesman, no clusters).

    With ``fixed_dummy_edges=False`` a symmetric open path with a fixed start or end uses the
    asymmetric reductions instead (for solvers that cannot fix edges, e.g. LKH through elkai).

    Symmetric open paths get a dummy node ``n`` at distance 0 from every node, with the edge
    ``(n, start)`` (and ``(n, end)``) fixed.  Asymmetric open paths need no fixed edge: the arcs into
    ``start`` cost 0 (free end), the arcs out of ``end`` cost 0 (free start), a dummy node (both free),
    or ``end`` is merged into ``start`` (both fixed: arcs into the merged node are arcs into ``end``,
    arcs out of it leave ``start``).

    Examples
    --------
    >>> tp = TourProblem([[0, 1, 5], [1, 0, 1], [5, 1, 0]], closed=False, start=2)
    >>> red = reduce_to_closed(tp)
    >>> red.n, red.fixed_edges
    (4, ((3, 2),))
    >>> red.decode([0, 1, 2, 3])
    [2, 1, 0]
    """
    if not tp.is_single_tour:
        raise ValueError("reduce_to_closed applies to one salesman without clusters")
    d = np.asarray(tp.distances, dtype=float)
    n = tp.n
    sym = bool(np.array_equal(d, d.T))
    fixed = tuple(tp.fixed_edges or ())
    start, end = tp.start, tp.end
    if tp.closed:
        first = 0 if start is None else int(start)
        return ClosedReduction(d, sym, fixed, lambda o: _rotate(o, first))
    if sym and (fixed_dummy_edges or (start is None and end is None)):
        m = n + 1
        D = np.zeros((m, m))
        D[:n, :n] = d
        extra = tuple((n, int(v)) for v in (start, end) if v is not None)

        def decode_sym(o, n=n, start=start, end=end):
            o = _rotate(o, n)[1:]  # path between the dummy's two neighbours
            if start is not None and o[0] != start:
                o.reverse()
            elif start is None and end is not None and o[-1] != end:
                o.reverse()
            return o

        return ClosedReduction(D, True, fixed + extra, decode_sym)
    if start is None and end is None:
        D = np.zeros((n + 1, n + 1))
        D[:n, :n] = d
        return ClosedReduction(D, False, fixed, lambda o, n=n: _rotate(o, n)[1:])
    if end is None:
        D = d.copy()
        D[:, start] = 0.0
        return ClosedReduction(D, False, fixed, lambda o, s=int(start): _rotate(o, s))
    if start is None:
        D = d.copy()
        D[end, :] = 0.0
        return ClosedReduction(D, False, fixed, lambda o, e=int(end): _rotate(o, e)[1:] + [e])
    s, e = int(start), int(end)
    keep = np.array([v for v in range(n) if v != e])
    D = d[np.ix_(keep, keep)].copy()
    si = int(np.flatnonzero(keep == s)[0])
    D[:, si] = d[keep, e]  # arcs into the merged node are arcs into `end`
    D[si, si] = 0.0
    if fixed:
        raise ValueError("fixed_edges with both start and end on an asymmetric open path are not supported")

    def decode_merge(o, keep=keep, si=si, e=e):
        return [int(keep[v]) for v in _rotate(o, si)] + [e]

    if D.shape[0] < 2:
        return ClosedReduction(np.zeros((2, 2)), True, (), lambda o, s=s, e=e: [s, e])
    return ClosedReduction(D, False, (), decode_merge)


def to_reduced_order(tp: TourProblem, red: ClosedReduction, order: Sequence[int]) -> list[int]:
    """A closed order of the reduced problem ``red = reduce_to_closed(tp)`` for a feasible order of ``tp``
    (the inverse of ``red.decode``, used to start a local search on the closed tour from a given order).

    Examples
    --------
    >>> tp = TourProblem([[0, 1, 5], [1, 0, 1], [5, 1, 0]], closed=False, start=2)
    >>> red = reduce_to_closed(tp)
    >>> red.decode(to_reduced_order(tp, red, [2, 1, 0]))
    [2, 1, 0]
    """
    o = [int(v) for v in order]
    if tp.closed:
        return o
    n = tp.n
    if red.n == n + 1:
        return o + [n]
    if red.n == n:
        return o
    e = int(tp.end)
    keep = [v for v in range(n) if v != e]
    pos = {v: k for k, v in enumerate(keep)}
    return [pos[v] for v in o if v != e]


def apply(tp: TourProblem, fixed_dummy_edges: bool = True) -> tuple[TourProblem, Callable[[Sequence[int]], list[int]]]:
    """``(closed, invert)``: the closed single-salesman :class:`TourProblem` equivalent to ``tp`` (its
    fixed edges included) and the map from its node orders to node orders of ``tp``.

    Examples
    --------
    >>> tp = TourProblem([[0, 1, 5], [1, 0, 1], [5, 1, 0]], closed=False, start=2)
    >>> closed, invert = apply(tp)
    >>> closed.n, closed.closed, closed.fixed_edges
    (4, True, ((3, 2),))
    >>> invert([0, 1, 2, 3])
    [2, 1, 0]
    """
    red = reduce_to_closed(tp, fixed_dummy_edges=fixed_dummy_edges)
    closed = TourProblem(red.distances, closed=True, fixed_edges=red.fixed_edges or None)
    return closed, red.decode
