"""Shared tour machinery: open-path reduction, tour extraction, subtour separation, 2-opt, Or-opt.

Every tour back-end (``"highs-bc"``, ``"mtz"``, ``"lkh"``, ``"ortools"``, ``"2opt"``, ``"oropt"``)
and every tour-building model uses these pieces, so each is written once:

* :func:`reduce_to_closed` turns an open path, a fixed start or a fixed end into a closed tour on a
  (possibly) different matrix, plus fixed edges, and back (a dummy node for symmetric matrices; zero
  return arcs or the contraction of ``end`` into ``start`` for asymmetric ones);
* :func:`tour_from_edges` / :func:`edge_components` extract a tour or its subtours from an edge set;
* :func:`violated_subtours` separates subtour-elimination constraints: connected components of the
  support graph, and on a connected fractional point the phase cuts of Stoer–Wagner's minimum-cut
  algorithm (Padberg & Rinaldi's shrinking of ``x_e = 1`` edges first);
* :func:`violated_blossoms` separates blossom inequalities (Padberg & Hong's odd-component heuristic),
  :func:`violated_blossoms_by_threshold` with Grötschel & Holland's thresholds and best teeth;
* :func:`nearest_neighbour_tour`, :func:`two_opt`, :func:`or_opt` and :func:`polish` are the local
  search (numpy-vectorised over the second move index, valid for asymmetric matrices);
* :func:`tour_problem_to_mtz` is the Miller–Tucker–Zemlin MILP of a :class:`TourProblem`, for the
  generic MILP back-ends;
* :func:`integer_matrix` scales a float matrix to integers for solvers that round (LKH, OR-Tools).

References
----------
.. [1] Dantzig, Fulkerson, Johnson (1954), "Solution of a large-scale traveling-salesman problem".
.. [2] Padberg, Rinaldi (1991), "A branch-and-cut algorithm for the resolution of large-scale
   symmetric traveling salesman problems", SIAM Review 33(1) (shrinking, min-cut separation).
.. [3] Stoer, Wagner (1997), "A simple min-cut algorithm", J. ACM 44(4).
.. [4] Miller, Tucker, Zemlin (1960), "Integer programming formulation of traveling salesman problems".
.. [5] Croes (1958) (2-opt); Or (1976) (Or-opt).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .forms import LinearProgram
from .tour import TourProblem

__all__ = ["ClosedReduction", "reduce_to_closed", "tour_from_edges", "edge_components", "violated_subtours",
           "violated_blossoms", "violated_blossoms_by_threshold",
           "stoer_wagner_phase_cuts", "nearest_neighbour_tour", "two_opt", "or_opt", "polish",
           "tour_problem_to_mtz", "integer_matrix", "fixed_edge_penalty", "tour_edges"]


# ----------------------------------------------------------------------------- reduction to closed tours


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


# ----------------------------------------------------------------------------- tours from edges


def tour_edges(order: Sequence[int]) -> np.ndarray:
    """The ``(n, 2)`` array of consecutive pairs of a closed order (last back to first)."""
    o = np.asarray(order, dtype=np.int64)
    return np.column_stack([o, np.roll(o, -1)])


def edge_components(n: int, u: np.ndarray, v: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components ``(count, label per node)`` of the undirected graph with edges ``u[k]-v[k]``."""
    g = sp.coo_matrix((np.ones(len(u)), (np.asarray(u), np.asarray(v))), shape=(n, n))
    return connected_components(g, directed=False)


def tour_from_edges(n: int, u: Sequence[int], v: Sequence[int]) -> list[int] | None:
    """The closed order of nodes ``0..n-1`` when edges ``u[k]-v[k]`` form one Hamiltonian cycle, else None.

    Examples
    --------
    >>> tour_from_edges(4, [0, 2, 1, 3], [1, 3, 2, 0])
    [0, 1, 2, 3]
    >>> tour_from_edges(4, [0, 1, 2, 3], [1, 0, 3, 2]) is None
    True
    """
    u = np.asarray(u, dtype=np.int64)
    v = np.asarray(v, dtype=np.int64)
    if len(u) != n or n < 2:
        return None
    if n == 2:
        return [0, 1] if sorted([*u, *v]) == [0, 0, 1, 1] else None
    deg = np.bincount(np.concatenate([u, v]), minlength=n)
    if (deg != 2).any():
        return None
    nbr = [[] for _ in range(n)]
    for a, b in zip(u.tolist(), v.tolist()):
        nbr[a].append(b)
        nbr[b].append(a)
    order = [0]
    prev, cur = -1, 0
    for _ in range(n - 1):
        a, b = nbr[cur]
        nxt = b if a == prev else a
        prev, cur = cur, nxt
        if cur == 0:
            return None
        order.append(cur)
    return order if 0 in nbr[cur] else None


# ----------------------------------------------------------------------------- subtour separation


def stoer_wagner_phase_cuts(W: np.ndarray, threshold: float) -> list[np.ndarray]:
    """Every "cut of the phase" of Stoer–Wagner with weight below ``threshold``, as boolean node masks.

    ``W`` is a dense symmetric non-negative weight matrix.  Each phase of Stoer & Wagner's algorithm
    [3]_ yields a cut (the last-added merged vertex against the rest); the global minimum cut is the
    lightest of them.  Returning all light ones gives many violated subtour constraints per round.
    Each phase is one maximum-adjacency ordering, vectorised over the remaining vertices.
    """
    W = np.array(W, dtype=float)
    k = W.shape[0]
    members = np.eye(k, dtype=bool)
    active = np.ones(k, dtype=bool)
    cuts: list[np.ndarray] = []
    seen: set[bytes] = set()
    for _ in range(k - 1):
        idx = np.flatnonzero(active)
        a = idx[0]
        key = W[a].copy()
        inset = ~active.copy()
        inset[a] = True
        key[inset] = -np.inf
        prev = a
        last = a
        for _step in range(len(idx) - 1):
            v = int(np.argmax(key))
            prev, last = last, v
            cut_value = key[v]
            inset[v] = True
            key += W[v]
            key[inset] = -np.inf
        s, t = prev, last
        if cut_value < threshold:
            mask = members[t].copy()
            if mask.sum() * 2 > k:
                mask = ~mask
            b = mask.tobytes()
            if b not in seen:
                seen.add(b)
                cuts.append(mask)
        W[s] += W[t]
        W[:, s] += W[:, t]
        W[s, s] = 0.0
        W[t] = 0.0
        W[:, t] = 0.0
        members[s] |= members[t]
        active[t] = False
    return cuts


def violated_subtours(n: int, u: np.ndarray, v: np.ndarray, x: np.ndarray, tol: float = 1e-6,
                      max_cuts: int = 200) -> list[np.ndarray]:
    """Node sets ``S`` whose subtour constraint :math:`x(\\delta(S)) \\ge 2` is violated at ``x``.

    First the connected components of the support graph (each violates its constraint with
    :math:`x(\\delta(S)) = 0`); when the support is connected, edges with ``x_e = 1`` are shrunk
    (Padberg & Rinaldi [2]_) and the light phase cuts of Stoer–Wagner on the shrunk graph are
    returned.  Each set is given as a boolean mask over the nodes, the smaller side of its cut.

    Examples
    --------
    >>> u, v = np.array([0, 1, 2, 3, 4, 5]), np.array([1, 2, 0, 4, 5, 3])
    >>> [m.nonzero()[0].tolist() for m in violated_subtours(6, u, v, np.ones(6))]
    [[0, 1, 2], [3, 4, 5]]
    """
    x = np.asarray(x, dtype=float)
    sup = x > tol
    count, labels = edge_components(n, u[sup], v[sup])
    if count > 1:
        masks = [labels == c for c in range(count)]
        masks = [m if 2 * m.sum() <= n else ~m for m in masks]
        return masks[:max_cuts]
    one = x > 1 - tol
    cnt1, lab1 = edge_components(n, u[one], v[one])
    W = np.zeros((cnt1, cnt1))
    a, b = lab1[u[sup]], lab1[v[sup]]
    keep = a != b
    np.add.at(W, (a[keep], b[keep]), x[sup][keep])
    W = W + W.T
    if cnt1 < 2:
        return []
    out = []
    for mask in stoer_wagner_phase_cuts(W, 2.0 - tol):
        node_mask = mask[lab1]
        if 2 * node_mask.sum() > n:
            node_mask = ~node_mask
        out.append(node_mask)
        if len(out) >= max_cuts:
            break
    return out


def violated_blossoms(n: int, u: np.ndarray, v: np.ndarray, x: np.ndarray, tol: float = 1e-6):
    r"""Violated blossom (2-matching comb) inequalities at ``x``, by Padberg & Hong's heuristic.

    Handles are the connected components ``H`` of the fractional edges (:math:`0 < x_e < 1`); teeth
    are the edges with :math:`x_e = 1` leaving ``H``.  With an odd number :math:`t \ge 3` of teeth
    (disjoint), the blossom :math:`x(E(H)) + \sum_i x(T_i) \le |H| + (t - 1)/2` holds for every tour;
    it is returned when ``x`` violates it.

    Returns
    -------
    list of (ndarray of bool, ndarray of int, int)
        ``(handle mask over nodes, teeth edge indices, right-hand side)`` per violated inequality.

    Examples
    --------
    >>> # two triangles {0,1,2}, {3,4,5} at x = 1/2 joined by three edges at x = 1 (Petersen-like point)
    >>> u = np.array([0, 1, 0, 3, 4, 3, 0, 1, 2])
    >>> v = np.array([1, 2, 2, 4, 5, 5, 3, 4, 5])
    >>> x = np.array([.5, .5, .5, .5, .5, .5, 1, 1, 1])
    >>> [(np.flatnonzero(h).tolist(), t.tolist(), r) for h, t, r in violated_blossoms(6, u, v, x)]
    [([0, 1, 2], [6, 7, 8], 4), ([3, 4, 5], [6, 7, 8], 4)]
    """
    x = np.asarray(x, dtype=float)
    frac = (x > tol) & (x < 1 - tol)
    if not frac.any():
        return []
    count, labels = edge_components(n, u[frac], v[frac])
    size = np.bincount(labels, minlength=count)
    touched = np.zeros(n, dtype=bool)
    touched[u[frac]] = True
    touched[v[frac]] = True
    one = np.flatnonzero(x >= 1 - tol)
    out = []
    for c in np.unique(labels[touched]):
        if size[c] < 2:
            continue
        H = labels == c
        teeth = one[H[u[one]] != H[v[one]]]
        t = teeth.size
        if t < 3 or t % 2 == 0:
            continue
        outside = np.where(H[u[teeth]], v[teeth], u[teeth])
        if np.unique(outside).size != t:
            continue
        inside = np.flatnonzero(H[u] & H[v])
        lhs = x[inside].sum() + x[teeth].sum()
        rhs = int(H.sum()) + (t - 1) // 2
        if lhs > rhs + tol:
            out.append((H, teeth, rhs))
    return out


def violated_blossoms_by_threshold(n: int, u: np.ndarray, v: np.ndarray, x: np.ndarray, tol: float = 1e-6,
                                   thresholds: Sequence[float] = (1e-6, 0.1, 0.2, 0.3, 0.4)):
    r"""Violated blossom inequalities by Grötschel & Holland's threshold heuristic, with the best
    teeth of each handle.

    For each threshold :math:`\varepsilon`, the handles are the connected components ``H`` of the
    edges with :math:`\varepsilon < x_e < 1 - \varepsilon`.  For a handle, the blossom
    :math:`x(E(H)) + \sum_i x(T_i) \le |H| + (t - 1)/2` is violated iff
    :math:`\sum_i (x(T_i) - 1/2) > |H| - x(E(H)) - 1/2`, so the teeth are picked greedily among
    the edges leaving ``H`` by decreasing :math:`x_e > 1/2`, pairwise disjoint; an even count is
    made odd by dropping the weakest tooth or adding the best remaining one, whichever is better.
    Every returned inequality is valid for every tour (any odd number :math:`t \ge 3` of disjoint
    edges leaving ``H``) and violated at ``x`` by more than ``tol``; it complements
    :func:`violated_blossoms` (which takes only the :math:`x_e = 1` edges as teeth).

    Returns
    -------
    list of (ndarray of bool, ndarray of int, int)
        ``(handle mask over nodes, teeth edge indices, right-hand side)``, as :func:`violated_blossoms`.

    References
    ----------
    .. [1] Grötschel, Holland (1991), "Solution of large-scale symmetric travelling salesman
       problems", Math. Programming 51, 141–202 (the threshold heuristic for 2-matching inequalities).
    .. [2] Padberg, Rinaldi (1991), SIAM Review 33(1) (blossom separation).

    Examples
    --------
    >>> # teeth at 0.9, not 1: Padberg & Hong's heuristic sees one handle with no teeth, the
    >>> # threshold 0.1 splits it into the two triangles
    >>> edges = np.array([(0, 1), (1, 2), (0, 2), (3, 4), (4, 5), (3, 5), (0, 3), (1, 4), (2, 5)])
    >>> x = np.array([.55] * 6 + [.9] * 3)
    >>> violated_blossoms(6, edges[:, 0], edges[:, 1], x)
    []
    >>> [(np.flatnonzero(h).tolist(), t.tolist(), r)
    ...  for h, t, r in violated_blossoms_by_threshold(6, edges[:, 0], edges[:, 1], x)]
    [([0, 1, 2], [6, 7, 8], 4), ([3, 4, 5], [6, 7, 8], 4)]
    """
    x = np.asarray(x, dtype=float)
    sup = np.flatnonzero(x > tol)
    us, vs, xs = u[sup], v[sup], x[sup]
    out, seen = [], set()
    for eps in thresholds:
        frac = (xs > eps) & (xs < 1 - eps)
        if not frac.any():
            continue
        count, labels = edge_components(n, us[frac], vs[frac])
        touched = np.zeros(n, dtype=bool)
        touched[us[frac]] = True
        touched[vs[frac]] = True
        for c in np.unique(labels[touched]):
            H = labels == c
            hsize = int(H.sum())
            if hsize < 2:
                continue
            key = H.tobytes()
            if key in seen:
                continue
            seen.add(key)
            hu, hv = H[us], H[vs]
            inside_x = float(xs[hu & hv].sum())
            cross = np.flatnonzero(hu != hv)
            cross = cross[np.argsort(-xs[cross], kind="stable")]
            used = set()
            teeth, rest = [], []
            for e in cross.tolist():
                a, b = int(us[e]), int(vs[e])
                if a in used or b in used:
                    continue
                if xs[e] > 0.5:
                    teeth.append(e)
                    used.update((a, b))
                else:
                    rest.append(e)
                    break  # the best remaining disjoint edge: candidates come sorted by x
            if len(teeth) % 2 == 0:
                drop_gain = -(xs[teeth[-1]] - 0.5) if teeth else -np.inf
                add_gain = xs[rest[0]] - 0.5 if rest else -np.inf
                if not teeth and not rest:
                    continue
                if add_gain >= drop_gain and rest:
                    teeth.append(rest[0])
                else:
                    teeth.pop()
            t = len(teeth)
            if t < 3:
                continue
            lhs = inside_x + float(xs[teeth].sum())
            rhs = hsize + (t - 1) // 2
            if lhs > rhs + tol:
                out.append((H, sup[np.array(teeth)], rhs))
    return out


# ----------------------------------------------------------------------------- local search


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
    closed = _to_reduced_order(tp, red, order)
    d = fixed_edge_penalty(red.distances, red.fixed_edges, red.symmetric)
    t = _local_search(d, closed, oropt, deadline)
    out = red.decode(t)
    return out if tp.length(out) <= tp.length(order) and not tp.violations(out) else [int(v) for v in order]


def _local_search(d, t, oropt, deadline):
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


def _to_reduced_order(tp: TourProblem, red: ClosedReduction, order: Sequence[int]) -> list[int]:
    """A closed order of the reduced problem for a feasible order of ``tp``."""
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


# ----------------------------------------------------------------------------- MTZ MILP


def tour_problem_to_mtz(tp: TourProblem) -> tuple[LinearProgram, Callable[[np.ndarray], list[int]]]:
    r"""The Miller–Tucker–Zemlin MILP of a single-salesman :class:`TourProblem` and its decoder.

    On the closed reduction (matrix :math:`d`, :math:`m` nodes) with arcs :math:`x_{ij} \in \{0,1\}`
    and orders :math:`1 \le u_i \le m-1` (:math:`i \ne 0`):

    .. math::

        \min \sum_{i \ne j} d_{ij} x_{ij}\quad\text{s.t.}\quad \sum_j x_{ij} = \sum_j x_{ji} = 1,\quad
        u_i - u_j + (m-1)\, x_{ij} \le m - 2 \quad (i, j \ne 0),

    and :math:`x_{ab} + x_{ba} = 1` (symmetric) or :math:`x_{ab} = 1` for a fixed edge.  Columns are
    the blocks ``x`` (row-major over the off-diagonal pairs) and ``u``.  Weak but exact: use it to
    cross-check on small ``n`` (or through ``solve(tp, "mtz:<LP back-end>")``).

    Examples
    --------
    >>> tp = TourProblem([[0, 1, 2], [1, 0, 1], [2, 1, 0]])
    >>> lp, decode = tour_problem_to_mtz(tp)
    >>> lp.num_cols, lp.num_rows
    (8, 8)
    """
    red = reduce_to_closed(tp)
    D = red.distances
    m = red.n
    ii, jj = np.nonzero(~np.eye(m, dtype=bool))
    na = ii.size
    nu = m - 1
    cols = na + nu
    rows = []
    # out-degree and in-degree rows
    A_out = sp.csr_matrix((np.ones(na), (ii, np.arange(na))), shape=(m, cols))
    A_in = sp.csr_matrix((np.ones(na), (jj, np.arange(na))), shape=(m, cols))
    rows += [A_out, A_in]
    lo = [np.ones(m), np.ones(m)]
    hi = [np.ones(m), np.ones(m)]
    # MTZ rows for arcs between non-zero nodes: u_i - u_j + (m-1) x_ij <= m-2
    sel = np.flatnonzero((ii != 0) & (jj != 0))
    k = sel.size
    if k:
        r = np.arange(k)
        data = np.concatenate([np.ones(k), -np.ones(k), np.full(k, m - 1.0)])
        rr = np.concatenate([r, r, r])
        cc = np.concatenate([na + ii[sel] - 1, na + jj[sel] - 1, sel])
        rows.append(sp.csr_matrix((data, (rr, cc)), shape=(k, cols)))
        lo.append(np.full(k, -np.inf))
        hi.append(np.full(k, m - 2.0))
    arc_index = -np.ones((m, m), dtype=np.int64)
    arc_index[ii, jj] = np.arange(na)
    for a, b in red.fixed_edges:
        row = np.zeros(cols)
        row[arc_index[a, b]] = 1.0
        if red.symmetric:
            row[arc_index[b, a]] = 1.0
        rows.append(sp.csr_matrix(row))
        lo.append(np.ones(1))
        hi.append(np.ones(1))
    A = sp.vstack(rows, format="csr")
    c = np.concatenate([D[ii, jj], np.zeros(nu)])
    col_lower = np.concatenate([np.zeros(na), np.ones(nu)])
    col_upper = np.concatenate([np.ones(na), np.full(nu, max(m - 1.0, 1.0))])
    integ = np.concatenate([np.ones(na, dtype=bool), np.zeros(nu, dtype=bool)])
    lp = LinearProgram(c=c, A=A, row_lower=np.concatenate(lo), row_upper=np.concatenate(hi), col_lower=col_lower,
                       col_upper=col_upper, integrality=integ, col_blocks={"x": slice(0, na), "u": slice(na, cols)},
                       row_blocks={"out": slice(0, m), "in": slice(m, 2 * m)})

    def decode(x: np.ndarray) -> list[int]:
        xa = np.asarray(x, dtype=float)[:na] > 0.5
        succ = np.full(m, -1, dtype=np.int64)
        succ[ii[xa]] = jj[xa]
        order = [0]
        for _ in range(m - 1):
            order.append(int(succ[order[-1]]))
        return red.decode(order)

    return lp, decode


# ----------------------------------------------------------------------------- integer scaling


def integer_matrix(d: np.ndarray, max_value: float = 1e7) -> tuple[np.ndarray, float]:
    """``(D, scale)`` with ``D = round(d * scale)`` an int64 matrix whose largest entry is at most
    ``max_value``; an integral ``d`` within range is returned unscaled (``scale = 1``), so nothing is
    lost.  LKH multiplies costs by its ``PRECISION`` (100) in 32-bit integers, hence the default.

    Examples
    --------
    >>> D, s = integer_matrix(np.array([[0, 1.5], [1.5, 0]]))
    >>> int(D[0, 1]), s
    (10000000, 6666666.666666667)
    """
    d = np.asarray(d, dtype=float)
    top = float(np.abs(d).max()) if d.size else 0.0
    if np.array_equal(d, np.round(d)) and top <= max_value:
        return d.astype(np.int64), 1.0
    scale = max_value / top if top > 0 else 1.0
    return np.rint(d * scale).astype(np.int64), scale
