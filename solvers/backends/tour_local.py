"""``"2opt"`` and ``"oropt"``: local search for a :class:`TourProblem` (the project's own back-ends).

``"2opt"`` runs 2-opt (:func:`solvers.tours.two_opt`) from a start tour until no move improves;
``"oropt"`` alternates 2-opt and Or-opt (:func:`solvers.tours.or_opt`, segments of 1–3 nodes moved
forwards or reversed) until neither improves.  The start tour is the nearest-neighbour tour from a
node drawn with ``seed`` (node 0 without a seed), or the order passed as ``initial=``.  Open paths,
fixed start or end and fixed edges go through :func:`solvers.tours.reduce_to_closed`; fixed edges are
kept by :func:`solvers.tours.fixed_edge_penalty`.  ``time_limit`` stops the search with the best
tour so far.  Status ``FEASIBLE`` (a local optimum proves nothing).  :func:`solvers.tours.polish`
is the same search as a polish step after another heuristic.

References
----------
.. [1] Croes (1958), "A method for solving traveling-salesman problems", Oper. Res. 6(6).
.. [2] Or (1976), PhD thesis, Northwestern University (segment insertion).
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import UnsupportedForm
from ..forms import TourProblem
from ..reductions.closed_tour import reduce_to_closed, to_reduced_order
from ..registry import Backend
from ..result import Result, Status
from ..tours import fixed_edge_penalty, nearest_neighbour_tour
from ..tours.local_search import local_search
from ._shared import single_tour_only

BACKENDS = [
    Backend("2opt", TourProblem, "solvers.backends.tour_local:solve_two_opt", (), "", "heuristic",
            "nearest neighbour + 2-opt local search (numpy-vectorised)", accepts=single_tour_only),
    Backend("oropt", TourProblem, "solvers.backends.tour_local:solve_or_opt", (), "", "heuristic",
            "nearest neighbour + 2-opt and Or-opt local search", accepts=single_tour_only),
]


def _run(tp: TourProblem, use_oropt: bool, time_limit, seed, initial, name) -> Result:
    if not tp.is_single_tour:
        raise UnsupportedForm(f"{name!r} solves one salesman without clusters")
    red = reduce_to_closed(tp)
    deadline = None if time_limit is None else time.perf_counter() + float(time_limit)
    d = fixed_edge_penalty(red.distances, red.fixed_edges, red.symmetric)
    if initial is not None:
        if tp.violations(initial):
            raise ValueError("initial: " + "; ".join(tp.violations(initial)))
        t = to_reduced_order(tp, red, initial)
    else:
        first = 0 if seed is None else int(np.random.default_rng(seed).integers(red.n))
        t = nearest_neighbour_tour(d, first, red.fixed_edges)
    t = local_search(d, t, use_oropt, deadline)
    order = red.decode(t)
    viol = tp.violations(order)
    if viol:  # only possible when fixed edges admit no tour
        return Result(Status.NO_SOLUTION, message="local search found no order with every fixed edge: " + viol[0])
    hit = deadline is not None and time.perf_counter() > deadline
    return Result(Status.FEASIBLE, solution=order, objective=tp.length(order),
                  message=("time limit hit; " if hit else "") + ("2-opt + Or-opt" if use_oropt else "2-opt")
                  + " local optimum")


def solve_two_opt(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None, initial=None,
                  verbose: bool = False) -> Result:
    """Nearest neighbour (or ``initial``) then 2-opt.

    Examples
    --------
    >>> from solvers import solve, TourProblem
    >>> p = np.random.default_rng(0).random((30, 2))
    >>> tp = TourProblem(np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1)))
    >>> r = solve(tp, "2opt", seed=1)
    >>> r.status.name, r.objective <= tp.length(range(30))
    ('FEASIBLE', True)
    """
    return _run(tp, False, time_limit, seed, initial, "2opt")


def solve_or_opt(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None, initial=None,
                 verbose: bool = False) -> Result:
    """Nearest neighbour (or ``initial``) then 2-opt and Or-opt alternately.

    Examples
    --------
    >>> from solvers import solve, TourProblem
    >>> p = np.random.default_rng(0).random((30, 2))
    >>> tp = TourProblem(np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1)))
    >>> solve(tp, "oropt", seed=1).objective <= solve(tp, "2opt", seed=1).objective
    True
    """
    return _run(tp, True, time_limit, seed, initial, "oropt")
