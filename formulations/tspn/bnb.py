"""Exact TSPN in the obstacle-free plane: best-first branch-and-bound over insertion sequences with the
touring SOCP as node bound (Coutinho et al. 2016)."""

from __future__ import annotations

import heapq
import itertools
import time

import numpy as np

from solvers import Result, Status
from solvers.forms.touring import Stop

from ..common.regions import Disk
from .solution import TSPNTour
from .touring import touring_points


def branch_and_bound(p, time_limit, upper_bound_tour) -> Result:
    """Best-first branch-and-bound over insertion sequences (see the module docstring)."""
    t0 = time.perf_counter()
    stops = p.stops()
    start = p.start_point
    n = p.n
    counter = itertools.count()
    nsolved = 0

    def evaluate(seq):
        nonlocal nsolved
        nsolved += 1
        stop_seq = ([Stop.point(start)] if start is not None else []) + [stops[i] for i in seq]
        res = touring_points(stop_seq)
        pts = res.points[1:] if start is not None else res.points
        path = np.vstack(([start] if start is not None else []) + [pts] + [pts[:1] if start is None else [start]])
        dist = p.distance_to_path(path)
        return res.length, pts, dist

    # incumbent: the touring heuristic, or a given tour
    best_tour = upper_bound_tour
    if best_tour is None:  # within half the limit: the search needs the rest
        best_tour = p._method_touring(time_limit=None if time_limit is None else 0.5 * time_limit).solution
    best = best_tour.length if best_tour is not None else np.inf
    # root: the sequence of the regions farthest apart (at most 3 regions give a single cycle)
    c = p.centroids()
    if start is not None:
        first = [int(np.argmax(np.linalg.norm(c - start, axis=1)))]
    else:
        i0 = int(np.argmax(np.linalg.norm(c - c.mean(axis=0), axis=1)))
        first = [i0, int(np.argmax(np.linalg.norm(c - c[i0], axis=1)))] if n > 1 else [i0]
    heap = []
    length, pts, dist = evaluate(first)
    heapq.heappush(heap, (length, next(counter), first, pts, dist))
    limit_hit = False
    while heap:
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            limit_hit = True
            break
        bound, _, seq, pts, dist = heapq.heappop(heap)
        if bound >= best - 1e-9 * max(1.0, best):
            heap = [(bound, 0, seq, pts, dist)]  # every open node is at least as long: done
            break
        uncovered = [i for i in range(n) if i not in seq and dist[i] > 1e-7 * max(1.0, best)]
        if not uncovered:
            points = np.zeros((n, 2))
            points[seq] = pts
            # regions touched in passing get the nearest point of the path as visiting point
            tour = complete_tour(p, seq, points)
            if tour.length < best:
                best, best_tour = tour.length, tour
            continue
        r = max(uncovered, key=lambda i: dist[i])
        k = len(seq)
        # without a start, two or three regions make one cycle; with one, the start is position 0
        positions = [k] if (start is None and k <= 2) else range(1 if start is None else 0, k + 1)
        for pos in positions:
            child = seq[:pos] + [r] + seq[pos:]
            clen, cpts, cdist = evaluate(child)
            if clen < best - 1e-9 * max(1.0, best):
                heapq.heappush(heap, (clen, next(counter), child, cpts, cdist))
    lower = min([h[0] for h in heap], default=best) if limit_hit else best
    lower = min(lower, best)
    status = Status.FEASIBLE if limit_hit else Status.OPTIMAL
    msg = f"bnb: {nsolved} touring SOCPs, {len(heap)} open nodes" + (" (time limit)" if limit_hit else "")
    if best_tour is None:
        return Result(Status.NO_SOLUTION, bound=lower if np.isfinite(lower) else None, message=msg,
                      termination="time_limit" if limit_hit else "other")
    return Result(status, solution=best_tour, bound=lower, message=msg,
                  termination="time_limit" if limit_hit else "optimal")


def complete_tour(p, seq, points) -> TSPNTour:
    """A full tour from a node sequence whose path touches every region: the regions not in the
    sequence are inserted where the path touches them (their visiting point is the touching point)."""
    start = p.start_point
    stops_pts = ([start] if start is not None else []) + [points[i] for i in seq]
    path = np.vstack(stops_pts + [stops_pts[0]])
    missing = [i for i in range(p.n) if i not in seq]
    where = []
    for i in missing:
        reg = p.regions[i]
        best = (np.inf, 0, 0.0, None)
        for s in range(len(path) - 1):
            a, b = path[s], path[s + 1]
            q, d = touch_point(reg, a, b)
            if d < best[0] - 1e-12:
                tpar = float(np.dot(q - a, b - a) / max(np.dot(b - a, b - a), 1e-300))
                best = (d, s, tpar, q)
        points[i] = best[3]
        where.append((best[1], best[2], i))
    # rebuild the order along the path
    legs = {}
    for s, tpar, i in where:
        legs.setdefault(s, []).append((tpar, i))
    order = []
    offset = 1 if start is not None else 0
    for s in range(len(path) - 1):
        if s >= offset:
            order.append(seq[s - offset])
        order += [i for _, i in sorted(legs.get(s, []))]
    return p.tour_of(order, points)


def touch_point(region, a: np.ndarray, b: np.ndarray):
    """The point of segment ab nearest to the region and its distance (0 when it touches)."""
    from shapely.geometry import LineString, Point
    from shapely.ops import nearest_points

    if isinstance(region, Disk):
        c = region.centroid
        ab = b - a
        L2 = float(np.dot(ab, ab))
        t = 0.0 if L2 == 0 else float(np.clip(np.dot(c - a, ab) / L2, 0, 1))
        q = a + t * ab
        return q, max(0.0, float(np.hypot(*(q - c))) - region.radius)
    seg = LineString([a, b]) if not np.allclose(a, b) else Point(a)
    q = np.asarray(nearest_points(seg, region)[0].coords[0])
    return q, float(region.distance(seg))
