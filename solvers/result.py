"""Outcomes shared by every back-end and method: :class:`Status`, :class:`Result`, :class:`Verdict`.

"Why it stopped" (the status) is kept apart from "what came back" (solution, objective, bound), in
the style of MathOptInterface and OR-Tools MathOpt.  Outcomes such as infeasibility or a time limit
are statuses; exceptions are reserved for misuse and bugs (see :mod:`solvers.errors`).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any

from .errors import SolverError


class Status(str, enum.Enum):
    """What came back (see :attr:`Result.termination` for why the method stopped).

    A status prints as it compares: ``str(Status.OPTIMAL) == Status.OPTIMAL.value == "optimal"``, and
    the ``status`` column of :func:`solvers.compare` holds these values, so
    ``df.status == Status.OPTIMAL`` selects the proven optima.

    Examples
    --------
    >>> str(Status.OPTIMAL), f"{Status.FEASIBLE}", Status.OPTIMAL == "optimal"
    ('optimal', 'feasible', True)

    ``OPTIMAL``
        a solution proven optimal (to the method's tolerance) came back.
    ``FEASIBLE``
        a feasible solution came back without proof of optimality (heuristic, time limit).
    ``INFEASIBLE``
        the problem has no feasible solution; ``Result.certificate`` may hold evidence.
    ``UNBOUNDED``, ``INFEASIBLE_OR_UNBOUNDED``
        as reported by the solver.
    ``NO_SOLUTION``
        the method stopped (time or iteration limit) before finding any solution.
    ``ERROR``
        the solver failed; ``Result.message`` says how.
    """
    OPTIMAL = "optimal"
    FEASIBLE = "feasible"
    INFEASIBLE = "infeasible"
    UNBOUNDED = "unbounded"
    INFEASIBLE_OR_UNBOUNDED = "infeasible_or_unbounded"
    NO_SOLUTION = "no_solution"
    ERROR = "error"

    @property
    def has_solution(self) -> bool:
        """True for the statuses that come with a solution (``OPTIMAL`` and ``FEASIBLE``)."""
        return self in (Status.OPTIMAL, Status.FEASIBLE)

    def __str__(self) -> str:
        """The value, so a status prints as it compares (``str(Status.OPTIMAL) == "optimal"``)."""
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)


def relative_gap(objective: float | None, bound: float | None) -> float | None:
    """Relative gap ``|objective - bound| / max(|objective|, 1e-9)``; 0 when both are equal.

    Examples
    --------
    >>> relative_gap(110.0, 100.0)
    0.09090909090909091
    >>> relative_gap(3.0, 3.0)
    0.0
    >>> relative_gap(None, 1.0) is None
    True
    """
    if objective is None or bound is None:
        return None
    if not (math.isfinite(objective) and math.isfinite(bound)):
        return None
    diff = abs(objective - bound)
    if diff <= 1e-12 * max(1.0, abs(objective)):
        return 0.0
    return diff / max(abs(objective), 1e-9)


@dataclass(frozen=True)
class Verdict:
    """A model's independent judgement of a solution.

    Attributes
    ----------
    feasible : bool
        True when no constraint of the model is violated.
    objective : float or None
        The objective recomputed from the model's own data (None when it cannot be computed).
    violations : tuple of str
        Human-readable descriptions of every violated constraint (empty when feasible).
    """
    feasible: bool
    objective: float | None
    violations: tuple[str, ...] = ()

    def __bool__(self) -> bool:
        return self.feasible


@dataclass
class Result:
    """What a solve returned.

    Attributes
    ----------
    status : Status
        Why the method stopped.
    objective : float or None
        For models: recomputed by ``verify()``, never copied from the solver.  For forms: the form's
        objective at the returned solution.
    bound : float or None
        Best proven bound on the optimum (a MIP dual bound, an LP relaxation; equal to the objective
        for exact methods that prove optimality).
    solution : object
        The model's own solution type, or for a form its raw solution (an ``x`` vector, an arc-flow
        array, a tour order).
    certificate : object
        Evidence for ``INFEASIBLE`` (checkable by the model's ``verify_certificate``).
    method : str
        The method name that produced this result.
    timings : dict
        Seconds spent in ``compile``, ``solve``, ``decode``, ``verify``.
    message : str
        Free text from the method (native status, reason for stopping).
    raw : object
        The native result object, for those who need it.
    verdict : Verdict or None
        The verdict of ``verify()`` on ``solution`` (models only).
    termination : str
        Why the method stopped, apart from what came back (the status), as in MathOptInterface:
        ``"optimal"``, ``"infeasible"``, ``"unbounded"``, ``"time_limit"``, ``"iteration_limit"``,
        ``"solution_limit"``, ``"no_improvement"``, ``"converged"`` (a heuristic ran to its own end),
        ``"error"``, ``"other"``.  Set by the method, else by :func:`solvers.solve` from the status.
    metrics : dict
        Numbers a method measures beside the objective (an exploration run's steps, a search's node
        count, ...); :func:`solvers.compare` stores them with the row.
    """
    status: Status
    objective: float | None = None
    bound: float | None = None
    solution: Any = None
    certificate: Any = None
    method: str = ""
    timings: dict[str, float] = field(default_factory=dict)
    message: str = ""
    raw: Any = None
    verdict: Verdict | None = None
    metrics: dict[str, Any] = field(default_factory=dict)
    termination: str = ""

    @property
    def gap(self) -> float | None:
        """Relative gap between objective and bound, None when either is unknown."""
        if not self.status.has_solution:
            return None
        return relative_gap(self.objective, self.bound)

    def ensure_optimal(self) -> "Result":
        """Return self when ``status`` is ``OPTIMAL``; raise :class:`SolverError` otherwise."""
        if self.status is not Status.OPTIMAL:
            raise SolverError(f"method {self.method!r} ended with status {self.status.value}: {self.message}")
        return self

    def __repr__(self) -> str:
        parts = [f"status={self.status.value}", f"objective={self.objective!r}", f"bound={self.bound!r}"]
        if self.gap is not None:
            parts.append(f"gap={self.gap:.3g}")
        parts.append(f"method={self.method!r}")
        if self.termination:
            parts.append(f"termination={self.termination!r}")
        return "Result(" + ", ".join(parts) + ")"
