"""What several back-ends share, once: HiGHS set-up, LP pre-checks and limit statuses, integer scaling
of flows and matrices, the one deadline mechanism for pure-Python solvers, LKH's closed-tour call.

Not a back-end itself (the registry skips modules whose name starts with ``_``); a back-end imports
from here and never from another back-end.
"""

from __future__ import annotations

import ctypes
import os
import sys
import threading
import time
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..errors import UnsupportedForm
from ..forms import FlowNetwork, LinearProgram
from ..result import Result, Status
from ..solving import check_options, unknown_options_error

__all__ = ["strong_branch", "strong_branch_scores", "bound_changes", "new_highs", "set_thread_pool", "configured_highs",
           "resolve_limit",
           "solve_without_columns", "nonempty_rows", "integer_scale", "IntegerFlowData", "integer_flow_data",
           "scaled_input",
           "run_in_thread", "integer_matrix", "lkh_closed_tour", "MAX_DENOMINATOR", "single_tour_only",
           "closed_single_salesman_only", "integer_scalable_flow_only", "set_highs_options", "highs_option_names",
           "HIGHS_OPTIONS_NOTE", "check_options", "unknown_options_error", "run_in_child", "run_lp"]


_banner_lock = threading.Lock()


_banner_shown = False


def new_highs():
    """A silent ``highspy.Highs`` object (the one-time banner is swallowed at file-descriptor level)."""
    global _banner_shown
    import highspy

    with _banner_lock:
        if not _banner_shown:
            sys.stdout.flush()
            sys.stderr.flush()
            saved = os.dup(1)
            devnull = os.open(os.devnull, os.O_WRONLY)
            try:
                os.dup2(devnull, 1)
                h = highspy.Highs()
            finally:
                os.dup2(saved, 1)
                os.close(saved)
                os.close(devnull)
            _banner_shown = True
        else:
            h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    return h


def set_thread_pool(threads) -> None:
    """Make HiGHS's process-wide thread pool take ``threads`` on the next run.

    HiGHS fixes its global scheduler's size at the first run of a process; a later run asking for
    another ``threads`` value fails with status "Not Set" unless the scheduler is reset first.
    """
    if threads is not None:
        import highspy

        highspy.Highs.resetGlobalScheduler(True)


def run_lp(h) -> bool:
    """``h.run()`` on an LP; a solve that ends neither optimal nor at the time limit is repeated once from
    scratch (``clearSolver``): HiGHS's "Unknown" or a solve error after numerical trouble in the
    warm-started simplex, an iteration limit, and also "Infeasible", which the searches prune on (and
    ``gtsp``'s root turns into a proof after reduced-cost fixing), so it is trusted only from a cold
    start.  Returns whether it was repeated; the model status is then that of the second solve."""
    import highspy

    MS = highspy.HighsModelStatus
    h.run()
    if h.getModelStatus() in (MS.kOptimal, MS.kTimeLimit, MS.kInterrupt):
        return False
    h.clearSolver()
    h.run()
    return True


def configured_highs(threads=None, seed=None, options=None, *, verbose: bool = False, method: str = "highs"):
    """A HiGHS object with ``threads`` (the process-wide pool reset to match), ``seed``, verbatim HiGHS
    ``options`` (checked: :func:`set_highs_options`) and its log on when ``verbose``: the set-up the
    HiGHS-based back-ends share."""
    h = new_highs()
    if threads is not None:
        set_thread_pool(threads)
        h.setOptionValue("threads", int(threads))
    if seed is not None:
        h.setOptionValue("random_seed", int(seed))
    set_highs_options(h, options or {}, method, verbose=verbose)
    return h


def highs_option_names() -> list[str]:
    """The names of HiGHS's options (as the installed highspy lists them)."""
    import highspy

    return sorted(a for a in dir(highspy.HighsOptions()) if not a.startswith("_"))


def set_highs_options(h, options: dict, method: str, accepted=(), *, verbose: bool = False) -> None:
    """Set verbatim HiGHS ``options`` on ``h`` (``output_flag`` follows ``verbose``); an option HiGHS
    refuses is a :class:`TypeError` naming it (:func:`solvers.solving.unknown_options_error`), never a
    silent warning.  ``accepted``: the method's own options, listed in the error."""
    h.setOptionValue("output_flag", bool(verbose))
    if verbose:
        h.setOptionValue("log_to_console", True)
    for name, val in options.items():
        try:
            status = h.setOptionValue(name, val)
        except Exception as exc:  # a value of the wrong type
            raise TypeError(f"HiGHS option {name!r} of method {method!r} refuses {val!r}: {exc}") from None
        if status != type(status).kOk:
            if name in highs_option_names():
                raise TypeError(f"HiGHS option {name!r} of method {method!r} refuses the value {val!r}")
            raise unknown_options_error(method, [name], accepted, HIGHS_OPTIONS_NOTE,
                                        candidates=highs_option_names())


#: what the HiGHS-based methods accept beside their own options
HIGHS_OPTIONS_NOTE = "any HiGHS option (https://ergo-code.github.io/HiGHS/stable/options/definitions/)"


def resolve_limit(status, has_solution: bool) -> Status:
    """Turn the pseudo-status ``"limit"`` of a status table into ``FEASIBLE`` / ``NO_SOLUTION``.

    Examples
    --------
    >>> resolve_limit("limit", True).name, resolve_limit("limit", False).name
    ('FEASIBLE', 'NO_SOLUTION')
    >>> resolve_limit(Status.OPTIMAL, True).name
    'OPTIMAL'
    """
    if status == "limit":
        return Status.FEASIBLE if has_solution else Status.NO_SOLUTION
    return status


def solve_without_columns(lp: LinearProgram, backend: str) -> Result:
    """Solve a program with no variables: ``Ax = 0`` must lie within the row bounds.

    Examples
    --------
    >>> import numpy as np
    >>> lp = LinearProgram(c=np.zeros(0), A=np.zeros((1, 0)), row_lower=[-1], row_upper=[1], c0=2.5)
    >>> solve_without_columns(lp, "demo").objective
    2.5
    """
    feasible = bool(np.all(lp.row_lower <= 0) and np.all(lp.row_upper >= 0))
    if not feasible:
        return Result(Status.INFEASIBLE, message=f"{backend}: a row's bounds exclude 0 in a program without columns")
    return Result(Status.OPTIMAL, objective=lp.c0, bound=lp.c0, solution=np.zeros(0),
                  message=f"{backend}: program without columns")


def nonempty_rows(lp: LinearProgram, backend: str) -> tuple[Result | None, np.ndarray]:
    """The rows with a nonzero coefficient, after checking that every empty row admits ``0``.

    Returns ``(result, rows)``: ``result`` is an ``INFEASIBLE`` (or, without columns, the final)
    :class:`Result` when no solver is needed, else None.  Some solver interfaces mishandle empty rows
    (cvxpy's SCIP interface fails to map duals back), so the LP back-ends leave them out.

    Examples
    --------
    >>> lp = LinearProgram(c=[1], A=[[0], [1]], row_lower=[1, 0], row_upper=[2, 1])
    >>> nonempty_rows(lp, "demo")[0].status.name
    'INFEASIBLE'
    >>> import scipy.sparse as sp  # a self-loop's +1 and -1 sum to an explicit zero
    >>> lp = LinearProgram(c=[1], A=sp.csr_matrix(([1.0, -1.0], ([0, 0], [0, 0])), shape=(1, 1)),
    ...                    row_lower=[0], row_upper=[0])
    >>> lp.A.nnz, nonempty_rows(lp, "demo")[1].tolist()
    (1, [])
    """
    A = lp.A
    row_of_entry = np.repeat(np.arange(lp.num_rows), np.diff(A.indptr))
    empty = np.bincount(row_of_entry[A.data != 0], minlength=lp.num_rows) == 0  # explicit zeros do not count
    bad = empty & ((lp.row_lower > 0) | (lp.row_upper < 0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        return Result(Status.INFEASIBLE, message=f"{backend}: row {i} has no coefficients and its bounds "
                                                 f"[{lp.row_lower[i]}, {lp.row_upper[i]}] exclude 0"), empty
    if lp.num_cols == 0:
        return solve_without_columns(lp, backend), np.zeros(0, dtype=np.int64)
    return None, np.flatnonzero(~empty)


#: largest common denominator accepted when scaling rationals to integers
MAX_DENOMINATOR = 10**6


#: magnitudes above this (the exact-integer range of a double, 2**53) are refused after scaling
_MAX_INT = 2**53


def integer_scale(values: np.ndarray, name: str, max_denominator: int = MAX_DENOMINATOR) -> tuple[np.ndarray, int]:
    """The least ``D`` with ``values * D`` all integers (to double precision), and those integers.

    ``D`` is the least common multiple of the values' denominators, found by at most ~20 vectorised
    passes (each pass multiplies ``D`` by the denominator of the first value still fractional).

    Parameters
    ----------
    values : ndarray
        Finite values.
    name : str
        Field name for error messages.
    max_denominator : int
        Largest ``D`` accepted.

    Returns
    -------
    scaled : ndarray of int64
    D : int

    Raises
    ------
    UnsupportedForm
        The values are not rationals whose common denominator is at most ``max_denominator`` (to
        ~45 ulps: ``sqrt(2)`` is refused, ``0.1`` and ``1/3`` are not), or a scaled value leaves the
        exact-integer range of a double.

    Examples
    --------
    >>> import numpy as np
    >>> integer_scale(np.array([0.5, 0.25, 3.0]), "weight")
    (array([ 2,  1, 12]), 4)
    >>> integer_scale(np.array([1 / 3, 2.0]), "weight")[1]
    3
    """
    v = np.asarray(values, dtype=float)
    D = 1
    while True:
        s = v * D
        r = np.round(s)
        off = np.abs(s - r) > 1e-14 * np.maximum(1.0, np.abs(s))  # ~45 ulps: rounding, not approximation
        if not off.any():
            break
        i = int(np.flatnonzero(off)[0])
        q = Fraction(float(s[i])).limit_denominator(max_denominator).denominator
        D *= q
        if q == 1 or D > max_denominator:
            raise UnsupportedForm(
                f"{name}[{i}] = {v[i]!r} is not a rational whose common denominator with the rest stays "
                f"<= {max_denominator}; this back-end needs integer-scalable data (use an LP back-end)")
    if r.size and np.abs(r).max() >= _MAX_INT:
        raise UnsupportedForm(f"{name} scaled by {D} exceeds 2**53 in magnitude; use an LP back-end")
    return r.astype(np.int64), D


@dataclass(frozen=True)
class IntegerFlowData:
    """A :class:`FlowNetwork` scaled to integers.

    ``capacity`` holds ``-1`` where the arc's capacity is infinite (see ``infinite``); the original
    flow of arc ``a`` is ``flow[a] / flow_scale`` and its cost ``weight / cost_scale``.
    """
    tail: np.ndarray
    head: np.ndarray
    capacity: np.ndarray
    infinite: np.ndarray
    weight: np.ndarray
    supply: np.ndarray
    flow_scale: int
    cost_scale: int

    def safe_capacity(self) -> int:
        """A finite capacity no optimal flow needs to exceed on an infinite arc, unless some
        negative-cost cycle uses only infinite arcs (then the problem is unbounded when feasible).

        In a flow decomposition of an optimal flow (with zero-cost all-infinite cycles removed), an
        arc carries at most the total path flow (the positive supply) plus the flow of cycles, each
        of which passes through a finite arc: ``sum(supply > 0) + sum(finite capacities)``.
        """
        finite = int(self.capacity[~self.infinite].sum()) if (~self.infinite).any() else 0
        return int(self.supply[self.supply > 0].sum()) + finite + 1


def integer_flow_data(net: FlowNetwork, max_denominator: int = MAX_DENOMINATOR) -> IntegerFlowData:
    """Scale ``net`` to integers: costs by one factor, capacities and supplies by another.

    Raises
    ------
    UnsupportedForm
        The data are not rationals of small denominator, or overflow after scaling.

    Examples
    --------
    >>> from solvers import FlowNetwork
    >>> net = FlowNetwork(2, tail=[0], head=[1], capacity=[1.5], weight=[0.1], supply=[0.5, -0.5])
    >>> d = integer_flow_data(net)
    >>> d.capacity.tolist(), d.supply.tolist(), d.weight.tolist(), d.flow_scale, d.cost_scale
    ([3], [1, -1], [1], 2, 10)
    """
    infinite = ~np.isfinite(net.capacity)
    finite_cap = net.capacity[~infinite]
    flow_values, flow_scale = integer_scale(np.concatenate([finite_cap, net.supply]),
                                            "capacity/supply", max_denominator)
    capacity = np.full(net.num_arcs, -1, dtype=np.int64)
    capacity[~infinite] = flow_values[:finite_cap.size]
    supply = flow_values[finite_cap.size:]
    weight, cost_scale = integer_scale(net.weight, "weight", max_denominator)
    data = IntegerFlowData(net.tail, net.head, capacity, infinite, weight, supply, flow_scale, cost_scale)
    total = float(np.abs(weight).max(initial=0)) * float(data.safe_capacity()) * max(1, net.num_arcs)
    if total >= 2.0**62:
        raise UnsupportedForm(f"the scaled flow network's costs may overflow 64-bit integers (~{total:.3g}); "
                              "use an LP back-end")
    return data


def scaled_input(net: FlowNetwork, backend: str, inner, max_denominator: int = MAX_DENOMINATOR) -> IntegerFlowData:
    """Check a flow back-end's arguments (no inner solver) and scale ``net`` to integers."""
    if inner is not None:
        raise UnsupportedForm(f"back-end {backend!r} for FlowNetwork has no inner solvers, got {inner!r}")
    return integer_flow_data(net, max_denominator)


class _Deadline(BaseException):
    """Raised asynchronously in a worker thread whose time limit has passed."""


def run_in_thread(fn, time_limit: float | None):
    """Run ``fn()`` in a worker thread for at most ``time_limit`` seconds.

    Returns ``(finished, value, elapsed)``; exceptions of ``fn`` are re-raised.  When the limit passes,
    an exception is raised asynchronously in the worker so pure-Python work stops at its next bytecode
    (native code that holds the GIL cannot be interrupted this way; it finishes first).

    Examples
    --------
    >>> run_in_thread(lambda: 6 * 7, 5.0)[:2]
    (True, 42)
    """
    box: dict = {}

    def work():
        try:
            box["value"] = fn()
        except _Deadline:
            box["deadline"] = True
        except BaseException as exc:  # handed to the caller
            box["error"] = exc

    t0 = time.perf_counter()
    worker = threading.Thread(target=work, name="navopt-flow-worker", daemon=True)
    worker.start()
    worker.join(time_limit)
    if worker.is_alive():
        ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(worker.ident), ctypes.py_object(_Deadline))
        worker.join(5.0)
        return False, None, time.perf_counter() - t0
    if "error" in box:
        raise box["error"]
    return "value" in box, box.get("value"), time.perf_counter() - t0


def _child_call(conn, fn, args):  # pragma: no cover - runs in the forked child
    try:
        conn.send(("ok", fn(*args)))
    except BaseException as exc:
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


def run_in_child(fn, args: tuple, time_limit: float | None):
    """``(finished, value)`` of ``fn(*args)`` run in a forked child process killed once ``time_limit``
    seconds pass: the deadline for native calls that cannot be interrupted (LKH's preprocessing,
    OR-Tools' min-cost flow).  Without a limit, or inside a daemonic process (a Dask or pool worker may
    not fork children), ``fn`` runs here and a run over the limit counts as not finished.

    Examples
    --------
    >>> run_in_child(sum, ([1, 2, 3],), 5.0)
    (True, 6)
    """
    import multiprocessing

    if time_limit is None or multiprocessing.current_process().daemon:
        t0 = time.perf_counter()
        value = fn(*args)
        return (time_limit is None or time.perf_counter() - t0 <= time_limit), value
    ctx = multiprocessing.get_context("fork")
    receiver, sender = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child_call, args=(sender, fn, args), daemon=True)
    proc.start()
    sender.close()
    try:
        if not receiver.poll(max(float(time_limit), 0.0)):
            return False, None
        kind, payload = receiver.recv()
    except EOFError:
        kind, payload = "error", f"the solver process died (exit code {proc.exitcode})"
    finally:
        if proc.is_alive():
            proc.kill()
        proc.join()
        receiver.close()
    if kind == "error":
        raise RuntimeError(payload)
    return True, payload


def lkh_seed(seed: int | None) -> int:
    """LKH's ``SEED`` for ``seed``: LKH-3 reads ``SEED = 0`` as "take the seed from the clock", so
    ``None`` and 0 map to 1 and other values are taken modulo 2³¹ − 1 (LKH's generator), a result of
    0 again becoming 1.  Runs with the same ``seed`` then give the same tour.

    Examples
    --------
    >>> lkh_seed(None), lkh_seed(0), lkh_seed(7)
    (1, 1, 7)
    """
    return int(seed) % 2147483647 or 1 if seed is not None else 1


def lkh_closed_tour(d: np.ndarray, fixed_edges=(), *, seed: int | None = None, runs: int = 1,
                    time_limit: float | None = None, max_trials: int | None = None,
                    initial_period: int | None = None) -> list[int]:
    """A closed tour (0-based order) of matrix ``d`` found by LKH; ``fixed_edges`` must be in it.

    Examples
    --------
    >>> d = np.abs(np.subtract.outer(np.arange(6.0), np.arange(6.0)))
    >>> t = lkh_closed_tour(d, seed=1)
    >>> float(d[t, np.roll(t, -1)].sum())
    10.0
    """
    from elkai import _elkai

    d = np.asarray(d, dtype=float)
    n = d.shape[0]
    if n < 3:
        return list(range(n))
    sym = bool(np.array_equal(d, d.T))
    if fixed_edges:  # elkai crashes on FIXED_EDGES_SECTION: make the fixed edges cheaper by K instead
        K = 4.0 * float(np.abs(d).max()) + 1.0  # > the cost of a 2-opt move that brings a fixed edge in
        keep = np.zeros_like(d, dtype=bool)
        for a, b in fixed_edges:
            keep[a, b] = True
            if sym:
                keep[b, a] = True
        d = np.where(keep, d - K, d)
        np.fill_diagonal(d, 0.0)
    D, _ = integer_matrix(d, 1e7)
    params = [f"RUNS = {int(runs)}", "PROBLEM_FILE = :stdin:", f"SEED = {lkh_seed(seed)}"]
    if time_limit is not None:
        params.append(f"TIME_LIMIT = {max(float(time_limit), 0.01):.3f}")
    if max_trials is not None:
        params.append(f"MAX_TRIALS = {int(max_trials)}")
    if initial_period is not None:
        params.append(f"INITIAL_PERIOD = {int(initial_period)}")
    lines = [f"TYPE : {'TSP' if sym else 'ATSP'}", f"DIMENSION : {n}", "EDGE_WEIGHT_TYPE : EXPLICIT",
             "EDGE_WEIGHT_FORMAT : FULL_MATRIX", "EDGE_WEIGHT_SECTION"]
    lines += [" ".join(map(str, row)) for row in D.tolist()]
    lines.append("EOF")
    order = _elkai.solve_problem("\n".join(params) + "\n", "\n".join(lines) + "\n")
    return [int(i) - 1 for i in order]


def integer_matrix(d: np.ndarray, max_value: float = 1e7) -> tuple[np.ndarray, float]:
    """``(D, scale)`` with ``D = round(d * scale)`` an int64 matrix whose largest entry is at most
    ``max_value``; an integral ``d`` within range is returned unscaled (``scale = 1``), so nothing is
    lost.  LKH multiplies costs by its ``PRECISION`` (100) in 32-bit integers, hence the default.

    Examples
    --------
    >>> D, s = integer_matrix(np.array([[0, 1.5], [1.5, 0]]))
    >>> int(D[0, 1]), s
    (10000000, 6666666.666666667)
    """
    d = np.asarray(d, dtype=float)
    top = float(np.abs(d).max()) if d.size else 0.0
    if np.array_equal(d, np.round(d)) and top <= max_value:
        return d.astype(np.int64), 1.0
    scale = max_value / top if top > 0 else 1.0
    return np.rint(d * scale).astype(np.int64), scale


def single_tour_only(tp) -> str | None:
    """The refusal of the single-salesman tour back-ends: ``None`` for one salesman without clusters."""
    return None if tp.is_single_tour else "solves one salesman without clusters (this is an mTSP or a GTSP)"


def closed_single_salesman_only(tp) -> str | None:
    """The refusal of the (generalised) TSP back-ends: ``None`` for a closed tour of one salesman."""
    return None if tp.closed and tp.salesmen == 1 else "solves closed single-salesman tours only"


def integer_scalable_flow_only(net: FlowNetwork) -> str | None:
    """The refusal of the integer flow solvers: ``None`` when the data scale to integers."""
    try:
        integer_flow_data(net)
    except UnsupportedForm as exc:
        return str(exc)
    return None


def strong_branch(h, cand, cols, iterations: int = 60, with_score: bool = False):
    """Strong branching on a solved HiGHS LP ``h``: of the candidates ``cand`` (HiGHS columns
    ``cols``), the one whose weaker child bound (the column fixed at 0 and at 1, ``iterations`` dual
    simplex iterations each from the current basis) is highest, ties broken by the stronger child
    (Applegate, Bixby, Chvátal, Cook 2006, *The Traveling Salesman Problem*, ch. 14).  The LP's
    bounds and basis are restored.  ``with_score``: ``(best, score)``, the score comparable with
    :func:`strong_branch_scores`'s."""
    cand = list(cand)
    if len(cand) == 1 and not with_score:
        return cand[0]
    scores = column_branch_scores(h, cols, iterations)
    k = int(np.argmax(scores))
    return (cand[k], float(scores[k])) if with_score else cand[k]


def column_branch_scores(h, cols, iterations: int = 60) -> np.ndarray:
    """:func:`strong_branch_scores` of the HiGHS columns ``cols``, each fixed at 0 and at 1 in turn (their
    bounds restored)."""
    cols = np.asarray(cols, dtype=np.int64)
    lp = h.getLp()
    lower, upper = np.asarray(lp.col_lower_)[cols].tolist(), np.asarray(lp.col_upper_)[cols].tolist()

    def child(k, side):
        col = int(cols[k])
        if side is None:
            h.changeColBounds(col, lower[k], upper[k])
        else:
            h.changeColBounds(col, float(side), float(side))

    return strong_branch_scores(h, cols.size, child, (0.0, 1.0), iterations)


def strong_branch_scores(h, count: int, child, sides, iterations: int = 60) -> np.ndarray:
    """The strong-branching score of each of ``count`` branchings on a solved HiGHS LP ``h``:
    ``child(k, side)`` imposes side ``side`` (one of ``sides``) of branching ``k`` and
    ``child(k, None)`` undoes it; each side gets ``iterations`` dual simplex iterations from the
    current basis.  Score: the weaker child's bound rise x 1000 plus the stronger's (``inf`` when a
    side is infeasible).  The basis is restored."""
    import highspy

    infeasible = highspy.HighsModelStatus.kInfeasible
    basis = h.getBasis()
    base = float(h.getInfo().objective_function_value)
    h.setOptionValue("simplex_iteration_limit", int(iterations))
    scores = np.full(count, -np.inf)
    try:
        for k in range(count):
            vals = []
            for side in sides:
                child(k, side)
                h.run()
                vals.append(np.inf if h.getModelStatus() == infeasible else float(h.getInfo().objective_function_value))
                h.setBasis(basis)
            child(k, None)
            d0, d1 = max(vals[0] - base, 0.0), max(vals[1] - base, 0.0)
            scores[k] = min(d0, d1) * 1e3 + max(d0, d1) if np.isfinite(max(d0, d1)) else np.inf
    finally:
        h.setOptionValue("simplex_iteration_limit", 2147483647)
        h.setBasis(basis)
    return scores


def bound_changes(current: dict, want: dict, base_lo, base_hi):
    """Moving a best-first tree from the node with branching fixes ``current`` (column -> value) to
    the node ``want``: ``(columns, lower, upper)`` of every column either fixes, at ``want``'s value or
    back at its base bounds ``base_lo``/``base_hi`` (arrays, or scalars for every column)."""
    cols = np.array(sorted(set(current) | set(want)), dtype=np.int64)
    lo = np.array([want.get(int(k), base_lo if np.isscalar(base_lo) else base_lo[k]) for k in cols], dtype=float)
    hi = np.array([want.get(int(k), base_hi if np.isscalar(base_hi) else base_hi[k]) for k in cols], dtype=float)
    return cols, lo, hi
