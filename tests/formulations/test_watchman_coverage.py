"""The coverage check of WatchmanRoute (formulations.watchman.coverage) is sound: every point it calls
covered is d-visible from the route (within d over a free straight line), checked independently by
brute force over a dense sampling of the route; its clear-segment step is what covers the open parts."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from formulations.geometry.polygon_map import PolygonMap
from formulations.watchman import WatchmanRoute
from formulations.watchman.coverage import remove_clear_segments


def seen_by_brute_force(free, route, p, d, step=0.002, tol=0.01):
    """Whether ``p`` is within ``d + tol`` of a point of the densely sampled route that sees it."""
    seg = np.diff(route, axis=0)
    n = np.maximum(1, np.ceil(np.linalg.norm(seg, axis=1) / step).astype(int))
    q = np.vstack([route[i] + np.linspace(0, 1, k, endpoint=False)[:, None] * seg[i] for i, k in enumerate(n)]
                  + [route[-1:]])
    near = q[np.linalg.norm(q - p, axis=1) <= d + tol]
    if not len(near):
        return False
    lines = shapely.linestrings(np.stack([np.broadcast_to(p, near.shape), near], axis=1))
    return bool(shapely.covers(free, lines).any())


@pytest.mark.parametrize("d", [0.8, 1.2])
def test_every_point_called_covered_is_d_visible(d):
    m = PolygonMap.rectangle(10, 6, holes=[[(4, 2), (6, 2), (6, 4), (4, 4)]])
    route = np.array([[1.5, 1.5], [8.5, 1.5], [8.5, 4.5], [5.0, 4.5], [1.5, 4.5], [1.5, 1.5]])
    p = WatchmanRoute(m, d)
    uncovered, covered = p.uncovered_region(route)
    assert covered.area > 0.3 * m.area and uncovered.area > 0
    _, clear = remove_clear_segments(m, m.free_space, route, d)
    assert clear.any() and not clear.all()  # the segment that grazes the obstacle is sampled instead
    rng = np.random.default_rng(0)
    pts = rng.uniform([0, 0], [10, 6], (4000, 2))
    pts = pts[shapely.contains_xy(covered, pts[:, 0], pts[:, 1])][:300]
    assert len(pts) == 300
    free = shapely.buffer(m.free_space, 1e-9)
    bad = [x for x in pts if not seen_by_brute_force(free, route, x, d)]
    assert not bad, bad[:5]


@pytest.mark.parametrize("d", [0.5, 1.0])
def test_the_sampling_stops_at_the_tolerance_with_the_verdict_of_the_full_sampling(d):
    """uncovered_region samples the route's vertices first and stops once the uncovered area is
    within the tolerance: a decoupled route (sensing locations as vertices) passes as it does with
    every sample, with at most the tolerance more left; a route that does not cover gets the area
    of the full sampling (it never stops early)."""
    from formulations.common.polylines import drop_repeats, samples_along
    from formulations.watchman.coverage import remove_sampled
    from solvers import solve

    m = PolygonMap.rectangle(10, 6, holes=[[(2, 2), (4, 2), (4, 4), (2, 4)]])
    allowed = 1e-3 * m.area

    def full_sampling(p, route):
        route = drop_repeats(route)
        left = p._unvisited_triangles(route)
        left, _ = remove_clear_segments(m, left, route, d)
        return remove_sampled(m, left, samples_along(route, p.spacing), d)[0]

    p = WatchmanRoute(m, d)
    route = solve(p, "decoupled", tsp_method="2opt", time_limit=60, verify=False).solution.polyline
    early, _ = p.uncovered_region(route)
    full = full_sampling(p, route)
    assert full.area <= allowed and early.area <= allowed
    assert p.verify(p.tour(route)).feasible
    assert shapely.difference(full, early).area <= 1e-9 * m.area  # the early region holds the full one

    half = WatchmanRoute(m, d)
    part = np.vstack([route[: len(route) // 3], route[:1]])  # a closed route through a third of the vertices
    early, _ = half.uncovered_region(part)
    assert early.area > allowed
    assert early.area == pytest.approx(full_sampling(half, part).area, rel=1e-9, abs=1e-12)
    assert not half.verify(half.tour(part)).feasible
