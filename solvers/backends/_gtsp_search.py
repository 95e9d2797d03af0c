r"""The integer phase of the ``"gtsp"`` back-end: HiGHS's MIP on the columns that reduced-cost fixing
left, with the root cuts, until its optimum is one tour; not a back-end itself.

The model is *fresh* (the fixed columns are deleted, not bounded at 0), holds the cluster and degree
rows and the root cuts that are tight at the root LP optimum, and gets the cutoff
``objective_bound`` (a tour must be strictly shorter than the incumbent, by at least 1 for integer
distances), so a MIP found infeasible proves the incumbent optimal.  HiGHS 1.16 has no
lazy-constraint callback: an integer point with subtours (seen by the improving-solution callback,
which then interrupts the search) gets the cluster-union subtour cut of every one of its cycles, and
the MIP is solved again.  The interrupt callback also stops HiGHS at the deadline, so a time limit
ends with the incumbent and the proven bound.  No start solution is handed to HiGHS
(``setSolution`` on a model with deleted columns and presolve on has returned wrong "optimal"
answers in HiGHS 1.16, e.g. on ``random_gtsp(28, 5, 2, symmetric=False)`` of the tests).

References
----------
M. Fischetti, J. J. Salazar González, P. Toth, "A branch-and-cut algorithm for the symmetric
generalized traveling salesman problem", Operations Research 45(3):378–394, 1997 (§4: the
integer phase of a branch-and-cut on this model).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ._gtsp_lp import proves as bound_proves
from ._gtsp_model import GtspCutModel, patch_subtours
from ._shared import configured_highs

__all__ = ["MipOutcome", "gtsp_mip_search", "add_flow_rows", "FLOW_MAX_COLUMNS"]

#: The flow rows are added to MIPs of at most this many columns (they double its size).
FLOW_MAX_COLUMNS = 30_000


@dataclass
class MipOutcome:
    """What the integer phase ended with: ``state`` is ``"optimal"`` (the incumbent is proved),
    ``"time_limit"``, ``"infeasible"`` (no tour at all) or ``"stopped"`` (HiGHS stopped otherwise,
    ``message`` says why); ``tour``/``length`` the best tour, ``bound`` the proven lower bound."""
    state: str
    tour: list
    length: float
    bound: float | None
    message: str
    rounds: int = 0
    cuts: int = 0
    seconds: list = field(default_factory=list)


def gtsp_mip_search(model: GtspCutModel, base, pool, keep: np.ndarray, root_activity: np.ndarray | None,
                    tour_length, ub_tour: list, bound: float | None, step: float, *, threads=None, seed=None,
                    options=None, deadline: float | None = None, flow: bool = True) -> MipOutcome:
    """HiGHS's MIP on the model columns ``keep`` (see the module docstring).

    Parameters
    ----------
    model : GtspCutModel
    base : tuple
        ``(cost, A, lo, hi)`` of :meth:`GtspCutModel.base_lp` over every model column.
    pool : list of (columns, values, upper)
        The root cut rows ``<= upper`` over model columns; ``root_activity`` their values at the
        root LP optimum (None: keep every row).
    keep : numpy.ndarray of bool
        The model columns not fixed at 0 by reduced costs.
    tour_length : callable
        Length of a node order.
    ub_tour, bound, step
        The incumbent, the root's proven bound and 1 for integer distances (a bound above
        ``incumbent - 1`` proves it) else 0.
    threads, seed, options, deadline
        HiGHS's threads, random seed and verbatim options; the ``time.perf_counter()`` to stop at.
    flow : bool
        Add the single-commodity flow rows of :func:`add_flow_rows` (up to ``FLOW_MAX_COLUMNS``
        columns), so that every integer point of the MIP is one tour and HiGHS's search is not
        restarted for subtours.
    """
    import highspy

    MS = highspy.HighsModelStatus
    cost, A, lo, hi = base
    cols = np.flatnonzero(keep)
    k = cols.size
    where = np.full(keep.size, -1, dtype=np.int64)
    where[cols] = np.arange(k)
    h = configured_highs(threads, seed, options, method="highs-gtsp")
    inf = highspy.kHighsInf
    h.addVars(k, np.zeros(k), np.ones(k))
    h.changeColsCost(k, np.arange(k, dtype=np.int32), cost[cols])
    B = A.tocsc()[:, cols].tocsr()
    h.addRows(B.shape[0], lo, hi, B.nnz, B.indptr[:-1].astype(np.int32), B.indices.astype(np.int32), B.data)
    nflow = add_flow_rows(h, model, cols[cols < model.L], where) if flow and k <= FLOW_MAX_COLUMNS else 0

    def add(rows):
        rows = [(where[c[keep[c]]], v[keep[c]], u) for c, v, u in rows]
        rows = [r for r in rows if r[0].size]
        if not rows:
            return 0
        starts = np.cumsum([0] + [r[0].size for r in rows])[:-1].astype(np.int32)
        idx = np.concatenate([r[0] for r in rows]).astype(np.int32)
        val = np.concatenate([r[1] for r in rows]).astype(float)
        up = np.array([r[2] for r in rows], dtype=float)
        h.addRows(len(rows), np.full(len(rows), -inf), up, idx.size, starts, idx, val)
        return len(rows)

    if root_activity is not None and len(pool) == root_activity.size:
        pool = [row for row, act in zip(pool, root_activity) if act >= row[2] - 1e-6]
    npool = add(pool)
    h.changeColsIntegrality(k, np.arange(k, dtype=np.int32), np.full(k, highspy.HighsVarType.kInteger))
    h.setOptionValue("mip_rel_gap", float((options or {}).get("mip_rel_gap", 0.0)))
    ub = tour_length(ub_tour)
    h.setOptionValue("mip_abs_gap", float((options or {}).get("mip_abs_gap", 1.0 - 1e-6 if step else
                                                              1e-7 * max(1.0, abs(ub)))))

    def full(xk):
        x = np.zeros(keep.size)
        x[cols] = np.round(np.asarray(xk)[:k])
        return x

    subtour_points: list[np.ndarray] = []
    state = {"interrupt": False, "timeout": False}

    def on_improving(e):
        x = full(e.data_out.mip_solution)
        cycles = model.subtours(x)
        if len(cycles) == 1 and len(cycles[0]) == model.m:
            tours_seen.append(cycles[0])
        else:
            subtour_points.append(x)
            state["interrupt"] = True

    def on_interrupt(e):  # HiGHS keeps the flag between runs: always set it
        if deadline is not None and time.perf_counter() > deadline:
            state["timeout"] = True
        e.data_in.user_interrupt = bool(state["interrupt"] or state["timeout"])

    tours_seen: list[list[int]] = []
    h.cbMipImprovingSolution.subscribe(on_improving)
    h.cbMipInterrupt.subscribe(on_interrupt)

    def proves(b):
        return bound_proves(b, ub, step)

    def cutoff():
        return ub - step + 0.5 if step else ub - 1e-9 * max(1.0, abs(ub))

    out = MipOutcome("stopped", ub_tour, ub, bound, "")
    ncuts = 0
    while True:
        out.rounds += 1
        subtour_points.clear()
        tours_seen.clear()
        state["interrupt"] = False
        h.setOptionValue("objective_bound", float(cutoff()))
        if deadline is not None:
            left = deadline - time.perf_counter()
            if left <= 0:
                out.state = "time_limit"
                break
            # per run: HiGHS's time_limit counts from the start of each run (getRunTime() accumulates,
            # so "getRunTime() + left" let a later round overrun by all the earlier rounds' time)
            h.setOptionValue("time_limit", float(0.9 * left))  # (HiGHS ends a little after its limit)
        t_run = time.perf_counter()
        h.run()
        out.seconds.append(time.perf_counter() - t_run)
        for t in tours_seen:
            if tour_length(t) < ub:
                ub_tour, ub = t, tour_length(t)
        st = h.getModelStatus()
        info = h.getInfo()
        if st == MS.kInfeasible:  # nothing shorter than the incumbent is left (or no tour at all)
            out.state = "optimal" if np.isfinite(ub) else "infeasible"
            out.bound = ub
            break
        db = float(info.mip_dual_bound)
        # the MIP relaxes the GTSP (some subtour cuts missing): its dual bound, even when interrupted, is
        # valid; with the cutoff it bounds only the tours shorter than ub
        if np.isfinite(db):
            out.bound = min(db, ub) if out.bound is None else max(out.bound, min(db, ub))
        points = list(subtour_points)
        if not points and info.primal_solution_status == 2:
            x = full(h.getSolution().col_value)
            cycles = model.subtours(x)
            if len(cycles) == 1 and len(cycles[0]) == model.m:
                if tour_length(cycles[0]) < ub:
                    ub_tour, ub = cycles[0], tour_length(cycles[0])
            else:
                points.append(x)
        if out.bound is not None and proves(out.bound):
            out.state, out.bound = "optimal", ub
            break
        if st == MS.kOptimal and not points:
            out.state, out.bound = "optimal", ub  # the MIP's optimum under the cutoff is a tour, or none is
            break
        if state["timeout"] or st == MS.kTimeLimit:
            out.state = "time_limit"
            break
        if not points:
            out.message = f"HiGHS {h.modelStatusToString(st)}"
            break
        rows = []
        for x in points:
            cycles = model.subtours(x)
            patched = patch_subtours(model, cycles)
            if tour_length(patched) < ub:
                ub_tour, ub = patched, tour_length(patched)
            for c in cycles:
                mask = np.zeros(model.m, dtype=bool)
                mask[model.cluster_of[c]] = True
                if mask.all():
                    continue
                rows.append(model.cut_row(mask))
        ncuts += add(rows)
    out.tour, out.length, out.cuts = ub_tour, ub, ncuts
    if out.bound is not None:
        out.bound = min(out.bound, ub)
    out.message = (f"MIP on {k} of {keep.size} columns (+ {nflow} flow columns) with {npool} root cuts, "
                   f"{ncuts} more subtour cuts, "
                   f"{out.rounds} MIP rounds ({', '.join(f'{t:.1f}' for t in out.seconds)} s)"
                   + (f"; {out.message}" if out.message else ""))
    return out


def add_flow_rows(h, model: GtspCutModel, links: np.ndarray, where: np.ndarray) -> int:
    r"""Single-commodity flow rows that make every integer point of the MIP one tour.

    Cluster 0 sends one unit to every other cluster along the links used: with a flow
    :math:`f_{ab} \ge 0` on each direction of each link ``e = (a, b)`` (each arc),
    :math:`f_{ab} + f_{ba} \le (m - 1)\,x_e` and, for every cluster :math:`k \ne 0`, inflow minus
    outflow :math:`= 1`.  A tour carries such a flow along its cycle; an integer point with a cycle
    that misses the visited node of cluster 0 cannot feed that cycle's clusters.  The flows are
    continuous columns after the first ``where.max() + 1``; returns how many were added.

    Examples
    --------
    >>> from solvers.forms import TourProblem
    >>> from solvers.backends._shared import new_highs
    >>> d = np.array([[0, 3, 4, 7], [3, 0, 6, 5], [4, 6, 0, 4], [7, 5, 4, 0]], float)
    >>> model = GtspCutModel(TourProblem(d), tuple(np.array([v]) for v in range(4)))
    >>> h = new_highs()
    >>> _ = h.addVars(model.L + model.n, np.zeros(model.L + model.n), np.ones(model.L + model.n))
    >>> add_flow_rows(h, model, np.arange(model.L), np.arange(model.L + model.n))
    12
    """
    import highspy

    m = model.m
    links = np.asarray(links, dtype=np.int64)
    a, b = model.i[links], model.j[links]
    xcol = where[links]
    if model.symmetric:  # flow a -> b, then b -> a, for every edge
        tail, head = np.concatenate([a, b]), np.concatenate([b, a])
        owner = np.concatenate([np.arange(links.size), np.arange(links.size)])
    else:
        tail, head, owner = a, b, np.arange(links.size)
    nf = tail.size
    first = int(h.getNumCol())
    h.addVars(nf, np.zeros(nf), np.full(nf, float(m - 1)))
    fcol = first + np.arange(nf)
    inf = highspy.kHighsInf
    # capacity: sum of the flows on a link - (m - 1) x_e <= 0
    cap = sp.csr_matrix((np.concatenate([np.ones(nf), np.full(links.size, -(m - 1.0))]),
                         (np.concatenate([owner, np.arange(links.size)]), np.concatenate([fcol, xcol]))),
                        shape=(links.size, first + nf))
    h.addRows(links.size, np.full(links.size, -inf), np.zeros(links.size), cap.nnz, cap.indptr[:-1].astype(np.int32),
              cap.indices.astype(np.int32), cap.data)
    # conservation at every cluster but 0: inflow - outflow = 1
    ch, ct = model.cluster_of[head], model.cluster_of[tail]
    rows = np.concatenate([ch, ct])
    vals = np.concatenate([np.ones(nf), -np.ones(nf)])
    colsf = np.concatenate([fcol, fcol])
    keep = rows != 0
    con = sp.csr_matrix((vals[keep], (rows[keep] - 1, colsf[keep])), shape=(m - 1, first + nf))
    h.addRows(m - 1, np.ones(m - 1), np.ones(m - 1), con.nnz, con.indptr[:-1].astype(np.int32),
              con.indices.astype(np.int32), con.data)
    return nf
