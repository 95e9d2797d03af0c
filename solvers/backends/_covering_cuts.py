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

__all__ = ["CoveringCutModel", "CoveringLP", "Cut", "gomory_hu_cuts", "cycles_of", "nearest_neighbour_edges", "edge_index"]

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
            side = _reachable(indptr, indices, (C.data - flow.data) > 0, s, k)  # residual on C's structure
        else:  # pragma: no cover - scipy returned another structure
            R = (C - flow).tocsr()
            side = _reachable(R.indptr, R.indices, R.data > 0, s, k)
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
    G = sp.csr_matrix((open_arc.astype(np.int8), indices.copy(), indptr.copy()), shape=(k, k))
    G.eliminate_zeros()
    seen = np.zeros(k, dtype=bool)
    seen[breadth_first_order(G, s, directed=True, return_predecessors=False)] = True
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
        _, terms, c = cut
        T = self.row_side(cut)
        edges = np.flatnonzero(T[self.i] & T[self.j])
        coef = np.zeros(self.n)
        coef[T] -= 1.0
        np.add.at(coef, np.asarray(terms, dtype=np.int64), 1.0)
        nz = np.flatnonzero(coef)
        cols = np.concatenate([edges, self.L + nz])
        vals = np.concatenate([np.ones(edges.size), coef[nz]])
        return cols, vals, -c

    def row_side(self, cut: Cut) -> np.ndarray:
        """The side ``T`` on which :meth:`cut_row` writes ``cut`` (its edge coefficients are
        :math:`[i, j \in T]`)."""
        inside = cut[0]
        return inside if int(inside.sum()) * 2 <= self.n else ~inside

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


class CoveringLP:
    """The HiGHS model of a :class:`CoveringCutModel` over a working set of edge columns.

    Every ``y`` column is present; an edge column only once *active* (the ``core`` edges at the
    start, then the edges that pricing finds with a negative reduced cost).  A cut row remembers its
    side ``T`` (its edge coefficients are :math:`[i, j \\in T]`), so a column added later gets its
    coefficients in every existing row.  Reduced costs of absent edges come from the row duals,
    :math:`d_e - \\pi_i - \\pi_j - \\sum_r \\pi_r [i, j \\in T_r]` (degree rows, cut rows), so the
    bound of the restricted LP is made valid for the full model by adding their negative parts
    (:meth:`price`; weak duality with :math:`x_e \\le 1`).
    """

    def __init__(self, model: CoveringCutModel, h, core: np.ndarray):
        import highspy

        self.model, self.h = model, h
        L, n = model.L, model.n
        cost, A, lo, hi, clo, chi = model.base_lp()
        self.cost = cost
        self.m = len(model.groups)
        self.active = np.zeros(L + n, dtype=bool)
        self.active[L:] = True
        self.active[np.asarray(core, dtype=np.int64)] = True
        self.cols = np.flatnonzero(self.active)  # model column of every HiGHS column
        self.pos = np.full(L + n, -1)
        self.pos[self.cols] = np.arange(self.cols.size)
        self.fixed = np.zeros(L + n, dtype=bool)  # bounded at 0 by reduced-cost fixing
        k = self.cols.size
        h.addVars(k, clo[self.cols], chi[self.cols])
        h.changeColsCost(k, np.arange(k, dtype=np.int32), cost[self.cols])
        Ar = A[:, self.cols].tocsr()
        inf = highspy.kHighsInf
        h.addRows(A.shape[0], np.where(np.isinf(lo), -inf, lo), np.where(np.isinf(hi), inf, hi), Ar.nnz,
                  Ar.indptr[:-1].astype(np.int32), Ar.indices.astype(np.int32), Ar.data)
        self.nbase = A.shape[0]
        self.sides: list = []  # per cut row: its side T (bool mask) or None (a row on existing columns)
        self.cut_upper = np.zeros(0)
        self.slack_age = np.zeros(0, dtype=np.int64)
        self.purged = 0

    @property
    def num_active_edges(self) -> int:
        return int(self.active[: self.model.L].sum())

    def values(self) -> np.ndarray:
        """The current solution over every model column (absent columns are 0)."""
        x = np.zeros(self.active.size)
        x[self.cols] = np.asarray(self.h.getSolution().col_value)
        return x

    def add_rows(self, rows, sides) -> None:
        """Add rows ``(model columns, values, upper)`` ``<= upper``; ``sides[k]`` is the side ``T`` of a
        cut row (None for a row whose columns are all present)."""
        import highspy

        if not rows:
            return
        keep = [self.pos[c] >= 0 for c, _, _ in rows]
        cols = [self.pos[c][k] for (c, _, _), k in zip(rows, keep)]
        vals = [v[k] for (_, v, _), k in zip(rows, keep)]
        starts = np.cumsum([0] + [c.size for c in cols])[:-1].astype(np.int32)
        up = np.array([u for _, _, u in rows], dtype=float)
        self.h.addRows(len(rows), np.full(len(rows), -highspy.kHighsInf), up, int(sum(c.size for c in cols)),
                       starts, np.concatenate(cols).astype(np.int32), np.concatenate(vals).astype(float))
        self.sides += list(sides)
        self.cut_upper = np.concatenate([self.cut_upper, up])
        self.slack_age = np.concatenate([self.slack_age, np.zeros(up.size, dtype=np.int64)])

    def purge(self, max_age: int = 6) -> None:
        """Delete the cut rows slack at the last ``max_age`` LP optima in a row."""
        if not self.cut_upper.size:
            return
        activity = np.asarray(self.h.getSolution().row_value)[self.nbase:]
        self.slack_age = np.where(activity < self.cut_upper - 1e-6, self.slack_age + 1, 0)
        old = np.flatnonzero(self.slack_age >= max_age)
        if old.size:
            self.h.deleteRows(old.size, (self.nbase + old).astype(np.int32))
            self.cut_upper = np.delete(self.cut_upper, old)
            self.slack_age = np.delete(self.slack_age, old)
            gone = set(old.tolist())
            self.sides = [t for r, t in enumerate(self.sides) if r not in gone]
            self.purged += old.size

    def reduced_costs(self) -> np.ndarray:
        """Reduced costs of every model column at the current LP optimum (absent edges priced from
        the row duals)."""
        model = self.model
        sol = self.h.getSolution()
        pi = np.asarray(sol.row_dual)
        rc = np.empty(self.active.size)
        rc[self.cols] = np.asarray(sol.col_dual)
        absent = np.flatnonzero(~self.active[: model.L])
        if absent.size:
            deg = pi[self.m: self.m + model.n]
            val = self.cost[absent] - deg[model.i[absent]] - deg[model.j[absent]]
            cut_pi = pi[self.nbase:]
            rows = [r for r in np.flatnonzero(np.abs(cut_pi) > 1e-12) if self.sides[r] is not None]
            if rows:
                T = np.array([self.sides[r] for r in rows], dtype=float)
                W = (T.T * cut_pi[rows]) @ T
                val -= W[model.i[absent], model.j[absent]]
            rc[absent] = val
        return rc

    def add_edges(self, edges: np.ndarray, integer: bool = False) -> None:
        """Make the model edges ``edges`` active columns, with their coefficients in every row."""
        import highspy

        model = self.model
        edges = np.asarray(edges, dtype=np.int64)
        edges = edges[~self.active[edges]]
        if not edges.size:
            return
        a, b = model.i[edges], model.j[edges]
        cut_rows = [r for r, t in enumerate(self.sides) if t is not None]
        if cut_rows:
            T = np.array([self.sides[r] for r in cut_rows])
            inside = T[:, a] & T[:, b]  # (rows, edges)
        starts, index, value = [], [], []
        for k in range(edges.size):
            rows = [self.m + a[k], self.m + b[k]]
            if cut_rows:
                rows += (self.nbase + np.asarray(cut_rows)[inside[:, k]]).tolist()
            starts.append(len(index))
            index += rows
            value += [1.0] * len(rows)
        self.h.addCols(edges.size, self.cost[edges], np.zeros(edges.size), np.ones(edges.size), len(index),
                       np.array(starts, dtype=np.int32), np.array(index, dtype=np.int32), np.array(value))
        first = self.cols.size
        self.cols = np.concatenate([self.cols, edges])
        self.pos[edges] = first + np.arange(edges.size)
        self.active[edges] = True
        if integer:
            self.h.changeColsIntegrality(edges.size, (first + np.arange(edges.size)).astype(np.int32),
                                         np.full(edges.size, highspy.HighsVarType.kInteger))

    def fix(self, columns: np.ndarray) -> None:
        """Bound the present model columns ``columns`` at 0."""
        columns = np.asarray(columns, dtype=np.int64)
        columns = columns[self.active[columns] & ~self.fixed[columns]]
        if columns.size:
            self.h.changeColsBounds(columns.size, self.pos[columns].astype(np.int32), np.zeros(columns.size),
                                    np.zeros(columns.size))
            self.fixed[columns] = True

    def set_integer(self) -> None:
        import highspy

        k = self.cols.size
        self.h.changeColsIntegrality(k, np.arange(k, dtype=np.int32), np.full(k, highspy.HighsVarType.kInteger))


def nearest_neighbour_edges(d: np.ndarray, k: int) -> np.ndarray:
    """Model edge indices (``np.triu_indices`` order) of every node's ``k`` nearest neighbours."""
    n = d.shape[0]
    k = min(k, n - 1)
    dd = np.array(d, dtype=float)
    np.fill_diagonal(dd, np.inf)
    nbr = np.argpartition(dd, k - 1, axis=1)[:, :k]
    a = np.repeat(np.arange(n), k)
    b = nbr.ravel()
    return edge_index(n, np.minimum(a, b), np.maximum(a, b))


def edge_index(n: int, a, b) -> np.ndarray:
    """Index of the edge ``(a, b)``, ``a < b``, in ``np.triu_indices(n, 1)`` order.

    Examples
    --------
    >>> i, j = np.triu_indices(5, 1)
    >>> bool((edge_index(5, i, j) == np.arange(i.size)).all())
    True
    """
    a = np.asarray(a, dtype=np.int64)
    b = np.asarray(b, dtype=np.int64)
    return a * n - a * (a + 1) // 2 + (b - a - 1)
