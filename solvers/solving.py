"""``solve(problem, method)``: the one entry point for models and forms alike."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .errors import BackendUnavailable, UnsupportedForm, VerificationError
from .forms import FlowNetwork, Form, LinearProgram, objective_of
from .reductions import flow_lp
from .registry import find_backend, split_method
from .result import Result, Status

__all__ = ["solve", "SOLVE_OPTIONS"]

#: keyword arguments with the same meaning for every method
SOLVE_OPTIONS = ("time_limit", "seed", "threads")


def _check_common(time_limit, seed, threads) -> None:
    if time_limit is not None and (not isinstance(time_limit, (int, float)) or not time_limit > 0
                                   or math.isnan(time_limit)):
        raise ValueError(f"time_limit must be a positive number of seconds, got {time_limit!r}")
    if seed is not None and (not isinstance(seed, int) or seed < 0):
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if threads is not None and (not isinstance(threads, int) or threads < 1):
        raise ValueError(f"threads must be a positive integer, got {threads!r}")


#: largest constraint violation (relative to the right-hand sides) of a FEASIBLE LP point
FEASIBILITY_TOLERANCE = 1e-6

#: the reductions :func:`solve` applies when a back-end does not take a form itself: source form →
#: [(target form, reduction module with ``apply(form) -> (new_form, invert)``)]
BRIDGES: dict[type, list[tuple[type, Any]]] = {FlowNetwork: [(LinearProgram, flow_lp)]}


def _run_backend(form: Form, method: str, time_limit, seed, threads, options) -> Result:
    try:
        backend = find_backend(method, type(form))
    except UnsupportedForm:
        for target, convert in BRIDGES.get(type(form), ()):
            try:
                find_backend(method, target)
            except UnsupportedForm:
                continue
            reduced, invert = convert.apply(form)
            res = _run_backend(reduced, method, time_limit, seed, threads, options)
            if res.status.has_solution and res.solution is not None:
                res.solution = invert(res.solution)
                res.objective = objective_of(form, res.solution)
            return res
        raise
    reason = backend.refusal(form)
    if reason is not None:
        raise UnsupportedForm(f"back-end {backend.name!r} refuses this {type(form).__name__}: {reason}")
    fn = backend.load()
    _, inner = split_method(method)
    t0 = time.perf_counter()
    try:
        res = fn(form, time_limit=time_limit, seed=seed, threads=threads, inner=inner, **options)
    except (BackendUnavailable, UnsupportedForm, ValueError, TypeError):
        raise
    except Exception as exc:  # a solver's failure is a status, not a crash
        res = Result(Status.ERROR, message=f"{type(exc).__name__}: {exc}")
    res.timings["solve"] = time.perf_counter() - t0
    res.method = method
    if (res.status is Status.FEASIBLE and isinstance(form, LinearProgram) and res.solution is not None
            and form.residual(res.solution) > FEASIBILITY_TOLERANCE * max(1.0, float(np.abs(form.row_upper[
                np.isfinite(form.row_upper)]).max(initial=1.0)))):
        # a limit stopped the solver with a point that is not feasible (cvxpy passes such points on)
        res = Result(Status.NO_SOLUTION, method=method, timings=res.timings, raw=res.raw,
                     message=f"{res.message}; the point returned violates the constraints by "
                             f"{form.residual(res.solution):.3g}")
    if res.status.has_solution and res.solution is not None and res.objective is None:
        res.objective = objective_of(form, res.solution)
    if res.status is Status.OPTIMAL and res.bound is None:
        res.bound = res.objective
    return res


def _is_model(obj) -> bool:
    """A :class:`~solvers.model.Model` (duck-typed: this module is imported by ``model``, not the reverse)."""
    return hasattr(type(obj), "model_methods") and callable(getattr(obj, "compile", None))


def solve(problem, method: str, *, time_limit: float | None = None, seed: int | None = None,
          threads: int | None = None, verify: bool = True, **options: Any) -> Result:
    """Solve a model or a form with a named method.

    Parameters
    ----------
    problem : Model or Form
        A declarative model (``formulations.*``) or an intermediate form (``LinearProgram``,
        ``FlowNetwork``, ``TourProblem``, ...).
    method : str
        A back-end name (``"highs"``, ``"networkx"``, ``"ortools"``, ...), a back-end with its inner
        solver (``"cvxpy:SCIP"``), or a method the model registers (``"greedy"``, ...); see
        ``problem.methods()``.
    time_limit : float, optional
        Seconds; a limit that is hit gives ``FEASIBLE`` with the bound so far, or ``NO_SOLUTION``.
    seed : int, optional
        For randomised methods; the same seed gives the same answer.
    threads : int, optional
        Threads the solver may use.
    verify : bool
        Check the answer with the model's ``verify()`` (always on for models unless switched off).
    **options
        Method-specific options, passed through.

    Returns
    -------
    Result
        For a model, ``objective`` is recomputed by ``verify()`` and ``solution`` is the model's
        solution type.

    Raises
    ------
    ValueError
        Unknown method or bad common option.
    UnsupportedForm
        The back-end accepts none of the model's forms.
    BackendUnavailable
        The back-end is not installed.
    VerificationError
        A method claimed a solution that fails ``verify()``.

    Examples
    --------
    >>> from solvers import LinearProgram, solve
    >>> lp = LinearProgram(c=[1, 1], A=[[1, 2]], row_lower=[2], row_upper=[float("inf")])
    >>> r = solve(lp, "highs")
    >>> r.status.name, r.objective
    ('OPTIMAL', 1.0)
    """
    _check_common(time_limit, seed, threads)
    if isinstance(problem, Form):
        return _run_backend(problem, method, time_limit, seed, threads, options)
    if not _is_model(problem):
        raise TypeError(f"problem must be a navopt model or form, got {type(problem).__name__}")

    timings: dict[str, float] = {}
    mm = problem.model_methods.get(method)
    if mm is not None:
        if mm.applies is not None and not mm.applies(problem):
            raise UnsupportedForm(f"method {method!r} does not apply to this {type(problem).__name__} instance")
        t0 = time.perf_counter()
        try:
            res = mm.function(problem, time_limit=time_limit, seed=seed, threads=threads, **options)
        except (BackendUnavailable, UnsupportedForm, ValueError, TypeError):
            raise
        except Exception as exc:
            res = Result(Status.ERROR, message=f"{type(exc).__name__}: {exc}")
        timings["solve"] = time.perf_counter() - t0
        native_objective = None
    else:
        base, _ = split_method(method)
        forms = problem.forms()
        backend_form = None
        last_error: Exception | None = None
        for form in forms:
            try:
                find_backend(method, form)
                backend_form = form
                break
            except UnsupportedForm as exc:
                last_error = exc
        if backend_form is None:
            names = ", ".join(sorted(problem.methods()))
            if last_error is None:
                find_backend(method, Form)  # raises ValueError for an unknown name
            raise UnsupportedForm(f"method {method!r} cannot solve {type(problem).__name__} "
                                  f"({last_error}); methods that apply: {names}")
        t0 = time.perf_counter()
        early = problem.presolve()
        if early is not None:
            early.method = method
            early.timings = {"compile": time.perf_counter() - t0}
            return early
        ir, decode = problem.compile(backend_form)
        timings["compile"] = time.perf_counter() - t0
        res = _run_backend(ir, method, time_limit, seed, threads, options)
        timings["solve"] = res.timings.get("solve", 0.0)
        native_objective = res.objective
        if res.status.has_solution and res.solution is not None:
            t0 = time.perf_counter()
            res.raw = res.raw if res.raw is not None else res.solution
            res.solution = decode(res.solution)
            timings["decode"] = time.perf_counter() - t0
    res.method = method
    res.timings = timings
    if res.status.has_solution and res.solution is not None and verify:
        t0 = time.perf_counter()
        verdict = problem.verify(res.solution)
        timings["verify"] = time.perf_counter() - t0
        res.verdict = verdict
        if not verdict.feasible:
            raise VerificationError(f"method {method!r} returned a solution that fails verify(): "
                                    + "; ".join(verdict.violations[:5]))
        res.objective = verdict.objective
        if (res.status is Status.OPTIMAL and native_objective is not None and verdict.objective is not None
                and abs(native_objective - verdict.objective) > 1e-5 * max(1.0, abs(verdict.objective))):
            raise VerificationError(f"method {method!r} reports objective {native_objective} but verify() "
                                    f"recomputes {verdict.objective}")
    if res.status is Status.OPTIMAL and res.bound is None:
        res.bound = res.objective
    if res.status is Status.INFEASIBLE and res.certificate is None:
        res.certificate = problem.infeasibility_certificate()
    return res
