"""``"lkh"``: Helsgaun's Lin–Kernighan heuristic (LKH-3) through elkai, for a :class:`TourProblem`.

elkai embeds LKH-3 and reads a TSPLIB problem text; it works in integers, so a float matrix is
scaled (:func:`solvers.tours.integer_matrix`, largest entry 10⁷ — LKH multiplies costs by its
``PRECISION`` of 100 in 32-bit integers) and the returned tour's length is recomputed from the
unscaled matrix.  Open paths, a fixed start or end go through :func:`solvers.tours.reduce_to_closed`
(zero-cost return arcs or a contraction, so no fixed edge is needed: elkai crashes on TSPLIB's
``FIXED_EDGES_SECTION``; fixed edges of the problem itself are enforced by making them cheaper by
``4 max d + 1`` (negative costs; an offset on all other edges instead misleads LKH's ascent): more than a 2-opt move that brings a missing fixed edge in can cost, so
LKH keeps them; the answer is checked and an order without them is an ``ERROR``).  ``seed`` gives LKH's
``SEED`` (``lkh_seed``: never 0, which LKH reads as the clock); ``time_limit`` is LKH's ``TIME_LIMIT`` (seconds, checked between trials; it does not
cover LKH's preprocessing, the subgradient ascent for the candidate sets, so a run can exceed it);
``runs`` (default 1), ``max_trials`` and ``initial_period`` (the ascent's length, ``n / 2`` by
default: most of the time on an explicit matrix of n ≈ 1000) are LKH's parameters.  LKH proves
nothing: status ``FEASIBLE``.

elkai's only public call takes no seed and no time limit, so this module calls the same function
elkai's :class:`elkai.DistanceMatrix` calls (``elkai._elkai.solve_problem(parameters, problem)``)
with the extra LKH parameters.  LKH's licence covers research use only (extra ``navopt[lkh]``).

References
----------
.. [1] Helsgaun (2000), "An effective implementation of the Lin–Kernighan traveling salesman
   heuristic", EJOR 126(1); Helsgaun (2017), LKH-3 report.
"""

from __future__ import annotations

import time

import numpy as np  # noqa: F401  (used by the doctests)

from ..errors import UnsupportedForm
from ..forms import TourProblem
from ..reductions.closed_tour import reduce_to_closed
from ..registry import Backend
from ..result import Result, Status
from ._shared import lkh_closed_tour, run_in_child, single_tour_only

BACKENDS = [
    Backend("lkh", TourProblem, "solvers.backends.lkh:solve_lkh", ("elkai",), "lkh", "heuristic",
            "LKH-3 (Lin-Kernighan-Helsgaun) through elkai; research-use licence", accepts=single_tour_only),
]


def _lkh_call(d, fixed_edges, seed, runs, time_limit, max_trials, initial_period):
    return lkh_closed_tour(d, fixed_edges, seed=seed, runs=runs, time_limit=time_limit, max_trials=max_trials,
                           initial_period=initial_period)


def solve_lkh(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
              runs: int = 1, max_trials: int | None = None, initial_period: int | None = None) -> Result:
    """Solve ``tp`` (one salesman, no clusters) with LKH; ``FEASIBLE`` with the node order.

    Examples
    --------
    >>> from solvers import solve, TourProblem
    >>> r = solve(TourProblem(np.abs(np.subtract.outer(np.arange(6.0), np.arange(6.0))), closed=False), "lkh")
    >>> r.status.name, r.objective
    ('FEASIBLE', 5.0)
    """
    if not tp.is_single_tour:
        raise UnsupportedForm("'lkh' solves one salesman without clusters; use 'ortools' for mTSP / GTSP")
    red = reduce_to_closed(tp, fixed_dummy_edges=False)
    if red.n < 3:
        order = red.decode(list(range(red.n)))
    elif time_limit is None:
        raw = lkh_closed_tour(red.distances, red.fixed_edges, seed=seed, runs=runs, max_trials=max_trials,
                              initial_period=initial_period)
    else:  # in a child killed at the limit: LKH's TIME_LIMIT (70 % of it here) leaves out its preprocessing
        t0 = time.perf_counter()
        finished, raw = run_in_child(_lkh_call, (red.distances, red.fixed_edges, seed, runs, 0.7 * time_limit,
                                                 max_trials, initial_period), time_limit)
        if not finished:
            return Result(Status.NO_SOLUTION, termination="time_limit",
                          message=f"LKH-3 via elkai: time limit ({time_limit:g} s) before LKH finished "
                                  f"({time.perf_counter() - t0:.3g} s)")
    if red.n >= 3:
        order = red.decode(raw)
    viol = tp.violations(order)
    if viol:
        return Result(Status.ERROR, message="LKH returned an infeasible order: " + "; ".join(viol))
    return Result(Status.FEASIBLE, solution=order, objective=tp.length(order), message=f"LKH-3 via elkai, runs={runs}")
