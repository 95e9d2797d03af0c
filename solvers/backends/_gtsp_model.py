"""The node–edge model of the generalised TSP used by the ``"gtsp"`` back-end: links, base rows, and the
separation and row of every cut family (Fischetti, Salazar & Toth 1997); not a back-end itself."""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from ..forms import TourProblem
from ..tours import violated_blossoms, violated_blossoms_by_threshold, violated_subtours
from ..tours.combs import segment_handles, segment_values, tooth_candidates, violated_combs
from ..tours.flows import SCALE, CutGraph, gomory_hu_tree_cuts
from ..tours.gtsp import best_nodes_for_cluster_order, greedy_cluster_order, heuristic_gtsp_tour

__all__ = ["GtspCutModel", "cluster_support", "gsec_by_gomory_hu", "violated_cluster_combs", "patch_subtours",
           "lp_guided_tour", "degree_bound"]


class GtspCutModel:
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
        scale_int = SCALE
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
        # one graph for every pair: the support arcs, source -> v and v -> sink for every node; a pair
        # only rewrites the capacities of its terminal arcs (0 elsewhere)
        nodes = np.arange(n)
        graph = CutGraph(n + 2, np.concatenate([br, np.full(n, s), nodes]), np.concatenate([bc, nodes, np.full(n, t)]),
                         np.concatenate([bcap, np.zeros(2 * n, dtype=np.int64)]))
        src_arc, sink_arc = br.size + nodes, br.size + n + nodes
        visited = [np.asarray(c)[ycap[c] > 0] for c in self.clusters]
        pairs = [(a, b) for a in range(m) for b in range(m) if (a < b if self.symmetric else a != b)]
        pairs = pairs[start % len(pairs):] + pairs[: start % len(pairs)]
        found: dict[bytes, np.ndarray] = {}
        covered = np.zeros((m, m), dtype=bool)  # pairs already violated by a set found in this call
        examined = 0
        last = np.zeros(0, dtype=np.int64)
        for a, b in pairs:
            if deadline is not None and time.perf_counter() > deadline:
                break
            examined += 1
            ca, cb = visited[a], visited[b]
            if ca.size == 0 or cb.size == 0 or covered[a, b]:
                continue
            graph.set_capacities(last, np.zeros(last.size, dtype=np.int64))
            last = np.concatenate([src_arc[ca], sink_arc[cb]])
            graph.set_capacities(last, np.concatenate([ycap[ca], ycap[cb]]))
            value, ins = graph.min_cut(s, t)
            if value >= k * scale_int * (1 - 1e-5):
                continue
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
        return self.violated_sets(found.values(), x), examined

    def violated_sets(self, sets, x: np.ndarray) -> list[tuple[np.ndarray, int, int]]:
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
        problems) holds; the blossoms are separated by :func:`solvers.tours.violated_blossoms`
        (Padberg–Hong) and :func:`solvers.tours.violated_blossoms_by_threshold` (Grötschel–Holland).
        Returns ``(columns, values, upper bound)`` rows.
        """

        u, v, w = cluster_support(self, x, tol)
        rows = []
        ca, cb = self.cluster_of[self.i], self.cluster_of[self.j]
        pair_key = np.minimum(ca, cb) * self.m + np.maximum(ca, cb)
        found = violated_blossoms(self.m, u, v, w, tol=1e-6)
        found += violated_blossoms_by_threshold(self.m, u, v, w, tol=1e-6)
        seen = set()
        for H, teeth, rhs in found:
            key = (H.tobytes(), tuple(sorted(np.asarray(teeth).tolist())))
            if key in seen:
                continue
            seen.add(key)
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


def gsec_by_gomory_hu(model: GtspCutModel, x: np.ndarray, tol: float = 1e-6) -> list[tuple[np.ndarray, int, int]]:
    r"""Generalised subtour elimination cuts violated by ``x`` among the ``n - 1`` fundamental cuts
    of a Gomory–Hu tree of the support graph (capacities :math:`x_e`, :math:`x_{ij} + x_{ji}` for
    arcs; :func:`~solvers.tours.flows.gomory_hu_tree_cuts`).  The tree holds a minimum cut between
    every two nodes, so every violated cut in the node form :math:`x(\delta(S)) \ge 2 (y_i + y_j -
    1)` is found (each set is then given its most violated cluster pair, which is at least as
    violated); the cluster form is only searched heuristically here (exactly by
    :meth:`GtspCutModel.separate_gsec`, one flow per cluster pair).  Returns ``(mask of S, h, l)``."""
    xs = x[: model.L]
    nz = xs > tol
    # on the visited nodes only (an unvisited node has no support edge and y = 0: either side)
    support = np.flatnonzero(x[model.L:] > tol)
    local = np.full(model.n, -1, dtype=np.int64)
    local[support] = np.arange(support.size)
    a, b = local[model.i[nz]], local[model.j[nz]]
    ok = (a >= 0) & (b >= 0)
    cuts = []
    for value, sub in gomory_hu_tree_cuts(support.size, a[ok], b[ok], xs[nz][ok]):
        mask = np.zeros(model.n, dtype=bool)
        mask[support[sub]] = True
        cuts.append((value, mask))
    # (a violated set has x(delta(S)) < 2 (y(S & C_h) + y(C_l - S) - 1) <= 2, in edge terms)
    return model.violated_sets([mask for value, mask in cuts if value < 2.0 - 1e-5], x)


def cluster_support(model: GtspCutModel, x: np.ndarray, tol: float = 1e-6):
    """The support of the cluster-contracted graph at ``x``: edges ``u < v`` between clusters with
    weights :math:`X_{uv} = x(C_u : C_v)` (arcs of both directions summed), from the links above ``tol``."""
    xs = x[: model.L]
    nz = xs > tol
    a, b = model.cluster_of[model.i[nz]], model.cluster_of[model.j[nz]]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    W = sp.coo_matrix((xs[nz], (lo, hi)), shape=(model.m, model.m)).tocsr().tocoo()
    return W.row.astype(np.int64), W.col.astype(np.int64), W.data


def violated_cluster_combs(model: GtspCutModel, x: np.ndarray, cluster_order=None, tol: float = 1e-6):
    r"""Comb inequalities of the cluster-contracted graph violated by ``x``: the TSP combs of
    :func:`solvers.tours.combs.violated_combs` on the weights :math:`X_{hl} = x(C_h : C_l)` (valid: a
    generalised tour is a Hamiltonian cycle on the clusters), teeth from the nearly tight sets of the
    cluster graph and the segments of ``cluster_order`` (the incumbent's cluster sequence), handles
    also from its segments.  A comb :math:`\sum_S X(E(S)) \le` ``rhs`` over cluster sets ``S`` is the
    row with coefficient "in how many of the sets both end clusters lie" on every link.  Returns
    ``(columns, values, upper bound)`` rows (none below 6 clusters: a comb has 3 teeth of 2)."""
    if model.m < 6:
        return []
    u, v, w = cluster_support(model, x, tol)
    order = None if cluster_order is None else np.asarray(cluster_order)
    seg = None if order is None else segment_values(order, u, v, w)
    T, val = tooth_candidates(model.m, u, v, w, order, seg=seg)
    H = segment_handles(order, u, v, w, seg=seg) if order is not None else ()
    ca, cb = model.cluster_of[model.i], model.cluster_of[model.j]
    rows = []
    for sets, rhs in violated_combs(model.m, u, v, w, T, val, tol, handles=H):
        coef = np.zeros(model.L)
        for S in sets:
            inside = np.zeros(model.m, dtype=bool)
            inside[S] = True
            coef += inside[ca] & inside[cb]
        cols = np.flatnonzero(coef)
        rows.append((cols, coef[cols], float(rhs)))
    return rows


def patch_subtours(model: GtspCutModel, tours: list[list[int]]) -> list[int]:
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




def lp_guided_tour(model: GtspCutModel, x: np.ndarray, D: np.ndarray) -> list[int]:
    """A tour from an LP point: the greedy cluster order on the weights ``x(C_h : C_l)``, then the
    best nodes for it and the local search of :func:`heuristic_gtsp_tour`."""
    xs = x[: model.L]
    nz = xs > 1e-6
    a, b = model.cluster_of[model.i[nz]], model.cluster_of[model.j[nz]]
    W = np.zeros((model.m, model.m))
    np.add.at(W, (a, b), xs[nz])
    W = W + W.T
    return heuristic_gtsp_tour(model.d, model.clusters, cluster_order=greedy_cluster_order(W, D))


def degree_bound(model: GtspCutModel) -> float:
    r"""A lower bound without any LP: every cluster's visited node ``v`` has two incident edges to
    other clusters (an out- and an in-arc for arcs), so the tour is at least
    :math:`\sum_k \min_{v \in C_k} (a_v + b_v) / 2` with :math:`a_v \le b_v` the two shortest
    such edges (the shortest out-arc :math:`a_v` alone, counted whole, for arcs)."""
    d = np.array(model.d, dtype=float)
    d[model.cluster_of[:, None] == model.cluster_of[None, :]] = np.inf
    if model.symmetric:
        two = np.partition(d, 1, axis=1)[:, :2].sum(axis=1) / 2
    else:
        two = d.min(axis=1)
    per_cluster = np.full(model.m, np.inf)
    np.minimum.at(per_cluster, model.cluster_of, two)
    return float(per_cluster.sum())
