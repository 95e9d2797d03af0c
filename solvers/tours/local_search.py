"""Local search on tours: 2-opt, Or-opt and the polish step (one implementation for open and closed
tours: an open one is improved on its closed reduction).

References
----------
.. [1] Croes (1958) (2-opt); Or (1976) (Or-opt).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..forms import TourProblem
from ..reductions.closed_tour import reduce_to_closed, to_reduced_order
from .construction import fixed_edge_penalty

__all__ = ["two_opt", "or_opt", "polish", "local_search"]


def _cost(d: np.ndarray, t: np.ndarray) -> float:
    return float(d[t, np.roll(t, -1)].sum())


def two_opt(d: np.ndarray, order: Sequence[int], *, max_rounds: int = 1000, deadline: float | None = None,
            tol: float = 1e-9) -> list[int]:
    """Improve a closed tour by 2-opt moves until none improves (first improvement per first edge).

    A move removes edges ``(t_i, t_{i+1})`` and ``(t_j, t_{j+1})`` and reverses ``t_{i+1}..t_j``.  Its
    gain is computed for all ``j`` at once, including the change of direction of the reversed segment
    (prefix sums of forward and backward edge lengths), so asymmetric matrices are handled exactly.

    Examples
    --------
    >>> p = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], dtype=float)
    >>> d = np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1))
    >>> two_opt(d, [0, 1, 2, 3])
    [0, 2, 1, 3]
    """
    import time

    d = np.asarray(d, dtype=float)
    t = np.asarray(order, dtype=np.int64).copy()
    n = t.size
    if n < 4:
        return t.tolist()
    sym = bool(np.array_equal(d, d.T))
    for _ in range(max_rounds):
        improved = False
        for i in range(n - 2):
            # pos i edge (t[i], t[i+1]); j in i+2 .. n-1 (edge (t[j], t[j+1 mod n])), skip j = n-1 when i = 0
            a, b = t[i], t[i + 1]
            j = np.arange(i + 2, n if i > 0 else n - 1)
            if j.size == 0:
                continue
            c = t[j]
            e = t[(j + 1) % n]
            delta = d[a, c] + d[b, e] - d[a, b] - d[c, e]
            if not sym:
                fwd = np.concatenate([[0.0], np.cumsum(d[t[:-1], t[1:]])])
                bwd = np.concatenate([[0.0], np.cumsum(d[t[1:], t[:-1]])])
                delta = delta + (bwd[j] - bwd[i + 1]) - (fwd[j] - fwd[i + 1])
            k = int(np.argmin(delta))
            if delta[k] < -tol:
                jj = int(j[k])
                t[i + 1:jj + 1] = t[i + 1:jj + 1][::-1].copy()
                improved = True
            if deadline is not None and (i & 63) == 0 and time.perf_counter() > deadline:
                return t.tolist()
        if not improved:
            break
    return t.tolist()


def or_opt(d: np.ndarray, order: Sequence[int], *, segment_lengths: Sequence[int] = (1, 2, 3),
           max_rounds: int = 1000, deadline: float | None = None, tol: float = 1e-9) -> list[int]:
    """Improve a closed tour by Or-opt moves: move a segment of 1–3 consecutive nodes elsewhere,
    in its own direction or reversed, all insertion points evaluated at once.

    Examples
    --------
    >>> d = np.abs(np.subtract.outer(np.arange(6.0), np.arange(6.0)))
    >>> t = or_opt(d, [0, 3, 1, 2, 4, 5])
    >>> float(d[t, np.roll(t, -1)].sum())
    10.0
    """
    import time

    d = np.asarray(d, dtype=float)
    t = np.asarray(order, dtype=np.int64).copy()
    n = t.size
    if n < 5:
        return t.tolist()
    for _ in range(max_rounds):
        improved = False
        for L in segment_lengths:
            if L > n - 3:
                continue
            i = 0
            while i < n:
                seg = t[(i + np.arange(L)) % n]
                p, q = t[(i - 1) % n], t[(i + L) % n]
                s0, s1 = seg[0], seg[-1]
                internal_f = float(d[seg[:-1], seg[1:]].sum())
                internal_b = float(d[seg[1:], seg[:-1]].sum())
                remove_gain = d[p, s0] + d[s1, q] - d[p, q]
                rest = np.roll(t, -(i + L))[: n - L]  # q ... p
                a, b = rest[:-1], rest[1:]  # insert between a and b
                ins_f = d[a, s0] + d[s1, b] - d[a, b] + internal_f
                ins_b = d[a, s1] + d[s0, b] - d[a, b] + internal_b
                delta_f = ins_f - internal_f - remove_gain
                delta_b = ins_b - internal_f - remove_gain
                kf, kb = int(np.argmin(delta_f)), int(np.argmin(delta_b))
                best, rev, k = (delta_f[kf], False, kf) if delta_f[kf] <= delta_b[kb] else (delta_b[kb], True, kb)
                if best < -tol:
                    piece = seg[::-1] if rev else seg
                    t = np.concatenate([rest[:k + 1], piece, rest[k + 1:]])
                    improved = True
                i += 1
                if deadline is not None and (i & 63) == 0 and time.perf_counter() > deadline:
                    return t.tolist()
        if not improved:
            break
    return t.tolist()


def polish(tp: TourProblem, order: Sequence[int], *, oropt: bool = True, time_limit: float | None = None) -> list[int]:
    """Improve a feasible node order of ``tp`` by 2-opt (and Or-opt) and return the better order.

    Usable as a polish step after any heuristic: the result is never longer than ``order``, and it
    keeps ``tp``'s start, end and fixed edges.

    Examples
    --------
    >>> p = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], dtype=float)
    >>> tp = TourProblem(np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1)))
    >>> tp.length(polish(tp, [0, 1, 2, 3])) < tp.length([0, 1, 2, 3])
    True
    """
    import time

    red = reduce_to_closed(tp)
    deadline = None if time_limit is None else time.perf_counter() + time_limit
    closed = to_reduced_order(tp, red, order)
    d = fixed_edge_penalty(red.distances, red.fixed_edges, red.symmetric)
    t = local_search(d, closed, oropt, deadline)
    out = red.decode(t)
    return out if tp.length(out) <= tp.length(order) and not tp.violations(out) else [int(v) for v in order]


def local_search(d, t, oropt, deadline):
    """2-opt, then Or-opt, repeated while the closed tour ``t`` on matrix ``d`` gets shorter (or until
    ``deadline``, a ``time.perf_counter()`` value); the shared loop of ``polish`` and the ``2opt`` /
    ``oropt`` back-ends."""
    import time

    best = _cost(d, np.asarray(t))
    while True:
        t = two_opt(d, t, deadline=deadline)
        if oropt:
            t = or_opt(d, t, deadline=deadline)
        c = _cost(d, np.asarray(t))
        if c >= best - 1e-9 or not oropt or (deadline is not None and time.perf_counter() > deadline):
            return t
        best = c
