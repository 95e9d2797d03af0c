r"""Exact Pareto fronts over waypoint choices: labels over the covariance recursion, pruned by
Loewner dominance (A7's problem: one waypoint of ``P_g`` before every goal).

For a fixed goal order ``start = g_0, g_1, …, g_{n-1}, g_0`` the route is fixed by the choice of one
waypoint per goal, and stage ``k`` (reaching ``g_k``, the last stage the return to the start) maps a
*label* — length so far ``L``, worst error so far ``E`` and the covariance ``A`` at the current goal —
through the chosen waypoint ``w`` by the affine transfer of the two legs ``g_{k-1} → w → g_k``:

.. math::  A' = Φ_w A Φ_w^T + Q_w, \qquad L' = L + ℓ_w, \qquad E' = \max(E, \sqrt{λ_{max}(A')}).

**Pruning and why it is valid.**  A label ``a`` *dominates* ``b`` at the same stage when
``L_a ≤ L_b``, ``E_a ≤ E_b`` and ``A_a ⪯ A_b`` in the Loewner order (``A_b − A_a`` positive
semidefinite).  Covariance matrices are only partially ordered, so two labels whose matrices are
incomparable are both kept, whatever their lengths and errors.

1. The transfer is Loewner-monotone: ``A_a ⪯ A_b`` gives
   ``(Φ A_b Φ^T + Q) − (Φ A_a Φ^T + Q) = Φ (A_b − A_a) Φ^T ⪰ 0``.
2. ``λ_max`` is Loewner-monotone (``λ_max(A) = max_{|x|=1} x^T A x``), so the error at every later
   goal is no larger for ``a`` than for ``b`` under the same remaining choices.
3. Lengths add the same amounts and ``max`` is monotone.  So every completion of ``b`` is weakly
   dominated in ``(L, E_max)`` by the same completion of ``a``: deleting ``b`` deletes no Pareto
   value (when ``a`` and ``b`` are equal in all three, the one with the lower index is kept).

Two more prunings are valid for the same reason.  A label whose ``L`` plus the least possible
remaining length exceeds the ``length_budget`` cannot end feasible.  A label is dominated by a
*complete* route already found (in the search over several orders) when that route has
``L' ≤ L + (least remaining length)`` and ``E' ≤ E``: ``L`` only grows by at least that much and
``E`` never decreases.  At the last stage ``A`` no longer matters and the labels are filtered by
``(L, E)`` alone.  The result is exact over the route class (one waypoint of ``P_g`` per goal, or
also straight legs with ``direct=True``); routes outside that class (``dadapt-ring``'s ring) can lie
below it.

Over all orders (``n ≤ 7``): every permutation of the non-start goals is searched, with the front of
the orders done so far pruning the next ones.
"""

from __future__ import annotations

import itertools
import time

import numpy as np

from solvers import Result, Status

from .covariance import apply_transfer, localisation_error, loewner_leq
from .solution import ParetoFront

__all__ = ["stage_transfers", "order_front", "pareto_front", "method_exact", "dominated", "SearchDeadline"]


def stage_transfers(problem, prev: int, goal: int, direct: bool = False):
    """``(Φ, Q, ℓ, choice)`` of every way from goal ``prev`` to ``goal``: through each waypoint of
    ``P_goal`` (and straight, ``choice = -1``, when ``direct``)."""
    key = ("stage", prev, goal, direct)
    cache = problem._cache
    if key in cache:
        return cache[key]
    W = problem.waypoints[goal]
    Phis, Qs, ls = [], [], []
    a, b = problem.goals[prev], problem.goals[goal]
    for j, w in enumerate(W):
        P1, Q1, l1 = problem.leg_transfer(a, w, prev, problem.point_index(goal, j))
        P2, Q2, l2 = problem.leg_transfer(w, b, problem.point_index(goal, j), goal)
        Phis.append(P2 @ P1), Qs.append(P2 @ Q1 @ P2.T + Q2), ls.append(l1 + l2)
    choice = list(range(len(W)))
    if direct:
        P, Q, l = problem.leg_transfer(a, b, prev, goal)
        Phis.append(P), Qs.append(Q), ls.append(l)
        choice.append(-1)
    out = (np.array(Phis), np.array(Qs), np.array(ls), np.array(choice))
    cache[key] = out
    return out


class SearchDeadline(Exception):
    """The wall-clock deadline of a front search passed (caught by :func:`order_front`)."""


def dominated(L, E, A=None, chunk: int = 256, max_dominators: int = 1500, deadline: float | None = None) -> np.ndarray:
    """Mask of labels dominated by another (``L``, ``E`` ≤ and, when ``A`` is given, ``A ⪯`` in the
    Loewner order); of labels equal in everything the first is kept.

    Without ``A`` the test is exact by one sort.  With ``A`` the possible dominators of every label
    are searched among at most ``max_dominators`` labels (the 2-D front in ``(L, E)`` and the labels
    best in ``L + E`` rank): a label not marked is merely kept, which is always safe — the search
    stays exact, it only prunes less.

    Examples
    --------
    >>> L, E = np.array([1.0, 2.0, 1.0]), np.array([1.0, 0.5, 2.0])
    >>> A = np.array([np.eye(2), np.eye(2), np.diag([0.5, 3.0])])
    >>> dominated(L, E).tolist(), dominated(L, E, A).tolist()
    ([False, False, True], [False, False, False])
    """
    L, E = np.asarray(L, dtype=float), np.asarray(E, dtype=float)
    n = len(L)
    out = np.zeros(n, dtype=bool)
    if n < 2:
        return out
    if A is None:
        o = np.lexsort((np.arange(n), E, L))          # by L, then E, then index
        best = np.minimum.accumulate(E[o])
        prev = np.r_[np.inf, best[:-1]]
        out[o] = E[o] >= prev                          # an earlier label is no longer and no worse
        return out
    idx = np.arange(n)
    cand = idx
    if n > max_dominators:
        front = np.flatnonzero(~dominated(L, E))
        rank = np.argsort(np.argsort(L)) + np.argsort(np.argsort(E))
        cand = np.unique(np.r_[front, np.argsort(rank)[:max(0, max_dominators - len(front))]])
    a, b, c = A[:, 0, 0], 0.5 * (A[:, 0, 1] + A[:, 1, 0]), A[:, 1, 1]
    tol = 1e-12 * (1.0 + np.abs(a) + np.abs(c))
    Lc, Ec, ac, bc, cc = L[cand], E[cand], a[cand], b[cand], c[cand]
    for s in range(0, n, chunk):
        if deadline is not None and time.perf_counter() > deadline:
            raise SearchDeadline
        i = idx[s:s + chunk]
        le = (Lc[None, :] <= L[i, None]) & (Ec[None, :] <= E[i, None])
        eq = (Lc[None, :] == L[i, None]) & (Ec[None, :] == E[i, None])
        da, db, dc = a[i, None] - ac[None, :], b[i, None] - bc[None, :], c[i, None] - cc[None, :]
        t = tol[i, None]
        le &= (da >= -t) & (dc >= -t) & (da * dc - db * db >= -t * (1.0 + np.abs(da) + np.abs(dc)))
        eq &= (da == 0) & (db == 0) & (dc == 0)
        # j dominates i: j <= i everywhere, and (strictly somewhere, or equal with j earlier)
        out[i] = ((le & ~eq) | (eq & (cand[None, :] < i[:, None]))).any(axis=1)
    return out


def _greedy_completions(stages, k, L, E, A, weights):
    """Complete labels ``(L, E, A)`` after stage ``k`` by choosing, stage by stage, the way that
    minimises ``ℓ + w · error`` for each weight ``w`` (myopic): complete routes that prune."""
    outL, outE = [], []
    for w in weights:
        l, e, a = L.copy(), E.copy(), A.copy()
        for Phi, Q, ell, _ in stages[k + 1:]:
            cand = apply_transfer(a[:, None], Phi[None], Q[None])
            err = localisation_error(cand)
            j = np.argmin(ell[None] + w * err, axis=1)
            r = np.arange(len(l))
            a, l, e = cand[r, j], l + ell[j], np.maximum(e, err[r, j])
        outL.append(l), outE.append(e)
    return np.concatenate(outL), np.concatenate(outE)


def order_front(problem, order, direct: bool = False, budget: float | None = None, incumbent=None,
                deadline: float | None = None):
    """The exact front ``(L, E, choices)`` over waypoint choices for one goal order (list starting
    with the start goal); ``incumbent`` = ``(L, E)`` arrays of complete routes that prune (see the
    module docstring).  Returns ``(L, E, choices, labels_kept)``, or None when the wall clock passes
    ``deadline`` (``time.perf_counter()`` seconds) before the last stage."""
    seq = list(order[1:]) + [order[0]]
    prevs = list(order)
    stages = [stage_transfers(problem, p, g, direct) for p, g in zip(prevs, seq)]
    min_rest = np.r_[np.cumsum([s[2].min() for s in stages][::-1])[::-1][1:], 0.0]
    # the least error each later stage can have: arriving with A = 0 (Φ A Φ^T ⪰ 0 only adds)
    floor = np.array([localisation_error(s[1]).min() for s in stages])
    floor_rest = np.r_[np.maximum.accumulate(floor[::-1])[::-1][1:], 0.0]
    iL, iE = (np.empty(0), np.empty(0)) if incumbent is None else (np.asarray(incumbent[0]), np.asarray(incumbent[1]))
    L, E, A = np.zeros(1), np.zeros(1), np.zeros((1, 2, 2))
    hist = np.zeros((1, 0), dtype=np.int64)
    kept = 0
    scale = float(np.mean([s[2].mean() for s in stages])) / max(float(floor.max()), 1e-12)
    weights = scale * np.array([0.0, 0.1, 0.3, 1.0, 3.0, 10.0, 1e3])
    for k, (Phi, Q, ell, choice) in enumerate(stages):
        if deadline is not None and time.perf_counter() > deadline:
            return None
        nl, nc = len(L), len(ell)
        A = apply_transfer(A[:, None], Phi[None], Q[None]).reshape(-1, 2, 2)
        L = (L[:, None] + ell[None]).ravel()
        E = np.maximum(E[:, None], localisation_error(A).reshape(nl, nc)).ravel()
        hist = np.hstack([np.repeat(hist, nc, axis=0), np.tile(choice, nl)[:, None]])
        keep = np.ones(len(L), dtype=bool)
        if budget is not None:
            keep &= L + min_rest[k] <= budget * (1 + 1e-12)
        L, E, A, hist = L[keep], E[keep], A[keep], hist[keep]
        last = k == len(stages) - 1
        if not last and len(L):
            # complete routes from a few promising labels prune the others
            pick = np.unique(np.r_[np.argsort(E)[:8], np.argsort(L)[:8], np.argsort(L / L.max() + E / E.max())[:8]])
            gL, gE = _greedy_completions(stages, k, L[pick], E[pick], A[pick], weights)
            if budget is not None:
                gE, gL = gE[gL <= budget * (1 + 1e-12)], gL[gL <= budget * (1 + 1e-12)]
            iL, iE = np.r_[iL, gL], np.r_[iE, gE]
            d = dominated(iL, iE)
            iL, iE = iL[~d], iE[~d]
        if len(iL) and len(L):
            lbL, lbE = L + min_rest[k], np.maximum(E, floor_rest[k])
            o = np.argsort(iL)
            sl, se = iL[o], np.minimum.accumulate(iE[o])   # least incumbent error at length <= x
            pos = np.searchsorted(sl, lbL * (1 + 1e-12), side="right") - 1
            best = np.where(pos >= 0, se[np.maximum(pos, 0)], np.inf)
            # strictly worse than a complete route: prune; ties kept (the route may be this one)
            keep = ~(best < lbE * (1 - 1e-12)) if not last else np.ones(len(L), dtype=bool)
            L, E, A, hist = L[keep], E[keep], A[keep], hist[keep]
        if len(L) == 0:
            break
        try:
            d = dominated(L, E, None if last else A, deadline=deadline)
        except SearchDeadline:
            return None
        L, E, A, hist = L[~d], E[~d], A[~d], hist[~d]
        kept += len(L)
    o = np.argsort(L, kind="stable")
    return L[o], E[o], [tuple(int(c) for c in h) for h in hist[o]], kept


def pareto_front(problem, order=None, direct: bool = False, time_limit: float | None = None) -> ParetoFront:
    r"""The exact Pareto front of ``(L, E_max)`` over waypoint choices: for the goal ``order`` given
    (a list starting with the start goal), or over every order (``order=None``; use for n ≤ 7).

    Examples
    --------
    >>> from formulations.surveillance import SurveillanceTour
    >>> p = SurveillanceTour([(0, 0), (30, 0), (30, 30)], 0, 8.0, waypoints_per_goal=6)
    >>> f = pareto_front(p)
    >>> bool(np.all(np.diff(f.lengths) > 0) and np.all(np.diff(f.errors) < 0))
    True

    References
    ----------
    A7 §III (one waypoint per goal, two criteria); A8 Eq. 4.
    """
    t0 = time.perf_counter()
    budget = problem.length_budget
    others = [g for g in range(problem.n) if g != problem.start]
    orders = [list(order)] if order is not None else [[problem.start] + list(p) for p in itertools.permutations(others)]
    allL, allE, allO, allC, kept = np.empty(0), np.empty(0), [], [], 0
    complete = True
    deadline = None if time_limit is None else t0 + time_limit
    for o in orders:
        res = order_front(problem, o, direct, budget, (allL, allE), deadline)
        if res is None:
            complete = False
            break
        L, E, C, k = res
        kept += k
        allL, allE = np.r_[allL, L], np.r_[allE, E]
        allO += [tuple(o)] * len(L)
        allC += C
        d = dominated(allL, allE)
        allL, allE = allL[~d], allE[~d]
        allO = [x for x, dd in zip(allO, d) if not dd]
        allC = [x for x, dd in zip(allC, d) if not dd]
    s = np.argsort(allL, kind="stable")
    return ParetoFront(allL[s], allE[s], [allO[i] for i in s], [allC[i] for i in s], kept, complete)


def method_exact(problem, *, time_limit=None, seed=None, threads=None, order=None, direct: bool = False,
                 **options):
    """The exact optimum of the model's criterion over waypoint choices (every order for ``n ≤ 7``,
    or the fixed ``order``), read off :func:`pareto_front` (a monotone criterion is optimal at a
    front point)."""
    if options:
        raise TypeError(f"unknown option(s) for exact: {', '.join(sorted(options))}; it accepts order, direct")
    front = pareto_front(problem, order=order, direct=direct, time_limit=time_limit)
    if len(front) == 0:
        return Result(Status.INFEASIBLE if front.complete else Status.NO_SOLUTION,
                      message="exact: no route within the length budget")
    obj = np.array([problem.objective_of(L, E) for L, E in zip(front.lengths, front.errors)])
    k = int(np.argmin(obj))
    route = problem.route(front.orders[k], front.choices[k], label="exact")
    exact = front.complete and order is None
    what = "over every goal order" if order is None else f"for the order {list(order)}"
    status = Status.OPTIMAL if exact else Status.FEASIBLE
    return Result(status, solution=route, bound=float(obj[k]) if exact else None,
                  message=f"exact: front of {len(front)} points {what}, {front.labels_kept} labels kept"
                          f"{'' if front.complete else ' (time limit: incomplete)'}",
                  raw=front, metrics={"front_size": len(front), "labels_kept": front.labels_kept})
