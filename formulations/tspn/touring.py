r"""The touring-regions problem: optimal visiting points for a fixed order of convex regions.

For a cyclic sequence of stops (fixed points, disks, convex polygons) in the obstacle-free plane,
find one point :math:`p_k` in each stop minimising the closed polyline length — a second-order cone
program:

.. math::

    \min \sum_k t_k \quad\text{s.t.}\quad \|p_{k+1} - p_k\|_2 \le t_k,\qquad
    \|p_k - c_k\|_2 \le r_k \;(\text{disk}),\qquad A_k p_k \le b_k \;(\text{polygon}),\qquad
    p_k = q_k \;(\text{fixed point}).

This is A4's reference refinement (the touring-polygons step after the centroid TSP) solved exactly
instead of by sampling the borders, and the node bound of the branch-and-bound of
:mod:`formulations.tspn`.  The cone program is the form :class:`solvers.TouringProblem`; the method
that solves it is an argument (``"clarabel"``: Clarabel on matrices built directly, fast enough for
thousands of branch-and-bound nodes; ``"cvxpy"``: the same program through cvxpy, a cross-check).

Examples
--------
>>> stops = [Stop.point((0, 0)), Stop.disk((4, 0), 1), Stop.disk((4, 3), 1)]
>>> res = touring_points(stops)
>>> round(res.length, 4)
9.0
>>> res.points.shape
(3, 2)

References
----------
M. Dror, A. Efrat, A. Lubiw, J. S. B. Mitchell, "Touring a sequence of polygons", STOC 2003.
J. Faigl, V. Vonásek, L. Přeučil, "Visiting convex regions in a polygonal map", Robotics and
Autonomous Systems 61(10), 2013, §4 (the TSP + TPP reference); digest_003.md §5.
W. P. Coutinho, R. Q. do Nascimento, A. A. Pessoa, A. Subramanian, "A branch-and-bound algorithm
for the close-enough traveling salesman problem", INFORMS J. Computing 28(4), 2016 (SOCP node bound).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solvers import Stop, TouringProblem, solve
from solvers.forms.touring import polygon_vertices

__all__ = ["Stop", "TouringResult", "touring_points"]


@dataclass
class TouringResult:
    """Optimal visiting points of a touring sequence.

    Attributes
    ----------
    points : numpy.ndarray, shape (k, 2)
        The visiting point of every stop, in sequence order (projected onto the stop).
    length : float
        Length of the closed (or open) polyline through ``points``.
    status : str
        The status of the touring solve (a :class:`solvers.Status` value, ``"trivial"`` for one stop).
    """
    points: np.ndarray
    length: float
    status: str


def touring_points(stops, closed: bool = True, method: str = "clarabel") -> TouringResult:
    """Shortest closed (or open) polyline through a sequence of convex stops, by SOCP.

    Parameters
    ----------
    stops : sequence of Stop
        The sequence (cyclic when ``closed``).
    closed : bool
        Return to the first stop.
    method : str
        The back-end of the :class:`solvers.TouringProblem`: ``"clarabel"`` or ``"cvxpy"``
        (``"cvxpy:SCS"`` etc. to name cvxpy's conic solver).

    Returns
    -------
    TouringResult

    Raises
    ------
    RuntimeError
        The conic solver returned no solution (its status and message are in the text).
    """
    stops = list(stops)
    k = len(stops)
    if k == 0:
        return TouringResult(np.zeros((0, 2)), 0.0, "empty")
    if k == 1:
        s = stops[0]
        p = s.center.copy() if s.center is not None else polygon_vertices(s).mean(axis=0)
        return TouringResult(p[None, :], 0.0, "trivial")
    res = solve(TouringProblem(tuple(stops), bool(closed)), method)
    if not res.status.has_solution:
        raise RuntimeError(f"touring SOCP by {method!r}: {res.status.value} ({res.message})")
    return TouringResult(np.asarray(res.solution, dtype=float), float(res.objective), res.status.value)
