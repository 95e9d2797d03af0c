r"""The SOM ring, written once for every variant: neurons, winner selection, neighbourhood
function, adaptation along (approximate) shortest paths, initialisations and tour extraction.

A *node* (neuron) is a point of ``W``; the nodes form a cyclic 1-D ring.  A goal presented to the
network selects a *winner* node, and the winner and its ring neighbours move towards the goal
**along the path** :math:`S(\nu, g)` by :math:`\mu f(\sigma, d)\,|S(\nu, g)|`, with the cardinal
ring distance ``d`` to the winner and

.. math:: f(\sigma, d) = \exp(-d^2/\sigma^2) \quad (d < \text{limit}), \qquad 0 \text{ otherwise}.

Winner selection is exact with a lossless speed-up: the Euclidean distance is a lower bound of
any path length, so nodes are examined in increasing Euclidean distance and the (approximate)
geodesic is computed only while the Euclidean distance is below the best candidate (A1's
``euclid-pre``); ``informed`` starts from the goal's previous winner.

References
----------
Faigl 2013, commentary Algorithm 1 and A1 §4.1–4.4 (digest §1.2, §2).
"""

from __future__ import annotations

import time

import numpy as np

from solvers import Result, Status
from solvers.solving import unknown_options_error

from ..geometry.partition import ApproximatePaths, ConvexPartition, EuclideanPaths
from .jit import allow_compile
from .paths import FastPaths

__all__ = ["Ring", "RingGains", "ring_offsets", "small_circle", "hull_ring", "ring_distance", "neighbourhood", "order_by_winners",
           "EpochClock"]


def ring_distance(m: int, winner: int) -> np.ndarray:
    """Cardinal distance along a ring of ``m`` nodes from node ``winner`` to every node.

    Examples
    --------
    >>> ring_distance(6, 1).tolist()
    [1, 0, 1, 2, 3, 2]
    """
    d = np.abs(np.arange(m) - winner)
    return np.minimum(d, m - d)


def ring_offsets(m: int) -> np.ndarray:
    """Signed ring offsets ``-⌈m/2⌉+1 .. ⌊m/2⌋`` in increasing order of ring distance: node
    ``(w + o) % m`` is at ring distance ``|o|`` from ``w``, every node once.

    Examples
    --------
    >>> ring_offsets(6).tolist()
    [0, -1, 1, -2, 2, 3]
    """
    d = np.arange(m // 2 + 1)
    offs = np.column_stack([-d, d]).ravel()[1:]
    offs = offs[(2 * offs > -m) & (2 * offs <= m)]
    _, first = np.unique(offs, return_index=True)
    return offs[np.sort(first)]


def neighbourhood(d, sigma: float, limit: float) -> np.ndarray:
    r"""The neighbourhood function :math:`f(\sigma, d) = e^{-d^2/\sigma^2}` for ``d < limit``, else 0.

    Examples
    --------
    >>> neighbourhood([0, 1, 5], 1.0, 3).round(4).tolist()
    [1.0, 0.3679, 0.0]
    """
    d = np.asarray(d, dtype=float)
    if sigma <= 0:
        return (d == 0).astype(float)
    return np.where(d < limit, np.exp(-(d / sigma) ** 2), 0.0)


def adaptation_gains(m: int, winner: int, mu: float, sigma: float, limit: float, beta: float | None = None) -> np.ndarray:
    r"""Per-node step fractions of one adaptation: :math:`\mu f(\sigma, d)` along the ring, cut to 0
    at or below ``beta`` (the β-condition, when given), the winner always moving by ``mu``.

    Examples
    --------
    >>> adaptation_gains(6, 1, 0.5, 1.0, 3, beta=0.1).round(3).tolist()
    [0.184, 0.5, 0.184, 0.0, 0.0, 0.0]
    """
    gains = mu * neighbourhood(ring_distance(m, winner), sigma, limit)
    if beta is not None:
        gains[gains <= beta] = 0.0
    gains[winner] = mu
    return gains


class RingGains:
    """The SME's adaptation gains of one epoch, by ring distance: the winner ``w`` moves nodes
    ``(w + offsets) % m`` by ``fractions`` (the same values as :func:`adaptation_gains`, without
    the per-step (m,) arrays).

    Examples
    --------
    >>> rg = RingGains(6, 0.5, 1.0, 3, beta=0.1)
    >>> idx, frac = rg.at(1)
    >>> sorted(zip(idx.tolist(), frac.round(3).tolist()))
    [(0, 0.184), (1, 0.5), (2, 0.184)]
    """

    def __init__(self, m: int, mu: float, sigma: float, limit: float, beta: float | None = None):
        d = np.arange(m // 2 + 1)
        gains = mu * neighbourhood(d, sigma, limit)
        if beta is not None:
            gains[gains <= beta] = 0.0
        gains[0] = mu
        keep = np.flatnonzero(gains > 0)
        # signed offsets in (-m/2, m/2]: every node once
        offs = np.concatenate([-keep[::-1], keep])
        offs = np.unique(offs[(2 * offs > -m) & (2 * offs <= m)])
        self.m = m
        self.offsets = offs
        self.fractions = np.minimum(gains[np.abs(offs)], 1.0)

    def at(self, winner: int) -> tuple[np.ndarray, np.ndarray]:
        """Nodes moved by winner ``winner`` and their fractions."""
        return (winner + self.offsets) % self.m, self.fractions


def order_by_winners(winner_of_goal, ring_position=None) -> list[int]:
    """Goal sequence read by traversing the ring: goals sorted by their winner's index (ties by
    ``ring_position``, e.g. distance to the winner).

    Examples
    --------
    >>> order_by_winners([4, 0, 2])
    [1, 2, 0]
    """
    w = np.asarray(winner_of_goal, dtype=float)
    key = (w, np.zeros_like(w) if ring_position is None else np.asarray(ring_position, dtype=float))
    return [int(i) for i in np.lexsort(key[::-1])]


#: batches of at most this many nodes take the per-node path (:mod:`formulations.som.scalar_paths`)
SMALL = 4


class Ring:
    """A ring of nodes in ``W`` with the oracle that measures and follows paths to goals.

    Parameters
    ----------
    nodes : array_like, shape (m, 2)
        Initial node positions (must lie in ``W``).
    oracle : formulations.geometry.partition.ApproximatePaths or EuclideanPaths
        Node–goal path lengths and movement along those paths.
    """

    def __init__(self, nodes, oracle):
        self.oracle = oracle
        self.nodes = np.array(nodes, dtype=float).reshape(-1, 2)
        #: the oracle keeps per-node state (triangle, interior flag) for its visibility table
        self.stateful = hasattr(oracle, "locate_state")
        #: (goal, node indices, (hop, length) pairs) of the last scalar distance query, valid until a node moves
        self._hops = None
        if self.stateful:
            self.cells, self.tris, self.inside = oracle.locate_state(self.nodes)
        else:
            self.cells = oracle.locate(self.nodes)
        self._euclidean = oracle.map is None
        #: compiled kernels of the oracle (:mod:`formulations.som.kernels`), None: the numpy/Python path
        self.kernels = getattr(oracle, "kernels", None) if self.stateful else None

    @property
    def m(self) -> int:
        """Number of nodes."""
        return len(self.nodes)

    def distance(self, idx, g: int) -> np.ndarray:
        """Path lengths from nodes ``idx`` to goal ``g``."""
        idx = np.atleast_1d(idx)
        if self.stateful:
            if idx.size <= SMALL:
                sc = self.oracle.scalar
                out = [sc.hop(*self.nodes[i].tolist(), int(self.cells[i]), int(self.tris[i]), bool(self.inside[i]), g)
                       for i in idx.tolist()]
                self._hops = (g, idx.tolist(), out)
                return np.array([o[1] for o in out])
            return self.oracle.node_goal_distance(self.nodes[idx], self.cells[idx], g, self.tris[idx], self.inside[idx])
        return self.oracle.node_goal_distance(self.nodes[idx], self.cells[idx], g)

    def select_winner(self, g: int, excluded=None, initial: int | None = None, batch: int = 8,
                      exhaustive: bool = False) -> tuple[int, float]:
        """The node nearest to goal ``g`` by path length among the nodes not ``excluded``.

        Exact: nodes are examined in increasing Euclidean distance (a lower bound of the path
        length) until no unexamined node can beat the best (A1's ``euclid-pre``); ``initial`` (A1's
        ``informed``) seeds the best candidate; ``exhaustive`` (A1's ``geodesic``) computes the path
        length to every node instead.  Returns ``(node, path length)``.
        """
        if self.kernels is not None:
            out = self.kernels.select_winner(self.nodes, self.cells, self.tris, self.inside, int(g), excluded,
                                             -1 if initial is None else int(initial), batch, bool(exhaustive))
            if out is not None:
                return out
        goal = self.oracle.goals[g]
        eu = np.sqrt(((self.nodes - goal) ** 2).sum(axis=1))
        if excluded is not None:
            eu = np.where(excluded, np.inf, eu)
        if exhaustive and not self._euclidean:
            cand = np.flatnonzero(np.isfinite(eu))
            if cand.size == 0:
                return -1, np.inf
            d = self.distance(cand, g)
            k = int(np.argmin(d))
            return int(cand[k]), float(d[k])
        if self._euclidean:
            k = int(np.argmin(eu))
            return k, float(eu[k])
        best, best_i = np.inf, -1
        if initial is not None and initial >= 0 and np.isfinite(eu[initial]):
            best, best_i = float(self.distance(initial, g)[0]), int(initial)
        cand = np.flatnonzero(eu < best)
        if cand.size == 0:
            return best_i, best
        cand = cand[np.argsort(eu[cand], kind="stable")]
        for s in range(0, cand.size, batch):
            idx = cand[s:s + batch]
            idx = idx[eu[idx] < best]
            if idx.size == 0:
                break
            d = self.distance(idx, g)
            k = int(np.argmin(d))
            if d[k] < best:
                best, best_i = float(d[k]), int(idx[k])
            if s + batch < cand.size and eu[cand[s + batch]] >= best:
                break
        return best_i, best

    def adapt(self, winner: int, g: int, gains) -> None:
        """Move nodes towards goal ``g`` along their paths by the fraction ``gains[i]`` (an (m,)
        array, 0 for nodes that stay); only nodes with a positive gain are touched."""
        gains = np.asarray(gains, dtype=float)
        idx = np.flatnonzero(gains > 0)
        if idx.size == 0:
            return
        self.move(idx, g, np.minimum(gains[idx], 1.0))

    def moved_elsewhere(self) -> None:
        """Nodes were moved in place by a kernel (:mod:`formulations.som.kernels`): forget cached hops."""
        self._hops = None

    def move(self, idx, g: int, fraction, compiled: bool = True) -> None:
        """Move nodes ``idx`` (distinct) towards goal ``g`` along their paths by ``fraction`` (in
        (0, 1]) of their path lengths (``compiled=False``: not with the kernels)."""
        if self.kernels is not None and compiled:
            self._hops = None
            idx = np.asarray(idx, dtype=np.int64)
            fraction = np.asarray(fraction, dtype=float)
            if fraction.shape != idx.shape:
                fraction = np.full(idx.shape, fraction, dtype=float)
            left = self.kernels.move(self.nodes, self.cells, self.tris, self.inside, idx, int(g), fraction)
            if left.size == 0:
                return
            idx, fraction = idx[left], fraction[left]
        if self.stateful and len(idx) <= SMALL:
            sc = self.oracle.scalar
            known = {}
            if self._hops is not None and self._hops[0] == g:
                known = dict(zip(self._hops[1], self._hops[2]))
            self._hops = None
            for i, f in zip(np.asarray(idx).tolist(), np.asarray(fraction, dtype=float).tolist()):
                x, y = self.nodes[i].tolist()
                hop, length = known.get(i, (None, None))
                x, y, c, t, ins = sc.move(x, y, int(self.cells[i]), int(self.tris[i]), bool(self.inside[i]), g, f,
                                          hop, length)
                self.nodes[i] = (x, y)
                self.cells[i], self.tris[i], self.inside[i] = c, t, ins
            return
        self._hops = None
        if self.stateful:
            out = self.oracle.move_towards(self.nodes[idx], self.cells[idx], g, fraction, tris=self.tris[idx],
                                           inside=self.inside[idx], state=True)
            self.nodes[idx], self.cells[idx], self.tris[idx], self.inside[idx] = out
            return
        new, cells = self.oracle.move_towards(self.nodes[idx], self.cells[idx], g, fraction)
        self.nodes[idx] = new
        self.cells[idx] = cells

    def insert(self, position: int, point, cell: int | None = None) -> None:
        """Insert a node before index ``position`` (A2's node creation)."""
        point = np.asarray(point, dtype=float).reshape(1, 2)
        self._hops = None
        if self.stateful:
            c, t, i = self.oracle.locate_state(point)
            self.tris = np.insert(self.tris, position, t[0])
            self.inside = np.insert(self.inside, position, i[0])
            c = c[0] if cell is None else cell
        else:
            c = self.oracle.locate(point)[0] if cell is None else cell
        self.nodes = np.insert(self.nodes, position, point, axis=0)
        self.cells = np.insert(self.cells, position, c)

    def delete(self, mask) -> None:
        """Delete the nodes where ``mask`` is True (A2's node deletion)."""
        keep = ~np.asarray(mask, dtype=bool)
        self._hops = None
        self.nodes, self.cells = self.nodes[keep], self.cells[keep]
        if self.stateful:
            self.tris, self.inside = self.tris[keep], self.inside[keep]

    def moved_by_hand(self, idx) -> None:
        """Nodes ``idx`` were moved without :meth:`move` (e.g. nudged): their cached interior flags
        no longer certify anything (their cells are kept, as before)."""
        self._hops = None
        if self.stateful:
            self.inside[np.asarray(idx, dtype=np.int64)] = False


def small_circle(center, m: int, radius: float, map=None) -> np.ndarray:
    """``m`` nodes on a circle of ``radius`` around ``center`` (A1's ``first``/``center``/``dev``
    initialisations use 5 mm); nodes that would fall outside ``W`` are put on the centre."""
    t = np.linspace(0, 2 * np.pi, m, endpoint=False)
    pts = np.asarray(center, dtype=float) + radius * np.column_stack([np.cos(t), np.sin(t)])
    if map is not None:
        out = ~map.contains(pts)
        pts[out] = center
    return pts


def hull_ring(problem, m: int, rng: np.random.Generator) -> np.ndarray:
    """A1's ``hull`` initialisation (also A2 Algorithm 1): join the convex-hull goals (ignoring
    obstacles) by shortest paths in ``W`` and place ``m`` nodes equidistantly on that closed path,
    starting at a random point."""
    from scipy.spatial import ConvexHull, QhullError

    goals = np.asarray(problem.goals)
    try:
        hull = list(ConvexHull(goals).vertices) if len(goals) >= 3 else list(range(len(goals)))
    except QhullError:  # collinear goals: the two extremes
        o = np.lexsort((goals[:, 1], goals[:, 0]))
        hull = [int(o[0]), int(o[-1])]
    poly = problem.paths.tour_polyline(hull)
    seg = np.linalg.norm(np.diff(poly, axis=0), axis=1)
    cum = np.r_[0.0, np.cumsum(seg)]
    total = cum[-1]
    s = (rng.uniform(0, total) + np.arange(m) * total / m) % total
    k = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1)
    t = np.where(seg[k] > 0, (s - cum[k]) / np.maximum(seg[k], 1e-300), 0.0)
    return poly[k] + t[:, None] * (poly[k + 1] - poly[k])


class EpochClock:
    """Wall-clock guard for a time limit checked once per epoch."""

    def __init__(self, time_limit: float | None):
        self.t0 = time.perf_counter()
        self.limit = time_limit

    @property
    def expired(self) -> bool:
        return self.limit is not None and time.perf_counter() - self.t0 >= self.limit

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.t0


def oracle_for(problem, refinement: str = "pa"):
    """The node–goal path oracle of a :class:`~formulations.multigoal.MultiGoalTour` (cached on
    the model): straight lines for an empty map, else
    :class:`~formulations.geometry.partition.ApproximatePaths` with the given refinement, built on
    the model's goal matrix (``problem.paths``, whose goal visibility it reuses)."""
    key = ("som-oracle", refinement)
    cache = problem._cache
    if key not in cache:
        if problem.map is None:
            cache[key] = EuclideanPaths(problem.goals)
        else:
            if "partition" not in cache:
                cache["partition"] = ConvexPartition(problem.map)
            cache[key] = FastPaths(ApproximatePaths(problem.map, problem.goals, refinement=refinement,
                                                    partition=cache["partition"], graph=problem.visibility_graph,
                                                    goal_paths=problem.paths))
    return cache[key]


class BestTour:
    """Keeps the shortest goal sequence seen (A1 tracks the best tour of any step)."""

    def __init__(self, problem):
        self.problem = problem
        self.order: list[int] | None = None
        self.length = np.inf
        self.epoch = -1
        self.ring: np.ndarray | None = None

    def offer(self, order, epoch: int, ring=None) -> float:
        length = self.problem.tour_length(order)
        if length < self.length - 1e-12:
            self.order, self.length, self.epoch = list(order), length, epoch
            self.ring = None if ring is None else np.array(ring)
        return length

    def result(self, message: str, raw=None):
        """The best tour as a Result (``raw``: run statistics, e.g. epochs and the last tour)."""
        if self.order is None:
            return Result(Status.NO_SOLUTION, message=message)
        sol = self.problem.solution_from_order(self.order, ring=self.ring)
        return Result(Status.FEASIBLE, solution=sol, objective=self.length, message=message, raw=raw)


def start_run(problem, what: str, unused: dict, time_limit, seed, variant: str | None = None, accepted=()):
    """Shared prologue of every SOM: check options, report unreachable goals, seed the generator.

    Returns ``(infeasible_result_or_None, rng, clock)``."""
    if variant is not None and variant not in ("original", "modified"):
        raise ValueError(f"variant must be 'original' or 'modified', got {variant!r}")
    if unused:
        raise unknown_options_error(f"the {what}", unused, [a for a in accepted if a not in ("variant", "problem")])
    allow_compile(time_limit)  # numba's first compilation only where the limit leaves time for it
    return problem.infeasible_result(), np.random.default_rng(seed), EpochClock(time_limit)
