r"""``"cover-local"``: covering tours by greedy construction and local search, with seeded restarts.

Each restart builds a covering tour greedily (:func:`~solvers.backends._covering_search.greedy_covering_tour`:
from the depot, or a node of the smallest group, insert the node with the most uncovered groups per
added length at its cheapest position) and improves it until no move helps
(:func:`~solvers.backends._covering_search.improve_covering_tour`): 2-opt and Or-opt of the order
(:func:`solvers.tours.local_search`), dropping nodes whose groups are covered twice, and swapping a
node for an outside one that covers the groups only it covers.  The first restart is deterministic;
the others alternate a fresh greedy start (start node drawn and scores perturbed with ``seed``) and
a kick of the best tour (iterated local search: a random stretch of about a fifth of its nodes
removed, the groups covered again greedily).  The search stops when
``stall`` restarts in a row found nothing shorter (``termination = "converged"``), after ``restarts``
restarts, or at the time limit.  Status ``FEASIBLE`` (a local optimum proves nothing), except a tour
of length 0, which is optimal since distances are non-negative.  Works for asymmetric matrices too.

References
----------
M. Gendreau, G. Laporte, F. Semet, "The covering tour problem", Oper. Res. 45(4), 1997 (the
construction-and-improvement idea); G. A. Croes (1958) (2-opt); I. Or (1976) (Or-opt).
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import UnsupportedForm
from ..forms import CoveringTourProblem
from ..registry import Backend
from ..result import Result, Status
from ._covering_search import greedy_covering_tour, improve_covering_tour

__all__ = ["solve_covering_local", "STATUS_TABLE", "OPTIONS"]

BACKENDS = [
    Backend("cover-local", CoveringTourProblem, "solvers.backends.covering_local:solve_covering_local", (), "",
            "heuristic", "greedy covering tour + node drops/swaps, 2-opt and Or-opt, seeded restarts"),
]

#: how a run ends → Status (a heuristic proves nothing unless its tour has length 0)
STATUS_TABLE = {
    "converged": Status.FEASIBLE,
    "iteration_limit": Status.FEASIBLE,
    "time_limit": Status.FEASIBLE,
    "zero_length": Status.OPTIMAL,
}

#: the options ``"cover-local"`` accepts besides time_limit, seed and threads (checked by solve())
OPTIONS = ("restarts", "stall", "noise", "initial_tour", "verbose")


def _perturbed(tour: list[int], depot, rng, d, M) -> list[int]:
    """The kick of the iterated local search: remove a random stretch of about a fifth of the tour's
    nodes (never the depot) and cover the groups again greedily from what is left."""
    t = list(tour)
    k = max(2, len(t) // 5)
    first = int(rng.integers(len(t)))
    gone = {t[(first + i) % len(t)] for i in range(k)} - {depot}
    rest = [v for v in t if v not in gone]
    return greedy_covering_tour(d, M, depot, rng, 0.1, start=rest if rest else None)


def solve_covering_local(cp: CoveringTourProblem, *, time_limit=None, seed=None, threads=None, inner=None,
                         restarts: int = 40, stall: int = 16, noise: float = 0.3, initial_tour=None,
                         verbose: bool = False) -> Result:
    """A covering tour by greedy construction and local search with seeded restarts.

    Parameters
    ----------
    cp : CoveringTourProblem
        Any covering tour problem (asymmetric matrices too).
    time_limit : float, optional
        Seconds; the best tour so far is returned when it passes.
    seed : int, optional
        Seed of the restarts (the same seed gives the same tour); ``None`` means 0.
    threads : int, optional
        Accepted and ignored (single-threaded).
    restarts : int
        At most this many restarts (the first is the deterministic greedy tour).
    stall : int
        Stop when this many restarts in a row found no shorter tour.
    noise : float
        Relative random perturbation of the greedy scores in the restarts after the first.
    initial_tour : sequence of int, optional
        A feasible order improved first (and kept when it stays best).
    verbose : bool
        Print one line per improving restart.

    Returns
    -------
    Result
        ``FEASIBLE`` with the best tour (``OPTIMAL`` for a tour of length 0); ``termination`` is
        ``"converged"``, ``"iteration_limit"`` or ``"time_limit"``.

    Raises
    ------
    TypeError
        An unknown option (raised by :func:`solvers.solve`, which checks the options against this
        signature and lists the accepted ones).

    Examples
    --------
    >>> from solvers import solve
    >>> p = np.array([[0, 0], [4, 0], [4, 3], [0, 3], [2, 1.5]])
    >>> d = np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1))
    >>> cp = CoveringTourProblem(d, groups=[[1, 2], [2, 3], [1, 3]], depot=0)
    >>> r = solve(cp, "cover-local", seed=0)
    >>> r.status.name, round(r.objective, 6), r.termination
    ('FEASIBLE', 12.0, 'converged')
    """
    if inner is not None:
        raise UnsupportedForm(f"back-end 'cover-local' has no inner solvers, got {inner!r}")
    if not (isinstance(restarts, (int, np.integer)) and restarts >= 1):
        raise ValueError(f"restarts must be a positive integer, got {restarts!r}")
    if not (isinstance(stall, (int, np.integer)) and stall >= 1):
        raise ValueError(f"stall must be a positive integer, got {stall!r}")
    if not 0.0 <= float(noise) < 1.0:
        raise ValueError(f"noise must be in [0, 1), got {noise!r}")
    deadline = None if time_limit is None else time.perf_counter() + 0.95 * float(time_limit)
    d, M, depot = cp.distances, cp.membership(), cp.depot
    rng = np.random.default_rng(0 if seed is None else seed)
    best, best_len = None, np.inf
    if initial_tour is not None:
        problems = cp.violations(initial_tour)
        if problems:
            raise ValueError("initial_tour: " + "; ".join(problems))
        best = improve_covering_tour(d, M, depot, list(initial_tour), deadline)
        best_len = cp.length(best)
    termination = "iteration_limit"
    since = 0
    done = 0
    for k in range(restarts):
        if best is not None and deadline is not None and time.perf_counter() > deadline:
            termination = "time_limit"
            break
        if k % 2 == 0 and best is not None and len(best) > 2:
            start = _perturbed(best, depot, rng, d, M)
        else:
            start = greedy_covering_tour(d, M, depot, None if k == 0 else rng, 0.0 if k == 0 else noise)
        tour = improve_covering_tour(d, M, depot, start, deadline)
        done += 1
        length = cp.length(tour)
        if length < best_len - 1e-9 * max(1.0, abs(best_len) if np.isfinite(best_len) else 1.0):
            best, best_len, since = tour, length, 0
            if verbose:
                print(f"cover-local: restart {k}: length {length:.6g} ({len(tour)} nodes)")
        else:
            since += 1
        if best_len <= 0.0:
            termination = "zero_length"
            break
        if since >= stall:
            termination = "converged"
            break
    else:
        termination = "converged" if since >= stall else "iteration_limit"
    problems = cp.violations(best)
    if problems:  # the moves keep feasibility: this is a bug
        return Result(Status.ERROR, message="cover-local produced an infeasible tour: " + "; ".join(problems),
                      termination="error")
    status = STATUS_TABLE[termination]
    return Result(status, objective=best_len, bound=0.0 if status is Status.OPTIMAL else None,
                  solution=[int(v) for v in best], termination="optimal" if status is Status.OPTIMAL else termination,
                  message=f"cover-local: {done} restarts, best {len(best)} nodes ({termination})")
