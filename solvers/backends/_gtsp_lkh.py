r"""The generalised TSP by LKH after the Noon–Bean transformation, shared by ``"gtsp-lkh"`` (as its
answer) and ``"gtsp"`` (as its first incumbent); not a back-end itself.

Noon & Bean (1993): order the nodes of every cluster in a cycle :math:`v_1 \to \dots \to v_k \to v_1`;
the transformed ATSP has the zero-cost intra-cluster arcs :math:`v_i \to v_{i+1}`, and every arc
:math:`v_i \to w` leaving the cluster costs :math:`d(v_{i+1}, w) + M`; with :math:`M` larger than
any tour an optimal ATSP tour enters every cluster once.  The ATSP is solved by LKH through elkai in
a child process that is killed at the time limit.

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

from ..reductions.noon_bean import decode_atsp_order, noon_bean_matrix
from ..tours.gtsp import best_nodes_for_cluster_order
from ._shared import lkh_seed, run_in_child

__all__ = ["lkh_gtsp_tour"]


def lkh_gtsp_tour(d: np.ndarray, clusters, *, seed: int | None = None, runs: int = 5,
                  max_trials: int | None = None, time_limit: float | None = None) -> list[int] | None:
    """A GTSP tour (one node per cluster, as a node order) by LKH on the Noon–Bean ATSP of ``d``.

    ``runs``, ``max_trials`` and ``seed`` are LKH's RUNS, MAX_TRIALS and SEED (:func:`lkh_seed`); LKH's
    TIME_LIMIT is half of ``time_limit`` (it covers the search only) and the child is killed at
    ``time_limit``.  Returns None when LKH did not finish in time.  Needs at least two clusters.

    Examples
    --------
    >>> d = np.abs(np.subtract.outer(np.arange(8.0), np.arange(8.0)))
    >>> clusters = [np.array([0, 7]), np.array([1, 6]), np.array([2, 5]), np.array([3, 4])]
    >>> t = lkh_gtsp_tour(d, clusters, seed=1)
    >>> float(d[t, np.roll(t, -1)].sum())
    6.0
    """
    import elkai._elkai as native

    t0 = time.perf_counter()
    n = d.shape[0]
    mat, _ = noon_bean_matrix(d, clusters)
    params = f"RUNS = {int(runs)}\nPROBLEM_FILE = :stdin:\nSEED = {lkh_seed(seed)}\n"
    if max_trials is not None:
        params += f"MAX_TRIALS = {int(max_trials)}\n"
    left = None if time_limit is None else max(0.05, float(time_limit) - (time.perf_counter() - t0))
    if left is not None:
        params += f"TIME_LIMIT = {0.5 * left:.3f}\n"
    problem = (f"TYPE : ATSP\nDIMENSION : {n}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
               "EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n"
               + "\n".join(" ".join(map(str, row)) for row in mat.tolist()) + "\n")
    finished, raw = run_in_child(native.solve_problem, (params, problem), left)
    if not finished:  # LKH's preprocessing (ascent, candidate sets) did not end in time
        return None
    order = [v - 1 for v in raw]
    tour = decode_atsp_order(order, clusters, n)
    cluster_of = np.empty(n, dtype=np.int64)
    for k, c in enumerate(clusters):
        cluster_of[np.asarray(c)] = k
    m = len(clusters)
    if len(tour) != m or len(set(cluster_of[tour].tolist())) != m:
        # LKH left a cluster's cycle more than once (only possible when M was not decisive)
        seen: list[int] = []
        for v in order:
            if int(cluster_of[v]) not in seen:
                seen.append(int(cluster_of[v]))
        tour = best_nodes_for_cluster_order(d, clusters, seen)
    return [int(v) for v in tour]
