r"""Self-organising-map rules for region goals (thesis A3 and A4), in the obstacle-free plane.

The ring machinery (cardinal ring distance, neighbourhood function, tour read from the winners)
comes from :mod:`formulations.som.ring`; this module adds the rules that decide, for a region goal
``g``, which node wins and where it moves (digest_003.md §4–§5):

``"interior"`` (A4 rule 1, *goal interior*)
    winner by distance to the centroid ``c(g)``; it adapts towards ``c(g)`` only if it is not already
    inside ``g``.
``"attraction"`` (A4 rule 2)
    winner by distance to ``c(g)``; the target is the point where the segment winner → ``c(g)``
    enters ``g``.
``"alternate"`` (A4 rule 3, *alternate goal*)
    winner by the node–region distance; the target is the nearest point of ``g`` (works for
    non-convex regions).
``"polygonal"`` (A3)
    segment–segment winner selection: the closest pair (ring point ``p_r``, region point ``p_g``)
    between the ring polyline and ``g``; a node is created at ``p_r`` and moves towards ``p_g``;
    the ring is regenerated (non-winners deleted) after every epoch; ``σ = 10``, ``μ = 1``,
    ``σ ← (1 − 0.001 i)σ``, ``μ ← i^{-1/4}``.

A4's rules use the baseline schedule: ``m = 2n`` nodes on a small circle around the first goal,
``σ_0 = 12.41 n + 0.06``, ``μ = 0.6``, ``σ ← (1 − α)σ`` with ``α = 0.1``, neighbourhood
``d < 0.2 m``, inhibition of winners within an epoch, stop when every winner lies in its goal or
``σ < 10^{-4}`` (or after ``max_epochs``).  The start point, when given, is a point goal.  The final
visiting point of each region is its winner projected onto the region, so the tour always verifies.

References
----------
J. Faigl, V. Vonásek, L. Přeučil, "Visiting convex regions in a polygonal map", RAS 2013, §5;
J. Faigl, L. Přeučil, "Self-organizing map for the multi-goal path planning with polygonal goals",
ICANN 2011, §3 (digest_003.md §4, §5).
"""

from __future__ import annotations

import numpy as np

from solvers import Result, Status

from .som.ring import EpochClock, neighbourhood, order_by_winners, ring_distance, small_circle

__all__ = ["som_regions", "RULES"]

RULES = ("interior", "attraction", "alternate", "polygonal")


class _Goal:
    """Vectorised geometry of one goal: a point, a disk or a shapely polygon."""

    def __init__(self, region=None, point=None):
        from .tspn import Disk

        self.point = None if point is None else np.asarray(point, dtype=float)
        self.disk = region if isinstance(region, Disk) else None
        self.poly = region if (region is not None and self.disk is None) else None
        if self.point is not None:
            self.centroid = self.point
        elif self.disk is not None:
            self.centroid = self.disk.centroid
        else:
            self.centroid = np.asarray(self.poly.centroid.coords[0])

    def distance(self, P: np.ndarray) -> np.ndarray:
        """Distance of points ``P`` (k, 2) to the goal (0 inside)."""
        if self.point is not None:
            return np.hypot(*(P - self.point).T)
        if self.disk is not None:
            return np.maximum(np.hypot(*(P - self.centroid).T) - self.disk.radius, 0.0)
        import shapely

        return shapely.distance(shapely.points(P), self.poly)

    def nearest(self, p: np.ndarray) -> np.ndarray:
        """The nearest point of the goal to ``p``."""
        if self.point is not None:
            return self.point.copy()
        if self.disk is not None:
            v = p - self.centroid
            nv = float(np.hypot(*v))
            return p.copy() if nv <= self.disk.radius else self.centroid + v * (self.disk.radius / nv)
        from shapely.geometry import Point
        from shapely.ops import nearest_points

        return np.asarray(nearest_points(self.poly, Point(p))[0].coords[0])

    def entry(self, a: np.ndarray) -> np.ndarray:
        """Where the segment ``a`` → centroid first meets the goal (the nearest point when the
        centroid lies outside a non-convex polygon)."""
        if self.point is not None:
            return self.point.copy()
        if self.disk is not None:
            return self.nearest(a)  # the segment to the centre enters the disk at the nearest point
        from shapely.geometry import LineString, Point

        seg = LineString([a, self.centroid])
        hit = seg.intersection(self.poly)
        if hit.is_empty:
            return self.nearest(a)
        from shapely.ops import nearest_points

        return np.asarray(nearest_points(hit, Point(a))[0].coords[0])

    def closest_to_polyline(self, poly: np.ndarray):
        """``(segment index, ring point, goal point, distance)`` of the closest pair between the
        closed polyline ``poly`` (k, 2) and the goal."""
        a = poly
        b = np.roll(poly, -1, axis=0)
        ab = b - a
        L2 = np.einsum("ij,ij->i", ab, ab)
        if self.poly is None:
            c = self.centroid
            t = np.where(L2 > 0, np.clip(np.einsum("ij,ij->i", c - a, ab) / np.where(L2 > 0, L2, 1), 0, 1), 0)
            q = a + t[:, None] * ab
            dist = self.distance(q)
            s = int(np.argmin(dist))
            return s, q[s], self.nearest(q[s]), float(dist[s])
        import shapely
        from shapely.ops import nearest_points

        segs = shapely.linestrings(np.stack([a, b], axis=1))
        dist = shapely.distance(segs, self.poly)
        s = int(np.argmin(dist))
        pr, pg = nearest_points(segs[s], self.poly)
        return s, np.asarray(pr.coords[0]), np.asarray(pg.coords[0]), float(dist[s])


def som_regions(problem, rule: str, *, seed=None, max_epochs: int | None = None, nodes_per_goal: float = 2.0,
                **options) -> Result:
    """Run one SOM rule on a :class:`formulations.TSPN` (see the module docstring)."""
    if options:
        raise TypeError(f"unknown option(s) for som-{rule}: {', '.join(sorted(options))}")
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    rng = np.random.default_rng(seed)
    goals = [_Goal(region=r) for r in problem.regions]
    if problem.start is not None:
        goals.append(_Goal(point=problem.start_point))
    n = len(goals)
    cents = np.asarray([g.centroid for g in goals])
    scale = max(float(np.ptp(cents, axis=0).max()), 1e-9)
    tol = 1e-3 * scale / 20.0
    clock = EpochClock(None)
    if rule == "polygonal":
        nodes, winner_of, epochs = _run_polygonal(goals, rng, scale, tol, max_epochs or 300)
    else:
        nodes, winner_of, epochs = _run_a4(goals, rule, rng, scale, tol, max_epochs or 180, nodes_per_goal)
    # the visiting point of every goal: its winner projected onto the goal
    visit = np.asarray([g.nearest(nodes[w]) for g, w in zip(goals, winner_of)])
    pos = np.hypot(*(visit - nodes[winner_of]).T)
    order = order_by_winners(winner_of, pos)
    if problem.start is not None:
        k0 = order.index(n - 1)
        order = order[k0 + 1:] + order[:k0]
    tour = problem.tour_of(order, visit[: problem.n])
    return Result(Status.FEASIBLE, solution=tour,
                  message=f"som-{rule}: {epochs} epochs, {len(nodes)} nodes, {clock.elapsed:.3g} s")


def _run_a4(goals, rule, rng, scale, tol, max_epochs, nodes_per_goal):
    n = len(goals)
    m = max(3, int(round(nodes_per_goal * n)))
    nodes = small_circle(goals[0].centroid, m, 1e-3 * scale)
    sigma, mu, alpha = 12.41 * n + 0.06, 0.6, 0.1
    limit = 0.2 * m
    winner_of = np.zeros(n, dtype=np.int64)
    cents = np.asarray([g.centroid for g in goals])
    epoch = 0
    for epoch in range(1, max_epochs + 1):
        inhibited = np.zeros(m, dtype=bool)
        all_inside = True
        for gi in rng.permutation(n):
            g = goals[gi]
            free = np.flatnonzero(~inhibited)
            if rule == "alternate":
                dist = g.distance(nodes[free])
            else:
                dist = np.hypot(*(nodes[free] - cents[gi]).T)
            w = int(free[np.argmin(dist)])
            winner_of[gi] = w
            inhibited[w] = True
            if g.distance(nodes[w:w + 1])[0] <= tol:
                continue  # the winner already lies in the goal: no adaptation
            all_inside = False
            target = {"interior": cents[gi], "attraction": None, "alternate": None}[rule]
            if rule == "attraction":
                target = g.entry(nodes[w])
            elif rule == "alternate":
                target = g.nearest(nodes[w])
            gain = mu * neighbourhood(ring_distance(m, w), sigma, limit)
            nodes += gain[:, None] * (target - nodes)
        if all_inside and epoch > 1:
            break
        sigma *= 1 - alpha
        if sigma < 1e-4:
            break
    return nodes, winner_of, epoch


def _run_polygonal(goals, rng, scale, tol, max_epochs):
    n = len(goals)
    m = 2 * n
    nodes = small_circle(goals[0].centroid, m, 1e-3 * scale)
    sigma, mu = 10.0, 1.0
    beta = 1e-5
    winner_of = np.zeros(n, dtype=np.int64)
    epoch = 0
    for epoch in range(1, max_epochs + 1):
        is_winner = np.zeros(len(nodes), dtype=bool)
        all_inside = True
        for gi in rng.permutation(n):
            g = goals[gi]
            s, pr, pg, dist = g.closest_to_polyline(nodes)
            # the winner: an existing node at p_r, else a new node inserted after node s
            near = np.flatnonzero(np.hypot(*(nodes - pr).T) <= 1e-12 * scale)
            if near.size:
                w = int(near[0])
            else:
                w = s + 1
                nodes = np.insert(nodes, w, pr, axis=0)
                is_winner = np.insert(is_winner, w, False)
                winner_of[winner_of >= w] += 1
            winner_of[gi] = w
            is_winner[w] = True
            if dist <= tol:
                continue
            all_inside = False
            mcur = len(nodes)
            gain = mu * neighbourhood(ring_distance(mcur, w), sigma, 0.2 * mcur)
            gain[gain <= beta] = 0.0
            gain[w] = mu
            target = pg
            nodes = nodes + gain[:, None] * (target - nodes)
        # ring regeneration: keep the winners only (straight segments between them in free space)
        keep = np.flatnonzero(is_winner)
        if keep.size >= 3:
            remap = -np.ones(len(nodes), dtype=np.int64)
            remap[keep] = np.arange(keep.size)
            nodes = nodes[keep]
            winner_of = remap[winner_of]
        if all_inside and epoch > 1:
            break
        sigma *= 1 - 0.001 * epoch
        mu = 1.0 / (epoch + 1) ** 0.25
        if sigma < 1e-4:
            break
    return nodes, winner_of, epoch
