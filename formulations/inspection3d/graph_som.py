r"""The graph-input self-organising map of Yamakawa et al. as thesis A5 uses it.

The neurons of a ring live on roadmap nodes and move along roadmap shortest paths, so the path is
feasible by construction.  For each object ``m`` (in a random order per epoch) the competitive rule
picks the winner and the target together over the covering space:

.. math:: (\nu^*, p) = \operatorname{argmin}_{\nu \notin I,\; e \in C_m} |S(\nu, \mathrm{centroid}(e))|,

with ``I`` the neurons that already won in this epoch (inhibition), computed from one multi-source
Dijkstra from the covering nodes of ``m`` (distances and the nearest covering node of every roadmap
node; computed once per object).  The winner and its ring neighbours move towards ``p`` along the
shortest path by :math:`\mu f(\sigma, d)\,|S(\nu, p)|` (SME's rule, :mod:`formulations.som.ring`), on
the predecessor tree of a Dijkstra from ``p`` — distances on demand with a bounded cache
(``cache_size`` trees, least recently used first out) instead of a full distance matrix.  After each
epoch the tour is read from the ring (objects ordered by their winners, each visited at its target)
and the shortest one so far is kept.

Parameters follow SME (digest §1.2): ``μ = 0.6``, ``α = 0.1``, ``σ_0 = 12.41 o + 0.06``, neighbourhood
limit ``0.2 N``, ``N = 2 (o + 1)`` neurons; the ring starts on the ``N`` roadmap nodes nearest the
mean of the covering nodes (or around the start).  It stops after ``epochs`` epochs (A5 reports 20,
40 and 60) or when every winner sits on its target.

References
----------
A5 §III (SOM with graph input, winner and target chosen together, cached distances),
digest_003.md §6; H. Yamakawa, et al. (cited in A5); K. Somhom, A. Modares, T. Enkawa (SME).
"""

from __future__ import annotations

import time
from collections import OrderedDict

import numpy as np

from solvers import Result, Status

from ..som.ring import adaptation_gains, order_by_winners
from .roadmap import walk

__all__ = ["graph_som", "method_graph_som", "SOM_PARAMETERS"]

#: SME's parameters (digest_003.md §1.2)
SOM_PARAMETERS = {"mu": 0.6, "alpha": 0.1, "sigma0_per_goal": 12.41, "sigma0_offset": 0.06, "limit": 0.2}


class _Trees:
    """Dijkstra trees from single nodes, at most ``size`` kept (least recently used out)."""

    def __init__(self, roadmap, size: int):
        self.roadmap = roadmap
        self.size = max(1, int(size))
        self.store: OrderedDict = OrderedDict()
        self.computed = 0

    def __call__(self, node: int):
        node = int(node)
        if node in self.store:
            self.store.move_to_end(node)
            return self.store[node]
        dist, pred = self.roadmap.distances(node, predecessors=True)
        self.computed += 1
        self.store[node] = (dist, pred)
        if len(self.store) > self.size:
            self.store.popitem(last=False)
        return dist, pred


def _move(node: int, fraction: float, dist: np.ndarray, pred: np.ndarray, positions: np.ndarray) -> int:
    """The node reached from ``node`` by ``fraction`` of the shortest path to the tree's root."""
    total = dist[node]
    if not np.isfinite(total) or total <= 0 or fraction <= 0:
        return node
    if fraction >= 1:
        return int(np.flatnonzero(dist == 0)[0]) if (dist == 0).any() else node
    want = dist[node] - fraction * total            # remaining distance to the root at the new node
    path = walk(pred, node)
    remaining = dist[np.asarray(path)]
    k = int(np.searchsorted(-remaining, -want))      # first node with remaining <= want
    k = min(max(k, 0), len(path) - 1)
    if k > 0 and abs(remaining[k - 1] - want) < abs(remaining[k] - want):
        k -= 1
    return path[k]


def graph_som(problem, *, time_limit=None, seed=None, epochs: int = 60, neurons: int | None = None,
              cache_size: int = 64, record=(20, 40, 60)) -> Result:
    """Run A5's graph SOM on an :class:`~formulations.inspection3d.model.Inspection3D` (see the
    module docstring).  ``Result.metrics`` holds ``lengths_by_epoch`` (tour length after each
    epoch), ``recorded`` (``{epoch: length}`` for the epochs in ``record``), ``epoch_seconds`` and
    ``dijkstra_trees`` (single-source trees computed)."""
    t0 = time.perf_counter()
    if problem.uncoverable():
        return problem.presolve()
    roadmap = problem.roadmap
    groups = [np.asarray(g, int) for g in problem.groups()]
    if problem.start_node is not None:
        groups = [np.array([problem.start_node])] + groups
    o = len(groups)
    rng = np.random.default_rng(seed)
    n_neurons = int(neurons) if neurons is not None else 2 * (o + 1)
    # multi-source distances from each covering space (static: computed once)
    near = []
    for g in groups:
        dist, _, source = roadmap.distances(g, min_only=True, predecessors=True)
        near.append((dist, source))
    pos = roadmap.positions
    centre = pos[np.concatenate(groups)].mean(0) if problem.start_node is None else pos[problem.start_node]
    order0 = np.argsort(np.linalg.norm(pos - centre, axis=1))[:n_neurons]
    ring = order0[np.argsort(np.arctan2(*(pos[order0, :2] - centre[:2]).T[::-1]))].astype(int)
    if len(ring) < n_neurons:
        ring = np.resize(ring, n_neurons)
    trees = _Trees(roadmap, cache_size)
    p = SOM_PARAMETERS
    sigma = p["sigma0_per_goal"] * o + p["sigma0_offset"]
    limit = p["limit"] * n_neurons
    best = (np.inf, None)
    lengths, epoch_seconds, recorded = [], [], {}
    termination = "iteration_limit"
    for epoch in range(1, int(epochs) + 1):
        te = time.perf_counter()
        inhibited = np.zeros(n_neurons, bool)
        error = 0.0
        for m in rng.permutation(o):
            dist_m, source_m = near[m]
            d = np.where(inhibited, np.inf, dist_m[ring])
            w = int(np.argmin(d))
            target = int(source_m[ring[w]])
            error = max(error, float(d[w]))
            gains = adaptation_gains(n_neurons, w, p["mu"], sigma, limit)
            tdist, tpred = trees(target)
            for j in np.flatnonzero(gains > 0):
                ring[j] = _move(int(ring[j]), float(gains[j]), tdist, tpred, pos)
            inhibited[w] = True
        sigma *= 1 - p["alpha"]
        length, tour = _tour(ring, near, trees)
        lengths.append(length)
        epoch_seconds.append(time.perf_counter() - te)
        if epoch in record:
            recorded[epoch] = length
        if length < best[0]:
            best = (length, tour)
        if error <= 1e-12:
            termination = "converged"
            break
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            termination = "time_limit"
            break
    if termination == "converged":     # the ring no longer moves: later epochs would give the same tour
        for e in record:
            if e > len(lengths):
                recorded[e] = lengths[-1]
    solution = problem.path_solution(best[1])
    return Result(Status.FEASIBLE, solution=solution, termination=termination,
                  message=f"graph SOM: {len(lengths)} epochs, best tour {best[0]:.4g} m",
                  metrics={"lengths_by_epoch": lengths, "recorded": recorded, "epoch_seconds": epoch_seconds,
                           "dijkstra_trees": trees.computed, "neurons": n_neurons})


def _tour(ring, near, trees):
    """The tour read from the ring: each object's winner (with inhibition, objects in index order of
    their distance), objects ordered by winner, visited at their targets; returns (length, nodes)."""
    o = len(near)
    d = np.stack([near[m][0][ring] for m in range(o)])        # (o, N)
    winner = np.full(o, -1)
    taken = np.zeros(len(ring), bool)
    for m in np.argsort(d.min(1)):
        row = np.where(taken, np.inf, d[m])
        winner[m] = int(np.argmin(row))
        taken[winner[m]] = True
    order = order_by_winners(winner, d[np.arange(o), winner])
    targets = [int(near[m][1][ring[winner[m]]]) for m in order]
    uniq = list(dict.fromkeys(targets))
    if len(uniq) == 1:
        return 0.0, uniq
    length = 0.0
    for a, b in zip(uniq, uniq[1:] + uniq[:1]):
        length += float(trees(b)[0][a])
    return length, uniq


def method_graph_som(problem, *, time_limit=None, seed=None, threads=None, epochs: int = 60,
                     neurons: int | None = None, cache_size: int = 64, record=(20, 40, 60), **options):
    """A5's graph SOM on the roadmap (winner and target chosen together over the covering spaces)."""
    if options:
        raise TypeError(f"unknown option(s) for graph-som: {', '.join(sorted(options))}; it accepts "
                        f"epochs, neurons, cache_size, record")
    if int(epochs) < 1:
        raise ValueError(f"epochs must be >= 1, got {epochs!r}")
    return graph_som(problem, time_limit=time_limit, seed=seed, epochs=epochs, neurons=neurons,
                     cache_size=cache_size, record=tuple(record))
