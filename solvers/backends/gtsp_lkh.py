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

import time

import numpy as np

from ..errors import UnsupportedForm
from ..forms import TourProblem
from ..reductions.noon_bean import decode_atsp_order, noon_bean_matrix
from ..registry import Backend
from ..result import Result, Status
from ..tours.gtsp import best_nodes_for_cluster_order, exact_small_gtsp
from ._shared import closed_single_salesman_only, run_in_child

BACKENDS = [
    Backend("gtsp-lkh", TourProblem, "solvers.backends.gtsp_lkh:solve_gtsp_lkh", ("elkai",), "lkh", "heuristic",
            "generalised TSP by the Noon–Bean transformation to an ATSP solved by LKH (elkai)", accepts=closed_single_salesman_only),
]

__all__ = ["solve_gtsp_lkh", "nearest_cluster_tour"]

def solve_gtsp_lkh(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
                   runs: int = 5, max_trials: int | None = None) -> Result:
    """Solve a closed single-salesman GTSP (or TSP) with LKH after the Noon–Bean transformation.

    ``runs`` and ``max_trials`` are LKH's RUNS and MAX_TRIALS; ``time_limit`` is LKH's TIME_LIMIT;
    ``seed`` its SEED.  The raw solution is the GTSP node order.
    """
    import elkai._elkai as native

    if not tp.closed or tp.salesmen != 1:
        raise UnsupportedForm("back-end 'gtsp-lkh' solves closed single-salesman tours only")
    clusters = tp.clusters if tp.clusters is not None else tuple(np.array([v]) for v in range(tp.n))
    m = len(clusters)
    if m <= 3 or tp.n < 3:
        tour = exact_small_gtsp(tp.distances, clusters)
        length = tp.length(tour)
        return Result(Status.OPTIMAL, objective=length, bound=length, solution=tour,
                      message="gtsp-lkh: at most three clusters, solved exactly (every cluster order)")
    t0 = time.perf_counter()
    mat, _ = noon_bean_matrix(tp.distances, clusters)
    params = f"RUNS = {int(runs)}\nPROBLEM_FILE = :stdin:\nSEED = {int(seed or 1)}\n"
    if max_trials is not None:
        params += f"MAX_TRIALS = {int(max_trials)}\n"
    left = None if time_limit is None else max(0.05, float(time_limit) - (time.perf_counter() - t0))
    if left is not None:  # LKH's TIME_LIMIT covers its search only: half for it, the child is killed at `left`
        params += f"TIME_LIMIT = {0.5 * left:.3f}\n"
    problem = (f"TYPE : ATSP\nDIMENSION : {tp.n}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
               "EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n"
               + "\n".join(" ".join(map(str, row)) for row in mat.tolist()) + "\n")
    finished, raw = run_in_child(native.solve_problem, (params, problem), left)
    if not finished:  # LKH's preprocessing (ascent, candidate sets) did not end in time
        tour = nearest_cluster_tour(tp.distances, clusters)
        return Result(Status.FEASIBLE, objective=tp.length(tour), solution=tour, termination="time_limit",
                      message=f"gtsp-lkh: time limit ({time_limit:g} s) before LKH finished on the Noon–Bean "
                              f"ATSP of {tp.n} nodes; nearest-cluster tour kept")
    order = [v - 1 for v in raw]
    tour = decode_atsp_order(order, clusters, tp.n)
    cluster_of = np.empty(tp.n, dtype=np.int64)
    for k, c in enumerate(clusters):
        cluster_of[np.asarray(c)] = k
    if len(tour) != m or len(set(cluster_of[tour].tolist())) != m:
        # LKH left a cluster's cycle more than once (only possible when M was not decisive)

        seen: list[int] = []
        for v in order:
            if int(cluster_of[v]) not in seen:
                seen.append(int(cluster_of[v]))
        tour = best_nodes_for_cluster_order(tp.distances, clusters, seen)
    return Result(Status.FEASIBLE, objective=tp.length(tour), solution=tour,
                  message=f"gtsp-lkh: LKH on the Noon–Bean ATSP ({tp.n} nodes, RUNS = {runs})")


def nearest_cluster_tour(d: np.ndarray, clusters) -> list[int]:
    """A quick GTSP tour: clusters in nearest-neighbour order from cluster 0 (cluster distance = the
    shortest distance between their nodes), then the best node of each cluster for that order.

    Examples
    --------
    >>> d = np.abs(np.subtract.outer(np.arange(6.0), np.arange(6.0)))
    >>> len(nearest_cluster_tour(d, [np.array([0, 1]), np.array([2, 3]), np.array([4, 5])]))
    3
    """
    k = len(clusters)
    perm = np.concatenate([np.asarray(c, dtype=np.int64) for c in clusters])
    starts = np.cumsum([0] + [len(c) for c in clusters[:-1]])
    rows = np.minimum.reduceat(np.asarray(d, dtype=float)[np.ix_(perm, perm)], starts, axis=0)
    between = np.minimum.reduceat(rows, starts, axis=1)  # shortest distance between two clusters' nodes
    order, left = [0], set(range(1, k))
    while left:
        nxt = min(left, key=lambda c: between[order[-1], c])
        order.append(nxt)
        left.remove(nxt)
    return best_nodes_for_cluster_order(d, clusters, order)
