r"""``"gtsp"``: exact generalised TSP by branch-and-cut on HiGHS (exactly one node per cluster).

The formulation is the node–edge model of Fischetti, Salazar & Toth (1997) for the E-GTSP.  With
``y_v`` = node ``v`` is visited and ``x_e`` = edge ``e`` (between nodes of *different* clusters) is
used:

.. math::

    \min \sum_e d_e x_e \quad\text{s.t.}\quad
    \sum_{v \in C_k} y_v = 1 \;\; (\text{every cluster}),\qquad
    x(\delta(v)) = 2 y_v \;\; (\text{every node}),\qquad
    x(\delta(S)) \ge 2 \;\; (S = \text{a union of clusters}, \emptyset \ne S \ne V),\qquad
    x(v : C_k) \le y_v \;\; (\text{fans}),

with binary ``x, y``.  For asymmetric distances the arcs are directed, in- and out-degree equal
``y_v`` and every cut is halved (``x(\delta^+(S)) \ge 1``).

**Root.**  The LP relaxation is tightened to convergence (FST §3–4) by, each round:

* the subtour cuts of cluster unions, exactly on the cluster-contracted support graph (components,
  then the phase cuts of Stoer–Wagner);
* the fans (one edge at most from a visited node to the one visited node of a cluster);
* the blossoms of the cluster-contracted graph (a generalised tour is a Hamiltonian cycle on the
  clusters, so TSP inequalities on :math:`X_{hl} = x(C_h : C_l)` hold; Padberg–Hong's heuristic);
* when no cluster cut is violated, the generalised subtour elimination cuts in their E-GTSP form
  :math:`x(\delta(S)) \ge 2\,(y(S \cap C_h) + y(C_l \setminus S) - 1)` (which contain the node
  form :math:`2(y_i + y_j - 1)` and :math:`x(\delta(S)) \ge 2 y_i`), separated exactly by one
  maximum flow per cluster pair (:meth:`_Model.separate_gsec`).

Every cut is written on the smaller side with the degree equations (:math:`x(E(S))`), so rows stay
sparse; cuts slack for several rounds are dropped.  An LP-guided heuristic (the greedy cluster order
on the weights :math:`X_{hl}`, then the best nodes and 2-opt/Or-opt) updates the incumbent, and
reduced-cost fixing against it deletes every column that no better tour can use.  With integer
distances a bound above ``incumbent - 1`` proves the incumbent optimal: on GTSPLIB 39rat195 the
root alone proves 854.

**Integer phase** (when the root does not close the gap): the MILP on the surviving columns is
re-solved by HiGHS, each subtour ``T`` of its integer solutions giving the cut for the union of the
clusters ``T`` visits, until its optimum is one tour, which is then optimal (HiGHS 1.16 offers no
lazy-constraint callback, so the loop re-solves).  The MILP dual bound (at most the incumbent once
columns are fixed) is a valid lower bound throughout, so a time limit gives ``FEASIBLE`` with the
best tour known and that bound (a MILP solution with subtours is patched into one tour and its nodes
re-chosen by :func:`best_nodes_for_cluster_order`).

Clusters of one node give the plain TSP; without ``clusters`` every node is its own cluster.

References
----------
M. Fischetti, J. J. Salazar González, P. Toth, "A branch-and-cut algorithm for the symmetric
generalized traveling salesman problem", Operations Research 45(3):378–394, 1997.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import scipy.sparse as sp

from ..errors import UnsupportedForm
from ..registry import Backend
from ..result import Result, Status
from ..tour import TourProblem

BACKENDS = [
    Backend("gtsp", TourProblem, "solvers.backends.highs_gtsp:solve_gtsp", ("highspy",), "highs",
            "exact", "generalised TSP (one node per cluster) by branch-and-cut on HiGHS with cluster cuts"),
]

_log = logging.getLogger(__name__)

__all__ = ["solve_gtsp", "best_nodes_for_cluster_order", "gtsp_clusters"]


def gtsp_clusters(tp: TourProblem) -> tuple[np.ndarray, ...]:
    """The clusters of a tour problem (every node its own cluster when it has none)."""
    if tp.clusters is None:
        return tuple(np.array([v]) for v in range(tp.n))
    return tuple(tp.clusters)


def best_nodes_for_cluster_order(d: np.ndarray, clusters, cluster_order) -> list[int]:
    """The shortest closed tour that visits the clusters in ``cluster_order``, one node each.

    A shortest path in the layered graph of the clusters, once per node of the smallest cluster
    (rotated to the front): ``O(min|C| * sum |C_k||C_{k+1}|)``.

    Examples
    --------
    >>> d = np.array([[0, 1, 5, 5], [1, 0, 2, 9], [5, 2, 0, 1], [5, 9, 1, 0]], float)
    >>> best_nodes_for_cluster_order(d, [np.array([0, 1]), np.array([2, 3])], [0, 1])
    [1, 2]
    """
    order = list(cluster_order)
    if not order:
        return []
    k0 = min(range(len(order)), key=lambda k: len(clusters[order[k]]))
    order = order[k0:] + order[:k0]
    if len(order) == 1:
        return [int(clusters[order[0]][0])]
    best_len, best_tour = np.inf, None
    for s in clusters[order[0]]:
        cost = np.zeros(1)
        prev = np.array([s])
        back = []
        for k in order[1:]:
            cur = np.asarray(clusters[k])
            tot = cost[:, None] + d[np.ix_(prev, cur)]
            arg = tot.argmin(axis=0)
            back.append((prev, arg))
            cost = tot[arg, np.arange(cur.size)]
            prev = cur
        closing = cost + d[prev, s]
        j = int(closing.argmin())
        if closing[j] < best_len:
            best_len = float(closing[j])
            tour = [int(prev[j])]
            for pv, arg in reversed(back):
                j = int(arg[j])
                tour.append(int(pv[j]))
            best_tour = tour[::-1]
    return best_tour


def heuristic_gtsp_tour(d: np.ndarray, clusters, rounds: int = 4, cluster_order=None) -> list[int]:
    """A good GTSP tour fast: nearest neighbour + 2-opt on the cluster-to-cluster minimum distances
    (or the given ``cluster_order``), then alternately the best nodes for the cluster order and
    2-opt + Or-opt on the chosen nodes.

    Examples
    --------
    >>> d = np.array([[0, 1, 5, 5], [1, 0, 2, 9], [5, 2, 0, 1], [5, 9, 1, 0]], float)
    >>> heuristic_gtsp_tour(d, [np.array([0, 1]), np.array([2, 3])])
    [1, 2]
    """
    from ..tours import nearest_neighbour_tour, or_opt, two_opt

    m = len(clusters)
    if cluster_order is not None:
        order = [int(k) for k in cluster_order]
    else:
        D = _cluster_distances(d, clusters)
        order = list(range(m)) if m < 4 else two_opt(D, nearest_neighbour_tour(D))
    tour = best_nodes_for_cluster_order(d, clusters, order)
    best = float(d[tour, np.roll(tour, -1)].sum())
    cluster_of = np.empty(len(d), dtype=np.int64)
    for k, c in enumerate(clusters):
        cluster_of[c] = k
    for _ in range(rounds):
        if m < 4:
            break
        sub = np.asarray(d)[np.ix_(tour, tour)]
        local = or_opt(sub, two_opt(sub, list(range(m))))
        order = [int(cluster_of[tour[k]]) for k in local]
        cand = best_nodes_for_cluster_order(d, clusters, order)
        length = float(d[cand, np.roll(cand, -1)].sum())
        if length >= best - 1e-12:
            break
        tour, best = cand, length
    return tour


def _cluster_distances(d: np.ndarray, clusters) -> np.ndarray:
    """The ``m x m`` matrix of the shortest distance from a node of one cluster to a node of another."""
    perm = np.concatenate(clusters)
    starts = np.cumsum([0] + [len(c) for c in clusters])[:-1]
    dd = np.asarray(d, dtype=float)[np.ix_(perm, perm)]
    return np.minimum.reduceat(np.minimum.reduceat(dd, starts, axis=0), starts, axis=1)


def _greedy_cluster_order(W: np.ndarray, D: np.ndarray) -> list[int]:
    """A cluster order from LP weights: the greedy-edge tour on the cluster graph, heaviest ``W``
    first (ties broken by the shorter symmetric distance ``D``), closed into a cycle at the end."""
    m = W.shape[0]
    iu, ju = np.triu_indices(m, 1)
    order = np.lexsort((D[iu, ju], -W[iu, ju]))
    parent = np.arange(m)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    deg = np.zeros(m, dtype=np.int64)
    adj: list[list[int]] = [[] for _ in range(m)]
    added = 0
    for e in order:
        a, b = int(iu[e]), int(ju[e])
        if deg[a] < 2 and deg[b] < 2:
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[ra] = rb
                deg[a] += 1
                deg[b] += 1
                adj[a].append(b)
                adj[b].append(a)
                added += 1
                if added == m - 1:
                    break
    start = int(np.flatnonzero(deg < 2)[0])
    path, prev, cur = [start], -1, start
    while len(path) < m:
        nxt = next(v for v in adj[cur] if v != prev)
        path.append(nxt)
        prev, cur = cur, nxt
    return path


class _Model:
    """The node–edge model of a tour problem: its links (edges, or arcs when asymmetric), the base
    rows, and the separation and row of every cut family."""

    def __init__(self, tp: TourProblem, clusters):
        self.d = tp.distances
        self.n = tp.n
        self.clusters = clusters
        self.m = len(clusters)
        self.cluster_of = np.empty(self.n, dtype=np.int64)
        for k, c in enumerate(clusters):
            self.cluster_of[c] = k
        self.symmetric = tp.is_symmetric
        cl = self.cluster_of
        if self.symmetric:
            i, j = np.triu_indices(self.n, 1)
        else:
            i, j = np.nonzero(~np.eye(self.n, dtype=bool))
        keep = cl[i] != cl[j]
        self.i, self.j = i[keep], j[keep]
        self.L = self.i.size
        self.sizes = np.asarray([len(c) for c in clusters])
        self.keys = self.i * self.n + self.j  # sorted: links are generated in row-major order

    def base_lp(self):
        n, L, m = self.n, self.L, self.m
        cost = np.concatenate([self.d[self.i, self.j], np.zeros(n)])
        e = np.arange(L)
        rows, cols, vals = [], [], []
        # cluster rows 0..m-1: sum of y over the cluster = 1
        rows.append(self.cluster_of)
        cols.append(L + np.arange(n))
        vals.append(np.ones(n))
        if self.symmetric:
            # degree rows m..m+n-1: x(delta(v)) - 2 y_v = 0
            rows += [m + self.i, m + self.j, m + np.arange(n)]
            cols += [e, e, L + np.arange(n)]
            vals += [np.ones(L), np.ones(L), -2 * np.ones(n)]
            nrows = m + n
        else:
            # out-degree rows m.., in-degree rows m+n..
            rows += [m + self.i, m + n + self.j, m + np.arange(n), m + n + np.arange(n)]
            cols += [e, e, L + np.arange(n), L + np.arange(n)]
            vals += [np.ones(L), np.ones(L), -np.ones(n), -np.ones(n)]
            nrows = m + 2 * n
        A = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(nrows, L + n))
        lo = np.zeros(nrows)
        lo[:m] = 1.0
        return cost, A, lo, lo.copy()

    def cut_row(self, cluster_mask: np.ndarray):
        r"""The subtour cut of the cluster union ``cluster_mask``: :math:`x(\delta(S)) \ge 2`
        (:math:`x(\delta^+(S)) \ge 1` for arcs), written on the smaller side with the degree and
        cluster equations as :math:`x(E(S)) \le |\{k : C_k \subseteq S\}| - 1`.
        Returns ``(columns, values, upper bound)``."""
        ins = cluster_mask[self.cluster_of]
        if 2 * int(ins.sum()) > self.n:
            ins, cluster_mask = ~ins, ~cluster_mask
        cols = self.inside_links(ins)
        return cols, np.ones(cols.size), float(cluster_mask.sum()) - 1.0

    def _candidate_sides(self, w: sp.spmatrix) -> list[np.ndarray]:
        """Node sets of the support graph ``w`` whose cut is below 2: its components, else the light
        phase cuts of Stoer–Wagner (the shared separation of :func:`solvers.tours.violated_subtours`)."""
        from ..tours import violated_subtours

        up = sp.triu(w, 1).tocoo()
        return violated_subtours(w.shape[0], up.row.astype(np.int64), up.col.astype(np.int64), up.data,
                                 tol=1e-5)

    def separate(self, x: np.ndarray, tol: float = 1e-6) -> list[np.ndarray]:
        """Cluster unions whose cut is violated by the (fractional) link values ``x``."""
        xs = x[: self.L]
        nz = xs > tol
        w = sp.coo_matrix((xs[nz], (self.cluster_of[self.i[nz]], self.cluster_of[self.j[nz]])),
                          shape=(self.m, self.m)).tocsr()
        w = w + w.T
        w.setdiag(0)
        w.eliminate_zeros()
        out = []
        for mask in self._candidate_sides(w):
            cols, _, upper = self.cut_row(mask)
            if xs[cols].sum() > upper + 1e-5:
                out.append(mask)
        return out

    def violated_fans(self, x: np.ndarray, tol: float = 1e-5) -> list[tuple[int, int]]:
        """Pairs (node ``v``, cluster ``k``) whose fan inequality ``x(v : C_k) <= y_v`` is violated:
        a visited node has at most one edge (one arc each way) to the one visited node of a cluster."""
        xs = x[: self.L]
        y = x[self.L:]
        nz = xs > tol
        i, j, val = self.i[nz], self.j[nz], xs[nz]
        if self.symmetric:
            rows = np.concatenate([i, j])
            cols = np.concatenate([self.cluster_of[j], self.cluster_of[i]])
            vals = np.concatenate([val, val])
        else:
            rows, cols, vals = i, self.cluster_of[j], val  # outgoing arcs; in-arcs are symmetric by flow
        S = sp.coo_matrix((vals, (rows, cols)), shape=(self.n, self.m)).tocsr().tocoo()
        bad = S.data > y[S.row] + tol
        return list(zip(S.row[bad].tolist(), S.col[bad].tolist()))

    def fan_row(self, v: int, k: int):
        """Column indices of ``x(v : C_k)`` (out-arcs for asymmetric problems)."""
        in_k = self.cluster_of == k
        if self.symmetric:
            return np.flatnonzero(((self.i == v) & in_k[self.j]) | ((self.j == v) & in_k[self.i]))
        return np.flatnonzero((self.i == v) & in_k[self.j])

    # ------------------------------------------------------------------ cuts written on the smaller side

    def inside_links(self, ins: np.ndarray) -> np.ndarray:
        """Links (arcs) with both ends in the node set ``ins``."""
        return np.flatnonzero(ins[self.i] & ins[self.j])

    def gsec_row(self, ins: np.ndarray, h: int, l: int):
        r"""The generalised subtour elimination cut of ``S = ins`` for the clusters ``h`` and ``l``.

        :math:`x(\delta(S)) \ge 2\,(y(S \cap C_h) + y(C_l \setminus S) - 1)` (half of it, with
        :math:`x(\delta^+(S))`, for arcs), written on the smaller side ``S`` with the degree equations
        as :math:`x(E(S)) - y(S \setminus C_h) + y(C_l \setminus S) \le 1` (the complement swaps the
        roles of ``h`` and ``l``); when ``S`` misses ``C_l`` entirely, :math:`y(C_l) = 1` gives the
        right-hand side 0.  Returns ``(columns, values, upper bound)``.
        """
        if 2 * int(ins.sum()) > self.n:
            ins, h, l = ~ins, l, h
        inside = self.inside_links(ins)
        cl = np.asarray(self.clusters[l])
        minus = np.flatnonzero(ins & (self.cluster_of != h))
        plus = cl[~ins[cl]]
        upper = 1.0
        if plus.size == cl.size:
            plus, upper = plus[:0], 0.0
        cols = np.concatenate([inside, self.L + minus, self.L + plus])
        vals = np.concatenate([np.ones(inside.size), -np.ones(minus.size), np.ones(plus.size)])
        return cols, vals, upper

    def separate_gsec(self, x: np.ndarray, tol: float = 1e-6, deadline: float | None = None,
                      max_sets: int = 400, start: int = 0) -> tuple[list[tuple[np.ndarray, int, int]], int]:
        r"""Generalised subtour elimination cuts violated by ``x``, by one maximum flow per cluster pair.

        For clusters ``h, l`` the most violated set is a minimum ``s``–``t`` cut in the support graph
        (capacities :math:`x_e`, both directions for edges) with a source joined to every
        :math:`v \in C_h` by capacity :math:`2 y_v` and every :math:`v \in C_l` joined to the sink by
        :math:`2 y_v` (capacities :math:`y_v` and the threshold 1 for arcs): the cut is
        :math:`x(\delta(S)) + 2 y(C_h \setminus S) + 2 y(C_l \cap S)`, below 2 exactly when ``S``
        violates its cut.  Exact over all pairs (unordered for edges), from the pair number ``start``
        on (cyclically); a pair already violated by a set found in the same call is skipped; stops
        early at ``deadline`` or after ``max_sets`` sets.  Each set found is given its most violated
        pair.  Returns the list of ``(mask of S, h, l)`` and the number of pairs examined.
        """
        from scipy.sparse.csgraph import breadth_first_order, maximum_flow

        scale_int = 1_000_000
        n, m = self.n, self.m
        xs, y = x[: self.L], x[self.L:]
        nz = np.flatnonzero(xs > tol)
        cap = np.round(xs[nz] * scale_int).astype(np.int64)
        k = 2.0 if self.symmetric else 1.0
        if self.symmetric:
            br = np.concatenate([self.i[nz], self.j[nz]])
            bc = np.concatenate([self.j[nz], self.i[nz]])
            bcap = np.concatenate([cap, cap])
        else:
            br, bc, bcap = self.i[nz], self.j[nz], cap
        ycap = np.round(k * y * scale_int).astype(np.int64)
        s, t = n, n + 1
        # one CSR structure for every pair: the support arcs, source -> v and v -> sink for every node;
        # a pair only rewrites the capacities of its terminal arcs (0 elsewhere)
        nodes = np.arange(n)
        rows = np.concatenate([br, np.full(n, s), nodes])
        cols = np.concatenate([bc, nodes, np.full(n, t)])
        C = sp.csr_matrix((np.arange(1, rows.size + 1, dtype=np.float64), (rows, cols)), shape=(n + 2, n + 2))
        slot = np.empty(rows.size, dtype=np.int64)
        slot[C.data.astype(np.int64) - 1] = np.arange(rows.size)
        src_slot, sink_slot = slot[br.size:br.size + n], slot[br.size + n:]
        template = np.zeros(rows.size, dtype=np.int32)
        template[slot[:br.size]] = bcap
        C.data = template.copy()
        visited = [np.asarray(c)[ycap[c] > 0] for c in self.clusters]
        pairs = [(a, b) for a in range(m) for b in range(m) if (a < b if self.symmetric else a != b)]
        pairs = pairs[start % len(pairs):] + pairs[: start % len(pairs)]
        found: dict[bytes, np.ndarray] = {}
        covered = np.zeros((m, m), dtype=bool)  # pairs already violated by a set found in this call
        examined = 0
        for a, b in pairs:
            if deadline is not None and time.perf_counter() > deadline:
                break
            examined += 1
            ca, cb = visited[a], visited[b]
            if ca.size == 0 or cb.size == 0 or covered[a, b]:
                continue
            data = template.copy()
            data[src_slot[ca]] = ycap[ca]
            data[sink_slot[cb]] = ycap[cb]
            C.data = data
            res = maximum_flow(C, s, t)
            if res.flow_value >= k * scale_int * (1 - 1e-5):
                continue
            R = (C - res.flow).tocsr()
            R.data[R.data < 0] = 0
            R.eliminate_zeros()
            ins = np.zeros(n + 2, dtype=bool)
            ins[breadth_first_order(R, s, directed=True, return_predecessors=False)] = True
            ins = ins[:n]
            key = ins.tobytes()
            if key in found:
                covered[a, b] = True
                continue
            found[key] = ins
            crossing = (ins[self.i] != ins[self.j]) if self.symmetric else (ins[self.i] & ~ins[self.j])
            cut = float(xs[crossing].sum())
            yin = np.bincount(self.cluster_of[ins], weights=y[ins], minlength=m)
            yout = np.bincount(self.cluster_of[~ins], weights=y[~ins], minlength=m)
            covered |= k * (yin[:, None] + yout[None, :] - 1.0) > cut + 1e-5
            if self.symmetric:
                covered |= covered.T
            covered[a, b] = True
            if len(found) >= max_sets:
                break
        return self._violated_sets(found.values(), x), examined

    def _violated_sets(self, sets, x: np.ndarray) -> list[tuple[np.ndarray, int, int]]:
        """The node sets (masks) among ``sets`` whose cut is violated for their most violated cluster
        pair ``h`` (inside, largest ``y(S & C_h)``) and ``l`` (outside, largest ``y(C_l - S)``)."""
        xs, y = x[: self.L], x[self.L:]
        k = 2.0 if self.symmetric else 1.0
        out = []
        for ins in sets:
            crossing = (ins[self.i] != ins[self.j]) if self.symmetric else (ins[self.i] & ~ins[self.j])
            cut = float(xs[crossing].sum())
            yin = np.bincount(self.cluster_of[ins], weights=y[ins], minlength=self.m)
            yout = np.bincount(self.cluster_of[~ins], weights=y[~ins], minlength=self.m)
            a, b = int(yin.argmax()), int(yout.argmax())
            if cut < k * (yin[a] + yout[b] - 1.0) - 1e-5:
                out.append((ins, a, b))
        return out

    def violated_cluster_blossoms(self, x: np.ndarray, tol: float = 1e-6):
        r"""Blossom inequalities of the cluster-contracted graph violated by ``x``.

        A generalised tour induces a Hamiltonian cycle on the clusters, so every TSP inequality on
        the cluster graph with :math:`X_{hl} = x(C_h : C_l)` (arcs in both directions for asymmetric
        problems) holds; the blossoms are separated by :func:`solvers.tours.violated_blossoms`.
        Returns ``(columns, values, upper bound)`` rows.
        """
        from ..tours import violated_blossoms

        xs = x[: self.L]
        nz = xs > tol
        a, b = self.cluster_of[self.i[nz]], self.cluster_of[self.j[nz]]
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        W = sp.coo_matrix((xs[nz], (lo, hi)), shape=(self.m, self.m)).tocsr().tocoo()
        u, v, w = W.row.astype(np.int64), W.col.astype(np.int64), W.data
        rows = []
        ca, cb = self.cluster_of[self.i], self.cluster_of[self.j]
        pair_key = np.minimum(ca, cb) * self.m + np.maximum(ca, cb)
        for H, teeth, rhs in violated_blossoms(self.m, u, v, w, tol=1e-6):
            sel = H[ca] & H[cb]
            sel |= np.isin(pair_key, u[teeth] * self.m + v[teeth])
            cols = np.flatnonzero(sel)
            rows.append((cols, np.ones(cols.size), float(rhs)))
        return rows

    def subtours(self, x: np.ndarray) -> list[list[int]]:
        """Node sequences of the cycles of an integer solution."""
        sel = np.flatnonzero(x[: self.L] > 0.5)
        succ: dict[int, list[int]] = {}
        for e in sel:
            a, b = int(self.i[e]), int(self.j[e])
            succ.setdefault(a, []).append(b)
            if self.symmetric:
                succ.setdefault(b, []).append(a)
        visited = set()
        tours = []
        for start in succ:
            if start in visited:
                continue
            tour, prev, cur = [start], None, start
            visited.add(start)
            while True:
                nxt = [v for v in succ[cur] if v != prev] if self.symmetric else succ[cur]
                if not nxt:
                    break
                nv = nxt[0]
                if nv == start or nv in visited:
                    break
                tour.append(nv)
                visited.add(nv)
                prev, cur = cur, nv
            tours.append(tour)
        return tours


def _patch(model: _Model, tours: list[list[int]]) -> list[int]:
    """Join subtours greedily (nearest next cluster) and re-choose the nodes of the cluster order."""
    order: list[int] = []
    for t in sorted(tours, key=len, reverse=True):
        for v in t:
            k = int(model.cluster_of[v])
            if k not in order:
                order.append(k)
    missing = [k for k in range(model.m) if k not in order]
    order += missing
    return best_nodes_for_cluster_order(model.d, model.clusters, order)




def _lp_guided_tour(model: _Model, x: np.ndarray, D: np.ndarray) -> list[int]:
    """A tour from an LP point: the greedy cluster order on the weights ``x(C_h : C_l)``, then the
    best nodes for it and the local search of :func:`heuristic_gtsp_tour`."""
    xs = x[: model.L]
    nz = xs > 1e-6
    a, b = model.cluster_of[model.i[nz]], model.cluster_of[model.j[nz]]
    W = np.zeros((model.m, model.m))
    np.add.at(W, (a, b), xs[nz])
    W = W + W.T
    return heuristic_gtsp_tour(model.d, model.clusters, cluster_order=_greedy_cluster_order(W, D))


def solve_gtsp(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None,
               max_root_rounds: int = 1000, root_stall_rounds: int = 12, root_stall_tolerance: float = 1e-4,
               initial_tour=None, **options) -> Result:
    """Solve a closed single-salesman (generalised) TSP exactly by branch-and-cut on HiGHS.

    The root LP is tightened to convergence with the cluster subtour cuts, fans, the generalised
    subtour elimination cuts (exact maximum-flow separation) and the blossoms of the cluster graph;
    an LP-guided heuristic updates the incumbent on the way, and the search stops as soon as the
    bound proves it optimal (with integer distances, a bound above ``incumbent - 1`` does).  Otherwise
    reduced-cost fixing against the incumbent shrinks the model and the MILP is re-solved with the
    subtour cuts of its integer solutions until its optimum is one tour.

    Parameters
    ----------
    tp : TourProblem
        A closed single-salesman tour problem; ``tp.clusters`` (every node its own cluster when
        absent) are visited exactly once each.
    time_limit, seed, threads
        Seconds for the whole solve (a limit that is hit gives ``FEASIBLE`` with the best tour and
        the proven bound), HiGHS's random seed and thread count.
    max_root_rounds, root_stall_rounds, root_stall_tolerance
        The root cut loop stops after ``max_root_rounds`` LP solves, or when the bound has risen by
        at most ``root_stall_tolerance`` (relative) over the last ``root_stall_rounds``.
    initial_tour : sequence of int, optional
        A node order (e.g. from ``"gtsp-lkh"``) that replaces the built-in heuristic as the first
        incumbent when it is shorter.
    **options
        Passed to HiGHS verbatim (e.g. ``mip_rel_gap``: a positive gap gives ``FEASIBLE`` unless the
        bound still proves the tour).

    Returns
    -------
    Result
        ``OPTIMAL`` with ``bound == objective`` when proved; the raw solution is the node order.

    Examples
    --------
    >>> d = np.array([[0, 3, 4, 7, 8, 2], [3, 0, 6, 5, 3, 9], [4, 6, 0, 4, 2, 6],
    ...               [7, 5, 4, 0, 1, 7], [8, 3, 2, 1, 0, 4], [2, 9, 6, 7, 4, 0]], float)
    >>> r = solve_gtsp(TourProblem(d, clusters=[np.array([0, 1]), np.array([2, 3]), np.array([4, 5])]))
    >>> r.status.name, r.objective, r.bound
    ('OPTIMAL', 9.0, 9.0)
    """
    from .highs import configured_highs
    import highspy

    if not tp.closed or tp.salesmen != 1:
        raise UnsupportedForm("back-end 'gtsp' solves closed single-salesman tours only")
    clusters = gtsp_clusters(tp)
    m = len(clusters)
    t_start = time.perf_counter()
    if m <= 2:
        best = None
        for a in clusters[0]:
            for b in (clusters[1] if m == 2 else [None]):
                order = [int(a)] if b is None else [int(a), int(b)]
                length = tp.length(order)
                if best is None or length < best[0]:
                    best = (length, order)
        return Result(Status.OPTIMAL, objective=best[0], bound=best[0], solution=best[1],
                      message="gtsp: enumerated (at most two clusters)")
    model = _Model(tp, clusters)
    link_cost = model.d[model.i, model.j]
    # with integer distances every tour length is an integer: a bound above ub - 1 proves ub
    step = 1.0 if np.array_equal(link_cost, np.round(link_cost)) else 0.0
    cost, A, lo, hi = model.base_lp()
    h = configured_highs(threads, seed, options)  # resets HiGHS's process-wide pool to `threads`
    ncol = model.L + model.n
    inf = highspy.kHighsInf
    M = highspy.HighsModelStatus
    h.addVars(ncol, np.zeros(ncol), np.ones(ncol))
    h.changeColsCost(ncol, np.arange(ncol, dtype=np.int32), cost)
    Acsr = A.tocsr()
    h.addRows(A.shape[0], lo, hi, Acsr.nnz, Acsr.indptr[:-1].astype(np.int32), Acsr.indices.astype(np.int32),
              Acsr.data)
    counts = {"subtour": 0, "fan": 0, "gsec": 0, "blossom": 0}
    cut_upper: list[np.ndarray] = []  # right-hand sides of the cut rows, in HiGHS's order
    fixed = np.zeros(ncol, dtype=bool)  # columns fixed at 0 by reduced costs (deleted from HiGHS)
    position = np.arange(ncol)  # HiGHS column of every model column, -1 once deleted

    def add_rows(kind, rows):
        """Append ``(columns, values, upper)`` rows ``<= upper`` in one call."""
        if not rows:
            return
        # a column fixed at 0 by reduced costs is 0 in every tour still wanted: leave it out
        rows = [(position[c[~fixed[c]]], v[~fixed[c]], u) for c, v, u in rows]
        starts = np.cumsum([0] + [r[0].size for r in rows])[:-1].astype(np.int32)
        cols = np.concatenate([r[0] for r in rows]).astype(np.int32)
        vals = np.concatenate([r[1] for r in rows]).astype(float)
        up = np.array([r[2] for r in rows], dtype=float)
        h.addRows(len(rows), np.full(len(rows), -inf), up, cols.size, starts, cols, vals)
        cut_upper.append(up)
        counts[kind] += len(rows)

    def cuts_message():
        return ", ".join(f"{v} {k}" for k, v in counts.items() if v) or "no"

    def remaining():
        return None if time_limit is None else time_limit - (time.perf_counter() - t_start)

    def out_of_time():
        return time_limit is not None and remaining() <= 0

    def run():
        if time_limit is not None:
            h.setOptionValue("time_limit", float(h.getRunTime() + max(remaining(), 1e-3)))
        h.run()

    ub_tour = heuristic_gtsp_tour(model.d, clusters)
    if initial_tour is not None and tp.length(list(initial_tour)) < tp.length(ub_tour):
        ub_tour = [int(v) for v in initial_tour]
    ub = tp.length(ub_tour)

    def proves(lb):
        """True when the lower bound ``lb`` proves the incumbent optimal."""
        return lb > ub - step + 1e-6 * max(1.0, abs(ub)) if step else lb >= ub - 1e-6 * max(1.0, abs(ub))

    def fix_by_reduced_cost(lb):
        """Fix to 0 every column whose reduced cost at the LP optimum ``lb`` exceeds the room left
        below the incumbent (``ub - step - lb``): it is 0 in every strictly better solution."""
        rc = np.full(ncol, -np.inf)
        rc[~fixed] = np.asarray(h.getSolution().col_dual)
        room = ub - step - lb + 1e-6 * max(1.0, abs(ub))
        fix = np.flatnonzero(rc > room)
        if fix.size:
            h.deleteCols(fix.size, position[fix].astype(np.int32))
            fixed[fix] = True
            position[:] = -1
            position[~fixed] = np.arange(int((~fixed).sum()))

    nbase = A.shape[0]
    slack_age = np.zeros(0, dtype=np.int64)  # consecutive LP rounds each cut row has been slack

    def purge_slack_cuts(max_age=8):
        """Delete the cut rows that have been slack for ``max_age`` LP rounds in a row (the LP stays
        small; a deleted cut is separated again if it is ever violated)."""
        nonlocal slack_age
        if not max_age:
            return
        upper = np.concatenate(cut_upper) if cut_upper else np.zeros(0)
        if slack_age.size < upper.size:
            slack_age = np.concatenate([slack_age, np.zeros(upper.size - slack_age.size, dtype=np.int64)])
        activity = np.asarray(h.getSolution().row_value)[nbase:]
        slack_age = np.where(activity < upper - 1e-6, slack_age + 1, 0)
        old = np.flatnonzero(slack_age >= max_age)
        if old.size:
            h.deleteRows(old.size, (nbase + old).astype(np.int32))
            slack_age = np.delete(slack_age, old)
            cut_upper[:] = [np.delete(upper, old)]

    def solution_values():
        """The LP or MILP solution over every model column (deleted ones are 0)."""
        x = np.zeros(ncol)
        x[~fixed] = np.asarray(h.getSolution().col_value)
        return x

    D = _cluster_distances(model.d, clusters)
    D = D + D.T
    h.setOptionValue("presolve", "off")
    history: list[float] = []
    lp_current = False  # the last LP solve saw every row added so far
    gsec_start = 0
    npairs = m * (m - 1) // (2 if model.symmetric else 1)
    lp_seconds = 0.0
    for _ in range(max_root_rounds):
        if out_of_time():
            break
        if len(history) > root_stall_rounds and history[-1] - history[-1 - root_stall_rounds] \
                <= root_stall_tolerance * max(1.0, abs(history[-1])):
            break  # tailing off: hand over to branching
        t_lp = time.perf_counter()
        run()
        lp_seconds = time.perf_counter() - t_lp
        if h.getModelStatus() == M.kInfeasible and fixed.any():
            return Result(Status.OPTIMAL, objective=ub, bound=ub, solution=ub_tour,
                          message=f"gtsp: no tour better than the incumbent is left after reduced-cost fixing "
                                  f"({int(fixed.sum())} columns fixed, {cuts_message()} cuts)")
        if h.getModelStatus() != M.kOptimal:
            lp_current = False
            break
        lp_current = True
        x = solution_values()
        lb = float(h.getInfo().objective_function_value)
        history.append(lb)
        purge_slack_cuts()
        if out_of_time():
            break
        cand = _lp_guided_tour(model, x, D)
        if tp.length(cand) < ub:
            ub_tour, ub = cand, tp.length(cand)
        _log.debug("root round %d: bound %.4f, incumbent %g, %d rows, %d columns fixed, %.2f s, cuts %s",
                   len(history), lb, ub, h.getNumRow(), int(fixed.sum()), time.perf_counter() - t_start, counts)
        if proves(lb):
            return Result(Status.OPTIMAL, objective=ub, bound=ub, solution=ub_tour,
                          message=f"gtsp: root bound proves the tour optimal ({len(history)} LP rounds, "
                                  f"{cuts_message()} cuts)")
        fix_by_reduced_cost(lb)
        found = False
        masks = model.separate(x)
        if masks:
            add_rows("subtour", [model.cut_row(mask) for mask in masks])
            found = True
        fans = model.violated_fans(x)
        if fans:
            rows = []
            for v, k in fans[:4 * model.n]:
                idx = model.fan_row(v, k)
                rows.append((np.concatenate([idx, [model.L + v]]), np.concatenate([np.ones(idx.size), [-1.0]]), 0.0))
            add_rows("fan", rows)
            found = True
        blossoms = model.violated_cluster_blossoms(x)
        if blossoms:
            add_rows("blossom", blossoms)
            found = True
        if not masks:
            sets: list = []
            examined = 0
            # the exact separation in slices of about one LP solve's time, until a slice finds cuts
            # or every cluster pair has been examined at this point
            while not sets and examined < npairs and not out_of_time():
                budget = max(0.5, lp_seconds)
                deadline = time.perf_counter() + (budget if time_limit is None else min(budget, remaining()))
                sets, done = model.separate_gsec(x, deadline=deadline, start=gsec_start)
                gsec_start += done
                examined += done
            if sets:
                add_rows("gsec", [model.gsec_row(ins, a, b) for ins, a, b in sets])
                found = True
        if found:
            lp_current = False
        else:
            break
    # after fixing, an LP value bounds only the tours shorter than the incumbent: min(lb, ub) is global
    root_bound = min(max(history), ub) if history else None
    if root_bound is not None and proves(max(history)):
        return Result(Status.OPTIMAL, objective=ub, bound=ub, solution=ub_tour,
                      message=f"gtsp: root bound proves the tour optimal ({cuts_message()} cuts)")
    if out_of_time():
        return Result(Status.FEASIBLE, objective=ub, bound=root_bound, solution=ub_tour,
                      message=f"gtsp: time limit in the root cut loop ({cuts_message()} cuts); heuristic tour kept")
    if not lp_current:
        run()
    if h.getModelStatus() == M.kInfeasible and fixed.any():
        return Result(Status.OPTIMAL, objective=ub, bound=ub, solution=ub_tour,
                      message=f"gtsp: no tour better than the incumbent is left after reduced-cost fixing "
                              f"({int(fixed.sum())} columns fixed, {cuts_message()} cuts)")
    if h.getModelStatus() == M.kOptimal:
        lb = float(h.getInfo().objective_function_value)
        root_bound = min(lb, ub) if root_bound is None else max(root_bound, min(lb, ub))
        if proves(lb):
            return Result(Status.OPTIMAL, objective=ub, bound=ub, solution=ub_tour,
                          message=f"gtsp: root bound proves the tour optimal ({cuts_message()} cuts)")
        fix_by_reduced_cost(lb)
    nfixed = int(fixed.sum())
    # integer phase; HiGHS's default relative gap (1e-4) would stop short of a proof: close it fully
    # (with integer lengths an absolute gap below 1 is a proof)
    h.setOptionValue("presolve", options.get("presolve", "choose"))
    h.setOptionValue("mip_rel_gap", float(options.get("mip_rel_gap", 0.0)))
    h.setOptionValue("mip_abs_gap", float(options.get("mip_abs_gap", 1.0 - 1e-6 if step else 1e-7 * max(1.0, abs(ub)))))
    nactive = h.getNumCol()
    h.changeColsIntegrality(nactive, np.arange(nactive, dtype=np.int32),
                            np.full(nactive, highspy.HighsVarType.kInteger))
    bound = root_bound

    # (no starting incumbent is handed to HiGHS: with columns fixed, HiGHS 1.16 given a start by
    # setSolution has returned "optimal" solutions worse than the true optimum, e.g. on
    # random_gtsp(28, 5, 2, symmetric=False); the incumbent is kept here instead)
    rounds = 0
    while True:
        rounds += 1
        run()
        status = h.getModelStatus()
        info = h.getInfo()
        if status == M.kInfeasible:
            if nfixed:  # reduced-cost fixing removed every solution not better than the incumbent
                return Result(Status.OPTIMAL, objective=ub, bound=ub, solution=ub_tour,
                              message=f"gtsp: incumbent optimal ({nfixed} columns fixed, {cuts_message()} cuts, "
                                      f"{rounds} MILP rounds)")
            return Result(Status.INFEASIBLE, message=f"gtsp: infeasible after {cuts_message()} cuts")
        if status not in (M.kOptimal, M.kTimeLimit, M.kInterrupt, M.kIterationLimit, M.kSolutionLimit):
            return Result(Status.ERROR, message=f"gtsp: HiGHS {h.modelStatusToString(status)}")
        tours = []
        if info.primal_solution_status == 2:
            tours = model.subtours(np.round(solution_values()))
            order = tours[0] if len(tours) == 1 and len(tours[0]) == m else _patch(model, tours)
            if tp.length(order) < ub:
                ub_tour, ub = order, tp.length(order)
        db = float(info.mip_dual_bound)
        if np.isfinite(db):  # with columns fixed it bounds only the tours shorter than the incumbent
            bound = min(db, ub) if bound is None else max(bound, min(db, ub))
            if proves(db):
                return Result(Status.OPTIMAL, objective=ub, bound=ub, solution=ub_tour,
                              message=f"gtsp: optimal after {rounds} MILP rounds, {cuts_message()} cuts, "
                                      f"{nfixed} columns fixed")
        if status != M.kOptimal or not tours:
            return Result(Status.FEASIBLE, objective=ub, bound=bound, solution=ub_tour,
                          message=f"gtsp: {h.modelStatusToString(status)} after {rounds} MILP rounds, "
                                  f"{cuts_message()} cuts")
        if len(tours) == 1 and len(tours[0]) == m:
            # optimal for the MILP but not proved to the tolerance (a gap option was given)
            return Result(Status.FEASIBLE, objective=ub, bound=bound, solution=ub_tour,
                          message=f"gtsp: MILP optimal to the requested gap after {rounds} rounds, "
                                  f"{cuts_message()} cuts")
        # an optimum with subtours: cut each off (the union of the clusters it visits) and re-solve
        masks = []
        for t in tours:
            mask = np.zeros(m, dtype=bool)
            mask[model.cluster_of[t]] = True
            masks.append(mask)
        add_rows("subtour", [model.cut_row(mask) for mask in masks])
