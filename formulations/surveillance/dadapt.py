r"""A7's ``dadapt`` SOM (double adaptation) in the plane, and A8's version in a polygon map.

The modified SME (digest §8–§9): an **oriented** ring ``ν_0 … ν_{m-1}`` whose two ends are tied to the
start goal; every node carries the covariance propagated along the ring from ``A = 0`` at the start
(:mod:`.covariance`; in a map along the shortest paths between consecutive nodes, segment by
segment, recomputed before every waypoint selection as A8 says).  In every epoch:

1. without competition, ``ν_0`` and its forward neighbours adapt to the start goal (regular rule) and
   ``ν_{m-1}`` by the double rule below (the return to the start); ``ν_0, ν_{m-2}, ν_{m-1}`` are inhibited;
2. the other goals are presented in random order; the winner ``ν*`` is the nearest non-inhibited
   node (Euclidean; path length in a map); the waypoint
   :math:`p_{g,*} = \arg\min_{p ∈ P_g} λ_{max}(A_g)` with ``A_g`` propagated along
   ``(ν*−1, p), (p, g)`` from the covariance at ``ν*−1`` (``‖A‖²`` = largest eigenvalue of ``A A^T``
   has the same minimiser); backward neighbours of ``ν*`` move towards ``p_{g,*}``, ``ν*`` and its
   forward neighbours towards ``g``, by ``μ f(σ, l)`` (:func:`formulations.som.ring.neighbourhood`);
   ``ν*`` and ``ν*−1`` are inhibited;
3. ``σ ← (1 − α)σ``; stop when every winner was within ``δ`` of its goal, or after ``i_max`` epochs.

Parameters (A7 §V): ``μ = 0.6``, ``α = 0.1``, ``δ = 0.001``, neighbourhood ``l < 0.2 m``, **m = 4n**,
``σ_0 = 12.41 n + 0.06`` — A7 prints ``12.14 n + 0.6``, evidently a misprint of the SME value every
other paper gives (digest §13 item 6; ``sigma0=`` overrides).  The ring starts on a circle of 5 mm
around the start goal (SME's initialisation; A7 does not say).

Paths (A7): ``dadapt-ring`` is the ring itself (winners snapped onto their goals), ``dadapt-perim``
keeps only the winners and their first backward nodes (the nodes, not ``p_{g,*}``: A7 reports
"perimeter points" of ``dadapt-perim`` that lie on the straight segment, which only node positions
can do).
"""

from __future__ import annotations

import numpy as np

from solvers import Result, Status

from ..geometry.map_paths import MapPaths
from ..som.ring import EpochClock, neighbourhood, order_by_winners, small_circle
from .covariance import apply_transfer, compose, localisation_error, segment_transfer
from .solution import SurveillanceRoute

__all__ = ["DADAPT_PARAMETERS", "DadaptRing", "dadapt", "method_dadapt_ring", "method_dadapt_perim"]

#: A7 §V parameters (σ₀ = 12.41 n + 0.06, see the module docstring)
DADAPT_PARAMETERS = dict(learning_rate=0.6, alpha=0.1, delta=0.001, max_epochs=180, nodes_per_goal=4.0,
                         neighbourhood_fraction=0.2, init_radius=0.005)


class DadaptRing:
    """The oriented ring of ``dadapt`` with its covariance chain (plane or map)."""

    def __init__(self, problem, nodes):
        self.p = problem
        self.nodes = np.array(nodes, dtype=float)
        self.paths = None
        if problem.map is not None:
            if "map-paths" not in problem._cache:
                problem._cache["map-paths"] = MapPaths(problem.map)
            self.paths = problem._cache["map-paths"]
        self.cells = None if self.paths is None else self.paths.locate(self.nodes)
        self.start = problem.goals[problem.start]

    @property
    def m(self) -> int:
        return len(self.nodes)

    def _leg_transfers(self, a, b, cells=None):
        """(Φ, Q) of the legs ``a[i] → b[i]`` (straight, or approximate paths in the map)."""
        if self.paths is None:
            N, T, _ = segment_transfer(a, b, self.p.noise, self.p.landmarks)
            return N, T
        cells = self.paths.locate(a) if cells is None else cells
        out = [compose(*segment_transfer(q[:-1], q[1:], self.p.noise, self.p.landmarks)[:2])
               for q in self.paths.paths(a, cells, b)]
        return np.array([o[0] for o in out]), np.array([o[1] for o in out])

    def covariance_at(self, k: int) -> np.ndarray:
        """Covariance at node ``k``: from ``A = 0`` at the start goal, ``start → ν_0 → … → ν_k``."""
        pts = np.vstack([self.start[None], self.nodes[:k + 1]])
        cells = None if self.paths is None else np.r_[self.paths.locate(self.start[None]), self.cells[:k]]
        Phi, Q = self._leg_transfers(pts[:-1], pts[1:], cells)
        A = np.zeros((2, 2))
        for i in range(len(Phi)):
            A = Phi[i] @ A @ Phi[i].T + Q[i]
        return A

    def best_waypoint(self, A, prev_index: int, g: int) -> int:
        """``argmin_{p ∈ P_g} λ_max(A_g)`` along ``(ν_prev, p), (p, g)``."""
        W = self.p.waypoints[g]
        a = np.broadcast_to(self.nodes[prev_index], W.shape)
        cells = None if self.paths is None else np.full(len(W), self.cells[prev_index])
        P1, Q1 = self._leg_transfers(a, W, cells)
        key = ("to-goal", g)
        if key not in self.p._cache:
            legs = [self.p.leg_transfer(w, self.p.goals[g], self.p.point_index(g, j), g) for j, w in enumerate(W)]
            self.p._cache[key] = (np.array([x[0] for x in legs]), np.array([x[1] for x in legs]))
        P2, Q2 = self.p._cache[key]
        Ag = apply_transfer(apply_transfer(A, P1, Q1), P2, Q2)
        return int(np.argmin(localisation_error(Ag)))

    def distances(self, target) -> np.ndarray:
        if self.paths is None:
            return np.linalg.norm(self.nodes - target, axis=1)
        return self.paths.distance(self.nodes, self.cells, target)

    def move(self, idx, target, gains) -> None:
        idx = idx[gains[idx] > 0]
        if idx.size == 0:
            return
        if self.paths is None:
            self.nodes[idx] += np.minimum(gains[idx], 1.0)[:, None] * (target - self.nodes[idx])
        else:
            new, cells = self.paths.move_towards(self.nodes[idx], self.cells[idx], target, gains[idx])
            self.nodes[idx], self.cells[idx] = new, cells

    def double_adapt(self, w: int, g: int, mu: float, sigma: float, limit: float):
        """A7's rule for winner ``w`` of goal ``g``; returns the chosen waypoint index."""
        A = self.covariance_at(w - 1)
        j = self.best_waypoint(A, w - 1, g)
        p = self.p.waypoints[g][j]
        ell = np.arange(self.m) - w
        gains = mu * neighbourhood(np.abs(ell), sigma, limit)
        gains[w] = mu
        self.move(np.flatnonzero(ell < 0), p, gains)
        self.move(np.flatnonzero(ell >= 0), self.p.goals[g], gains)
        return j


def dadapt(problem, *, time_limit=None, seed=None, nodes_per_goal=None, max_epochs=None, sigma0=None):
    """Run ``dadapt``; returns ``(ring nodes, winner per goal, chosen waypoint per goal, epochs, stop)``."""
    P = DADAPT_PARAMETERS
    n = problem.n
    m = max(4, int(round((nodes_per_goal or P["nodes_per_goal"]) * n)))
    rng = np.random.default_rng(seed)
    clock = EpochClock(time_limit)
    start = problem.start
    init = small_circle(problem.goals[start], m, P["init_radius"], problem.map)
    ring = DadaptRing(problem, init)
    sigma = 12.41 * n + 0.06 if sigma0 is None else float(sigma0)
    mu, limit = P["learning_rate"], P["neighbourhood_fraction"] * m
    winner = np.full(n, -1)
    chosen = np.full(n, -1)
    others = np.array([g for g in range(n) if g != start])
    stop, epoch = "epoch limit", 0
    for epoch in range(1, (max_epochs or P["max_epochs"]) + 1):
        error = max(float(ring.distances(problem.goals[start])[[0, m - 1]].max()), 0.0)
        gains = mu * neighbourhood(np.arange(m), sigma, limit)
        gains[0] = mu
        ring.move(np.arange(m), problem.goals[start], gains)
        chosen[start] = ring.double_adapt(m - 1, start, mu, sigma, limit)
        winner[start] = m - 1
        inhibited = np.zeros(m, dtype=bool)
        inhibited[[0, m - 2, m - 1]] = True
        for g in rng.permutation(others):
            d = np.where(inhibited, np.inf, ring.distances(problem.goals[g]))
            w = int(np.argmin(d))
            error = max(error, float(d[w]))
            chosen[g] = ring.double_adapt(w, g, mu, sigma, limit)
            winner[g] = w
            inhibited[[w, w - 1]] = True
        sigma *= 1.0 - P["alpha"]
        if error <= P["delta"]:
            stop = f"converged (winner error {error:.2g} <= delta)"
            break
        if clock.expired:
            stop = "time limit"
            break
    return ring, winner, chosen, epoch, stop


def _finish(problem, ring, winner, chosen, epoch, stop, variant, perimeter_points="nodes"):
    n, start = problem.n, problem.start
    others = [g for g in range(n) if g != start]
    order = [start] + [others[i] for i in order_by_winners(winner[others])]
    msg = f"dadapt-{variant}: {stop} after {epoch} epochs, m = {ring.m}"
    if variant == "perim":
        if perimeter_points == "selected":      # the chosen p_{g,*} of P_g: a route of exact.py's class
            choice = [int(chosen[g]) for g in order[1:] + [start]]
        else:
            choice = [ring.nodes[winner[g] - 1] for g in order[1:] + [start]]
        route = problem.route(order, choice, label="dadapt-perim")
    else:
        pts = np.vstack([problem.goals[start][None], ring.nodes[:-1], problem.goals[start][None]])
        is_goal = np.full(len(pts), -1)
        for g in others:
            pts[winner[g] + 1] = problem.goals[g]
            is_goal[winner[g] + 1] = g
        is_goal[-1] = start
        pieces, visits = [pts[:1]], np.zeros(n, dtype=np.int64)
        for k in range(1, len(pts)):
            pieces.append(problem.leg(pts[k - 1], pts[k])[1:])
            if is_goal[k] >= 0:
                visits[is_goal[k]] = sum(len(x) for x in pieces) - 1
        route = SurveillanceRoute(np.vstack(pieces), visits, None, problem.goals, problem.map,
                                  problem.perimeter_radius, "dadapt-ring", nodes=ring.nodes.copy())
    chosen_pts = np.array([problem.waypoints[g][chosen[g]] for g in range(n)])
    return Result(Status.FEASIBLE, solution=route, message=msg,
                  metrics={"epochs": epoch, "order": order, "selected_waypoints": chosen_pts.tolist()})


def method_dadapt_ring(problem, *, time_limit=None, seed=None, threads=None, nodes_per_goal=None,
                       max_epochs=None, sigma0=None, **options):
    """A7's ``dadapt-ring``: the SOM with double adaptation; the ring itself is the route."""
    if options:
        raise TypeError(f"unknown option(s) for dadapt-ring: {', '.join(sorted(options))}; "
                        f"it accepts nodes_per_goal, max_epochs, sigma0")
    out = dadapt(problem, time_limit=time_limit, seed=seed, nodes_per_goal=nodes_per_goal,
                 max_epochs=max_epochs, sigma0=sigma0)
    return _finish(problem, *out, "ring")


def method_dadapt_perim(problem, *, time_limit=None, seed=None, threads=None, nodes_per_goal=None,
                        max_epochs=None, sigma0=None, perimeter_points: str = "nodes", **options):
    """A7's ``dadapt-perim``: the SOM with double adaptation; the route keeps the winners and their
    first backward nodes (``perimeter_points="selected"``: the selected waypoints ``p_{g,*}`` instead)."""
    if options:
        raise TypeError(f"unknown option(s) for dadapt-perim: {', '.join(sorted(options))}; "
                        f"it accepts nodes_per_goal, max_epochs, sigma0, perimeter_points")
    if perimeter_points not in ("nodes", "selected"):
        raise ValueError(f"perimeter_points must be 'nodes' or 'selected', got {perimeter_points!r}")
    out = dadapt(problem, time_limit=time_limit, seed=seed, nodes_per_goal=nodes_per_goal,
                 max_epochs=max_epochs, sigma0=sigma0)
    return _finish(problem, *out, "perim", perimeter_points)
