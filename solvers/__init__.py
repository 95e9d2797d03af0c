"""Problem-agnostic solving machinery: forms, results and statuses, back-ends, ``solve`` and ``compare``.

This package knows nothing of robots.  Models (in :mod:`formulations`) compile to the forms defined
here, and any installed back-end that accepts a form solves it.

Examples
--------
>>> from solvers import LinearProgram, solve, Status
>>> lp = LinearProgram(c=[-1, -1], A=[[1, 1]], row_lower=[-float("inf")], row_upper=[1.5],
...                    integrality=[True, True])
>>> r = solve(lp, "highs")
>>> r.status is Status.OPTIMAL, r.objective
(True, -1.0)
"""

from .compare import compare  # noqa: E402  (eager: a lazy attribute would be shadowed by the submodule)
from .errors import BackendUnavailable, SolverError, UnsupportedForm, VerificationError
from .forms import (
                    CoveringTourProblem,
                    FlowNetwork,
                    Form,
                    LinearProgram,
                    QuadraticProgram,
                    Stop,
                    TouringProblem,
                    TourProblem,
)
from .model import Model, method
from .reductions.flow_lp import flow_to_lp
from .registry import Backend, all_backends, backend_names, backends_for
from .result import Result, Status, Verdict, relative_gap
from .solving import solve

__all__ = [
    "BackendUnavailable", "SolverError", "UnsupportedForm", "VerificationError",
    "Form", "LinearProgram", "FlowNetwork", "TourProblem", "QuadraticProgram", "TouringProblem", "Stop",
    "CoveringTourProblem", "flow_to_lp",
    "Model", "method", "Backend", "all_backends", "backend_names", "backends_for",
    "Result", "Status", "Verdict", "relative_gap", "solve", "compare",
]

