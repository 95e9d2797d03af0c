r"""The node–edge model of the covering tour problem and its cuts, used by ``"highs-cover"``; not a
back-end itself.

Columns: ``x_e`` for the edges ``e = (i, j), i < j`` (in HiGHS's column order first), then ``y_v`` for
the nodes.  Base rows: one group row :math:`\sum_{v \in G_k} y_v \ge 1` per group, one degree row
:math:`x(\delta(v)) - 2 y_v = 0` per node; the depot's ``y`` has lower bound 1.

Cuts: the generalised subtour elimination cuts of Fischetti, Salazar & Toth (1997), in node form,

.. math::

    x(\delta(S)) \ge 2\,(y_i + y_j - 1) \quad (i \in S,\ j \notin S),

strengthened where a *cut group* (a group, or the depot as a one-node group) lies entirely on one side:
if some cut group misses ``S`` every tour through ``i \in S`` also visits a node outside, so
:math:`x(\delta(S)) \ge 2 y_i`; if cut groups lie on both sides, :math:`x(\delta(S)) \ge 2`.  With a
depot ``r \notin S`` this is the rooted form :math:`x(\delta(S)) \ge 2 y_i` of the brief.  Every cut
is written on the side ``T`` with fewer inside edges as
:math:`x(E(T)) - y(T) + \sum_t y_t \le -c` (from :math:`x(\delta(T)) = 2 y(T) - 2 x(E(T))`), where
the right-hand side is :math:`2(\sum_t y_t + c)`.

Separation (:meth:`CoveringCutModel.separate`): the connected components of the support graph, and
on a connected support the Gomory–Hu tree of the support graph (Gusfield's algorithm: one maximum
flow per support node, :func:`gomory_hu_cuts`), whose fundamental cuts contain a minimum
``i``–``j`` cut for every pair; checking each with its most violated ``i``, ``j`` separates the
node-form cuts exactly.

References
----------
M. Fischetti, J. J. Salazar González, P. Toth, "A branch-and-cut algorithm for the symmetric
generalized traveling salesman problem", Oper. Res. 45(3), 1997 (§2, generalised subtour cuts).
R. E. Gomory, T. C. Hu, "Multi-terminal network flows", J. SIAM 9(4), 1961; D. Gusfield, "Very simple
methods for all pairs network flow analysis", SIAM J. Comput. 19(1), 1990.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order, connected_components, maximum_flow

from ..forms import CoveringTourProblem
from ..tours.local_search import local_search

__all__ = ["CoveringCutModel", "Cut", "gomory_hu_cuts", "cycles_of", "greedy_covering_tour", "improve_covering_tour"]

#: integer scale of the edge values for scipy's maximum flow (it takes integer capacities)
FLOW_SCALE = 1_000_000


class Cut(tuple):
    """A cut :math:`x(\\delta(S)) \\ge 2(\\sum_{t \\in terms} y_t + c)`: ``(mask of S, terms, c)``."""

    __slots__ = ()

    def __new__(cls, inside: np.ndarray, terms: tuple[int, ...], constant: float):
        return super().__new__(cls, (inside, tuple(int(t) for t in terms), float(constant)))


def gomory_hu_cuts(k: int, u: np.ndarray, v: np.ndarray, w: np.ndarray) -> list[tuple[np.ndarray, float]]:
    """The fundamental cuts of a Gomory–Hu tree of the undirected graph on nodes ``0..k-1`` with
    edges ``u[e]-v[e]`` of weight ``w[e] >= 0``: a list of ``(side mask, cut value)``, one per tree
    edge.  For every node pair ``a, b`` some listed cut is a minimum ``a``–``b`` cut.

    Gusfield's algorithm: ``k - 1`` maximum flows (scipy's, on weights scaled to integers), no
    contraction; the sides are read off the final tree.

    Examples
    --------
    >>> u, v, w = np.array([0, 1, 2, 0]), np.array([1, 2, 3, 3]), np.array([1.0, 3.0, 1.0, 0.5])
    >>> sorted((m.nonzero()[0].tolist(), round(c, 6)) for m, c in gomory_hu_cuts(4, u, v, w))
    [([1, 2, 3], 1.5), ([2, 3], 3.5), ([3], 1.5)]
    """
    if k < 2:
        return []
    cap = np.maximum(np.round(np.asarray(w, dtype=float) * FLOW_SCALE), 0).astype(np.int64)
    rows = np.concatenate([u, v])
    cols = np.concatenate([v, u])
    C = sp.csr_matrix((np.concatenate([cap, cap]).astype(np.int32), (rows, cols)), shape=(k, k))
    C.sum_duplicates()
    C.sort_indices()
    indptr, indices = C.indptr, C.indices
    parent = np.zeros(k, dtype=np.int64)
    value = np.zeros(k)
    for s in range(1, k):
        t = int(parent[s])
        res = maximum_flow(C, s, t)
        flow = res.flow
        if flow.nnz == C.nnz and np.array_equal(flow.indptr, indptr) and np.array_equal(flow.indices, indices):
            open_arc = (C.data - flow.data) > 0  # the residual graph, on C's structure
        else:  # pragma: no cover - scipy returned another structure
            R = (C - flow).tocsr()
            R.sort_indices()
            open_arc = np.zeros(C.nnz, dtype=bool)
            open_arc[:] = (R[C.nonzero()].A.ravel() > 0) if R.nnz else False
        side = _reachable(indptr, indices, open_arc, s, k)
        value[s] = res.flow_value / FLOW_SCALE
        others = np.arange(k) != s
        parent[side & others & (parent == t)] = s
        if side[parent[t]]:
            parent[s], parent[t] = parent[t], s
            value[s], value[t] = value[t], value[s]
    # the fundamental cut of every tree edge (s, parent[s]): the subtree below s (node 0 is the root)
    children: list[list[int]] = [[] for _ in range(k)]
    for s in range(1, k):
        children[int(parent[s])].append(s)
    out = []
    for s in range(1, k):
        side = np.zeros(k, dtype=bool)
        stack = [s]
        while stack:
            a = stack.pop()
            side[a] = True
            stack.extend(children[a])
        out.append((side, float(value[s])))
    return out


def _reachable(indptr: np.ndarray, indices: np.ndarray, open_arc: np.ndarray, s: int, k: int) -> np.ndarray:
    """The nodes reachable from ``s`` over the arcs of a CSR structure where ``open_arc`` is True."""
    seen = np.zeros(k, dtype=bool)
    seen[s] = True
    frontier = np.array([s])
    while frontier.size:
        starts, ends = indptr[frontier], indptr[frontier + 1]
        lens = ends - starts
        pos = np.repeat(ends - np.cumsum(lens), lens) + np.arange(int(lens.sum()))
        nxt = indices[pos[open_arc[pos]]]
        nxt = np.unique(nxt[~seen[nxt]])
        seen[nxt] = True
        frontier = nxt
    return seen


def cycles_of(n: int, i: np.ndarray, j: np.ndarray) -> list[list[int]]:
    """The node sequences of the cycles formed by the edges ``i[e]-j[e]`` (each node of degree 2).

    Examples
    --------
    >>> cycles_of(6, np.array([0, 1, 0, 3, 4, 3]), np.array([1, 2, 2, 4, 5, 5]))
    [[0, 1, 2], [3, 4, 5]]
    """
    nbr: dict[int, list[int]] = {}
    for a, b in zip(np.asarray(i).tolist(), np.asarray(j).tolist()):
        nbr.setdefault(a, []).append(b)
        nbr.setdefault(b, []).append(a)
    seen: set[int] = set()
    out = []
    for start in sorted(nbr):
        if start in seen:
            continue
        cyc, prev, cur = [start], -1, start
        seen.add(start)
        while True:
            nxt = [w for w in nbr[cur] if w != prev and w not in seen]
            if not nxt:
                break
            prev, cur = cur, nxt[0]
            cyc.append(cur)
            seen.add(cur)
        out.append(cyc)
    return out


class CoveringCutModel:
    """The node–edge model of a symmetric :class:`CoveringTourProblem`: columns, base rows, cut rows
    and the separation of the generalised subtour cuts."""

    def __init__(self, cp: CoveringTourProblem):
        self.n = cp.n
        self.d = cp.distances
        self.i, self.j = np.triu_indices(self.n, 1)
        self.L = self.i.size
        self.groups = cp.groups
        self.depot = cp.depot
        self.membership = cp.membership()
        # the cut groups: every group, and the depot as a group of one node
        cut_groups = list(self.groups) + ([np.array([cp.depot])] if cp.depot is not None else [])
        self.cut_membership = np.zeros((self.n, len(cut_groups)), dtype=bool)
        for k, g in enumerate(cut_groups):
            self.cut_membership[g, k] = True

    @property
    def num_cols(self) -> int:
        return self.L + self.n

    def base_lp(self):
        """``(cost, A (csr), row_lower, row_upper, col_lower, col_upper)`` of the base model."""
        n, L, m = self.n, self.L, len(self.groups)
        e = np.arange(L)
        gv, gk = np.nonzero(self.membership)
        rows = [gk, m + self.i, m + self.j, m + np.arange(n)]
        cols = [L + gv, e, e, L + np.arange(n)]
        vals = [np.ones(gv.size), np.ones(L), np.ones(L), -2.0 * np.ones(n)]
        A = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(m + n, L + n))
        lo = np.concatenate([np.ones(m), np.zeros(n)])
        hi = np.concatenate([np.full(m, np.inf), np.zeros(n)])
        cost = np.concatenate([self.d[self.i, self.j], np.zeros(n)])
        col_lo = np.zeros(L + n)
        if self.depot is not None:
            col_lo[L + self.depot] = 1.0
        return cost, A, lo, hi, col_lo, np.ones(L + n)

    def cut_row(self, cut: Cut):
        r"""The row of ``cut`` as ``(columns, values, upper)``: :math:`x(E(T)) - y(T) + \sum_t y_t \le -c`
        on the side ``T`` of ``S`` with fewer inside edges."""
        inside, terms, c = cut
        T = inside if int(inside.sum()) * 2 <= self.n else ~inside
        edges = np.flatnonzero(T[self.i] & T[self.j])
        coef = np.zeros(self.n)
        coef[T] -= 1.0
        np.add.at(coef, np.asarray(terms, dtype=np.int64), 1.0)
        nz = np.flatnonzero(coef)
        cols = np.concatenate([edges, self.L + nz])
        vals = np.concatenate([np.ones(edges.size), coef[nz]])
        return cols, vals, -c

    def strongest_cut(self, inside: np.ndarray, y: np.ndarray) -> Cut:
        """The strongest cut of the family for the node set ``inside`` at the node values ``y``."""
        outside = ~inside
        misses_in = bool((~(self.cut_membership & inside[:, None]).any(axis=0)).any())
        misses_out = bool((~(self.cut_membership & outside[:, None]).any(axis=0)).any())
        if misses_in and misses_out:
            return Cut(inside, (), 1.0)
        yi = np.where(inside, y, -np.inf)
        yo = np.where(outside, y, -np.inf)
        a, b = int(np.argmax(yi)), int(np.argmax(yo))
        if misses_in:
            return Cut(inside, (a,), 0.0)
        if misses_out:
            return Cut(inside, (b,), 0.0)
        return Cut(inside, (a, b), -1.0)

    def cut_violation(self, cut: Cut, x: np.ndarray, y: np.ndarray) -> float:
        """How much ``x(delta(S))`` falls short of the cut's right-hand side (positive: violated)."""
        inside, terms, c = cut
        crossing = inside[self.i] != inside[self.j]
        return 2.0 * (float(y[list(terms)].sum()) + c) - float(x[crossing].sum())

    def separate(self, values: np.ndarray, tol: float = 1e-6, max_cuts: int = 200) -> list[Cut]:
        """Violated cuts at the (fractional or integer) point ``values`` (``x`` then ``y``): the
        components of the support graph when it is disconnected, else the fundamental cuts of its
        Gomory–Hu tree; each set with its strongest cut (:meth:`strongest_cut`), most violated first."""
        x, y = values[: self.L], values[self.L:]
        sup = np.flatnonzero(y > tol)
        if sup.size < 2:
            return []
        pos = np.full(self.n, -1)
        pos[sup] = np.arange(sup.size)
        nz = np.flatnonzero(x > tol)
        nz = nz[(pos[self.i[nz]] >= 0) & (pos[self.j[nz]] >= 0)]
        u, v, w = pos[self.i[nz]], pos[self.j[nz]], x[nz]
        count, labels = connected_components(
            sp.coo_matrix((np.ones(u.size), (u, v)), shape=(sup.size, sup.size)), directed=False)
        if count > 1:
            sides = [labels == c for c in range(count)]
        else:
            sides = [side for side, value in gomory_hu_cuts(sup.size, u, v, w) if value < 2.0 - tol]
        cuts, seen = [], set()
        for side in sides:
            inside = np.zeros(self.n, dtype=bool)
            inside[sup[side]] = True
            key = inside.tobytes()
            if key in seen:
                continue
            seen.add(key)
            cut = self.strongest_cut(inside, y)
            viol = self.cut_violation(cut, x, y)
            if viol > 1e-5:
                cuts.append((viol, cut))
        cuts.sort(key=lambda vc: -vc[0])
        return [c for _, c in cuts[:max_cuts]]

    def violated_links(self, values: np.ndarray, tol: float = 1e-6, max_rows: int = 2000):
        r"""Rows :math:`x_e - y_v \le 0` (an edge used only from a visited node) violated at ``values``,
        most violated first, as ``(columns, values, upper)``."""
        x, y = values[: self.L], values[self.L:]
        rows = []
        for end in (self.i, self.j):
            bad = np.flatnonzero(x > y[end] + tol)
            rows += [(x[e] - y[end[e]], e, int(end[e])) for e in bad]
        rows.sort(key=lambda r: -r[0])
        return [(np.array([e, self.L + v]), np.array([1.0, -1.0]), 0.0) for _, e, v in rows[:max_rows]]

    def group_flow_cuts(self, values: np.ndarray, tol: float = 1e-6, sources: int = 3) -> list[Cut]:
        r"""Cuts :math:`x(\delta(S)) \ge 2` with a cut group ``A`` inside ``S`` and a disjoint one ``B``
        outside, by one maximum flow from ``A`` (contracted) to ``B`` (contracted) per pair: exact for
        the depot (then ``A = {r}``) against every group, and for the ``sources`` smallest groups
        against the others when there is no depot."""
        x = values[: self.L]
        n = self.n
        nz = np.flatnonzero(x > tol)
        cap = np.round(x[nz] * FLOW_SCALE).astype(np.int64)
        big = 4 * FLOW_SCALE
        cm = self.cut_membership
        k = cm.shape[1]
        if self.depot is not None:
            firsts = [k - 1]
        else:
            firsts = [int(a) for a in np.argsort(cm.sum(axis=0), kind="stable")[:sources]]
        s, t = n, n + 1
        # one CSR structure for every pair: the support arcs both ways, source -> v and v -> sink for
        # every node; a pair only rewrites the capacities of its terminal arcs (0 elsewhere)
        nodes = np.arange(n)
        rows = np.concatenate([self.i[nz], self.j[nz], np.full(n, s), nodes])
        cols = np.concatenate([self.j[nz], self.i[nz], nodes, np.full(n, t)])
        C = sp.csr_matrix((np.arange(1, rows.size + 1, dtype=np.float64), (rows, cols)), shape=(n + 2, n + 2))
        slot = np.empty(rows.size, dtype=np.int64)
        slot[C.data.astype(np.int64) - 1] = np.arange(rows.size)
        support = 2 * nz.size
        src_slot, sink_slot = slot[support:support + n], slot[support + n:]
        template = np.zeros(rows.size, dtype=np.int32)
        template[slot[:support]] = np.concatenate([cap, cap])
        cuts, seen = [], set()
        for a in firsts:
            A = cm[:, a]
            for b in range(k):
                B = cm[:, b]
                if b == a or (A & B).any():
                    continue
                data = template.copy()
                data[src_slot[A]] = big
                data[sink_slot[B]] = big
                C.data = data
                res = maximum_flow(C, s, t)
                if res.flow_value >= 2 * FLOW_SCALE * (1 - 1e-5):
                    continue
                R = (C - res.flow).tocsr()  # the residual graph (C holds explicit zeros: no shared structure)
                inside = _reachable(R.indptr, R.indices, R.data > 0, s, n + 2)[:n]
                key = inside.tobytes()
                if key in seen:
                    continue
                seen.add(key)
                cuts.append(Cut(inside, (), 1.0))
        return cuts

    def integer_cycle_cuts(self, cycles: list[list[int]], y: np.ndarray) -> list[Cut]:
        """Cuts that remove an integer point made of several ``cycles``: for each cycle ``C`` and each
        ``i`` in it, the strongest cut of ``S = C`` with ``i`` as its inside node (one row per ``i``
        forbids every closed sub-cycle of ``C`` through ``i``)."""
        cuts = []
        big = max(cycles, key=len)
        for cyc in cycles:
            inside = np.zeros(self.n, dtype=bool)
            inside[cyc] = True
            base = self.strongest_cut(inside, y)
            other = big[0] if cyc is not big else next(c for c in cycles if c is not big)[0]
            for i in cyc[:50]:
                _, terms, c = base
                if len(terms) == 2:
                    terms = (i, other)
                elif len(terms) == 1 and inside[terms[0]]:
                    terms = (i,)
                cuts.append(Cut(inside, terms, c))
        return cuts

    def cycles(self, values: np.ndarray) -> list[list[int]]:
        """The cycles of an integer point."""
        sel = np.flatnonzero(values[: self.L] > 0.5)
        return cycles_of(self.n, self.i[sel], self.j[sel])


# ---------------------------------------------------------------------------------------------------
# The covering heuristic shared by "cover-local" (the whole method) and "highs-cover" (its incumbent and
# the repair of MILP points with subtours).  It lives here, beside the model, because a back-end never
# imports another back-end.


def _insertion_costs(d: np.ndarray, tour: np.ndarray, cand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cheapest insertion of every node of ``cand`` into the closed ``tour``: ``(cost, position)``,
    the node going after ``tour[position]``."""
    if tour.size == 0:
        return np.zeros(cand.size), np.zeros(cand.size, dtype=np.int64)
    a, b = tour, np.roll(tour, -1)
    extra = d[a[None, :], cand[:, None]] + d[cand[:, None], b[None, :]]
    if tour.size > 1:
        extra = extra - d[a, b][None, :]
    pos = np.argmin(extra, axis=1)
    return extra[np.arange(cand.size), pos], pos


def greedy_covering_tour(d: np.ndarray, M: np.ndarray, depot: int | None, rng=None, noise: float = 0.0,
                         start=None) -> list[int]:
    """A covering tour built greedily: from the depot (else a node of the smallest group), insert
    repeatedly the node with the most uncovered groups per added length at its cheapest position.
    With ``rng`` the start node is drawn at random and each score is scaled by a random factor in
    ``[1 - noise, 1 + noise]`` (the restarts of ``"cover-local"``).  ``start``: nodes inserted first
    (each at its cheapest position; the LP-guided tours of ``"highs-cover"``).

    Examples
    --------
    >>> d = np.abs(np.subtract.outer(np.arange(5.0), np.arange(5.0)))
    >>> M = np.zeros((5, 2), bool); M[[1, 4], 0] = True; M[3, 1] = True
    >>> greedy_covering_tour(d, M, depot=0)
    [0, 3, 1]
    """
    n, m = M.shape
    if start is not None and len(start):
        tour = [int(depot)] if depot is not None else []
        for v in start:
            v = int(v)
            if v not in tour:
                if len(tour) < 2:
                    tour.append(v)
                else:
                    _, pos = _insertion_costs(d, np.asarray(tour), np.array([v]))
                    tour.insert(int(pos[0]) + 1, v)
    elif depot is not None:
        tour = [int(depot)]
    elif m:
        smallest = np.flatnonzero(M[:, int(np.argmin(M.sum(axis=0)))])
        if rng is None:
            tour = [int(smallest[np.argmax(M[smallest].sum(axis=1))])]
        else:
            tour = [int(rng.choice(smallest))]
    else:
        return [0]
    counts = M[tour].sum(axis=0)
    tiny = 1e-12 * max(1.0, float(d.max(initial=0.0)))
    in_tour = np.zeros(n, dtype=bool)
    in_tour[tour] = True
    while (counts == 0).any():
        gain = M[:, counts == 0].sum(axis=1)
        cand = np.flatnonzero((gain > 0) & ~in_tour)
        cost, pos = _insertion_costs(d, np.asarray(tour), cand)
        score = gain[cand] / np.maximum(cost, tiny)
        if rng is not None and noise:
            score = score * rng.uniform(1 - noise, 1 + noise, cand.size)
        k = int(np.argmax(score))
        v = int(cand[k])
        tour.insert(int(pos[k]) + 1, v)
        in_tour[v] = True
        counts = counts + M[v]
    return tour


def _drop_redundant(d, M, depot, tour: list[int], tol: float) -> tuple[list[int], bool]:
    """Remove, one at a time, the node whose groups are all covered twice and whose removal shortens
    the tour most (or keeps its length)."""
    changed = False
    while len(tour) > 1:
        t = np.asarray(tour)
        counts = M[t].sum(axis=0)
        ok = ~((M[t] & (counts == 1)[None, :]).any(axis=1))
        if depot is not None:
            ok &= t != depot
        if not ok.any():
            break
        p, q = np.roll(t, 1), np.roll(t, -1)
        gain = d[p, t] + d[t, q] - (d[p, q] if t.size > 2 else 0.0)
        gain = np.where(ok, gain, -np.inf)
        k = int(np.argmax(gain))
        if gain[k] < -tol:
            break
        del tour[k]
        changed = True
    return tour, changed


def _swap_nodes(d, M, depot, tour: list[int], tol: float, deadline=None) -> tuple[list[int], bool]:
    """One sweep of node swaps: replace a tour node by an outside node that covers the groups only it
    covers, at the cheapest position, when the tour gets shorter (first improvement per node)."""
    import time

    n = d.shape[0]
    changed = False
    k = 0
    while k < len(tour) and len(tour) > 1:
        if deadline is not None and time.perf_counter() > deadline:
            break
        v = tour[k]
        if v == depot:
            k += 1
            continue
        t = np.asarray(tour)
        counts = M[t].sum(axis=0)
        uniq = M[v] & (counts == 1)
        in_tour = np.zeros(n, dtype=bool)
        in_tour[t] = True
        cand = np.flatnonzero(~in_tour & M[:, uniq].all(axis=1))
        if cand.size:
            p, q = t[k - 1], t[(k + 1) % t.size]
            removal = d[p, v] + d[v, q] - (d[p, q] if t.size > 2 else 0.0)
            rest = np.delete(t, k)
            cost, pos = _insertion_costs(d, rest, cand)
            j = int(np.argmin(cost))
            if cost[j] < removal - tol:
                rest = rest.tolist()
                rest.insert(int(pos[j]) + 1, int(cand[j]))
                tour = rest
                changed = True
        k += 1
    return tour, changed


def improve_covering_tour(d: np.ndarray, M: np.ndarray, depot: int | None, tour, deadline=None) -> list[int]:
    """Local search on a covering tour until no move shortens it: 2-opt and Or-opt of the order
    (:func:`solvers.tours.local_search`), dropping redundant nodes, swapping a node for an outside
    one that covers its unique groups.  The result is never longer than ``tour`` and covers the same
    groups.

    Examples
    --------
    >>> d = np.abs(np.subtract.outer(np.arange(5.0), np.arange(5.0)))
    >>> M = np.zeros((5, 1), bool); M[[2, 4], 0] = True
    >>> improve_covering_tour(d, M, 0, [0, 4, 3, 2])
    [0, 2]
    """
    import time

    tour = [int(v) for v in tour]
    tol = 1e-9 * max(1.0, float(d.max(initial=0.0)))

    def length(t):
        return float(d[t, np.roll(t, -1)].sum()) if len(t) > 1 else 0.0

    best = length(tour)
    while True:
        if len(tour) >= 4:
            sub = d[np.ix_(tour, tour)]
            order = local_search(sub, list(range(len(tour))), True, deadline)
            cand = [tour[i] for i in order]
            if length(cand) < best - tol:
                tour = cand
        tour, _ = _drop_redundant(d, M, depot, tour, tol)
        if deadline is None or time.perf_counter() < deadline:
            tour, _ = _swap_nodes(d, M, depot, tour, tol, deadline)
        tour, _ = _drop_redundant(d, M, depot, tour, tol)
        now = length(tour)
        if now >= best - tol or (deadline is not None and time.perf_counter() > deadline):
            return tour
        best = now
