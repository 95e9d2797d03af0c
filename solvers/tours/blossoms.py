"""Exact separation of blossom inequalities (Padberg–Rao, in Letchford–Reinelt–Theis's form).

A blossom with handle ``H`` and an odd set ``F`` of edges of :math:`\\delta(H)` (the teeth),

.. math:: x(E(H)) + x(F) \\le |H| + (|F| - 1)/2,

holds for every tour (every simple 2-matching).  Under the degree equations it reads
:math:`x(\\delta(H) \\setminus F) + \\sum_{e \\in F} (1 - x_e) \\ge 1`, so the most violated blossom
with a given handle takes :math:`F = \\{e \\in \\delta(H) : x_e > 1/2\\}`, made odd by moving the edge
with the smallest :math:`|1 - 2x_e|` in or out.  Letchford, Reinelt and Theis (2008) showed that a
violated blossom exists iff one exists whose handle is a fundamental cut of a Gomory–Hu tree of the
support graph with capacities :math:`\\min(x_e, 1 - x_e)`; :func:`exact_blossoms` builds that tree
(Gusfield's algorithm, :func:`solvers.tours.flows.gomory_hu_tree_cuts`: ``n - 1`` maximum flows on
one graph, OR-Tools' push–relabel when installed) and checks all ``n - 1`` handles, so it finds a
violated blossom whenever there is one (up to the flows' integer scaling, ``1e-6``).

References
----------
.. [1] Padberg, Rao (1982), "Odd minimum cut-sets and b-matchings", Math. Oper. Res. 7(1), 67–80.
.. [2] Letchford, Reinelt, Theis (2008), "Odd minimum cut sets and b-matchings revisited",
   SIAM J. Discrete Math. 22(4), 1480–1487.
.. [3] Gusfield (1990), "Very simple methods for all pairs network flow analysis", SIAM J. Comput. 19(1).
"""

from __future__ import annotations

import numpy as np

from .flows import gomory_hu_tree_cuts

__all__ = ["blossom_slack", "exact_blossoms"]


def blossom_slack(H: np.ndarray, u: np.ndarray, v: np.ndarray, x: np.ndarray) -> tuple[float, np.ndarray]:
    """For the handle ``H`` (node mask), the smallest :math:`x(\\delta(H) \\setminus F) + \\sum_F (1 - x_e)`
    over odd ``F`` ⊆ δ(H) and that ``F`` (edge indices); the blossom is violated iff the value is below 1.

    Examples
    --------
    >>> u, v = np.array([0, 1, 0, 3, 4, 3, 0, 1, 2]), np.array([1, 2, 2, 4, 5, 5, 3, 4, 5])
    >>> x = np.array([.5] * 6 + [1] * 3)
    >>> val, F = blossom_slack(np.array([1, 1, 1, 0, 0, 0], bool), u, v, x)
    >>> float(val), F.tolist()
    (0.0, [6, 7, 8])
    """
    cross = np.flatnonzero(H[u] != H[v])
    xc = x[cross]
    teeth = xc > 0.5
    val = float(np.minimum(xc, 1 - xc).sum())
    if teeth.sum() % 2 == 0:
        if cross.size == 0:
            return np.inf, cross[:0]
        j = int(np.argmin(np.abs(1 - 2 * xc)))
        val += float(abs(1 - 2 * xc[j]))
        teeth[j] = not teeth[j]
    return val, cross[teeth]


def exact_blossoms(n: int, u: np.ndarray, v: np.ndarray, x: np.ndarray, tol: float = 1e-6,
                   max_cuts: int = 50):
    r"""Violated blossom inequalities at ``x`` (a point satisfying the degree equations), exactly:
    every handle that is a fundamental cut of the Gomory–Hu tree of the support graph with
    capacities :math:`\min(x_e, 1 - x_e)` is checked with its best teeth (see the module doc).

    Returns
    -------
    list of (ndarray of bool, ndarray of int, int)
        ``(handle mask over nodes, teeth edge indices, right-hand side)``, most violated first, at
        most ``max_cuts``, each with at least three teeth (one tooth is a subtour inequality), the
        same format as :func:`solvers.tours.violated_blossoms`.

    Examples
    --------
    >>> # two triangles at x = 0.6 joined by three teeth at 0.8: x(E(H)) + x(F) = 4.2 > 4
    >>> u = np.array([0, 1, 0, 3, 4, 3, 0, 1, 2])
    >>> v = np.array([1, 2, 2, 4, 5, 5, 3, 4, 5])
    >>> x = np.array([.6, .6, .6, .6, .6, .6, .8, .8, .8])
    >>> [(np.flatnonzero(h).tolist(), t.tolist(), r) for h, t, r in exact_blossoms(6, u, v, x)]
    [([3, 4, 5], [6, 7, 8], 4)]
    """
    x = np.asarray(x, dtype=float)
    sup = np.flatnonzero(x > tol)
    us, vs, xs = u[sup], v[sup], x[sup]
    found = {}
    for _, side in gomory_hu_tree_cuts(n, us, vs, np.minimum(xs, 1 - xs)):
        H = side if 2 * side.sum() <= n else ~side
        if H.sum() < 2 or (~H).sum() < 2:
            continue
        val, F = blossom_slack(H, us, vs, xs)
        if val < 1 - 2 * tol and F.size >= 3:
            key = H.tobytes()
            if key not in found or val < found[key][0]:
                found[key] = (val, H, sup[F], int(H.sum()) + (F.size - 1) // 2)
    best = sorted(found.values(), key=lambda r: r[0])[:max_cuts]
    return [(H, F, rhs) for _, H, F, rhs in best]
