"""Tour -> Miller–Tucker–Zemlin MILP (a single-salesman tour on any LP/MILP back-end).

References
----------
.. [1] Miller, Tucker, Zemlin (1960), "Integer programming formulation of traveling salesman problems".
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import scipy.sparse as sp

from ..forms import LinearProgram, TourProblem
from .closed_tour import reduce_to_closed

__all__ = ["tour_problem_to_mtz", "apply"]


def tour_problem_to_mtz(tp: TourProblem) -> tuple[LinearProgram, Callable[[np.ndarray], list[int]]]:
    r"""The Miller–Tucker–Zemlin MILP of a single-salesman :class:`TourProblem` and its decoder.

    On the closed reduction (matrix :math:`d`, :math:`m` nodes) with arcs :math:`x_{ij} \in \{0,1\}`
    and orders :math:`1 \le u_i \le m-1` (:math:`i \ne 0`):

    .. math::

        \min \sum_{i \ne j} d_{ij} x_{ij}\quad\text{s.t.}\quad \sum_j x_{ij} = \sum_j x_{ji} = 1,\quad
        u_i - u_j + (m-1)\, x_{ij} \le m - 2 \quad (i, j \ne 0),

    and :math:`x_{ab} + x_{ba} = 1` (symmetric) or :math:`x_{ab} = 1` for a fixed edge.  Columns are
    the blocks ``x`` (row-major over the off-diagonal pairs) and ``u``.  Weak but exact: use it to
    cross-check on small ``n`` (or through ``solve(tp, "mtz:<LP back-end>")``).

    Examples
    --------
    >>> tp = TourProblem([[0, 1, 2], [1, 0, 1], [2, 1, 0]])
    >>> lp, decode = tour_problem_to_mtz(tp)
    >>> lp.num_cols, lp.num_rows
    (8, 8)
    """
    red = reduce_to_closed(tp)
    D = red.distances
    m = red.n
    ii, jj = np.nonzero(~np.eye(m, dtype=bool))
    na = ii.size
    nu = m - 1
    cols = na + nu
    rows = []
    # out-degree and in-degree rows
    A_out = sp.csr_matrix((np.ones(na), (ii, np.arange(na))), shape=(m, cols))
    A_in = sp.csr_matrix((np.ones(na), (jj, np.arange(na))), shape=(m, cols))
    rows += [A_out, A_in]
    lo = [np.ones(m), np.ones(m)]
    hi = [np.ones(m), np.ones(m)]
    # MTZ rows for arcs between non-zero nodes: u_i - u_j + (m-1) x_ij <= m-2
    sel = np.flatnonzero((ii != 0) & (jj != 0))
    k = sel.size
    if k:
        r = np.arange(k)
        data = np.concatenate([np.ones(k), -np.ones(k), np.full(k, m - 1.0)])
        rr = np.concatenate([r, r, r])
        cc = np.concatenate([na + ii[sel] - 1, na + jj[sel] - 1, sel])
        rows.append(sp.csr_matrix((data, (rr, cc)), shape=(k, cols)))
        lo.append(np.full(k, -np.inf))
        hi.append(np.full(k, m - 2.0))
    arc_index = -np.ones((m, m), dtype=np.int64)
    arc_index[ii, jj] = np.arange(na)
    for a, b in red.fixed_edges:
        row = np.zeros(cols)
        row[arc_index[a, b]] = 1.0
        if red.symmetric:
            row[arc_index[b, a]] = 1.0
        rows.append(sp.csr_matrix(row))
        lo.append(np.ones(1))
        hi.append(np.ones(1))
    A = sp.vstack(rows, format="csr")
    c = np.concatenate([D[ii, jj], np.zeros(nu)])
    col_lower = np.concatenate([np.zeros(na), np.ones(nu)])
    col_upper = np.concatenate([np.ones(na), np.full(nu, max(m - 1.0, 1.0))])
    integ = np.concatenate([np.ones(na, dtype=bool), np.zeros(nu, dtype=bool)])
    lp = LinearProgram(c=c, A=A, row_lower=np.concatenate(lo), row_upper=np.concatenate(hi), col_lower=col_lower,
                       col_upper=col_upper, integrality=integ, col_blocks={"x": slice(0, na), "u": slice(na, cols)},
                       row_blocks={"out": slice(0, m), "in": slice(m, 2 * m)})

    def decode(x: np.ndarray) -> list[int]:
        xa = np.asarray(x, dtype=float)[:na] > 0.5
        succ = np.full(m, -1, dtype=np.int64)
        succ[ii[xa]] = jj[xa]
        order = [0]
        for _ in range(m - 1):
            order.append(int(succ[order[-1]]))
        return red.decode(order)

    return lp, decode


def apply(tp: TourProblem) -> tuple[LinearProgram, Callable[[np.ndarray], list[int]]]:
    """``(lp, invert)``: the MTZ MILP of ``tp`` and the map from its ``x`` vector to a node order of ``tp``
    (the same pair as :func:`tour_problem_to_mtz`)."""
    return tour_problem_to_mtz(tp)
