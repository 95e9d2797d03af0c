"""Exact tours on HiGHS: ``"highs-bc"`` (branch-and-cut) and ``"mtz"`` (the MTZ MILP on any LP back-end).

``"highs-bc"`` solves the symmetric TSP formulation of Dantzig, Fulkerson & Johnson on the closed
reduction of a :class:`~solvers.tour.TourProblem` (an asymmetric matrix goes through the 2n-node
symmetric transformation of Jonker & Volgenant, with each node's in/out edge fixed):

.. math::

    \\min \\sum_{e} d_e x_e \\quad\\text{s.t.}\\quad x(\\delta(v)) = 2 \\;\\forall v,\\qquad
    x(E(S)) \\le |S| - 1 \\;\\forall S,\\qquad x_e \\in \\{0, 1\\}.

1. *Cutting-plane phase* (``"mip"`` and ``"branch"``; ``"cut"`` below): the LP with the degree rows is solved and subtour constraints are
   separated (:func:`solvers.tours.violated_subtours`: components, then Stoer–Wagner phase cuts on the
   shrunk support graph), then blossoms (:func:`solvers.tours.violated_blossoms`), in rounds until
   none is found: the root bound.
2. *Pruning*: an upper bound comes from a heuristic tour (LKH through elkai when installed, else
   nearest neighbour + 2-opt + Or-opt); edges whose LP reduced cost exceeds ``UB - LB`` (``UB - 1 -
   LB`` for integral data, where only strictly better tours matter) cannot be in a better tour and
   are fixed to 0.  When ``LB`` (rounded up for integral data) reaches ``UB`` the tour is optimal.
3. *Search* (``search=``):

   * ``"cut"`` (default): the sparse branch-and-cut of :mod:`solvers.backends._tour_bc`: the LP over
     k-nearest-neighbour and LKH-tour edges of the matrix (no coordinates needed: geodesic matrices
     work the same) with reduced-cost pricing over all edges, cuts kept as node sets with a pool
     (segment and min-cut subtours, blossoms, combs with tight-set teeth), reduced-cost fixing over
     all edges, then best-first branch-and-cut with strong branching; ``Result.metrics`` holds the
     bound's kind, the cut families and the node count.  A matrix asymmetric only by rounding noise
     (``|d_ij - d_ji| <= 1e-9 max|d|``, as shortest-path matrices are) is solved on its symmetric
     part, the bound lowered by ``n max|d - d^T| / 2``;
   * ``"cut-mip"``: the same root, then HiGHS's MIP as below;
   * ``"branch"``: the project's own best-first branch-and-cut on the same HiGHS LP
     (warm-started dual simplex): subtour and blossom separation at every node, cuts kept as global
     rows, branching on the edge closest to 1/2, pruning by the incumbent;
   * ``"mip"``: HiGHS's MIP solver on a *fresh* model holding only the edges left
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

import dataclasses
import time

import numpy as np
import scipy.sparse as sp

from ..errors import UnsupportedForm
from ..forms import TourProblem
from ..reductions.closed_tour import reduce_to_closed
from ..reductions.mtz import tour_problem_to_mtz
from ..registry import Backend, find_backend
from ..result import Result, Status
from ..solving import solve
from ..tours import fixed_edge_penalty, nearest_neighbour_tour, tour_from_edges, violated_subtours
from ..tours.local_search import local_search
from ._shared import lkh_closed_tour, run_in_child, single_tour_only
from ._tour_bc import sparse_branch_and_cut
from ._tour_cuts import (
    add_rows,
    blossom_rows,
    configured_tour_highs,
    edge_set,
    mip_search,
    root_blossoms,
    sec_rows,
    tour_branch_and_bound,
)

BACKENDS = [
    Backend("highs-bc", TourProblem, "solvers.backends.highs_tour:solve_branch_and_cut", ("highspy",), "highs",
            "exact", "branch-and-cut on HiGHS: subtour cuts by components and min cut, reduced-cost fixing", accepts=single_tour_only),
    Backend("mtz", TourProblem, "solvers.backends.highs_tour:solve_mtz", ("highspy",), "highs", "exact",
            "Miller-Tucker-Zemlin MILP on an LP back-end ('mtz:highs', 'mtz:cvxpy:SCIP', ...)", accepts=single_tour_only),
    Backend("highs", TourProblem, "solvers.backends.highs_tour:solve_mtz_highs", ("highspy",), "highs", "exact",
            "the Miller-Tucker-Zemlin MILP solved by HiGHS (small n; prefer 'highs-bc')", accepts=single_tour_only),
]


def _require_single(tp: TourProblem, name: str) -> None:
    if not tp.is_single_tour:
        raise UnsupportedForm(f"back-end {name!r} solves one salesman without clusters; "
                              f"use 'ortools' for salesmen = {tp.salesmen} / clusters")


# ----------------------------------------------------------------------------- MTZ


def solve_mtz(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
              **options) -> Result:
    """Solve ``tp`` as the MTZ MILP (:func:`solvers.tours.tour_problem_to_mtz`) on the LP back-end
    ``inner`` (default ``"highs"``); the solution is the node order."""
    _require_single(tp, "mtz")
    t0 = time.perf_counter()
    lp, decode = tour_problem_to_mtz(tp)
    left = None if time_limit is None else max(1e-3, time_limit - (time.perf_counter() - t0))  # the build counts
    res = solve(lp, inner or "highs", time_limit=left, seed=seed, threads=threads, verbose=verbose, **options)
    out = Result(res.status, bound=res.bound, message=f"MTZ on {inner or 'highs'}: {res.message}", raw=res,
                 termination=res.termination)
    if res.status.has_solution:
        out.solution = decode(res.solution)
        out.objective = tp.length(out.solution)
    return out


def solve_mtz_highs(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
                    **kw) -> Result:
    """``solve(tp, "highs")``: the MTZ MILP on HiGHS."""
    return solve_mtz(tp, time_limit=time_limit, seed=seed, threads=threads, inner="highs", verbose=verbose, **kw)


# ----------------------------------------------------------------------------- heuristic upper bound


def lkh_runs(n: int) -> int:
    """LKH's ``RUNS`` for the starting tour of an ``n``-node branch-and-cut: one below 400 nodes, then
    one more per 200 nodes.  A run costs 2-4 s at 500 nodes, against a 600 s limit in the benchmark; with
    seed 1, d493's first run ends 2 above the optimum and the best of three finds it
    (``benchmarks/results/tsp.md``).

    Examples
    --------
    >>> lkh_runs(100), lkh_runs(493), lkh_runs(1002)
    (1, 3, 6)
    """
    return 1 if n < 400 else 1 + n // 200


def heuristic_tour(d: np.ndarray, fixed_edges=(), *, seed: int | None = None, time_limit: float | None = None,
                   info: dict | None = None) -> list[int]:
    """A good closed tour of matrix ``d`` for an upper bound: LKH (elkai) when installed, with
    :func:`lkh_runs` runs, else nearest neighbour followed by 2-opt and Or-opt.  With ``time_limit`` LKH
    runs in a child process killed at the limit (its subgradient ascent cannot be interrupted), the
    local search then taking over with what is left.  ``info["start"]`` says which gave the tour."""
    n = d.shape[0]
    t0 = time.perf_counter()
    info = {} if info is None else info
    info["start"] = "local search (no LKH)"
    if n >= 5 and find_backend("lkh", TourProblem).installed:
        kw = {"seed": seed, "runs": lkh_runs(n), "initial_period": min(max(n // 2, 1), 100)}
        info["start"] = "local search (the LKH child returned no tour)"
        try:
            if time_limit is None:
                info["start"] = "lkh"
                return lkh_closed_tour(d, fixed_edges, **kw)
            done, order = run_in_child(_lkh_call, (d, tuple(fixed_edges), kw, 0.7 * time_limit), 0.8 * time_limit)
            if done and order is not None:
                info["start"] = "lkh"
                return list(order)
            if not done:
                info["start"] = f"local search (LKH stopped at {0.8 * time_limit:.3g} s)"
        except Exception as exc:  # pragma: no cover - fall back to local search
            info["start"] = f"local search (LKH failed: {type(exc).__name__})"
        if time_limit is not None:
            time_limit = max(0.05, time_limit - (time.perf_counter() - t0))
    dd = fixed_edge_penalty(d, fixed_edges, bool(np.array_equal(d, d.T)))
    deadline = None if time_limit is None else time.perf_counter() + time_limit
    return local_search(dd, nearest_neighbour_tour(dd, 0, fixed_edges), True, deadline)


def _lkh_call(d, fixed_edges, kw, seconds):
    return lkh_closed_tour(d, list(fixed_edges), time_limit=seconds, **kw)


# ----------------------------------------------------------------------------- branch-and-cut


#: the values of ``search=`` and ``upper_bound=`` of :func:`solve_branch_and_cut`.
SEARCHES = ("cut", "cut-mip", "mip", "branch")
UPPER_BOUNDS = ("auto", "lkh", "local", "none")


def solve_branch_and_cut(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None,
                         upper_bound: str = "auto", max_lp_rounds: int = 1000, blossoms: bool = True,
                         interrupt_on_subtour: bool = True, search: str = "cut", verbose: bool = False,
                         **options) -> Result:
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
    search : {"cut", "cut-mip", "mip", "branch"}
        ``"cut"`` (default): the sparse branch-and-cut of :mod:`solvers.backends._tour_bc` (candidate
        edges, pricing, combs, strong branching); ``"cut-mip"``: its root, then HiGHS's MIP;
        ``"mip"`` / ``"branch"``: the dense root and HiGHS's MIP or the simple branch-and-bound (see
        the module doc).  Another value is a ``ValueError`` before any solving.
    blossoms : bool
        Separate blossom inequalities as well as subtour constraints.
    interrupt_on_subtour : bool
        With ``search="mip"``: stop HiGHS at the first improving integer point with subtours.
    verbose : bool
        HiGHS's log of the LP and MIP solves (``output_flag``).
    **options
        HiGHS options passed verbatim to the LP/MIP solves (an unknown name is a ``TypeError``).

    Returns
    -------
    Result
        ``solution`` the node order, ``bound`` the proven lower bound, ``message`` counts of cuts,
        fixed edges and MIP rounds.  ``termination`` is ``"optimal"``, ``"time_limit"``, or ``"error"``
        when an LP failed twice (:func:`~solvers.backends._shared.run_lp`) and the search stopped before
        the time limit (the message names HiGHS's status; the bound holds).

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
    if search not in SEARCHES:
        raise ValueError(f"search must be one of {', '.join(map(repr, SEARCHES))}, got {search!r}")
    if upper_bound not in UPPER_BOUNDS:
        raise ValueError(f"upper_bound must be one of {', '.join(map(repr, UPPER_BOUNDS))}, got {upper_bound!r}")
    t0 = time.perf_counter()
    deadline = None if time_limit is None else t0 + float(time_limit)
    red, sym_slack = _near_symmetric(reduce_to_closed(tp))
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
    N, u, v, cost, fixed, to_order, from_order = edge_set(red)
    E = u.size

    def remaining():
        return None if deadline is None else deadline - time.perf_counter()

    # -- upper bound
    ub_order = None
    start_info: dict = {"start": upper_bound}
    if upper_bound != "none":
        if upper_bound == "local":
            dd = fixed_edge_penalty(D, red.fixed_edges, red.symmetric)
            closed = local_search(dd, nearest_neighbour_tour(dd, 0, red.fixed_edges), True, None)
        else:
            rem = remaining()
            closed = heuristic_tour(D, red.fixed_edges, seed=seed,
                                    time_limit=None if rem is None else max(0.1, 0.3 * rem), info=start_info)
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

    if verbose:
        options = {**options, "output_flag": True}
    if search in ("cut", "cut-mip"):
        return _sparse_search(tp, red, N, u, v, cost, fixed, to_order, ub_order, integral, remaining, threads, seed,
                              options, "mip" if search == "cut-mip" else "own", sym_slack, start_info["start"])
    # -- LP with degree rows
    if verbose:
        options = {**options, "output_flag": True}
    h = configured_tour_highs(threads, seed, options)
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
            A, rhs = sec_rows(cuts, u, v, E)
            add_rows(h, A, rhs)
            pool.append((A, rhs))
            n_cuts += len(cuts)
            continue
        combs = root_blossoms(N, u, v, x) if blossoms else []
        if not combs:
            break
        A, rhs = blossom_rows(combs, u, v, E)
        add_rows(h, A, rhs)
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
        return tour_branch_and_bound(h, run, remaining, N, u, v, cost, integral, fixed, ub_x, lb, blossoms, result,
                                 n_cuts + n_blossoms, n_fixed)
    # -- MIP rounds, on a fresh model (see :func:`mip_search`)
    return mip_search(h, N, u, v, cost, fixed, integral, ub_x, lb, drop, pool, threads, seed, options,
                       remaining, interrupt_on_subtour, result,
                       f"root bound {lb:.6g} after {rounds} LP rounds, {n_cuts} subtour cuts, {n_blossoms} blossoms, "
                       f"{n_fixed} edges fixed by reduced cost")




def _near_symmetric(red):
    """``(reduction, slack)``: a closed matrix asymmetric only by rounding noise (a geodesic matrix from
    shortest paths, ``|d_ij - d_ji| <= 1e-9 max|d|``) is replaced by its symmetric part ``M``; every
    directed tour is then at most ``slack = m max|d - d^T| / 2`` shorter under ``d`` than under ``M``,
    which the reported bound subtracts."""
    D = red.distances
    if red.symmetric or red.fixed_edges or not np.isfinite(D).all():
        return red, 0.0
    asym = float(np.abs(D - D.T).max())
    if asym > 1e-9 * max(1.0, float(np.abs(D).max())):
        return red, 0.0
    M = 0.5 * (D + D.T)
    return dataclasses.replace(red, distances=M, symmetric=True), 0.5 * asym * red.n


def _sparse_search(tp, red, N, u, v, cost, fixed, to_order, ub_order, integral, remaining, threads, seed, options,
                   tree, sym_slack=0.0, start=None):
    """``search="cut"``: the symmetric cost matrix of the edge list (``inf`` off it), then
    :func:`~solvers.backends._tour_bc.sparse_branch_and_cut`; the bound, the cut families and the
    search statistics go to ``Result.metrics``."""
    C = np.full((N, N), np.inf)
    C[u, v] = cost
    C[v, u] = cost
    fixed_pairs = list(zip(u[fixed].tolist(), v[fixed].tolist()))
    start_length = None if ub_order is None else float(C[ub_order, np.roll(ub_order, -1)].sum())
    status, order, bound, metrics = sparse_branch_and_cut(C, fixed_pairs, integral, ub_order, remaining, threads,
                                                          seed, options, tree=tree)
    metrics.update(start=start, start_length=start_length)
    fams = ", ".join(f"{k} {n}" for k, n in sorted(metrics.get("cut_families", {}).items()))
    msg = (f"sparse branch-and-cut: bound {bound} ({metrics.get('bound_kind')}), cuts: {fams or 'none'}; "
           f"{metrics.get('candidate_edges')} candidate edges of {metrics.get('edges_total')}, "
           f"{metrics.get('nodes', 0)} nodes")
    if "edges_fixed_out" in metrics:
        msg += (f"; reduced-cost fixing: {metrics['edges_fixed_out'] - metrics['edges_bounded_at_0']} edges deleted "
                f"(never priced in), {metrics['edges_bounded_at_0']} LP columns bounded at 0")
    if status == "infeasible":
        return Result(Status.INFEASIBLE, message="no tour satisfies the fixed edges", metrics=metrics,
                      termination="infeasible")
    stop = ("stopped at the time limit; " if status == "time" else
            f"stopped before the time limit: {metrics['stop_reason']}; " if status == "error" else "")
    termination = {"time": "time_limit", "error": "error"}.get(status, "other")
    if order is None:
        return Result(Status.NO_SOLUTION, bound=bound, message=stop + msg, metrics=metrics, termination=termination)
    tour = red.decode(to_order(list(order)))
    if sym_slack:  # a symmetrised matrix: the better direction under the original one
        back = red.decode(to_order(list(order)[::-1]))
        tour = min((tour, back), key=tp.length)
        metrics["symmetrised_slack"] = sym_slack
        bound = None if bound is None else bound - sym_slack
    obj = tp.length(tour)
    if status == "optimal":
        return Result(Status.OPTIMAL, solution=tour, objective=obj, bound=obj, message=msg, metrics=metrics,
                      termination="optimal")
    b = None if bound is None else float(min(bound, obj))
    # the stop reason first: the cut counts make the rest long
    return Result(Status.FEASIBLE, solution=tour, objective=obj, bound=b, message=stop + msg, metrics=metrics,
                  termination=termination)
