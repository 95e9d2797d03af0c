r"""Self-organising-map rules for region goals (thesis A3 and A4), in the plane and in polygon maps.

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

**In a polygon map** (A4 §2.1, §5): for A4's three rules, winners for the
centroids are selected by the approximate node–goal shortest paths of §1.3
(:class:`~formulations.geometry.partition.ApproximatePaths`, ``va-1`` refinement by default as in
A4's baseline SOM, Euclidean pre-selection) and nodes move along them; targets that are not fixed in advance (the attraction
point where ``S(ν*, c(g))`` enters ``g``; the alternate goal point on a border segment) are reached
along the approximate point–point paths of :class:`MapPaths`.  The alternate rule selects its winner
by the point–segment approximation of A4 §5.3: Euclidean node–segment distances over the border
segments lying in free ``W`` first, the approximate path only for pairs whose Euclidean distance is
below the current candidate's.  Every move follows a path in ``W``, so nodes stay in free space;
A3's ``"polygonal"`` rule treats the ring as the polyline of its nodes (a ring segment that
crosses an obstacle counts by its start node) and picks the pair (ring point, goal point) with the
shortest approximate point–point path, Euclidean distances first; ring regeneration keeps the
winners and inserts the map vertices of the approximate paths between consecutive winners
(digest §1.4).  The final path joins the visiting points (start first) by exact shortest paths
(visibility graph).  ``time_limit`` is checked after every epoch.

References
----------
J. Faigl, V. Vonásek, L. Přeučil, "Visiting convex regions in a polygonal map", RAS 2013, §5;
J. Faigl, L. Přeučil, "Self-organizing map for the multi-goal path planning with polygonal goals",
ICANN 2011, §3 (digest_003.md §4, §5).
"""

from __future__ import annotations

import numpy as np

from solvers import Result, Status
from solvers.solving import check_options, method_options

from ..common.regions import Disk
from ..geometry.map_paths import MapPaths, border_segments
from ..geometry.partition import ApproximatePaths
from ..geometry.structures import map_structures, snap_into_free_space
from .ring import EpochClock, Ring, adaptation_gains, order_by_winners, small_circle

__all__ = ["som_regions", "RULES"]

RULES = ("interior", "attraction", "alternate", "polygonal")


class _Goal:
    """Vectorised geometry of one goal: a point, a disk or a shapely polygon."""

    def __init__(self, region=None, point=None):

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

    def entry_segment(self, a: np.ndarray, b: np.ndarray):
        """The point of segment ``ab`` in the (polygon) goal nearest to ``a``; None when the
        segment misses the goal."""
        from shapely.geometry import LineString, Point
        from shapely.ops import nearest_points

        hit = LineString([a, b]).intersection(self.poly)
        if hit.is_empty:
            return None
        return np.asarray(nearest_points(hit, Point(a))[0].coords[0])

    def nearest_on_segments(self, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For a point or disk goal: the point of each segment ``a[i] b[i]`` nearest to the goal
        and its distance to the goal."""
        ab = b - a
        L2 = np.einsum("ij,ij->i", ab, ab)
        c = self.centroid
        t = np.where(L2 > 0, np.clip(np.einsum("ij,ij->i", c - a, ab) / np.where(L2 > 0, L2, 1), 0, 1), 0)
        q = a + t[:, None] * ab
        return q, self.distance(q)

    def closest_to_polyline(self, poly: np.ndarray):
        """``(segment index, ring point, goal point, distance)`` of the closest pair between the
        closed polyline ``poly`` (k, 2) and the goal."""
        a = poly
        b = np.roll(poly, -1, axis=0)
        if self.poly is None:
            q, dist = self.nearest_on_segments(a, b)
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
                time_limit=None, refinement: str = "va-1", **options) -> Result:
    """Run one SOM rule on a :class:`formulations.TSPN` (see the module docstring).

    ``refinement`` is the node–goal path refinement in a map (``"va-0"``, ``"va-1"`` — A4's
    baseline SOM, the thesis's best trade-off — or ``"pa"``); ``time_limit`` is checked after
    every epoch in a map."""
    check_options(f"som-{rule}", options, [n for n in method_options(som_regions)[0] if n != "rule"])
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    rng = np.random.default_rng(seed)
    if problem.map is not None:
        return _som_in_map(problem, rule, rng, max_epochs or 180, nodes_per_goal, time_limit, refinement)
    goals = [_Goal(region=r) for r in problem.regions]
    if problem.start is not None:
        goals.append(_Goal(point=problem.start_point))
    n = len(goals)
    cents = np.asarray([g.centroid for g in goals])
    scale = max(float(np.ptp(cents, axis=0).max()), 1e-9)
    tol = 1e-3 * scale / 20.0
    clock = EpochClock(time_limit)
    if rule == "polygonal":
        nodes, winner_of, epochs = _run_polygonal(goals, rng, scale, tol, max_epochs or 300, clock)
    else:
        nodes, winner_of, epochs = _run_a4(goals, rule, rng, scale, tol, max_epochs or 180, nodes_per_goal, clock)
    # the visiting point of every goal: its winner projected onto the goal
    visit = np.asarray([g.nearest(nodes[w]) for g, w in zip(goals, winner_of)])
    pos = np.hypot(*(visit - nodes[winner_of]).T)
    order = order_by_winners(winner_of, pos)
    if problem.start is not None:
        k0 = order.index(n - 1)
        order = order[k0 + 1:] + order[:k0]
    tour = problem.tour_of(order, visit[: problem.n])
    stopped = clock.expired
    return Result(Status.FEASIBLE, solution=tour, termination="time_limit" if stopped else "converged",
                  message=f"som-{rule}: {epochs} epochs, {len(nodes)} nodes, {clock.elapsed:.3g} s"
                          + (f"; stopped at the time limit ({time_limit:g} s)" if stopped else ""))


def _run_a4(goals, rule, rng, scale, tol, max_epochs, nodes_per_goal, clock=None):
    n = len(goals)
    m = max(3, int(round(nodes_per_goal * n)))
    nodes = small_circle(goals[0].centroid, m, 1e-3 * scale)
    sigma, mu, alpha = 12.41 * n + 0.06, 0.6, 0.1
    limit = 0.2 * m
    winner_of = np.zeros(n, dtype=np.int64)
    cents = np.asarray([g.centroid for g in goals])
    epoch = 0
    for epoch in range(1, max_epochs + 1):
        if epoch > 1 and clock is not None and clock.expired:  # the limit, checked once per epoch
            epoch -= 1
            break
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
            gain = adaptation_gains(m, w, mu, sigma, limit)
            nodes += gain[:, None] * (target - nodes)
        if all_inside and epoch > 1:
            break
        sigma *= 1 - alpha
        if sigma < 1e-4:
            break
    return nodes, winner_of, epoch


def _run_polygonal(goals, rng, scale, tol, max_epochs, clock=None):
    n = len(goals)
    m = 2 * n
    nodes = small_circle(goals[0].centroid, m, 1e-3 * scale)
    sigma, mu = 10.0, 1.0
    beta = 1e-5
    winner_of = np.zeros(n, dtype=np.int64)
    epoch = 0
    for epoch in range(1, max_epochs + 1):
        if epoch > 1 and clock is not None and clock.expired:  # the limit, checked once per epoch
            epoch -= 1
            break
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
            gain = adaptation_gains(mcur, w, mu, sigma, 0.2 * mcur, beta)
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


# --- in a polygonal map (A4 §2.1, §5; digest §1.3, §5) ------------------------------------------


def _entry_along(goal: _Goal, path: np.ndarray) -> np.ndarray:
    """A4 §5.2: the first point where the path ``S(ν*, c(g))`` meets the goal."""
    for a, b in zip(path[:-1], path[1:]):
        if goal.distance(a[None])[0] <= 0:
            return a.copy()
        if goal.disk is not None:
            c, r = goal.centroid, goal.disk.radius
            d = b - a
            A, B, C = float(d @ d), 2 * float(d @ (a - c)), float((a - c) @ (a - c)) - r * r
            disc = B * B - 4 * A * C
            if A > 0 and disc >= 0:
                t = (-B - np.sqrt(disc)) / (2 * A)
                if 0 <= t <= 1:
                    return goal.nearest(a + t * d)  # on the circle up to rounding
            continue
        hit = goal.entry_segment(a, b)
        if hit is not None:
            return hit
    return goal.nearest(path[-1])


def _alternate_winner(paths: MapPaths, goal: _Goal, segs, nodes, cells, free, batch: int = 8):
    """A4 §5.3 winner selection: the non-inhibited node with the shortest approximate path to a
    border segment of the goal, and the border point it reaches (the alternate goal).

    Euclidean node–segment distances first (a lower bound of the path length); approximate paths
    only for the (node, segment) pairs whose Euclidean distance is below the current candidate's."""
    P = nodes[free]
    inside = goal.distance(P) <= 0
    if inside.any():
        k = int(np.flatnonzero(inside)[0])
        return int(free[k]), P[k].copy()
    a, b = segs
    ab = b - a
    L2 = np.einsum("ij,ij->i", ab, ab)
    t = np.clip(np.einsum("mkj,kj->mk", P[:, None, :] - a[None], ab) / L2[None], 0.0, 1.0)
    Q = a[None] + t[:, :, None] * ab[None]
    e = np.linalg.norm(P[:, None, :] - Q, axis=2).ravel()
    order = np.argsort(e, kind="stable")
    ks = len(a)
    best, bw, bq = np.inf, -1, None
    for s in range(0, len(order), batch):
        idx = order[s:s + batch]
        idx = idx[e[idx] < best]
        if idx.size == 0:
            break
        ni, si = np.divmod(idx, ks)
        q = Q[ni, si]
        d = paths.distance(P[ni], cells[free[ni]], q, paths.locate(q))
        k = int(np.argmin(d))
        if d[k] < best:
            best, bw, bq = float(d[k]), int(free[ni[k]]), q[k].copy()
    return bw, bq


def _som_in_map(problem, rule, rng, max_epochs, nodes_per_goal, time_limit=None, refinement="va-1") -> Result:
    """The SOM rules in a polygonal map (see the module docstring): A4's three rules move along
    the approximate node–goal paths of §1.3 to the goal centroids and along approximate
    point–point paths to border points; A3's rule selects winners on the ring polyline; the final
    path joins the visiting points by exact shortest paths."""
    import shapely


    wmap = problem.map
    st = map_structures(wmap)
    paths: MapPaths = st["paths"]
    goals = [_Goal(region=r) for r in problem.regions]
    if problem.start is not None:
        goals.append(_Goal(point=problem.start_point))
    n = len(goals)
    # the point representative of each goal: its centroid, or an interior point when the
    # centroid of a non-convex region lies outside it (A4 §7)
    anchors = []
    for g in goals:
        c = g.centroid
        if g.poly is not None and not g.poly.covers(shapely.Point(c)):
            c = np.asarray(g.poly.representative_point().coords[0])
        anchors.append(c)
    anchors = np.asarray(anchors)
    scale = max(float(np.ptp(anchors, axis=0).max()), 1e-9)
    tol = 1e-3 * scale / 20.0
    clock = EpochClock(time_limit)
    if rule == "polygonal":
        nodes, winner_of, epoch, stop = _run_polygonal_map(goals, anchors, paths, rng, scale, tol, max_epochs, clock)
    else:
        key = ("anchors", refinement, anchors.tobytes())
        if key not in st:  # node–goal paths to these goals, shared by every run on the same goals
            st[key] = ApproximatePaths(wmap, anchors, refinement=refinement, partition=paths.partition,
                                       graph=paths.graph)
        ring = Ring(small_circle(anchors[0], max(3, int(round(nodes_per_goal * n))), 1e-3 * scale, wmap), st[key])
        winner_of, epoch, stop = _run_a4_map(goals, rule, ring, paths, rng, tol, max_epochs, clock)
        nodes = ring.nodes
    visit = np.asarray([g.nearest(nodes[w]) for g, w in zip(goals, winner_of)])
    visit = snap_into_free_space(wmap, visit, anchors)
    pos = np.hypot(*(visit - nodes[winner_of]).T)
    order = order_by_winners(winner_of, pos)
    if problem.start is not None:
        k0 = order.index(n - 1)
        order = order[k0 + 1:] + order[:k0]
    seq = ([problem.start_point] if problem.start is not None else []) + [visit[i] for i in order]
    polyline = paths.graph.point_paths(np.asarray(seq)).tour_polyline(list(range(len(seq))))
    tour = problem.tour_of(order, visit[: problem.n], polyline)
    return Result(Status.FEASIBLE, solution=tour,
                  message=f"som-{rule} in the map: {stop} after {epoch} epochs, {len(nodes)} nodes, "
                          f"{clock.elapsed:.3g} s")


def _run_a4_map(goals, rule, ring, paths, rng, tol, max_epochs, clock):
    """A4's baseline schedule with one of its three rules, in a map (A4 §2.1, §5)."""
    n, m = len(goals), ring.m
    oracle = ring.oracle
    segs = [None if g.point is not None else border_segments(g.disk if g.disk is not None else g.poly, paths.map)
            for g in goals]
    sigma, mu, alpha = 12.41 * n + 0.06, 0.6, 0.1
    limit = 0.2 * m
    winner_of = np.zeros(n, dtype=np.int64)
    epoch, stop = 0, "epoch limit"
    for epoch in range(1, max_epochs + 1):
        inhibited = np.zeros(m, dtype=bool)
        all_inside = True
        for gi in rng.permutation(n):
            g = goals[gi]
            target = None
            if rule == "alternate" and g.point is None:
                w, target = _alternate_winner(paths, g, segs[gi], ring.nodes, ring.cells, np.flatnonzero(~inhibited))
            else:
                w, _ = ring.select_winner(int(gi), excluded=inhibited)
            winner_of[gi] = w
            inhibited[w] = True
            if g.distance(ring.nodes[w:w + 1])[0] <= tol:
                continue  # the winner already lies in the goal: no adaptation
            all_inside = False
            gains = adaptation_gains(m, w, mu, sigma, limit, 1e-12)
            if rule == "interior" or g.point is not None:
                ring.adapt(w, int(gi), gains)
                continue
            if rule == "attraction":
                target = _entry_along(g, oracle.node_goal_path(ring.nodes[w], ring.cells[w], int(gi)))
            idx = np.flatnonzero(gains > 0)
            new, cells = paths.move_towards(ring.nodes[idx], ring.cells[idx], target, gains[idx])
            ring.nodes[idx] = new
            ring.cells[idx] = cells
        if all_inside and epoch > 1:
            stop = "every winner in its goal"
            break
        sigma *= 1 - alpha
        if sigma < 1e-4:
            stop = "sigma < 1e-4"
            break
        if clock.expired:
            stop = "time limit"
            break
    return winner_of, epoch, stop


def _ring_goal_pair(paths: MapPaths, goal: _Goal, nodes, cells, batch: int = 4):
    """A3 step 3 in a map: the ring point ``p_r`` and goal point ``p_g`` with the shortest
    approximate path between them, over the ring's segments (those crossing an obstacle count
    by their start node only), Euclidean distances first (a lower bound of the path length).

    Returns ``(segment index, p_r, p_g, path length)``."""
    import shapely
    from shapely.ops import nearest_points

    a = nodes
    b = np.roll(nodes, -1, axis=0)
    free = paths.map.segment_free(a, b)
    b = np.where(free[:, None], b, a)
    if goal.poly is None:
        pr_all, e = goal.nearest_on_segments(a, b)
        pg_all = np.asarray([goal.nearest(q) for q in pr_all]) if goal.disk is not None else \
            np.repeat(goal.centroid[None], len(a), 0)
    else:
        segs = np.empty(len(a), dtype=object)
        same = np.all(a == b, axis=1)
        segs[~same] = shapely.linestrings(np.stack([a[~same], b[~same]], axis=1))
        segs[same] = shapely.points(a[same])
        e = shapely.distance(segs, goal.poly)
        pr_all = pg_all = None
    order = np.argsort(e, kind="stable")
    best = (np.inf, -1, None, None)
    for s in range(0, len(order), batch):
        idx = order[s:s + batch]
        idx = idx[e[idx] < best[0]]
        if idx.size == 0:
            break
        if pr_all is not None:
            pr, pg = pr_all[idx], pg_all[idx]
        else:
            pairs = [nearest_points(segs[k], goal.poly) for k in idx]
            pr = np.asarray([q[0].coords[0] for q in pairs])
            pg = np.asarray([q[1].coords[0] for q in pairs])
        d = paths.distance(pr, paths.locate(pr), pg, paths.locate(pg))
        k = int(np.argmin(d))
        if d[k] < best[0]:
            best = (float(d[k]), int(idx[k]), pr[k].copy(), pg[k].copy())
    return best[1], best[2], best[3], best[0]


def _run_polygonal_map(goals, anchors, paths: MapPaths, rng, scale, tol, max_epochs, clock):
    """A3's SOM in a map (digest §4, steps 1–7): segment–segment winner selection on the ring
    polyline with node creation, adaptation along approximate paths with the β-condition, and
    ring regeneration that keeps the winners and re-inserts the map vertices of the approximate
    paths between consecutive winners; ``σ ← (1 − 0.001 i)σ``, ``μ ← i^{-1/4}``."""
    n = len(goals)
    nodes = small_circle(anchors[0], 2 * n, 1e-3 * scale, paths.map)
    cells = paths.locate(nodes)
    sigma, mu, beta = 10.0, 1.0, 1e-5
    winner_of = np.zeros(n, dtype=np.int64)
    epoch, stop = 0, "epoch limit"
    for epoch in range(1, min(max_epochs, 300) + 1):
        is_winner = np.zeros(len(nodes), dtype=bool)
        all_inside = True
        for gi in rng.permutation(n):
            g = goals[gi]
            s, pr, pg, _ = _ring_goal_pair(paths, g, nodes, cells)
            near = np.flatnonzero(np.hypot(*(nodes - pr).T) <= 1e-12 * scale)
            if near.size and not is_winner[near[0]]:
                w = int(near[0])
            else:  # a new node at p_r (a copy when the node there already won in this epoch)
                w = s + 1
                nodes = np.insert(nodes, w, pr, axis=0)
                cells = np.insert(cells, w, paths.locate(pr[None])[0])
                is_winner = np.insert(is_winner, w, False)
                winner_of[winner_of >= w] += 1
            winner_of[gi] = w
            is_winner[w] = True
            if g.distance(nodes[w:w + 1])[0] <= tol:
                continue
            all_inside = False
            mcur = len(nodes)
            gains = adaptation_gains(mcur, w, mu, sigma, 0.2 * mcur, beta)
            idx = np.flatnonzero(gains > 0)
            new, new_cells = paths.move_towards(nodes[idx], cells[idx], pg, gains[idx])
            nodes[idx] = new
            cells[idx] = new_cells
        # ring regeneration: the winners, joined by approximate paths whose map vertices become nodes
        keep = np.flatnonzero(is_winner)
        if keep.size >= 2:
            W = nodes[keep]
            nxt = np.roll(W, -1, axis=0)
            links = paths.paths(W, cells[keep], nxt, np.roll(cells[keep], -1))
            pieces, remap = [], -np.ones(len(nodes), dtype=np.int64)
            count = 0
            for k, (node, link) in enumerate(zip(W, links)):
                remap[keep[k]] = count
                inner = link[1:-1]
                pieces.append(node[None])
                pieces.append(inner)
                count += 1 + len(inner)
            nodes = np.vstack(pieces)
            cells = paths.locate(nodes)
            winner_of = remap[winner_of]
        if all_inside and epoch > 1:
            stop = "every winner in its goal"
            break
        sigma *= 1 - 0.001 * epoch
        mu = 1.0 / (epoch + 1) ** 0.25
        if sigma < 1e-4:
            stop = "sigma < 1e-4"
            break
        if clock.expired:
            stop = "time limit"
            break
    return nodes, winner_of, epoch, stop
