"""``"cvxpy"`` on the touring SOCP (:class:`~solvers.forms.TouringProblem`): the same cone program written
with cvxpy atoms and solved by the conic solver named as ``inner`` (default Clarabel) — a cross-check of
the ``"clarabel"`` back-end's hand-built matrices.

Examples
--------
>>> from solvers import Stop, TouringProblem, solve
>>> r = solve(TouringProblem((Stop.point((0, 0)), Stop.disk((3, 4), 1))), "cvxpy")
>>> r.status.name, round(r.objective, 5)
('OPTIMAL', 8.0)
"""

from __future__ import annotations

import numpy as np

from ..errors import BackendUnavailable
from ..forms import TouringProblem
from ..registry import Backend
from ..result import Result, Status
from ._shared import unknown_options_error

BACKENDS = [
    Backend("cvxpy", TouringProblem, "solvers.backends.cvxpy_touring:solve_touring", ("cvxpy",), "cvxpy", "exact",
            "cvxpy with a conic solver (default CLARABEL) on the touring SOCP"),
]

__all__ = ["solve_touring", "STATUS_TABLE"]

#: cvxpy's problem statuses → :class:`Status`
STATUS_TABLE = {
    "optimal": Status.OPTIMAL,
    "optimal_inaccurate": Status.OPTIMAL,
    "infeasible": Status.INFEASIBLE,
    "infeasible_inaccurate": Status.INFEASIBLE,
    "unbounded": Status.UNBOUNDED,
    "unbounded_inaccurate": Status.UNBOUNDED,
    "user_limit": "limit",
    "solver_error": Status.ERROR,
}


def solve_touring(tp: TouringProblem, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
                  **options) -> Result:
    """Solve the touring SOCP through cvxpy; ``inner`` names cvxpy's solver (``"CLARABEL"`` by default),
    ``verbose`` shows its log, other options go to ``Problem.solve`` verbatim."""
    import cvxpy as cp

    solver = (inner or "CLARABEL").upper()
    if solver not in cp.installed_solvers():
        raise BackendUnavailable(f"cvxpy's solver {solver!r} is not installed; installed: {cp.installed_solvers()}")
    k = tp.n
    p = cp.Variable((k, 2))
    cons = []
    for i, s in enumerate(tp.stops):
        if s.kind == "point":
            cons.append(p[i] == s.center)
        elif s.kind == "disk":
            cons.append(cp.norm(p[i] - s.center) <= s.radius)
        else:
            cons.append(s.A @ p[i] <= s.b)
    nxt = list(range(1, k)) + ([0] if tp.closed else [])
    cur = list(range(k)) if tp.closed else list(range(k - 1))
    prob = cp.Problem(cp.Minimize(cp.sum(cp.norm(p[nxt] - p[cur], axis=1))), cons)
    try:
        prob.solve(solver=solver, verbose=bool(verbose), **options)
    except (ValueError, KeyError, TypeError) as exc:  # the inner solver refused an option
        if not options:
            raise
        raise TypeError(f"{unknown_options_error(f'cvxpy:{solver}', options, [], f'the options of cvxpy {solver}')}"
                        f" ({exc})") from None
    except cp.error.SolverError as exc:
        return Result(Status.ERROR, message=f"cvxpy/{solver}: {exc}")
    status = STATUS_TABLE.get(str(prob.status), Status.ERROR)
    has = p.value is not None and np.isfinite(p.value).all()
    if status == "limit":
        status = Status.FEASIBLE if has else Status.NO_SOLUTION
    if not status.has_solution or not has:
        return Result(status if not status.has_solution else Status.ERROR, message=f"cvxpy/{solver}: {prob.status}")
    pts = np.asarray([s.project(q) for s, q in zip(tp.stops, np.asarray(p.value))])
    return Result(status, objective=tp.length(pts), bound=float(prob.value) if status is Status.OPTIMAL else None,
                  solution=pts, message=f"cvxpy/{solver}: {prob.status}", raw=prob)
