"""Helpers of the generalised TSP shared by its back-ends: clusters of a tour problem, the best nodes for
a cluster order (a layered shortest path), a fast heuristic tour, the greedy cluster order of an LP point."""

from __future__ import annotations

import numpy as np

from ..forms import TourProblem
from .construction import nearest_neighbour_tour
from .local_search import or_opt, two_opt

__all__ = ["gtsp_clusters", "best_nodes_for_cluster_order", "heuristic_gtsp_tour", "cluster_distances",
           "greedy_cluster_order", "exact_small_gtsp"]


def gtsp_clusters(tp: TourProblem) -> tuple[np.ndarray, ...]:
    """The clusters of a tour problem (every node its own cluster when it has none)."""
    if tp.clusters is None:
        return tuple(np.array([v]) for v in range(tp.n))
    return tuple(tp.clusters)


def best_nodes_for_cluster_order(d: np.ndarray, clusters, cluster_order) -> list[int]:
    """The shortest closed tour that visits the clusters in ``cluster_order``, one node each.

    A shortest path in the layered graph of the clusters, once per node of the smallest cluster
    (rotated to the front): ``O(min|C| * sum |C_k||C_{k+1}|)``.

    Examples
    --------
    >>> d = np.array([[0, 1, 5, 5], [1, 0, 2, 9], [5, 2, 0, 1], [5, 9, 1, 0]], float)
    >>> best_nodes_for_cluster_order(d, [np.array([0, 1]), np.array([2, 3])], [0, 1])
    [1, 2]
    """
    order = list(cluster_order)
    if not order:
        return []
    k0 = min(range(len(order)), key=lambda k: len(clusters[order[k]]))
    order = order[k0:] + order[:k0]
    if len(order) == 1:
        return [int(clusters[order[0]][0])]
    best_len, best_tour = np.inf, None
    for s in clusters[order[0]]:
        cost = np.zeros(1)
        prev = np.array([s])
        back = []
        for k in order[1:]:
            cur = np.asarray(clusters[k])
            tot = cost[:, None] + d[np.ix_(prev, cur)]
            arg = tot.argmin(axis=0)
            back.append((prev, arg))
            cost = tot[arg, np.arange(cur.size)]
            prev = cur
        closing = cost + d[prev, s]
        j = int(closing.argmin())
        if closing[j] < best_len:
            best_len = float(closing[j])
            tour = [int(prev[j])]
            for pv, arg in reversed(back):
                j = int(arg[j])
                tour.append(int(pv[j]))
            best_tour = tour[::-1]
    return best_tour


def heuristic_gtsp_tour(d: np.ndarray, clusters, rounds: int = 4, cluster_order=None) -> list[int]:
    """A good GTSP tour fast: nearest neighbour + 2-opt on the cluster-to-cluster minimum distances
    (or the given ``cluster_order``), then alternately the best nodes for the cluster order and
    2-opt + Or-opt on the chosen nodes.

    Examples
    --------
    >>> d = np.array([[0, 1, 5, 5], [1, 0, 2, 9], [5, 2, 0, 1], [5, 9, 1, 0]], float)
    >>> heuristic_gtsp_tour(d, [np.array([0, 1]), np.array([2, 3])])
    [1, 2]
    """
    m = len(clusters)
    if cluster_order is not None:
        order = [int(k) for k in cluster_order]
    else:
        D = cluster_distances(d, clusters)
        order = list(range(m)) if m < 4 else two_opt(D, nearest_neighbour_tour(D))
    tour = best_nodes_for_cluster_order(d, clusters, order)
    best = float(d[tour, np.roll(tour, -1)].sum())
    cluster_of = np.empty(len(d), dtype=np.int64)
    for k, c in enumerate(clusters):
        cluster_of[c] = k
    for _ in range(rounds):
        if m < 4:
            break
        sub = np.asarray(d)[np.ix_(tour, tour)]
        local = or_opt(sub, two_opt(sub, list(range(m))))
        order = [int(cluster_of[tour[k]]) for k in local]
        cand = best_nodes_for_cluster_order(d, clusters, order)
        length = float(d[cand, np.roll(cand, -1)].sum())
        if length >= best - 1e-12:
            break
        tour, best = cand, length
    return tour


def cluster_distances(d: np.ndarray, clusters) -> np.ndarray:
    """The ``m x m`` matrix of the shortest distance from a node of one cluster to a node of another."""
    perm = np.concatenate(clusters)
    starts = np.cumsum([0] + [len(c) for c in clusters])[:-1]
    dd = np.asarray(d, dtype=float)[np.ix_(perm, perm)]
    return np.minimum.reduceat(np.minimum.reduceat(dd, starts, axis=0), starts, axis=1)


def greedy_cluster_order(W: np.ndarray, D: np.ndarray) -> list[int]:
    """A cluster order from LP weights: the greedy-edge tour on the cluster graph, heaviest ``W``
    first (ties broken by the shorter symmetric distance ``D``), closed into a cycle at the end."""
    m = W.shape[0]
    iu, ju = np.triu_indices(m, 1)
    order = np.lexsort((D[iu, ju], -W[iu, ju]))
    parent = np.arange(m)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    deg = np.zeros(m, dtype=np.int64)
    adj: list[list[int]] = [[] for _ in range(m)]
    added = 0
    for e in order:
        a, b = int(iu[e]), int(ju[e])
        if deg[a] < 2 and deg[b] < 2:
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[ra] = rb
                deg[a] += 1
                deg[b] += 1
                adj[a].append(b)
                adj[b].append(a)
                added += 1
                if added == m - 1:
                    break
    start = int(np.flatnonzero(deg < 2)[0])
    path, prev, cur = [start], -1, start
    while len(path) < m:
        nxt = next(v for v in adj[cur] if v != prev)
        path.append(nxt)
        prev, cur = cur, nxt
    return path


def exact_small_gtsp(d: np.ndarray, clusters) -> list[int]:
    """The optimal GTSP tour by enumeration of every cluster order (cluster 0 first) with the best nodes
    for each: exact, for a handful of clusters.

    Examples
    --------
    >>> d = np.array([[0, 1, 5, 5], [1, 0, 2, 9], [5, 2, 0, 1], [5, 9, 1, 0]], float)
    >>> exact_small_gtsp(d, [np.array([0, 1]), np.array([2, 3])])
    [1, 2]
    """
    from itertools import permutations

    m = len(clusters)
    if m > 8:
        raise ValueError(f"exact_small_gtsp enumerates every cluster order: m = {m} clusters is too many (<= 8)")
    best, best_len = None, np.inf
    for rest in permutations(range(1, m)):
        tour = best_nodes_for_cluster_order(d, clusters, [0, *rest])
        length = float(sum(d[tour[i], tour[(i + 1) % len(tour)]] for i in range(len(tour)))) if len(tour) > 1 else 0.0
        if length < best_len - 1e-12:
            best, best_len = tour, length
    return best
