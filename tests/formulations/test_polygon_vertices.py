"""Seed 000 Appendix B: shortest-path trees in a simple polygon and the window intervals of its vertices.

Independent checks: the funnel tree's distances against the visibility-graph geodesics; every vertex's
window against visibility sampled along SP(s, t) with shapely and refined by bisection; the GREEDY
optimum on the Appendix B windows against GREEDY on those independently computed windows.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Polygon

from formulations import KDisjointPaths
from formulations.geometry.polygon_map import PolygonMap
from formulations.geometry.polygon_spt import shortest_path_tree
from formulations.geometry.visibility_graph import geodesic_distance_matrix
from formulations.landmark_selection.polygon_vertices import (
    polygon_vertex_greedy,
    random_star_polygon,
    vertex_window_intervals,
)
from tests.conftest import QUICK

SEEDS = range(8 if QUICK else 30)


def _n(seed):
    return (8, 12, 20, 40)[seed % 4]


@pytest.mark.parametrize("seed", SEEDS)
def test_funnel_tree_distances_are_the_geodesics(seed):
    P = random_star_polygon(_n(seed), seed=seed)
    D = geodesic_distance_matrix(PolygonMap(P.tolist(), []), P)
    for source in (0, len(P) // 3):
        tree = shortest_path_tree(P, source)
        assert tree.distance == pytest.approx(D[source], abs=1e-9)
        for v in range(len(P)):  # the tree's paths are as long as its distances
            path = P[tree.path_to(v)]
            assert np.hypot(*np.diff(path, axis=0).T).sum() == pytest.approx(tree.distance[v], abs=1e-9)


def _sampled_windows(P, path, samples=600):
    """Each vertex's visible stretches of the path: sampled with shapely (segment inside the polygon,
    boundary included), then each endpoint refined by bisection to 1e-10."""
    poly = Polygon(P).buffer(1e-11)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])

    def point(x):
        return np.array([np.interp(x, arc, path[:, 0]), np.interp(x, arc, path[:, 1])])

    def sees(v, x):
        return poly.covers(LineString([P[v], point(x)]))

    grid = np.linspace(0.0, arc[-1], samples)
    out = {}
    for v in range(len(P)):
        vis = [sees(v, x) for x in grid]
        runs, i = [], 0
        while i < len(grid):
            if vis[i]:
                j = i
                while j + 1 < len(grid) and vis[j + 1]:
                    j += 1
                lo, hi = grid[i], grid[j]
                if i > 0:  # refine the start between grid[i-1] (hidden) and grid[i] (seen)
                    a, b = grid[i - 1], grid[i]
                    for _ in range(40):
                        m = (a + b) / 2
                        a, b = (a, m) if sees(v, m) else (m, b)
                    lo = b
                if j < len(grid) - 1:
                    a, b = grid[j], grid[j + 1]
                    for _ in range(40):
                        m = (a + b) / 2
                        a, b = (m, b) if sees(v, m) else (a, m)
                    hi = a
                if hi - lo > 1e-9:
                    runs.append((lo, hi))
                i = j + 1
            else:
                i += 1
        out[v] = runs
    return out, arc[-1]


@pytest.mark.parametrize("seed", SEEDS)
def test_windows_match_sampled_visibility_and_greedy_agrees(seed):
    P = random_star_polygon(_n(seed), seed=seed)
    s, t = 0, len(P) // 2
    w = vertex_window_intervals(P, s, t)
    ref, length = _sampled_windows(P, w.path)
    assert w.path_length == pytest.approx(length)
    mine = {int(v): (a, b) for v, a, b in zip(w.landmarks, w.start, w.end)}
    for v, runs in ref.items():
        assert len(runs) <= 1, f"vertex {v} sees {len(runs)} stretches (Lemma B.3 says one)"
        if runs:
            assert v in mine, f"vertex {v} sees {runs} but has no window"
            assert mine[v] == pytest.approx(runs[0], abs=1e-7)
        else:
            assert v not in mine, f"vertex {v} has window {mine.get(v)} but sees nothing"
    windows = [(v, a, b) for v, runs in ref.items() for a, b in runs]
    for k in (1, 2, 3):
        fast = polygon_vertex_greedy(P, s, t, k)
        slow = KDisjointPaths.from_windows(windows, k).solve("greedy")
        assert fast.status == slow.status
        assert fast.objective == slow.objective


def test_a_triangulation_keeps_three_vertices_in_view():
    """Lemma B.1 in practice: with k <= 3 the uniform problem is feasible on these polygons."""
    for seed in range(5):
        P = random_star_polygon(60, seed=seed)
        r = polygon_vertex_greedy(P, 0, 30, k=3)
        assert r.status.name == "OPTIMAL" and r.verdict.feasible


def test_bad_polygons_and_vertices_are_refused():
    P = random_star_polygon(10, seed=0)
    with pytest.raises(ValueError, match="not simple"):
        vertex_window_intervals([(0, 0), (2, 2), (2, 0), (0, 2)], 0, 2)
    with pytest.raises(ValueError, match="no holes"):
        vertex_window_intervals(shapely.box(0, 0, 4, 4).difference(shapely.box(1, 1, 2, 2)), 0, 2)
    with pytest.raises(ValueError, match="t = 10"):
        vertex_window_intervals(P, 0, 10)
    with pytest.raises(ValueError, match="s = True"):
        vertex_window_intervals(P, True, 3)
    with pytest.raises(ValueError, match="must differ"):
        vertex_window_intervals(P, 2, 2)
    with pytest.raises(ValueError, match="repeats"):
        vertex_window_intervals([(0, 0), (1, 0), (1, 0), (0, 1)], 0, 2)
