"""``solve(problem, method)``: the one entry point for models and forms alike."""

from __future__ import annotations

import difflib
import inspect
import math
import time
from typing import Any, Callable

import numpy as np

from .errors import BackendUnavailable, UnsupportedForm, VerificationError
from .forms import FlowNetwork, Form, LinearProgram, objective_of
from .guard import bounded_call
from .reductions import flow_lp
from .registry import all_backends, backend_names, find_backend, split_method
from .result import Result, Status
from .timebound import TimeLimitPassed, soft_bound, time_bound

__all__ = ["solve", "SOLVE_OPTIONS", "method_options", "check_options", "unknown_options_error", "Deadline"]

#: keyword arguments with the same meaning for every method
SOLVE_OPTIONS = ("time_limit", "seed", "threads", "verbose")

#: terminations :func:`solve` fills in when a method leaves ``Result.termination`` empty
_TERMINATION_OF = {Status.OPTIMAL: "optimal", Status.INFEASIBLE: "infeasible", Status.UNBOUNDED: "unbounded",
                   Status.INFEASIBLE_OR_UNBOUNDED: "infeasible_or_unbounded", Status.ERROR: "error"}


def method_options(fn: Callable) -> tuple[list[str], bool]:
    """The options a method or back-end function names (beyond :data:`SOLVE_OPTIONS` and ``inner``),
    and whether it also takes ``**options`` (which it then passes on or checks itself).

    Examples
    --------
    >>> def greedy(problem, *, time_limit=None, seed=None, threads=None, lazy=True, batch=16): ...
    >>> method_options(greedy)
    (['lazy', 'batch'], False)
    """
    params = list(inspect.signature(fn).parameters.values())[1:]
    named = [p.name for p in params if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)
             and p.name not in SOLVE_OPTIONS and p.name != "inner"]
    return named, any(p.kind is p.VAR_KEYWORD for p in params)


def unknown_options_error(method: str, unknown, accepted, more: str = "", candidates=()) -> TypeError:
    """The one :class:`TypeError` for misspelled or unknown options: names them, suggests the closest
    accepted name, and lists what the method accepts (``more``: what else it takes, e.g. "any HiGHS
    option"); ``candidates``: further names to suggest from.

    Examples
    --------
    >>> str(unknown_options_error("highs", ["time_limt"], ["mip_rel_gap"]))
    "unknown options for method 'highs': 'time_limt' (did you mean 'time_limit'?); it accepts time_limit, seed, threads, verbose, mip_rel_gap"
    """
    unknown = sorted(unknown)
    everything = list(SOLVE_OPTIONS) + [a for a in accepted if a not in SOLVE_OPTIONS]
    hints = [m for u in unknown for m in difflib.get_close_matches(u, everything + list(candidates), n=1,
                                                                   cutoff=0.7)]
    words = ", ".join(repr(u) for u in unknown)
    text = (f"unknown options for method {method!r}: {words}"
            + (f" (did you mean {', '.join(repr(h) for h in hints)}?)" if hints else "")
            + f"; it accepts {', '.join(everything)}" + (f" and {more}" if more else ""))
    return TypeError(text)


def check_options(method: str, options: dict, accepted, more: str = "") -> None:
    """Raise :func:`unknown_options_error` when ``options`` holds a name outside ``accepted``.

    Examples
    --------
    >>> check_options("greedy", {"lazy": False}, ["lazy"])
    >>> check_options("greedy", {"bogus": 1}, ["lazy"])
    Traceback (most recent call last):
    ...
    TypeError: unknown options for method 'greedy': 'bogus'; it accepts time_limit, seed, threads, verbose, lazy
    """
    unknown = set(options) - set(accepted) - set(SOLVE_OPTIONS)
    if unknown:
        raise unknown_options_error(method, unknown, accepted, more)


class Deadline:
    """The wall-clock end of a call with ``time_limit`` seconds (``None``: no limit), started now.

    Methods pass ``deadline.remaining()`` to inner solves and stop their loops on
    ``deadline.passed()``, so the whole call (compile, solve, decode, verify) keeps the limit.

    Examples
    --------
    >>> d = Deadline(None)
    >>> d.remaining() is None, d.passed()
    (True, False)
    >>> 0 < Deadline(5.0).remaining() <= 5.0
    True
    """

    def __init__(self, time_limit: float | None, share: float = 1.0):
        self.time_limit = time_limit
        self.end = None if time_limit is None else time.perf_counter() + share * float(time_limit)

    def remaining(self, floor: float = 1e-3) -> float | None:
        """Seconds left (at least ``floor``, so it stays a valid time limit), None without a limit."""
        return None if self.end is None else max(floor, self.end - time.perf_counter())

    def passed(self) -> bool:
        return self.end is not None and time.perf_counter() >= self.end


def _call_checked(name: str, fn: Callable, problem, common: dict, options: dict) -> Result:
    """Call ``fn(problem, **common, **options)`` after checking ``options`` against what ``fn`` names
    (a function with ``**options`` checks or passes on the rest itself).  ``verbose`` goes only to a
    method that names it: a method without a solver log of its own has nothing to show."""
    named, open_ended = method_options(fn)
    if not open_ended:
        check_options(name, options, named)
    if "verbose" not in inspect.signature(fn).parameters:
        common = {k: v for k, v in common.items() if k != "verbose"}
    return fn(problem, **common, **options)


def _check_common(time_limit, seed, threads, verbose) -> None:
    if time_limit is not None and (not isinstance(time_limit, (int, float)) or not time_limit > 0
                                   or math.isnan(time_limit)):
        raise ValueError(f"time_limit must be a positive number of seconds, got {time_limit!r}")
    if seed is not None and (not isinstance(seed, int) or seed < 0):
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if threads is not None and (not isinstance(threads, int) or threads < 1):
        raise ValueError(f"threads must be a positive integer, got {threads!r}")
    if not isinstance(verbose, bool):
        raise TypeError(f"verbose must be True or False, got {verbose!r}")


#: largest constraint violation (relative to the right-hand sides) of a FEASIBLE LP point
FEASIBILITY_TOLERANCE = 1e-6

#: the reductions :func:`solve` applies when a back-end does not take a form itself: source form →
#: [(target form, reduction module with ``apply(form) -> (new_form, invert)``)]
BRIDGES: dict[type, list[tuple[type, Any]]] = {FlowNetwork: [(LinearProgram, flow_lp)]}


def _run_backend(form: Form, method: str, time_limit, seed, threads, options, verbose: bool = False) -> Result:
    try:
        backend = find_backend(method, type(form))
    except UnsupportedForm:
        for target, convert in BRIDGES.get(type(form), ()):
            try:
                find_backend(method, target)
            except UnsupportedForm:
                continue
            reduced, invert = convert.apply(form)
            res = _run_backend(reduced, method, time_limit, seed, threads, options, verbose)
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
        named, open_ended = method_options(fn)
        if not open_ended:
            check_options(method, options, named)
        log = {"verbose": verbose} if "verbose" in inspect.signature(fn).parameters else {}
        res = fn(form, time_limit=time_limit, seed=seed, threads=threads, inner=inner, **log, **options)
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
          threads: int | None = None, verbose: bool = False, verify: bool = True, **options: Any) -> Result:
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
        Seconds of wall-clock time for the whole call (compile, solve, decode, verify): every method
        returns within ``time_limit * 1.1 + 1`` s.  A limit that is hit gives ``FEASIBLE`` with the
        bound so far, or ``NO_SOLUTION``, and ``Result.termination == "time_limit"``.  The call runs
        in a forked child process stopped at that bound (:mod:`solvers.guard`; Linux; off with the
        environment variable ``NAVOPT_WALL_CLOCK_GUARD=0``), so stages a method cannot interrupt
        (a native build, a presolve) cannot overrun it; a method's own nested calls run in place.
        Before that bound, at ``1.05 * time_limit + 0.25`` s, long geometric stages that take no limit
        of their own (visibility tests, meshes) stop between chunks and the call answers
        ``NO_SOLUTION`` naming the stage (:mod:`solvers.timebound`).
    seed : int, optional
        For randomised methods; the same seed gives the same answer.
    threads : int, optional
        Threads the solver may use.
    verbose : bool
        Show the solver's own log (HiGHS ``output_flag``, cvxpy ``verbose``, Pyomo ``tee``, OR-Tools
        ``log_search_progress``, ...); methods without a solver log of their own ignore it.
    verify : bool
        Check the answer with the model's ``verify()`` (always on for models unless switched off).
    **options
        Method-specific options (``problem.methods(details=True)`` lists them); a misspelled or
        unknown option is a ``TypeError`` naming it and the options the method accepts.

    Returns
    -------
    Result
        For a model, ``objective`` is recomputed by ``verify()`` and ``solution`` is the model's
        solution type.

    Raises
    ------
    ValueError
        Unknown method or bad common option.
    TypeError
        An option the method does not accept.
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
    _check_common(time_limit, seed, threads, verbose)
    all_backends()  # the registry's one-off imports are not part of any call's time limit
    if not isinstance(problem, Form) and not _is_model(problem):
        raise TypeError(f"problem must be a navopt model or form, got {type(problem).__name__}")
    if time_limit is not None:
        return bounded_call(lambda: _solve_here(problem, method, time_limit, seed, threads, verbose, verify,
                                                options), time_limit, method)
    return _solve_here(problem, method, time_limit, seed, threads, verbose, verify, options)


def _solve_here(problem, method: str, time_limit, seed, threads, verbose: bool, verify: bool,
                options: dict) -> Result:
    """:func:`solve` in this process (the guarded child's body when there is a time limit)."""
    started = time.perf_counter()
    soft_end = None if time_limit is None else started + soft_bound(time_limit)  # stages that ignore the limit
    if isinstance(problem, Form):
        return _finish(_run_backend(problem, method, time_limit, seed, threads, options, verbose), time_limit,
                       started)

    timings: dict[str, float] = {}
    mm = problem.model_methods.get(method)
    if mm is not None:
        if mm.applies is not None and not mm.applies(problem):
            raise UnsupportedForm(f"method {method!r} does not apply to this {type(problem).__name__} instance")
        t0 = time.perf_counter()
        try:
            with time_bound(soft_end):
                res = _call_checked(method, mm.function, problem, dict(time_limit=time_limit, seed=seed,
                                                                       threads=threads, verbose=verbose), options)
        except TimeLimitPassed as exc:
            res = _stopped_in(exc, method, time_limit)
        except (BackendUnavailable, UnsupportedForm, ValueError, TypeError):
            raise
        except Exception as exc:
            res = Result(Status.ERROR, message=f"{type(exc).__name__}: {exc}")
        timings["solve"] = time.perf_counter() - t0
        native_objective = None
    else:
        base, _ = split_method(method)
        forms = problem.forms()
        candidates: list = []
        last_error: Exception | None = None
        for form in forms:
            try:
                candidates.append((form, find_backend(method, form)))
            except UnsupportedForm as exc:
                last_error = exc
            except ValueError:  # not a back-end name either: say what this model does take
                own = sorted(problem.model_methods)
                raise ValueError(f"unknown method {method!r} for {type(problem).__name__}; its own methods: "
                                 f"{', '.join(own) or 'none'}; methods that apply to this instance: "
                                 f"{', '.join(sorted(problem.methods()))}; known back-ends: "
                                 f"{', '.join(backend_names())}") from None
        if not candidates:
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
            return _finish(early, time_limit, started)
        try:
            with time_bound(soft_end):
                for i, (form, backend) in enumerate(candidates):  # the first form whose back-end takes it
                    ir, decode = problem.compile(form)
                    if i == len(candidates) - 1 or backend.refusal(ir) is None:
                        break
        except TimeLimitPassed as exc:
            res = _stopped_in(exc, method, time_limit)
            res.method, res.timings = method, {"compile": time.perf_counter() - t0}
            return _finish(res, time_limit, started)
        timings["compile"] = time.perf_counter() - t0
        left = None if time_limit is None else time_limit - (time.perf_counter() - started)
        if left is not None and left <= 0.0:  # compiling took the whole limit
            res = Result(Status.NO_SOLUTION, termination="time_limit",
                         message=f"compiling to {type(ir).__name__} took {timings['compile']:.3g} s of the "
                                 f"{time_limit:g} s time limit")
        else:
            # the back-end gets what compiling left of the limit (the limit bounds the whole call)
            res = _run_backend(ir, method, left, seed, threads, options, verbose)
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
    return _finish(res, time_limit, started)


def _stopped_in(exc: TimeLimitPassed, method: str, time_limit) -> Result:
    """NO_SOLUTION for a method stopped by :func:`~solvers.timebound.check_time` in a stage that ran past
    its time limit."""
    return Result(Status.NO_SOLUTION, termination="time_limit",
                  message=f"{method!r}: the time limit ({time_limit:g} s) passed during {exc.stage}; "
                          f"stopped there without an answer")


def _finish(res: Result, time_limit, started: float) -> Result:
    """Fill in ``termination`` where the method left it empty, and say so in the message when a time
    limit degraded the answer."""
    elapsed = time.perf_counter() - started
    if not res.termination:
        if res.status in _TERMINATION_OF:
            res.termination = _TERMINATION_OF[res.status]
        elif time_limit is not None and elapsed >= 0.9 * time_limit:
            res.termination = "time_limit"
        elif res.status is Status.FEASIBLE:
            res.termination = "converged"  # a heuristic that ran to its own end before any limit
        else:
            res.termination = "other"
    if res.termination == "time_limit" and "time limit" not in (res.message or ""):
        note = f"stopped at the time limit ({time_limit:g} s)" if time_limit is not None else \
            "stopped at a time limit"
        res.message = f"{res.message}; {note}" if res.message else note
    return res
