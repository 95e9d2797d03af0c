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
``y_v`` and the cut reads ``x(\delta^+(S)) \ge 1``.  The cluster cuts are separated exactly on the
cluster-contracted support graph (connected components, then the phase cuts of Stoer–Wagner) for the LP relaxation
at the root, then, on the integer solutions HiGHS returns, each subtour ``T`` gives the cut for the
union of the clusters ``T`` visits; the MILP is re-solved until its optimum is one tour, which is then
optimal.  The MILP dual bound is a valid lower bound throughout, so a time limit gives ``FEASIBLE``
with that bound (the incumbent's subtours are patched into one tour and its nodes re-chosen by
:func:`best_nodes_for_cluster_order`), or ``NO_SOLUTION``.

Clusters of one node give the plain TSP; without ``clusters`` every node is its own cluster.

References
----------
M. Fischetti, J. J. Salazar González, P. Toth, "A branch-and-cut algorithm for the symmetric
generalized traveling salesman problem", Operations Research 45(3):378–394, 1997.
"""

from __future__ import annotations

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


def heuristic_gtsp_tour(d: np.ndarray, clusters, rounds: int = 4) -> list[int]:
    """A good GTSP tour fast: nearest neighbour + 2-opt on the cluster-to-cluster minimum distances,
    then alternately the best nodes for the cluster order and 2-opt + Or-opt on the chosen nodes.

    Examples
    --------
    >>> d = np.array([[0, 1, 5, 5], [1, 0, 2, 9], [5, 2, 0, 1], [5, 9, 1, 0]], float)
    >>> heuristic_gtsp_tour(d, [np.array([0, 1]), np.array([2, 3])])
    [1, 2]
    """
    from ..tours import nearest_neighbour_tour, or_opt, two_opt

    m = len(clusters)
    perm = np.concatenate(clusters)
    starts = np.cumsum([0] + [len(c) for c in clusters])[:-1]
    dd = np.asarray(d, dtype=float)[np.ix_(perm, perm)]
    D = np.minimum.reduceat(np.minimum.reduceat(dd, starts, axis=0), starts, axis=1)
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


class _Model:
    """The growing MILP: links, rows, and the cut separation."""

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
        """Indices and the right-hand side of the cut of the cluster union ``cluster_mask``."""
        ins = cluster_mask[self.cluster_of]
        if self.symmetric:
            return np.flatnonzero(ins[self.i] != ins[self.j]), 2.0
        return np.flatnonzero(ins[self.i] & ~ins[self.j]), 1.0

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
            idx, rhs = self.cut_row(mask)
            if xs[idx].sum() < rhs - 1e-5:
                out.append(mask)
        return out

    def separate_nodes(self, x: np.ndarray, tol: float = 1e-6) -> list[tuple[np.ndarray, int, int]]:
        """Node sets ``S`` whose generalised subtour elimination cut is violated.

        The cut is ``x(delta(S)) >= 2 (a + b - 1)`` with ``a = 1`` when ``S`` holds a whole cluster
        and ``a = y_i`` for a node ``i`` in ``S`` otherwise (``b`` likewise outside ``S``); the sets
        come from the components and the Stoer–Wagner phase cuts of the support graph on the visited nodes.
        Returns ``(mask of S, i or None, j or None)``.
        """
        y = x[self.L:]
        xs = x[: self.L]
        nodes = np.flatnonzero(y > tol)
        local = -np.ones(self.n, dtype=np.int64)
        local[nodes] = np.arange(nodes.size)
        nz = np.flatnonzero((xs > tol) & (local[self.i] >= 0) & (local[self.j] >= 0))
        w = sp.coo_matrix((xs[nz], (local[self.i[nz]], local[self.j[nz]])), shape=(nodes.size,) * 2).tocsr()
        w = w + w.T
        out = []
        scale = 2.0 if self.symmetric else 1.0
        for side in self._candidate_sides(w) if nodes.size > 1 else []:
            ins = np.zeros(self.n, dtype=bool)
            ins[nodes[side]] = True
            crossing = (ins[self.i] != ins[self.j]) if self.symmetric else (ins[self.i] & ~ins[self.j])
            cut = float(xs[crossing].sum())
            full_in = bool(np.any(np.bincount(self.cluster_of[ins], minlength=self.m) == self.sizes))
            full_out = bool(np.any(np.bincount(self.cluster_of[~ins], minlength=self.m) == self.sizes))
            i = None if full_in else int(np.where(ins, y, -1.0).argmax())
            j = None if full_out else int(np.where(~ins, y, -1.0).argmax())
            a = 1.0 if i is None else y[i]
            b = 1.0 if j is None else y[j]
            if cut < scale * (a + b - 1.0) - 1e-5:
                out.append((ins, i, j))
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


def solve_gtsp(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None,
               max_root_rounds: int = 300, root_stall_rounds: int = 10, root_stall_tolerance: float = 2e-4,
               initial_tour=None, **options) -> Result:
    """Solve a closed single-salesman (generalised) TSP exactly by branch-and-cut on HiGHS.

    ``initial_tour`` (a node order, e.g. from ``"gtsp-lkh"``) replaces the built-in heuristic as the
    first incumbent when it is shorter; its length drives reduced-cost fixing after the root.
    Other options are passed to HiGHS verbatim (e.g. ``mip_rel_gap``).  The raw solution is the node
    order.
    """
    from .highs import new_highs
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
    cost, A, lo, hi = model.base_lp()
    h = new_highs()
    if seed is not None:
        h.setOptionValue("random_seed", int(seed))
    if threads is not None:
        h.setOptionValue("threads", int(threads))
    for k, v in options.items():
        h.setOptionValue(k, v)
    ncol = model.L + model.n
    inf = highspy.kHighsInf
    h.addVars(ncol, np.zeros(ncol), np.ones(ncol))
    h.changeColsCost(ncol, np.arange(ncol, dtype=np.int32), cost)
    Acsr = A.tocsr()
    h.addRows(A.shape[0], lo, hi, Acsr.nnz, Acsr.indptr[:-1].astype(np.int32), Acsr.indices.astype(np.int32),
              Acsr.data)
    ncuts = 0

    def add_cuts(masks):
        nonlocal ncuts
        for mask in masks:
            idx, rhs = model.cut_row(mask)
            h.addRow(rhs, inf, idx.size, idx.astype(np.int32), np.ones(idx.size))
            ncuts += 1

    def remaining():
        return None if time_limit is None else time_limit - (time.perf_counter() - t_start)

    def run():
        if time_limit is not None:
            h.setOptionValue("time_limit", float(h.getRunTime() + max(remaining(), 1e-3)))
        h.run()

    def add_node_cuts(found):
        nonlocal ncuts
        scale = 2.0 if model.symmetric else 1.0
        for ins, i, j in found:
            idx = np.flatnonzero((ins[model.i] != ins[model.j]) if model.symmetric else (ins[model.i] & ~ins[model.j]))
            ys = [model.L + v for v in (i, j) if v is not None]
            cols = np.concatenate([idx, ys]).astype(np.int32)
            vals = np.concatenate([np.ones(idx.size), np.full(len(ys), -scale)])
            h.addRow(scale * ((i is None) + (j is None) - 1.0), inf, cols.size, cols, vals)
            ncuts += 1

    h.setOptionValue("presolve", "off")
    # root: LP relaxation with separation of the cluster cuts, then of the node-level cuts
    history: list[float] = []
    for _ in range(max_root_rounds):
        if remaining() is not None and remaining() <= 0:
            break
        if len(history) > root_stall_rounds and history[-1] - history[-1 - root_stall_rounds] \
                <= root_stall_tolerance * abs(history[-1]):
            break  # tailing off: hand over to branching
        run()
        if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            break
        xval = np.asarray(h.getSolution().col_value)
        history.append(h.getInfo().objective_function_value)
        masks = model.separate(xval)
        if masks:
            add_cuts(masks)
            continue
        fans = model.violated_fans(xval)
        if fans:
            for v, k in fans[:2 * model.n]:
                idx = model.fan_row(v, k)
                cols = np.concatenate([idx, [model.L + v]]).astype(np.int32)
                h.addRow(-inf, 0.0, cols.size, cols, np.concatenate([np.ones(idx.size), [-1.0]]))
                ncuts += 1
            continue
        found = model.separate_nodes(xval)
        if not found:
            break
        add_node_cuts(found)
    # an upper bound from the heuristic, then reduced-cost fixing: a column whose reduced cost
    # exceeds (upper bound - root bound) is 0 in every better solution
    ub_tour = heuristic_gtsp_tour(model.d, clusters)
    if initial_tour is not None and tp.length(list(initial_tour)) < tp.length(ub_tour):
        ub_tour = [int(v) for v in initial_tour]
    ub = tp.length(ub_tour)
    nfixed = 0
    # (only for symmetric instances: on asymmetric ones the fixing cut off optima, found by the
    # brute-force test, e.g. random_gtsp(12, 5, 2, symmetric=False))
    if model.symmetric and h.getModelStatus() == highspy.HighsModelStatus.kOptimal:
        lb = h.getInfo().objective_function_value
        rc = np.asarray(h.getSolution().col_dual)
        fix = np.flatnonzero(rc > (ub - lb) + 1e-9 * max(1.0, abs(ub)))
        if fix.size:
            h.changeColsBounds(fix.size, fix.astype(np.int32), np.zeros(fix.size), np.zeros(fix.size))
            nfixed = int(fix.size)
    # every LP optimum of the root loop bounds the optimum from below (cuts only raise it)
    root_bound = max(history) if history else None
    if remaining() is not None and remaining() <= 0:
        return Result(Status.FEASIBLE, objective=ub, bound=root_bound, solution=ub_tour,
                      message=f"gtsp: time limit in the root cut loop ({ncuts} cuts); heuristic tour kept")
    # integer phase
    h.setOptionValue("presolve", options.get("presolve", "choose"))
    h.changeColsIntegrality(ncol, np.arange(ncol, dtype=np.int32),
                            np.full(ncol, highspy.HighsVarType.kInteger))
    bound = root_bound

    def give_start(order):
        xs = np.zeros(ncol)
        a = np.asarray(order)
        b = np.roll(a, -1)
        if model.symmetric:
            a, b = np.minimum(a, b), np.maximum(a, b)
        pos = np.searchsorted(model.keys, a * model.n + b)
        xs[pos] = 1.0
        xs[model.L + np.asarray(order)] = 1.0
        sol = highspy.HighsSolution()
        sol.col_value = xs
        sol.value_valid = True
        h.setSolution(sol)

    give_start(ub_tour)
    best_order, best_len = ub_tour, ub
    rounds = 0
    while True:
        rounds += 1
        run()
        status = h.getModelStatus()
        info = h.getInfo()
        M = highspy.HighsModelStatus
        if status == M.kInfeasible:
            if nfixed:  # reduced-cost fixing removed every solution not better than the heuristic tour
                return Result(Status.OPTIMAL, objective=best_len, bound=best_len, solution=best_order,
                              message=f"gtsp: heuristic tour optimal ({nfixed} columns fixed, {ncuts} cuts)")
            return Result(Status.INFEASIBLE, message=f"gtsp: infeasible after {ncuts} cuts")
        if status not in (M.kOptimal, M.kTimeLimit, M.kInterrupt, M.kIterationLimit, M.kSolutionLimit):
            return Result(Status.ERROR, message=f"gtsp: HiGHS {h.modelStatusToString(status)}")
        db = float(info.mip_dual_bound)
        if np.isfinite(db):
            bound = db if bound is None else max(bound, db)
        has_primal = info.primal_solution_status == 2
        if not has_primal:
            return Result(Status.FEASIBLE, objective=best_len, bound=bound, solution=best_order,
                          message=f"gtsp: time limit; heuristic tour kept ({ncuts} cuts)")
        x = np.round(np.asarray(h.getSolution().col_value))
        tours = model.subtours(x)
        if status == M.kOptimal and len(tours) == 1 and len(tours[0]) == m:
            order = tours[0]
            length = tp.length(order)
            if length > best_len:  # fixing keeps only solutions better than the heuristic tour
                order, length = best_order, best_len
            return Result(Status.OPTIMAL, objective=length, bound=length, solution=order,
                          message=f"gtsp: optimal after {rounds} MILP rounds, {ncuts} cuts, {nfixed} columns fixed")
        if status != M.kOptimal:
            order = tours[0] if len(tours) == 1 and len(tours[0]) == m else _patch(model, tours)
            if tp.length(order) > best_len:
                order = best_order
            return Result(Status.FEASIBLE, objective=tp.length(order), bound=bound, solution=order,
                          message=f"gtsp: time limit after {rounds} MILP rounds, {ncuts} cluster cuts")
        masks = []
        for t in tours:
            mask = np.zeros(m, dtype=bool)
            mask[model.cluster_of[t]] = True
            masks.append(mask)
        add_cuts(masks)
        # keep the best of the patched tour and the incumbent as a starting solution for the next round
        order = _patch(model, tours)
        if tp.length(order) < best_len:
            best_order, best_len = order, tp.length(order)
        give_start(best_order)
