"""A4's reference method: the optimal geodesic TSP of the region centroids, samples on the borders every
ρ, refinement of the visiting points (digest §5)."""

from __future__ import annotations

import time

import numpy as np

from solvers import Result, Status, solve
from solvers.forms import TourProblem

from ..common.regions import Disk
from ..geometry.structures import border_samples, map_structures


def anchors(problem) -> np.ndarray:
    """The point representative of each region (A4 §4.1): its centroid, or an interior point
    when the centroid of a non-convex region lies outside it.  Shape (n, 2)."""
    from shapely.geometry import Point

    out = problem.centroids()
    for i, r in enumerate(problem.regions):
        if not isinstance(r, Disk) and not r.covers(Point(out[i])):
            out[i] = r.representative_point().coords[0]
    return out


def method_reference(problem, *, time_limit=None, seed=None, threads=None, spacing=None, order=None,
                      epsilon=0.0, max_rounds=10_000, tour_method: str = "highs-bc"):
    """A4's deterministic reference (TSP + TPP): the optimal geodesic TSP of the region
    centroids gives the order; each region's border is sampled every ``spacing`` and the
    refinement loop picks one sample per region.

    Steps (A4 §4, digest §5): (1) exact shortest paths among obstacles between the centroids
    (visibility graph) and the optimal TSP on them (``"highs-bc"`` branch-and-cut instead of
    Concorde; ``order=`` skips it); (2) border samples :func:`border_samples` with step
    ``spacing`` (default: the map's larger side / 200, 0.1 m on a 20 m map as in A4 Table 6);
    (3) the first sample of each region; (4) for each region in turn, the sample minimising
    ``d(p_{i-1}, p*) + d(p*, p_{i+1})`` with geodesic ``d`` replaces ``p_i`` when shorter; rounds
    repeat while the length decreases by more than ``epsilon`` (A4 prints "stop if L_new − L <
    ε" with ε = 0, evidently meaning the decrease); (5) the path joins the points by exact
    shortest paths.  Works with or without a map, for any region (the representative is an
    interior point when the centroid is outside a non-convex region); the start, when given, is
    a fixed point of the sequence.
    """
    t0 = time.perf_counter()
    graph = map_structures(problem.map)["graph"] if problem.map is not None else None
    reps = problem.anchors()
    head = [problem.start_point] if problem.start is not None else []
    if order is None:
        pts = np.vstack(head + [reps])
        d = graph.point_paths(pts).lengths if graph is not None else \
            np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=-1)
        tsp_msg = "trivial"
        seq = list(range(len(pts)))
        if len(pts) > 3:
            r = solve(TourProblem(d), tour_method, time_limit=time_limit, threads=threads)
            if not r.status.has_solution:
                return Result(r.status, message=f"centroid TSP: {r.message}")
            seq, tsp_msg = list(r.solution), f"centroid TSP {r.status.name} {r.objective:.6g}"
        if problem.start is not None:
            k0 = seq.index(0)
            seq = [v - 1 for v in seq[k0 + 1:] + seq[:k0]]
        order = seq
    else:
        order = [int(i) for i in order]
        if sorted(order) != list(range(problem.n)):
            raise ValueError(f"order must be a permutation of range({problem.n}), got {order!r}")
        tsp_msg = "given order"
    if spacing is None:
        box_pts = problem.map.vertices if problem.map is not None else np.vstack(head + [reps])
        spacing = max(float(np.ptp(box_pts, axis=0).max()), 1e-9) / 200.0
    samples = [p[None] for p in head] + [border_samples(problem.regions[i], spacing, problem.map) for i in order]
    N = len(samples)
    if N == 1:
        tour = problem.tour_of(order, samples[0][:1], None if graph is None else np.vstack([samples[0][:1]] * 2))
        return Result(Status.FEASIBLE, solution=tour, message="one region")
    blocks = []
    for k in range(N):
        a, b = samples[k], samples[(k + 1) % N]
        if graph is None:
            blocks.append(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1))
        else:
            blocks.append(graph.point_paths(np.vstack([a, b])).lengths[:len(a), len(a):])
    idx = np.zeros(N, dtype=np.int64)

    def total(ix):
        return float(sum(blocks[k][ix[k], ix[(k + 1) % N]] for k in range(N)))

    length, rounds = total(idx), 0
    while rounds < max_rounds:
        rounds += 1
        for k in range(N):
            if len(samples[k]) == 1:
                continue
            prev, nxt = (k - 1) % N, (k + 1) % N
            cost = blocks[prev][idx[prev], :] + blocks[k][:, idx[nxt]]
            j = int(np.argmin(cost))
            if cost[j] < cost[idx[k]]:
                idx[k] = j
        new = total(idx)
        done = length - new <= epsilon
        length = new
        if done:
            break
    chosen = np.asarray([samples[k][idx[k]] for k in range(N)])
    offset = len(head)
    points = np.zeros((problem.n, 2))
    points[order] = chosen[offset:]
    polyline = None
    if graph is not None:
        polyline = graph.point_paths(chosen).tour_polyline(list(range(N)))
    tour = problem.tour_of(order, points, polyline)
    n_p = sum(len(s) for s in samples) - offset
    return Result(Status.FEASIBLE, solution=tour,
                  message=f"reference (A4 §4): {tsp_msg}; {n_p} border samples (spacing {spacing:.3g}), "
                          f"{rounds} refinement rounds, {time.perf_counter() - t0:.3g} s")
