"""Comb separation for the symmetric TSP in node-set form, and fast subtour cuts from tour segments.

A comb is a handle ``H`` and an odd number :math:`t \\ge 3` of pairwise disjoint teeth ``T_i``, each
meeting ``H`` and its complement; every tour satisfies

.. math::

    x(E(H)) + \\sum_i x(E(T_i)) \\le |H| + \\sum_i (|T_i| - 1) - (t + 1)/2 ,

equivalently :math:`x(\\delta(H)) + \\sum_i x(\\delta(T_i)) \\ge 3t + 1` (Chvátal; Grötschel & Padberg).
:func:`violated_combs` takes handles from the components of the fractional support (several
thresholds, after the ``x_e = 1`` paths) and picks teeth greedily from a family of nearly tight
sets (:func:`tooth_candidates`: 1-paths, edges with :math:`x_e > 1/2`, segments of a good tour with
:math:`x(\\delta(T)) < 3`), lightest first, disjoint, odd count.  :func:`segment_cuts` returns the
segments of a tour order whose subtour constraint is violated (all segments at once from 2-D prefix
sums).  Every cut is ``(sets, rhs)``: the row :math:`\\sum_S x(E(S)) \\le` ``rhs``.

References
----------
.. [1] Grötschel, Padberg (1979), "On the symmetric travelling salesman problem I–II", Math.
   Programming 16 (comb inequalities).
.. [2] Applegate, Bixby, Chvátal, Cook (2006), *The Traveling Salesman Problem: A Computational
   Study*, ch. 6–7 (segment cuts, comb heuristics from tight sets).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .cuts import edge_components, threshold_handles

__all__ = ["set_lhs", "segment_values", "segment_cuts", "segment_handles", "tooth_candidates", "violated_combs"]


def set_lhs(sets, n, u, v, x) -> float:
    """:math:`\\sum_S x(E(S))` for node index arrays ``sets`` at ``x`` on edges ``u``-``v``."""
    total = 0.0
    for s in sets:
        m = np.zeros(n, dtype=bool)
        m[s] = True
        total += float(x[m[u] & m[v]].sum())
    return total


def segment_values(order, u, v, x, max_len=None):
    """``(starts, lengths, cut)``: :math:`x(\\delta(S))` of every segment ``S`` of the closed ``order``
    (consecutive positions, no wrap-around) with ``2 <= |S| <= max_len``.

    Examples
    --------
    >>> u, v = np.array([0, 1, 2, 3, 4, 5]), np.array([1, 2, 0, 4, 5, 3])
    >>> s, L, c = segment_values([0, 1, 2, 3, 4, 5], u, v, np.ones(6), max_len=3)
    >>> float(c[(s == 0) & (L == 3)][0])
    0.0
    """
    order = np.asarray(order)
    n = order.size
    max_len = n // 2 if max_len is None else min(max_len, n - 1)
    pos = np.empty(n, dtype=np.int64)
    pos[order] = np.arange(n)
    sup = x > 1e-9
    p, q = pos[u[sup]], pos[v[sup]]
    W = sp.coo_matrix((x[sup], (np.minimum(p, q), np.maximum(p, q))), shape=(n, n)).toarray()
    P = np.zeros((n + 1, n + 1))
    P[1:, 1:] = W.cumsum(0).cumsum(1)
    starts, lengths = [], []
    for L in range(2, max_len + 1):
        i = np.arange(0, n - L + 1)
        starts.append(i)
        lengths.append(np.full(i.size, L))
    starts, lengths = np.concatenate(starts), np.concatenate(lengths)
    j = starts + lengths  # exclusive end
    inner = P[j, j] - P[starts, j] - P[j, starts] + P[starts, starts]  # x(E(S)), pairs p <= q inside
    return starts, lengths, 2.0 * lengths - 2.0 * inner


def segment_cuts(order, u, v, x, tol=1e-6, limit=200, seg=None):
    """Subtour cuts ``(sets, rhs)`` of the segments of ``order`` with :math:`x(\\delta(S)) < 2`,
    the most violated first, pairwise not nested (a greedy pick); ``seg``: the output of
    :func:`segment_values` when already computed."""
    order = np.asarray(order)
    s, L, c = segment_values(order, u, v, x) if seg is None else seg
    bad = np.flatnonzero(c < 2.0 - tol)
    bad = bad[np.argsort(c[bad], kind="stable")]
    out, used = [], np.zeros(order.size, dtype=bool)
    for k in bad.tolist():
        seg = order[s[k]: s[k] + L[k]]
        if used[s[k]: s[k] + L[k]].all():
            continue
        used[s[k]: s[k] + L[k]] = True
        out.append(([seg], L[k] - 1))
        if len(out) >= limit:
            break
    return out


def tooth_candidates(n, u, v, x, order=None, max_len=12, tol=1e-6, seg=None):
    """Nearly tight sets for teeth: ``(list of node arrays, x(delta(T)) per set)`` with
    :math:`x(\\delta(T)) < 3`: the ``x_e = 1`` paths, the edges with :math:`x_e > 1/2`, and the
    segments of ``order`` (when given) of at most ``max_len`` nodes."""
    sets, vals = [], []
    one = x > 1 - tol
    cnt, lab = edge_components(n, u[one], v[one])
    size = np.bincount(lab, minlength=cnt)
    deg_cut = _cut_values(n, u, v, x, lab, cnt)
    for c in np.flatnonzero((size >= 2) & (deg_cut < 3 - tol)):
        sets.append(np.flatnonzero(lab == c))
        vals.append(float(deg_cut[c]))
    half = np.flatnonzero(x > 0.5 + tol)
    for e in half.tolist():
        sets.append(np.array([u[e], v[e]]))
        vals.append(4.0 - 2.0 * float(x[e]))
    if order is not None:
        order = np.asarray(order)
        s, L, c = segment_values(order, u, v, x, max_len=max_len) if seg is None else seg
        for k in np.flatnonzero((c < 3 - tol) & (L >= 3) & (L <= max_len)).tolist():
            sets.append(order[s[k]: s[k] + L[k]])
            vals.append(float(c[k]))
    return sets, np.asarray(vals)


def _repaired(H, Tm, tsize, teeth_vals, n, rounds=3):
    """Handles grown from ``H``: nodes outside ``H`` shared by two tight teeth join it (Padberg & Hong's
    repair of teeth meeting outside the handle), ``rounds`` times."""
    out = []
    H = H.copy()
    for _ in range(rounds):
        inter = Tm @ H.astype(float)
        ok = np.flatnonzero((inter > 0) & (inter < tsize) & (teeth_vals < 2.5))
        if ok.size < 2:
            break
        outside = (Tm[ok].tocoo().col).astype(np.int64)
        outside = outside[~H[outside]]
        cnt = np.bincount(outside, minlength=n)
        add = cnt >= 2
        if not add.any():
            break
        H = H | add
        out.append(H.copy())
    return out


def _cut_values(n, u, v, x, lab, cnt):
    """:math:`x(\\delta(C))` of each class ``C`` of the labelling ``lab``."""
    a, b = lab[u], lab[v]
    cross = a != b
    out = np.zeros(cnt)
    np.add.at(out, a[cross], x[cross])
    np.add.at(out, b[cross], x[cross])
    return out


def segment_handles(order, u, v, x, max_cut=4.5, limit=400, seg=None):
    """Handles for :func:`violated_combs`: the segments of ``order`` (3 to n/2 nodes) with the smallest
    :math:`x(\delta(S)) <` ``max_cut``, as boolean masks."""
    order = np.asarray(order)
    s, L, c = segment_values(order, u, v, x) if seg is None else seg
    ok = np.flatnonzero((c < max_cut) & (L >= 3))
    ok = ok[np.argsort(c[ok], kind="stable")][:limit]
    out = []
    for k in ok.tolist():
        m = np.zeros(order.size, dtype=bool)
        m[order[s[k]: s[k] + L[k]]] = True
        out.append(m)
    return out


def violated_combs(n, u, v, x, teeth_sets, teeth_vals, tol=1e-6, thresholds=(1e-6, 0.1, 0.25, 0.4),
                   limit=100, handles=(), max_teeth=2000, repair=True):
    r"""Violated combs ``(sets, rhs)``: handles from the components of
    :math:`\{e : \varepsilon < x_e < 1 - \varepsilon\}` (each threshold), teeth picked greedily from
    ``teeth_sets`` by increasing :math:`x(\delta(T))`, pairwise disjoint, meeting the handle and its
    complement, then made odd (the weakest dropped or the next one added, whichever is better).

    Examples
    --------
    >>> # two triangles at x = 1/2 joined by three edges at x = 1: the blossom with handle {3,4,5}
    >>> u = np.array([0, 1, 0, 3, 4, 3, 0, 1, 2]); v = np.array([1, 2, 2, 4, 5, 5, 3, 4, 5])
    >>> x = np.array([.5] * 6 + [1.0] * 3)
    >>> T, val = tooth_candidates(6, u, v, x)
    >>> [([s.tolist() for s in sets], rhs) for sets, rhs in violated_combs(6, u, v, x, T, val)][:1]
    [([[3, 4, 5], [0, 3], [1, 4], [2, 5]], 4)]
    """
    if not len(teeth_sets):
        return []
    rows = np.repeat(np.arange(len(teeth_sets)), [len(s) for s in teeth_sets])
    Tm = sp.csr_matrix((np.ones(rows.size), (rows, np.concatenate(teeth_sets))), shape=(len(teeth_sets), n))
    tsize = np.asarray(Tm.sum(axis=1)).ravel()
    as_lists: dict = {}  # tooth index -> its nodes as a list, made when a handle first meets the tooth
    sup = x > tol
    us, vs, xs = u[sup], v[sup], x[sup]
    out, seen = [], set()
    cands = threshold_handles(n, us, vs, xs, thresholds, 3)
    queue = [(H, False) for H in handles] + [(H, repair) for H in cands]
    while queue:
        H, fix = queue.pop()
        key = H.tobytes()
        if key in seen or 2 * H.sum() > n:
            continue
        seen.add(key)
        if fix:  # the fractional components only, not their repairs or the segment handles
            queue.extend((G, False) for G in _repaired(H, Tm, tsize, teeth_vals, n))
        hu, hv = H[us], H[vs]
        h_cut = float(xs[hu != hv].sum())
        inter = Tm @ H.astype(float)
        ok = np.flatnonzero((inter > 0) & (inter < tsize))
        ok = ok[np.argsort(teeth_vals[ok], kind="stable")]
        used: set = set()
        teeth = []
        for k in ok[:max_teeth].tolist():  # every disjoint tooth with x(delta(T)) < 3 adds to the violation
            s = as_lists.get(k)
            if s is None:
                s = as_lists[k] = np.asarray(teeth_sets[k]).tolist()
            if used.isdisjoint(s):
                teeth.append(k)
                used.update(s)
        if len(teeth) % 2 == 0 and teeth:
            teeth.pop()  # the weakest: the sets come lightest first
        t = len(teeth)
        if t < 3:
            continue
        lhs_delta = h_cut + float(teeth_vals[teeth].sum())
        if lhs_delta < 3 * t + 1 - tol:
            sets = [np.flatnonzero(H)] + [np.asarray(teeth_sets[k]) for k in teeth]
            rhs = int(H.sum()) + int(sum(len(teeth_sets[k]) - 1 for k in teeth)) - (t + 1) // 2
            out.append((sets, rhs))
            if len(out) >= limit:
                return out
    return out
