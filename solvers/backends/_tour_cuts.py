"""The cut loop and the integer phase of ``"highs-bc"`` (the TSP branch-and-cut on HiGHS): candidate edges,
subtour and blossom rows, the MIP search with subtour cuts, the separate-and-resolve round and the
branch-and-bound over fractional edges; not a back-end itself."""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from ..result import Result, Status
from ..tours import (
    edge_components,
    tour_from_edges,
    violated_blossoms,
    violated_blossoms_by_threshold,
    violated_subtours,
)
from ._shared import configured_highs


def edge_set(red):
    """Symmetric edge list ``(n_sym, u, v, cost, fixed, to_order)`` of the closed reduction."""
    D = red.distances
    m = red.n
    if red.symmetric:
        u, v = np.triu_indices(m, 1)
        cost = D[u, v]
        fixed = np.zeros(u.size, dtype=bool)
        if red.fixed_edges:
            fe = np.array([sorted(e) for e in red.fixed_edges])
            idx = {(int(a), int(b)): k for k, (a, b) in enumerate(zip(u, v))} if u.size < 2_000_000 else None
            for a, b in fe:
                fixed[idx[(int(a), int(b))]] = True

        def to_order(order):
            return list(order)

        def from_order(order):
            return list(order)

        return m, u, v, cost, fixed, to_order, from_order
    # Jonker-Volgenant: node i (in) and m + i (out); edge (i, m+i) fixed; edge (m+i, j) is arc i -> j.
    ii, jj = np.nonzero(~np.eye(m, dtype=bool))
    u = np.concatenate([np.arange(m), jj])
    v = np.concatenate([m + np.arange(m), m + ii])
    cost = np.concatenate([np.zeros(m), D[ii, jj]])
    fixed = np.concatenate([np.ones(m, dtype=bool), np.zeros(ii.size, dtype=bool)])
    if red.fixed_edges:
        pos = {(int(a), int(b)): m + k for k, (a, b) in enumerate(zip(ii, jj))}
        for a, b in red.fixed_edges:
            fixed[pos[(int(a), int(b))]] = True
    lo = np.minimum(u, v)
    hi = np.maximum(u, v)

    def to_order(order):  # symmetric order on 2m nodes -> directed order on m nodes
        o = list(order)
        k = o.index(0)
        o = o[k:] + o[:k]
        if o[1] != m:  # walk 0 -> m (out copy of 0) -> in copy of the successor
            o = [o[0]] + o[1:][::-1]
        return [w for w in o if w < m]

    def from_order(order):
        out = []
        for w in order:
            out += [int(w), m + int(w)]
        return out

    return 2 * m, lo, hi, cost, fixed, to_order, from_order


def sec_rows(masks, u, v, m_cols):
    """Rows ``x(E(S)) <= |S| - 1`` for node masks ``S`` (sparse, vectorised per set)."""
    rows, cols = [], []
    rhs = []
    for r, S in enumerate(masks):
        inside = np.flatnonzero(S[u] & S[v])
        rows.append(np.full(inside.size, r))
        cols.append(inside)
        rhs.append(float(S.sum() - 1))
    rows = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
    cols = np.concatenate(cols) if cols else np.zeros(0, dtype=np.int64)
    A = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(len(masks), m_cols))
    return A, np.array(rhs)


def root_blossoms(N, u, v, x):
    """Violated blossoms at the root: Padberg & Hong's (:func:`solvers.tours.violated_blossoms`) and
    Grötschel & Holland's threshold ones (:func:`solvers.tours.violated_blossoms_by_threshold`),
    without repeats."""
    out, seen = [], set()
    for H, teeth, rhs in violated_blossoms(N, u, v, x) + violated_blossoms_by_threshold(N, u, v, x):
        key = (H.tobytes(), tuple(sorted(teeth.tolist())))
        if key not in seen:
            seen.add(key)
            out.append((H, teeth, rhs))
    return out


def blossom_rows(combs, u, v, m_cols):
    """Rows ``x(E(H)) + x(teeth) <= rhs`` for the blossoms of :func:`solvers.tours.violated_blossoms`."""
    rows, cols, rhs = [], [], []
    for r, (H, teeth, b) in enumerate(combs):
        idx = np.concatenate([np.flatnonzero(H[u] & H[v]), teeth])
        rows.append(np.full(idx.size, r))
        cols.append(idx)
        rhs.append(float(b))
    A = sp.csr_matrix((np.ones(sum(c.size for c in cols)), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(len(combs), m_cols))
    return A, np.array(rhs)


def configured_tour_highs(threads, seed, options):
    """A quiet HiGHS object with the run's ``threads``, ``seed`` and verbatim options."""
    return configured_highs(threads, seed, options, method="highs-bc")


def add_rows(h, A, rhs):
    import highspy

    A = A.tocsr()
    h.addRows(A.shape[0], np.full(A.shape[0], -highspy.kHighsInf), rhs, A.nnz, A.indptr[:-1].astype(np.int32),
              A.indices.astype(np.int32), A.data)


def mip_search(h, N, u, v, cost, fixed, integral, ub_x, lb, drop, pool, threads, seed, options, remaining,
                interrupt_on_subtour, result, done_msg):
    """HiGHS's MIP on a fresh model: the edges left after reduced-cost fixing (fixed edges are
    *deleted*, not bounded), the degree rows and the root cuts tight at the root LP optimum.

    No start solution is handed to HiGHS (``setSolution`` on a model with fixed/deleted columns
    and presolve on has returned wrong "optimal" answers in HiGHS 1.16, see ``highs_gtsp``): the
    incumbent is kept here, and HiGHS gets the cutoff ``objective_bound`` instead (a tour must be
    strictly shorter than the incumbent, by at least 1 for integral data: *bound > UB - 1 proves
    UB*), so that a MIP found infeasible proves the incumbent optimal.  An integer point with
    subtours (seen by the improving-solution callback, which interrupts HiGHS) gets the subtour
    constraints of its components, and the MIP is solved again.
    """
    import highspy

    MS = highspy.HighsModelStatus
    E = u.size
    keep = np.flatnonzero(~drop)
    k = keep.size
    ku, kv, kfixed = u[keep], v[keep], fixed[keep]
    # root cuts tight at the root LP optimum, restricted to the kept columns
    if pool:
        P = sp.vstack([A for A, _ in pool]).tocsr()
        prhs = np.concatenate([r for _, r in pool])
        rows = P @ np.asarray(h.getSolution().col_value)  # the pool's own activity (h's rows may differ in form)
        tight = rows >= prhs - 1e-6
        P, prhs = P[tight][:, keep], prhs[tight]
    else:
        P, prhs = sp.csr_matrix((0, k)), np.zeros(0)
    m = configured_tour_highs(threads, seed, options)
    inf = highspy.kHighsInf
    deg = sp.csr_matrix((np.ones(2 * k), (np.concatenate([ku, kv]), np.tile(np.arange(k), 2))), shape=(N, k))
    m.addVars(k, kfixed.astype(float), np.ones(k))
    m.changeColsCost(k, np.arange(k, dtype=np.int32), cost[keep])
    m.addRows(N, np.full(N, 2.0), np.full(N, 2.0), deg.nnz, deg.indptr[:-1].astype(np.int32),
              deg.indices.astype(np.int32), deg.data)
    if P.shape[0]:
        add_rows(m, P, prhs)
    m.changeColsIntegrality(k, np.arange(k, dtype=np.int32), np.full(k, highspy.HighsVarType.kInteger))
    m.setOptionValue("mip_rel_gap", 0.0)  # HiGHS's default 1e-4 would stop short of a proof
    m.setOptionValue("mip_abs_gap", 1.0 - 1e-6 if integral else 1e-9 * max(1.0, abs(lb)))

    def full(xk):
        x = np.zeros(E)
        x[keep] = np.round(xk[:k])
        return x

    def is_tour(x):
        sel_ = x > 0.5
        return tour_from_edges(N, u[sel_], v[sel_]) is not None

    best_x = ub_x
    n_fixed_cols = E - k
    bound = lb
    found: list[np.ndarray] = []  # integer points with subtours seen by the callback this round
    tours_found: list[np.ndarray] = []
    interrupted = [False]

    def on_improving(e):
        xs = full(np.asarray(e.data_out.mip_solution))
        if is_tour(xs):
            tours_found.append(xs)
        else:
            found.append(xs)
            if interrupt_on_subtour:
                interrupted[0] = True

    def on_interrupt(e):
        e.data_in.user_interrupt = bool(interrupted[0])

    m.cbMipImprovingSolution.subscribe(on_improving)
    m.cbMipInterrupt.subscribe(on_interrupt)

    def incumbent_value():
        return np.inf if best_x is None else float(cost @ best_x)

    def cutoff(value):
        if not np.isfinite(value):
            return inf
        return value - 0.5 if integral else value - 1e-9 * max(1.0, abs(value))

    def proves(b):
        ub = incumbent_value()
        return np.isfinite(ub) and (b > ub - 1 + 1e-6 if integral else b >= ub - 1e-9 * max(1.0, abs(ub)))

    n_sec = 0
    mip_rounds = 0
    round_seconds = []
    while True:
        mip_rounds += 1
        found.clear()
        tours_found.clear()
        interrupted[0] = False
        m.setOptionValue("objective_bound", float(cutoff(incumbent_value())))
        rem = remaining()
        if rem is not None:
            if rem <= 0:
                return result(Status.FEASIBLE, best_x, bound, f"time limit before MIP round {mip_rounds}")
            m.setOptionValue("time_limit", float(rem))
        t_run = time.perf_counter()
        m.run()
        round_seconds.append(time.perf_counter() - t_run)
        for xs in tours_found:
            if float(cost @ xs) < incumbent_value() - 1e-9:
                best_x = xs
        st = m.getModelStatus()
        info = m.getInfo()
        msg = (f"{done_msg}; MIP on {k} of {E} edges ({n_fixed_cols} deleted) with "
               f"{P.shape[0]} root cuts, {n_sec} more subtour cuts, {mip_rounds} MIP rounds "
               f"({', '.join(f'{t:.2f}' for t in round_seconds)} s)")
        if st == MS.kInfeasible:
            if best_x is not None:  # nothing shorter than the incumbent is left
                return result(Status.OPTIMAL, best_x, incumbent_value(), msg)
            return Result(Status.INFEASIBLE, message="no tour satisfies the fixed edges")
        db = float(info.mip_dual_bound)
        if np.isfinite(db):  # with the cutoff and fixing it bounds only the tours shorter than the incumbent
            bound = max(bound, min(db, incumbent_value()))
        if interrupted[0] and found:
            pass  # a subtour point: cut it off and solve again
        elif info.primal_solution_status == 2:
            x = full(np.asarray(m.getSolution().col_value))
            if is_tour(x):
                if float(cost @ x) < incumbent_value() - 1e-9:
                    best_x = x
                if st == MS.kOptimal:
                    return result(Status.OPTIMAL, best_x, incumbent_value(), msg)
                return result(Status.FEASIBLE, best_x, bound, f"MIP stopped: {m.modelStatusToString(st)}; {msg}")
            if st != MS.kOptimal:
                return result(Status.FEASIBLE if best_x is not None else Status.NO_SOLUTION, best_x, bound,
                              f"MIP stopped: {m.modelStatusToString(st)}; {msg}")
            found.append(x)
        else:
            if st == MS.kOptimal and proves(db):
                return result(Status.OPTIMAL, best_x, incumbent_value(), msg)
            return result(Status.FEASIBLE if best_x is not None else Status.NO_SOLUTION, best_x, bound,
                          f"MIP stopped: {m.modelStatusToString(st)}; {msg}")
        if proves(bound):
            return result(Status.OPTIMAL, best_x, incumbent_value(), msg)
        masks = []
        for xs in found:
            sel_ = xs > 0.5
            count, labels = edge_components(N, u[sel_], v[sel_])
            masks += [labels == c if 2 * (labels == c).sum() <= N else labels != c for c in range(count)]
        A, rhs = sec_rows(masks, ku, kv, k)
        add_rows(m, A, rhs)
        n_sec += len(masks)


def separate_and_resolve(h, run, N, u, v, E, blossoms, max_rounds, ub_cut):
    """Cutting-plane loop at a node: ``(state, x, lb, cuts added)``, state ``"ok"``, ``"infeasible"``,
    ``"pruned"`` (bound reaches ``ub_cut``), ``"time"`` or ``"error"``."""
    import highspy

    MS = highspy.HighsModelStatus
    added = 0
    x = lb = None
    last = -np.inf
    for _ in range(max_rounds):
        if not run():
            return "time", x, lb, added
        st = h.getModelStatus()
        if st == MS.kInfeasible:
            return "infeasible", None, None, added
        if st == MS.kTimeLimit:
            return "time", x, lb, added
        if st != MS.kOptimal:
            return "error", None, None, added
        x = np.asarray(h.getSolution().col_value)
        lb = float(h.getInfo().objective_function_value)
        if lb >= ub_cut:
            return "pruned", x, lb, added
        cuts = violated_subtours(N, u, v, x)
        if cuts:
            A, rhs = sec_rows(cuts, u, v, E)
        else:
            combs = violated_blossoms(N, u, v, x) if blossoms else []
            if not combs:
                return "ok", x, lb, added
            A, rhs = blossom_rows(combs, u, v, E)
        add_rows(h, A, rhs)
        added += A.shape[0]
        if lb - last < 1e-9 * max(1.0, abs(lb)) and not cuts:
            return "ok", x, lb, added  # tailing off on blossoms: branch instead
        last = lb
    return "ok", x, lb, added


def tour_branch_and_bound(h, run, remaining, N, u, v, cost, integral, fixed, ub_x, root_lb, blossoms, result,
                      n_cuts, n_fixed):
    """Best-first branch-and-cut over the LP kept in ``h`` (cuts are global rows; branching changes
    column bounds): subtour and blossom separation at every node, pruning by the incumbent."""
    import heapq

    E = u.size
    lp = h.getLp()
    base_lo = np.asarray(lp.col_lower_, dtype=float).copy()
    base_hi = np.asarray(lp.col_upper_, dtype=float).copy()
    best_x = ub_x
    best = np.inf if ub_x is None else float(cost @ ub_x)

    def cutoff():
        if not np.isfinite(best):
            return np.inf
        return best - 1 + 1e-6 if integral else best - 1e-9 * max(1.0, abs(best))

    heap = [(root_lb, 0, ())]
    counter = 1
    nodes = 0
    current: dict[int, float] = {}
    while heap:
        node_lb, _, fixes = heapq.heappop(heap)
        if node_lb >= cutoff():
            continue
        rem = remaining()
        if rem is not None and rem <= 0:
            heap.append((node_lb, 0, fixes))
            break
        nodes += 1
        # move the bounds from the current node's fixings to this node's
        want = dict(fixes)
        changed = set(current) | set(want)
        if changed:
            idx = np.array(sorted(changed), dtype=np.int32)
            lo = np.array([want.get(int(k), base_lo[k]) for k in idx], dtype=float)
            hi = np.array([want.get(int(k), base_hi[k]) for k in idx], dtype=float)
            h.changeColsBounds(idx.size, idx, lo, hi)
        current = want
        state, x, lb, added = separate_and_resolve(h, run, N, u, v, E, blossoms, 50, cutoff())
        n_cuts += added
        if state == "time":
            heap.append((node_lb, 0, fixes))
            break
        if state in ("infeasible", "pruned"):
            continue
        if state == "error":
            return result(Status.FEASIBLE if best_x is not None else Status.NO_SOLUTION, best_x,
                          min(n[0] for n in heap + [(node_lb,)]), "LP error inside branch-and-cut")
        frac = np.abs(x - np.round(x))
        if frac.max() < 1e-6:
            xi = np.round(x)
            sel = xi > 0.5
            if tour_from_edges(N, u[sel], v[sel]) is not None and float(cost @ xi) < best - 1e-9:
                best, best_x = float(cost @ xi), xi
            continue
        score = np.where(frac > 1e-6, -np.abs(x - 0.5), -np.inf)
        j = int(np.argmax(score))
        for val in (1.0, 0.0):
            heapq.heappush(heap, (lb, counter, fixes + ((j, val),)))
            counter += 1
    if heap:
        bound = min(n[0] for n in heap)
        if integral:
            bound = float(np.ceil(bound - 1e-6))
        return result(Status.FEASIBLE if best_x is not None else Status.NO_SOLUTION, best_x, bound,
                      f"time limit in branch-and-cut after {nodes} nodes")
    if best_x is None:
        return Result(Status.INFEASIBLE, message="no tour satisfies the fixed edges")
    return result(Status.OPTIMAL, best_x, best,
                  f"{n_cuts} cuts, {n_fixed} edges fixed by reduced cost, {nodes} branch-and-cut nodes")
