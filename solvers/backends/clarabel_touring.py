"""``"clarabel"``: the touring SOCP (:class:`~solvers.forms.TouringProblem`) by Clarabel on sparse matrices.

Variables: the visiting points ``p_k`` (2 each) and one length ``t`` per leg; cones: zero (fixed
points), non-negative (polygon half-planes), second-order (disks and legs).  Built directly, without
a modelling layer, so a branch-and-bound can solve thousands of them.

Examples
--------
>>> from solvers import Stop, TouringProblem, solve
>>> r = solve(TouringProblem((Stop.point((0, 0)), Stop.disk((3, 4), 1))), "clarabel")
>>> r.status.name, round(r.objective, 6)
('OPTIMAL', 8.0)
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from ..forms import TouringProblem
from ..registry import Backend
from ..result import Result, Status

BACKENDS = [
    Backend("clarabel", TouringProblem, "solvers.backends.clarabel_touring:solve_touring", ("clarabel",), "cvxpy",
            "exact", "Clarabel interior point on the touring SOCP, matrices built directly"),
]

__all__ = ["solve_touring", "socp_data", "STATUS_TABLE"]

#: Clarabel's ``SolverStatus`` names → :class:`Status` ("limit": FEASIBLE with a solution, else NO_SOLUTION)
STATUS_TABLE = {
    "Solved": Status.OPTIMAL,
    "AlmostSolved": Status.OPTIMAL,
    "PrimalInfeasible": Status.INFEASIBLE,
    "AlmostPrimalInfeasible": Status.INFEASIBLE,
    "DualInfeasible": Status.UNBOUNDED,
    "AlmostDualInfeasible": Status.UNBOUNDED,
    "MaxIterations": "limit",
    "MaxTime": "limit",
    "NumericalError": Status.ERROR,
    "InsufficientProgress": "limit",
}


def socp_data(tp: TouringProblem):
    """``(P, q, A, b, cones)`` of the touring SOCP in Clarabel's form ``A x + s = b, s in K``; cones are
    ``(kind, size)`` pairs with kind ``"zero"``, ``"nonneg"`` or ``"soc"``."""
    stops, k = tp.stops, tp.n
    legs = k if tp.closed else k - 1
    nvar = 2 * k + legs
    zero_r, zero_c, zero_b = [], [], []
    neg_rows, neg_b = [], []
    soc = []  # (row indices within block, col, value) per 3-row block, rhs
    for i, s in enumerate(stops):
        if s.kind == "point":
            zero_r += [len(zero_b), len(zero_b) + 1]
            zero_c += [2 * i, 2 * i + 1]
            zero_b += [s.center[0], s.center[1]]
        elif s.kind == "polygon":
            for a, bb in zip(s.A, s.b):
                neg_rows.append((2 * i, 2 * i + 1, a[0], a[1]))
                neg_b.append(bb)
        else:
            soc.append(([1, 2], [2 * i, 2 * i + 1], [-1.0, -1.0], [s.radius, -s.center[0], -s.center[1]]))
    for leg in range(legs):
        i, j = leg, (leg + 1) % k
        soc.append(([0, 1, 1, 2, 2], [2 * k + leg, 2 * j, 2 * i, 2 * j + 1, 2 * i + 1],
                    [-1.0, -1.0, 1.0, -1.0, 1.0], [0.0, 0.0, 0.0]))
    rows, cols, vals, rhs, cones = [], [], [], [], []
    base = 0
    if zero_b:
        rows += zero_r
        cols += zero_c
        vals += [1.0] * len(zero_r)
        rhs += zero_b
        cones.append(("zero", len(zero_b)))
        base += len(zero_b)
    if neg_b:
        for r, (c0, c1, a0, a1) in enumerate(neg_rows):
            rows += [base + r, base + r]
            cols += [c0, c1]
            vals += [a0, a1]
        rhs += neg_b
        cones.append(("nonneg", len(neg_b)))
        base += len(neg_b)
    for rr, cc, vv, bb in soc:
        rows += [base + r for r in rr]
        cols += cc
        vals += vv
        rhs += bb
        cones.append(("soc", 3))
        base += 3
    A = sp.csc_matrix((vals, (rows, cols)), shape=(base, nvar))
    q = np.concatenate([np.zeros(2 * k), np.ones(legs)])
    return sp.csc_matrix((nvar, nvar)), q, A, np.asarray(rhs, dtype=float), cones


def solve_touring(tp: TouringProblem, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
                  tolerance: float = 1e-9) -> Result:
    """Solve the touring SOCP with Clarabel; ``tolerance`` sets its absolute and relative gap tolerances,
    ``verbose`` prints Clarabel's log, ``time_limit`` is Clarabel's ``time_limit``."""
    import clarabel

    t0 = time.perf_counter()
    P, q, A, b, cones = socp_data(tp)
    native = {"zero": clarabel.ZeroConeT, "nonneg": clarabel.NonnegativeConeT, "soc": clarabel.SecondOrderConeT}
    settings = clarabel.DefaultSettings()
    settings.verbose = bool(verbose)
    settings.tol_gap_abs = settings.tol_gap_rel = float(tolerance)
    if time_limit is not None:
        settings.time_limit = max(float(time_limit) - (time.perf_counter() - t0), 1e-3)
    solution = clarabel.DefaultSolver(P, q, A, b, [native[c](n) for c, n in cones], settings).solve()
    name = str(solution.status).rsplit(".", 1)[-1]
    status = STATUS_TABLE.get(name, Status.ERROR)
    x = np.asarray(solution.x, dtype=float)
    has = x.size == q.size and np.isfinite(x).all()
    if status == "limit":
        status = Status.FEASIBLE if has else Status.NO_SOLUTION
    if not status.has_solution or not has:
        return Result(status if not status.has_solution else Status.ERROR, message=f"clarabel: {name}")
    pts = np.asarray([s.project(p) for s, p in zip(tp.stops, x[: 2 * tp.n].reshape(tp.n, 2))])
    length = tp.length(pts)
    return Result(status, objective=length, bound=float(solution.obj_val) if status is Status.OPTIMAL else None,
                  solution=pts, message=f"clarabel: {name}", raw=solution)
