r"""``"gtsp-lkh"``: the generalised TSP by the Noon–Bean transformation to an asymmetric TSP, solved by LKH.

Noon & Bean (1993): order the nodes of every cluster in a cycle :math:`v_1 \to \dots \to v_k \to v_1`;
the transformed ATSP has the zero-cost intra-cluster arcs :math:`v_i \to v_{i+1}`, and every arc
:math:`v_i \to w` leaving the cluster costs :math:`d(v_{i+1}, w) + M` (the tour enters a cluster at
the node it visits, walks the whole intra-cluster cycle and leaves from the predecessor of its entry
node, paying the distance from the entry node);
other arcs are forbidden.  With :math:`M` larger than any tour, an optimal ATSP tour enters every
cluster once and its cost is the GTSP cost plus :math:`mM`.  The ATSP is solved by LKH through
elkai (research-use licence, hence an optional extra); elkai takes integers, so distances are scaled
and rounded, and the length of the decoded GTSP tour is recomputed from the unrounded matrix.

References
----------
C. E. Noon, J. C. Bean, "An efficient transformation of the generalized traveling salesman
problem", INFOR 31(1):39–44, 1993.
K. Helsgaun, "Solving the equality generalized traveling salesman problem using the
Lin–Kernighan–Helsgaun algorithm", Math. Prog. Computation 7:269–287, 2015.
"""

from __future__ import annotations

import numpy as np

from ..errors import UnsupportedForm
from ..registry import Backend
from ..result import Result, Status
from ..tour import TourProblem

BACKENDS = [
    Backend("gtsp-lkh", TourProblem, "solvers.backends.gtsp_lkh:solve_gtsp_lkh", ("elkai",), "lkh", "heuristic",
            "generalised TSP by the Noon–Bean transformation to an ATSP solved by LKH (elkai)"),
]

__all__ = ["noon_bean_matrix", "solve_gtsp_lkh"]

#: bound on the total scaled cost of a tour (LKH multiplies costs by its PRECISION = 100 in 32 bits)
_TOUR_BUDGET = 10_000_000


def noon_bean_matrix(distances: np.ndarray, clusters) -> tuple[np.ndarray, float]:
    """The integer ATSP matrix of the Noon–Bean transformation and the scale applied to distances.

    Returns ``(matrix, scale)``: ``matrix[a, b]`` for the transformed arcs, with forbidden arcs set to
    a value larger than any tour using allowed arcs only.

    Examples
    --------
    >>> d = np.array([[0, 1, 4], [1, 0, 3], [4, 3, 0]], float)
    >>> mat, scale = noon_bean_matrix(d, [np.array([0, 1]), np.array([2])])
    >>> int(mat[0, 1]), int(mat[1, 0])     # the intra-cluster cycle 0 -> 1 -> 0 costs nothing
    (0, 0)
    >>> bool(mat[0, 2] - mat[1, 2] == round((d[1, 2] - d[0, 2]) * scale))   # leaving 0: entered at 1
    True
    """
    d = np.asarray(distances, dtype=float)
    n = d.shape[0]
    m = len(clusters)
    cluster_of = np.empty(n, dtype=np.int64)
    succ = np.empty(n, dtype=np.int64)
    for k, c in enumerate(clusters):
        c = np.asarray(c)
        cluster_of[c] = k
        succ[c] = np.roll(c, -1)
    same = cluster_of[:, None] == cluster_of[None, :]
    # the scale comes from the arcs a tour can use (between clusters): GTSPLIB files put huge
    # values between nodes of one cluster, which would otherwise round every real distance away
    finite = d[np.isfinite(d) & ~same]
    dmax = float(finite.max()) if finite.size else 1.0
    resolution = max(100.0, min(10_000.0, _TOUR_BUDGET / (5.0 * max(m, 1))))
    scale = resolution / dmax if dmax > 0 else 1.0
    ds = np.round(np.minimum(d, dmax) * scale).astype(np.int64)
    big_m = int(4 * resolution) + 1     # a cluster entered twice pays M once more
    forbidden = 20 * big_m
    mat = ds[succ, :] + big_m  # leaving from v costs the distance from its successor (the entry node)
    mat[same] = forbidden
    sizes = np.bincount(cluster_of, minlength=m)
    multi = sizes[cluster_of] > 1
    mat[np.flatnonzero(multi), succ[multi]] = 0
    np.fill_diagonal(mat, 0)
    return mat, scale


def _decode(order: list[int], clusters, n: int) -> list[int]:
    """The GTSP node order of an ATSP tour: the node where the tour enters each cluster."""
    cluster_of = np.empty(n, dtype=np.int64)
    for k, c in enumerate(clusters):
        cluster_of[np.asarray(c)] = k
    tour = []
    L = len(order)
    for p in range(L):
        v, nxt = order[p], order[(p + 1) % L]
        if cluster_of[v] != cluster_of[nxt]:
            tour.append(int(nxt))
    return tour


def solve_gtsp_lkh(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None, runs: int = 5,
                   max_trials: int | None = None, **options) -> Result:
    """Solve a closed single-salesman GTSP (or TSP) with LKH after the Noon–Bean transformation.

    ``runs`` and ``max_trials`` are LKH's RUNS and MAX_TRIALS; ``time_limit`` is LKH's TIME_LIMIT;
    ``seed`` its SEED.  The raw solution is the GTSP node order.
    """
    import elkai._elkai as native

    if options:
        raise TypeError(f"unknown option(s) for 'gtsp-lkh': {', '.join(sorted(options))}")
    if not tp.closed or tp.salesmen != 1:
        raise UnsupportedForm("back-end 'gtsp-lkh' solves closed single-salesman tours only")
    clusters = tp.clusters if tp.clusters is not None else tuple(np.array([v]) for v in range(tp.n))
    m = len(clusters)
    if m <= 3 or tp.n < 3:
        from .highs_gtsp import solve_gtsp

        res = solve_gtsp(tp)
        res.message = "gtsp-lkh: at most three clusters, solved exactly"
        return res
    mat, _ = noon_bean_matrix(tp.distances, clusters)
    params = f"RUNS = {int(runs)}\nPROBLEM_FILE = :stdin:\nSEED = {int(seed or 1)}\n"
    if max_trials is not None:
        params += f"MAX_TRIALS = {int(max_trials)}\n"
    if time_limit is not None:
        params += f"TIME_LIMIT = {float(time_limit)}\n"
    problem = (f"TYPE : ATSP\nDIMENSION : {tp.n}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
               "EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n"
               + "\n".join(" ".join(map(str, row)) for row in mat.tolist()) + "\n")
    order = [v - 1 for v in native.solve_problem(params, problem)]
    tour = _decode(order, clusters, tp.n)
    cluster_of = np.empty(tp.n, dtype=np.int64)
    for k, c in enumerate(clusters):
        cluster_of[np.asarray(c)] = k
    if len(tour) != m or len(set(cluster_of[tour].tolist())) != m:
        # LKH left a cluster's cycle more than once (only possible when M was not decisive)
        from .highs_gtsp import best_nodes_for_cluster_order

        seen: list[int] = []
        for v in order:
            if int(cluster_of[v]) not in seen:
                seen.append(int(cluster_of[v]))
        tour = best_nodes_for_cluster_order(tp.distances, clusters, seen)
    return Result(Status.FEASIBLE, objective=tp.length(tour), solution=tour,
                  message=f"gtsp-lkh: LKH on the Noon–Bean ATSP ({tp.n} nodes, RUNS = {runs})")
