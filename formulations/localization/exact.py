"""The optimal localizing decision tree by exact search (small instances, ``k <= 6``).

Over the model's probe set (the reference points ``Q`` or a subset) the optimal weighted height is

.. math::  W(A, x) = 0 \\text{ if } |A| = 1, \\qquad
           W(A, x) = \\min_{y} \\; d_A(x, y) + \\max_{g} W(A \\cap g, y),

with ``A`` the active hypotheses, ``x`` the robot's position (origin or a probe), ``y`` a probe in
every active translate whose cell splits ``A`` into classes ``g``, and ``d_A`` the geodesic distance
inside the intersection of the active translates.  The search memoises ``W`` and prunes a probe
once ``d_A(x, y)`` alone (or with the worst child found so far) reaches the best value.

References
----------
Dudek, Romanik, Whitesides 1998, Def. 2.2–2.3 (optimal localizing decision tree), §3 (NP-hard).
"""

from __future__ import annotations

import time

import numpy as np

from solvers import Result, Status

from . import tours
from .solution import LocalizingDecisionTree, TreeNode
from .strategies import groups_of, informative

__all__ = ["optimal_tree", "method_exact", "verification_tour", "verification_lower_bound", "SearchTimeout"]

verification_tour = tours.verification_tour
verification_lower_bound = tours.verification_lower_bound


class SearchTimeout(Exception):
    """The exact search ran out of its time limit."""


def optimal_tree(problem, probes=None, deadline: float | None = None):
    """The optimal tree over the probes ``probes`` (indices into ``Q``; default all of ``Q``).

    Returns
    -------
    (tree, states) : LocalizingDecisionTree, int
        The tree and the number of memoised states.
    """
    Q, A = problem.reference_points, problem.arrangement
    allowed = np.zeros(len(Q), dtype=bool)
    allowed[np.arange(len(Q)) if probes is None else np.asarray(probes, dtype=int)] = True
    labels_q = A.labels[Q.cell]
    inside_q = A.inside[Q.cell]
    memo: dict = {}
    cands: dict = {}
    dists: dict = {}

    def candidates(active):
        if active not in cands:
            ok = allowed & inside_q[:, list(active)].all(axis=1) & informative(labels_q, active)
            cands[active] = np.flatnonzero(ok)
        return cands[active]

    def dist(active, pos):
        key = (active, pos)
        if key not in dists:
            idx = candidates(active)
            geo = problem.active_geodesics(active)
            src = np.zeros(2) if pos < 0 else Q.probe[pos]
            dists[key] = geo.from_point(src, Q.probe[idx])[0] if geo is not None and len(idx) else np.empty(0)
        return dists[key]

    def value(active, pos):
        if len(active) == 1:
            return 0.0
        key = (active, pos)
        if key in memo:
            return memo[key][0]
        if deadline is not None and time.perf_counter() > deadline:
            raise SearchTimeout
        idx, d = candidates(active), dist(active, pos)
        best, choice = np.inf, -1
        for o in np.argsort(d, kind="stable"):
            if d[o] >= best:
                break
            y = int(idx[o])
            worst = 0.0
            for g in sorted(groups_of(labels_q[y], active), key=len, reverse=True):
                worst = max(worst, value(g, y))
                if d[o] + worst >= best:
                    break
            if d[o] + worst < best:
                best, choice = float(d[o] + worst), y
        memo[key] = (best, choice)
        return best

    root = tuple(range(problem.k))
    value(root, -1)
    nodes: list[TreeNode] = []

    def build(active, pos):
        nid = len(nodes)
        nodes.append(TreeNode(active))
        if len(active) == 1:
            return nid
        _, y = memo[(active, pos)]
        if y < 0:
            raise RuntimeError(f"exact: no probe splits {active} from position {pos}")
        geo = problem.active_geodesics(active)
        src = np.zeros(2) if pos < 0 else Q.probe[pos]
        node = nodes[nid]
        node.probe = Q.probe[y].copy()
        node.path = geo.path(src, node.probe)
        node.home = geo.path(node.probe, np.zeros(2))
        node.children = tuple(build(g, y) for g in groups_of(labels_q[y], active))
        return nid

    build(root, -1)
    tree = LocalizingDecisionTree(nodes, problem.hypotheses.copy(), problem.true_index, "exact", problem.map)
    return tree, len(memo)


def method_exact(problem, *, time_limit=None, seed=None, threads=None, verbose=False, tour_method: str | None = None,
                 probe_set: str = "Q", max_k: int = 6, ratios: bool = True):
    """The optimal localizing decision tree over ``Q`` (``probe_set="Q"``) or ``Q'`` (``"Q'"``) for ``k <= max_k``.

    OPTIMAL means optimal among the trees that probe at the chosen reference points; ``tour_method``
    solves the verification tours of the reported ratios.
    """
    t0 = time.perf_counter()
    if problem.k == 1:
        return tours.trivial_result(problem, "exact", t0, tour_method)
    if problem.k > max_k:
        raise ValueError(f"exact search takes k <= max_k = {max_k}, this instance has k = {problem.k}")
    if probe_set not in ("Q", "Q'"):
        raise ValueError(f"probe_set must be 'Q' or \"Q'\", got {probe_set!r}")
    probes = None if probe_set == "Q" else problem.reduced_indices
    deadline = None if time_limit is None else t0 + 0.9 * time_limit
    try:
        tree, states = optimal_tree(problem, probes, deadline)
    except SearchTimeout:
        return Result(Status.NO_SOLUTION, termination="time_limit",
                      message=f"exact tree search hit the {time_limit:g} s time limit")
    tree.metrics["states"] = states
    tree.metrics["probe_set"] = probe_set
    n = len(problem.reference_points) if probes is None else len(probes)
    return tours.finish(problem, tree, t0, f"exact search over |{probe_set}| = {n} probes, {states} states",
                        Status.OPTIMAL, tree.weighted_height, tour_method, ratios)
