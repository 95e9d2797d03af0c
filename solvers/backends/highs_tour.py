"""Exact tours on HiGHS: ``"highs-bc"`` (branch-and-cut) and ``"mtz"`` (the MTZ MILP on any LP back-end).

``"highs-bc"`` solves the symmetric TSP formulation of Dantzig, Fulkerson & Johnson on the closed
reduction of a :class:`~solvers.tour.TourProblem` (an asymmetric matrix goes through the 2n-node
symmetric transformation of Jonker & Volgenant, with each node's in/out edge fixed):

.. math::

    \\min \\sum_{e} d_e x_e \\quad\\text{s.t.}\\quad x(\\delta(v)) = 2 \\;\\forall v,\\qquad
    x(E(S)) \\le |S| - 1 \\;\\forall S,\\qquad x_e \\in \\{0, 1\\}.

1. *Cutting-plane phase*: the LP with the degree rows is solved and subtour constraints are
   separated (:func:`solvers.tours.violated_subtours`: components, then Stoer–Wagner phase cuts on the
   shrunk support graph), then blossoms (:func:`solvers.tours.violated_blossoms`), in rounds until
   none is found: the root bound.
2. *Pruning*: an upper bound comes from a heuristic tour (LKH through elkai when installed, else
   nearest neighbour + 2-opt + Or-opt); edges whose LP reduced cost exceeds ``UB - LB`` (``UB - 1 -
   LB`` for integral data, where only strictly better tours matter) cannot be in a better tour and
   are fixed to 0.  When ``LB`` (rounded up for integral data) reaches ``UB`` the tour is optimal.
3. *Search* (``search=``):

   * ``"branch"``: the project's own best-first branch-and-cut on the same HiGHS LP
     (warm-started dual simplex): subtour and blossom separation at every node, cuts kept as global
     rows, branching on the edge closest to 1/2, pruning by the incumbent;
   * ``"mip"`` (default): HiGHS's MIP solver on a *fresh* model holding only the edges left
     after reduced-cost fixing (the others are deleted, not bounded at 0), the degree rows and the
     root cuts tight at the root LP optimum; ``mip_rel_gap = 0``.  No start solution is handed to
     HiGHS (``setSolution`` on a model with fixed or deleted columns and presolve on has returned
     wrong "optimal" answers in HiGHS 1.16, see :mod:`solvers.backends.highs_gtsp`): the
     incumbent is kept here, and HiGHS gets the cutoff ``objective_bound`` (strictly shorter than
     the incumbent, by at least 1 for integral data: a bound ``> UB - 1`` proves ``UB``), so that
     a MIP found infeasible proves the incumbent optimal.  An integer point with subtours (seen by
     HiGHS's improving-solution callback, which interrupts the search; HiGHS has no lazy-constraint
     callback) gets the subtour constraints of its components and the MIP is solved again.

The result carries the proven bound (``OPTIMAL`` with gap 0, or ``FEASIBLE`` with the bound so far
when ``time_limit`` is hit).

References
----------
.. [1] Dantzig, Fulkerson, Johnson (1954), Oper. Res. 2(4), 393–410.
.. [2] Padberg, Rinaldi (1991), SIAM Review 33(1), 60–100 (branch-and-cut, reduced-cost fixing).
.. [3] Jonker, Volgenant (1983), "Transforming asymmetric into symmetric traveling salesman
   problems", Oper. Res. Lett. 2(4).
.. [4] Miller, Tucker, Zemlin (1960), J. ACM 7(4).
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from ..errors import UnsupportedForm
from ..registry import Backend
from ..result import Result, Status
from ..forms import TourProblem
from ..tours import fixed_edge_penalty, nearest_neighbour_tour, tour_from_edges, violated_blossoms, violated_blossoms_by_threshold, violated_subtours, edge_components
from ..reductions.closed_tour import reduce_to_closed
from ..reductions.mtz import tour_problem_to_mtz
from ..tours.local_search import local_search

BACKENDS = [
    Backend("highs-bc", TourProblem, "solvers.backends.highs_tour:solve_branch_and_cut", ("highspy",), "highs",
            "exact", "branch-and-cut on HiGHS: subtour cuts by components and min cut, reduced-cost fixing"),
    Backend("mtz", TourProblem, "solvers.backends.highs_tour:solve_mtz", ("highspy",), "highs", "exact",
            "Miller-Tucker-Zemlin MILP on an LP back-end ('mtz:highs', 'mtz:cvxpy:SCIP', ...)"),
    Backend("highs", TourProblem, "solvers.backends.highs_tour:solve_mtz_highs", ("highspy",), "highs", "exact",
            "the Miller-Tucker-Zemlin MILP solved by HiGHS (small n; prefer 'highs-bc')"),
]


def _require_single(tp: TourProblem, name: str) -> None:
    if not tp.is_single_tour:
        raise UnsupportedForm(f"back-end {name!r} solves one salesman without clusters; "
                              f"use 'ortools' for salesmen = {tp.salesmen} / clusters")


# ----------------------------------------------------------------------------- MTZ


def solve_mtz(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None, **options) -> Result:
    """Solve ``tp`` as the MTZ MILP (:func:`solvers.tours.tour_problem_to_mtz`) on the LP back-end
    ``inner`` (default ``"highs"``); the solution is the node order."""
    from ..solving import solve

    _require_single(tp, "mtz")
    lp, decode = tour_problem_to_mtz(tp)
    res = solve(lp, inner or "highs", time_limit=time_limit, seed=seed, threads=threads, **options)
    out = Result(res.status, bound=res.bound, message=f"MTZ on {inner or 'highs'}: {res.message}", raw=res)
    if res.status.has_solution:
        out.solution = decode(res.solution)
        out.objective = tp.length(out.solution)
    return out


def solve_mtz_highs(tp: TourProblem, *, inner=None, **kw) -> Result:
    """``solve(tp, "highs")``: the MTZ MILP on HiGHS."""
    return solve_mtz(tp, inner="highs", **kw)


# ----------------------------------------------------------------------------- heuristic upper bound


def heuristic_tour(d: np.ndarray, fixed_edges=(), *, seed: int | None = None, time_limit: float | None = None) -> list[int]:
    """A good closed tour of matrix ``d`` for an upper bound: LKH (elkai) when installed, else
    nearest neighbour followed by 2-opt and Or-opt."""
    from ..registry import find_backend

    n = d.shape[0]
    if n >= 5 and find_backend("lkh", TourProblem).installed:
        from ._shared import lkh_closed_tour

        try:
            return lkh_closed_tour(d, fixed_edges, seed=seed, runs=1, time_limit=time_limit)
        except Exception:  # pragma: no cover - fall back to local search
            pass
    dd = fixed_edge_penalty(d, fixed_edges, bool(np.array_equal(d, d.T)))
    deadline = None if time_limit is None else time.perf_counter() + time_limit
    return local_search(dd, nearest_neighbour_tour(dd, 0, fixed_edges), True, deadline)


# ----------------------------------------------------------------------------- branch-and-cut


def _edge_set(red):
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


def _sec_rows(masks, u, v, m_cols):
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


def _root_blossoms(N, u, v, x):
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


def _blossom_rows(combs, u, v, m_cols):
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


def _configured_highs(threads, seed, options):
    """A quiet HiGHS object with the run's ``threads``, ``seed`` and verbatim options."""
    from ._shared import configured_highs

    return configured_highs(threads, seed, options)


def _add_rows(h, A, rhs):
    import highspy

    A = A.tocsr()
    h.addRows(A.shape[0], np.full(A.shape[0], -highspy.kHighsInf), rhs, A.nnz, A.indptr[:-1].astype(np.int32),
              A.indices.astype(np.int32), A.data)


def solve_branch_and_cut(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None,
                         upper_bound: str = "auto", max_lp_rounds: int = 1000, blossoms: bool = True,
                         interrupt_on_subtour: bool = True, search: str = "mip", **options) -> Result:
    """Exact branch-and-cut for a single-salesman :class:`TourProblem` on HiGHS (see the module doc).

    Parameters
    ----------
    tp : TourProblem
        One salesman, no clusters; symmetric or asymmetric, closed or open, fixed edges allowed.
    time_limit : float, optional
        Seconds for the whole run; when hit, the best tour so far comes back ``FEASIBLE`` with the
        bound so far.
    upper_bound : {"auto", "lkh", "local", "none"}
        Heuristic for the initial tour (``"auto"``: LKH when installed).
    search : {"mip", "branch"}
        The search after the root (see the module doc).
    blossoms : bool
        Separate blossom inequalities as well as subtour constraints.
    interrupt_on_subtour : bool
        With ``search="mip"``: stop HiGHS at the first improving integer point with subtours.
    **options
        HiGHS options passed verbatim to the LP/MIP solves.

    Returns
    -------
    Result
        ``solution`` the node order, ``bound`` the proven lower bound, ``message`` counts of cuts,
        fixed edges and MIP rounds.

    Examples
    --------
    >>> from solvers import solve, TourProblem
    >>> p = np.random.default_rng(0).random((12, 2))
    >>> r = solve(TourProblem(np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1))), "highs-bc")
    >>> r.status.name, r.gap
    ('OPTIMAL', 0.0)
    """
    import highspy

    _require_single(tp, "highs-bc")
    t0 = time.perf_counter()
    deadline = None if time_limit is None else t0 + float(time_limit)
    red = reduce_to_closed(tp)
    D = red.distances
    if red.n <= 3:  # every closed order is optimal for m <= 3 when symmetric; try both for asymmetric
        cands = [list(range(red.n)), [0] + list(range(red.n - 1, 0, -1))]
        best = min(cands, key=lambda o: float(D[o, np.roll(o, -1)].sum()))
        order = red.decode(best)
        if tp.violations(order):
            return Result(Status.INFEASIBLE, message="no tour uses every fixed edge")
        return Result(Status.OPTIMAL, solution=order, objective=tp.length(order), bound=tp.length(order),
                      message="enumerated")
    integral = bool(np.array_equal(D, np.round(D)))
    off = D + np.diag(np.full(red.n, np.inf))
    if red.symmetric:  # every tour uses two edges at each node: half the two cheapest per node
        trivial_lb = 0.5 * float(np.sort(off, axis=1)[:, :2].sum())
    else:
        trivial_lb = max(float(off.min(axis=1).sum()), float(off.min(axis=0).sum()))
    N, u, v, cost, fixed, to_order, from_order = _edge_set(red)
    E = u.size

    def remaining():
        return None if deadline is None else deadline - time.perf_counter()

    # -- upper bound
    ub_order = None
    if upper_bound != "none":
        if upper_bound == "local":
            dd = fixed_edge_penalty(D, red.fixed_edges, red.symmetric)
            closed = local_search(dd, nearest_neighbour_tour(dd, 0, red.fixed_edges), True, None)
        else:
            rem = remaining()
            closed = heuristic_tour(D, red.fixed_edges, seed=seed,
                                    time_limit=None if rem is None else max(0.1, 0.3 * rem))
        ub_order = from_order(closed)
    edge_id = {}

    def order_x(order):
        a = np.asarray(order)
        b = np.roll(a, -1)
        lo_, hi_ = np.minimum(a, b), np.maximum(a, b)
        if not edge_id:
            edge_id.update({(int(p), int(q)): k for k, (p, q) in enumerate(zip(u, v))})
        x = np.zeros(E)
        for p, q in zip(lo_.tolist(), hi_.tolist()):
            k = edge_id.get((p, q))
            if k is None:
                return None
            x[k] = 1.0
        return x if (x[fixed] == 1).all() else None

    ub_x = order_x(ub_order) if ub_order is not None else None
    ub = float(cost @ ub_x) if ub_x is not None else np.inf

    def result(status, x_best, lb, msg):
        if x_best is None:
            return Result(Status.NO_SOLUTION if status is not Status.INFEASIBLE else status, bound=lb, message=msg)
        sel = x_best > 0.5
        closed = tour_from_edges(N, u[sel], v[sel])
        order = red.decode(to_order(closed))
        obj = tp.length(order)
        if status is Status.OPTIMAL:
            lb = obj
        return Result(status, solution=order, objective=obj, bound=None if lb is None else float(min(lb, obj)),
                      message=msg)

    # -- LP with degree rows
    h = _configured_highs(threads, seed, options)
    deg = sp.csc_matrix((np.ones(2 * E), (np.concatenate([u, v]), np.tile(np.arange(E), 2))), shape=(N, E))
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = E, N
    lp.col_cost_ = cost
    lp.col_lower_ = fixed.astype(float)
    lp.col_upper_ = np.ones(E)
    lp.row_lower_ = np.full(N, 2.0)
    lp.row_upper_ = np.full(N, 2.0)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = deg.indptr
    lp.a_matrix_.index_ = deg.indices
    lp.a_matrix_.value_ = deg.data
    lp.a_matrix_.num_col_, lp.a_matrix_.num_row_ = E, N
    h.passModel(lp)

    mip_phase = [False]

    def run():
        rem = remaining()
        if rem is not None:
            if rem <= 0:
                return False
            # HiGHS's LP solver checks the object's total run time, its MIP solver the time of this run
            h.setOptionValue("time_limit", float(rem if mip_phase[0] else h.getRunTime() + rem))
        h.run()
        return True

    n_cuts = 0
    n_blossoms = 0
    lb = trivial_lb
    rounds = 0
    M = h.getModelStatus
    MS = highspy.HighsModelStatus
    pool: list = []  # the cut rows, in the LP's order after the degree rows
    while rounds < max_lp_rounds:
        rounds += 1
        if not run():
            return result(Status.FEASIBLE, ub_x, lb, f"time limit in the cutting-plane phase after {n_cuts} cuts")
        st = M()
        if st == MS.kInfeasible:
            return Result(Status.INFEASIBLE, message="the degree and fixed-edge constraints are infeasible")
        if st != MS.kOptimal:
            return result(Status.FEASIBLE, ub_x, lb, f"LP stopped: {h.modelStatusToString(st)}")
        x = np.asarray(h.getSolution().col_value)
        lb = float(h.getInfo().objective_function_value)
        cuts = violated_subtours(N, u, v, x)
        if cuts:
            A, rhs = _sec_rows(cuts, u, v, E)
            _add_rows(h, A, rhs)
            pool.append((A, rhs))
            n_cuts += len(cuts)
            continue
        combs = _root_blossoms(N, u, v, x) if blossoms else []
        if not combs:
            break
        A, rhs = _blossom_rows(combs, u, v, E)
        _add_rows(h, A, rhs)
        pool.append((A, rhs))
        n_blossoms += len(combs)
    lb_r = np.ceil(lb - 1e-6) if integral else lb
    sel = x > 0.5
    if np.all((x < 1e-9) | (x > 1 - 1e-9)):
        closed = tour_from_edges(N, u[sel], v[sel])
        if closed is not None:
            return result(Status.OPTIMAL, np.round(x), lb, f"LP optimum is a tour; {n_cuts} subtour cuts")
    if ub_x is not None and lb_r >= ub - 1e-6 * max(1.0, abs(ub)):
        return result(Status.OPTIMAL, ub_x, ub, f"subtour bound meets the heuristic tour; {n_cuts} subtour cuts")
    # -- reduced-cost fixing
    n_fixed = 0
    drop = np.zeros(E, dtype=bool)
    if ub_x is not None:
        rc = np.asarray(h.getSolution().col_dual)
        slack = ub - lb + 1e-6 * max(1.0, abs(ub))
        if integral:
            slack = ub - 1 - lb + 1e-6  # only strictly better (integral) tours are of interest now
        # (the incumbent's own edges may go too: it is kept outside the LP, only shorter tours are sought)
        drop = (rc > slack) & (x < 1e-9) & ~fixed
        if drop.any():
            idx = np.flatnonzero(drop).astype(np.int32)
            h.changeColsBounds(idx.size, idx, np.zeros(idx.size), np.zeros(idx.size))
            n_fixed = int(idx.size)
    if search == "branch":
        return _branch_and_bound(h, run, remaining, N, u, v, cost, integral, fixed, ub_x, lb, blossoms, result,
                                 n_cuts + n_blossoms, n_fixed)
    # -- MIP rounds, on a fresh model (see :func:`_mip_search`)
    return _mip_search(h, N, u, v, cost, fixed, integral, ub_x, lb, drop, pool, threads, seed, options,
                       remaining, interrupt_on_subtour, result,
                       f"root bound {lb:.6g} after {rounds} LP rounds, {n_cuts} subtour cuts, {n_blossoms} blossoms, "
                       f"{n_fixed} edges fixed by reduced cost")


def _mip_search(h, N, u, v, cost, fixed, integral, ub_x, lb, drop, pool, threads, seed, options, remaining,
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
    rows = np.asarray(h.getSolution().row_value)[N:]
    if pool:
        P = sp.vstack([A for A, _ in pool]).tocsr()
        prhs = np.concatenate([r for _, r in pool])
        tight = rows >= prhs - 1e-6 if rows.size == prhs.size else np.ones(prhs.size, dtype=bool)
        P, prhs = P[tight][:, keep], prhs[tight]
    else:
        P, prhs = sp.csr_matrix((0, k)), np.zeros(0)
    m = _configured_highs(threads, seed, options)
    inf = highspy.kHighsInf
    deg = sp.csr_matrix((np.ones(2 * k), (np.concatenate([ku, kv]), np.tile(np.arange(k), 2))), shape=(N, k))
    m.addVars(k, kfixed.astype(float), np.ones(k))
    m.changeColsCost(k, np.arange(k, dtype=np.int32), cost[keep])
    m.addRows(N, np.full(N, 2.0), np.full(N, 2.0), deg.nnz, deg.indptr[:-1].astype(np.int32),
              deg.indices.astype(np.int32), deg.data)
    if P.shape[0]:
        _add_rows(m, P, prhs)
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
        A, rhs = _sec_rows(masks, ku, kv, k)
        _add_rows(m, A, rhs)
        n_sec += len(masks)


def _separate_and_resolve(h, run, N, u, v, E, blossoms, max_rounds, ub_cut):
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
            A, rhs = _sec_rows(cuts, u, v, E)
        else:
            combs = violated_blossoms(N, u, v, x) if blossoms else []
            if not combs:
                return "ok", x, lb, added
            A, rhs = _blossom_rows(combs, u, v, E)
        _add_rows(h, A, rhs)
        added += A.shape[0]
        if lb - last < 1e-9 * max(1.0, abs(lb)) and not cuts:
            return "ok", x, lb, added  # tailing off on blossoms: branch instead
        last = lb
    return "ok", x, lb, added


def _branch_and_bound(h, run, remaining, N, u, v, cost, integral, fixed, ub_x, root_lb, blossoms, result,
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
        state, x, lb, added = _separate_and_resolve(h, run, N, u, v, E, blossoms, 50, cutoff())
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
