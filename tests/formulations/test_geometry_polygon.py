"""PolygonMap validation, visibility and exact shortest paths (checked against networkx on an
independently built visibility graph and against a fine-grid upper bound)."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
import shapely
from shapely.geometry import LineString

from formulations.geometry.polygon_map import PolygonMap
from formulations.geometry.visibility_graph import VisibilityGraph, geodesic_distance_matrix, shortest_path
from tests.conftest import QUICK


def two_walls():
    return PolygonMap.rectangle(10, 10, holes=[[(2, 0.5), (3, 0.5), (3, 7), (2, 7)],
                                              [(6, 3), (7, 3), (7, 9.5), (6, 9.5)],
                                              [(4, 8), (5, 8.5), (4.5, 9)]])


def networkx_lengths(m: PolygonMap, points):
    """All-vertex visibility graph built with shapely only, solved by networkx."""
    pts = np.vstack([m.vertices, points])
    G = nx.Graph()
    for i, j in itertools.combinations(range(len(pts)), 2):
        if m.free_space.covers(LineString([pts[i], pts[j]])):
            G.add_edge(i, j, weight=float(np.linalg.norm(pts[i] - pts[j])))
    off = m.n_vertices
    n = len(points)
    out = np.full((n, n), np.inf)
    for a in range(n):
        dist = nx.single_source_dijkstra_path_length(G, off + a)
        for b in range(n):
            out[a, b] = dist.get(off + b, np.inf)
    return out


def test_shortest_paths_match_networkx():
    m = two_walls()
    pts = m.random_free_points(8 if QUICK else 15, seed=3)
    ours = geodesic_distance_matrix(m, pts)
    ref = networkx_lengths(m, pts)
    np.testing.assert_allclose(ours, ref, rtol=1e-9, atol=1e-9)


def test_shortest_paths_match_networkx_potholes(shared_instances):
    m = PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")
    pts = m.random_free_points(4, seed=0)
    np.testing.assert_allclose(geodesic_distance_matrix(m, pts), networkx_lengths(m, pts), rtol=1e-9)


def grid_path_length(m: PolygonMap, p, q, h: float) -> float:
    """Length of a shortest 16-connected grid path (every edge checked to lie in W): an upper bound."""
    x0, y0, x1, y1 = m.bounds
    xs, ys = np.arange(x0, x1 + 1e-9, h), np.arange(y0, y1 + 1e-9, h)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    cells = np.column_stack([X.ravel(), Y.ravel()])
    nodes = np.vstack([cells, [p, q]])
    free = m.contains(nodes)
    idx = np.flatnonzero(free)
    pos = {tuple(np.round(nodes[k] / h).astype(int)): k for k in idx[:-2]}
    moves = [(1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2)]
    a, b = [], []
    for (i, j), k in pos.items():
        for di, dj in moves:
            k2 = pos.get((i + di, j + dj))
            if k2 is not None:
                a.append(k), b.append(k2)
    # connect p and q to the grid points around them
    for s in (len(nodes) - 2, len(nodes) - 1):
        near = np.flatnonzero(np.linalg.norm(cells - nodes[s], axis=1) < 1.5 * h)
        a += [s] * len(near)
        b += list(near)
    a, b = np.array(a), np.array(b)
    ok = m.segment_free(nodes[a], nodes[b])
    G = nx.Graph()
    G.add_weighted_edges_from(zip(a[ok], b[ok], np.linalg.norm(nodes[a[ok]] - nodes[b[ok]], axis=1)))
    return nx.dijkstra_path_length(G, len(nodes) - 2, len(nodes) - 1)


def test_shortest_path_below_fine_grid_bound():
    m = two_walls()
    p, q = (0.5, 0.3), (9.5, 9.7)
    L, poly = shortest_path(m, p, q)
    grid = grid_path_length(m, np.array(p), np.array(q), 0.25 if QUICK else 0.1)
    assert L <= grid + 1e-9
    assert grid <= L * 1.03  # 16-connected grid paths are within a few percent of the geodesic
    assert m.polyline_free(poly)
    assert np.isclose(np.linalg.norm(np.diff(poly, axis=0), axis=1).sum(), L)


def test_unreachable_points_have_infinite_distance():
    m = PolygonMap.rectangle(10, 10, holes=[[(-1, 4), (11, 4), (11, 6), (-1, 6)]])
    assert m.n_components == 2
    L, path = shortest_path(m, (5, 1), (5, 9))
    assert L == np.inf


def test_empty_map_is_euclidean():
    D = geodesic_distance_matrix(None, [(0, 0), (3, 4), (6, 8)])
    assert D[0, 2] == 10.0


def test_segment_free_agrees_with_shapely():
    m = two_walls()
    rng = np.random.default_rng(0)
    a, b = rng.uniform(0, 10, (300, 2)), rng.uniform(0, 10, (300, 2))
    # include segments along edges and through vertices
    v = m.vertices
    a, b = np.vstack([a, v, v[:5]]), np.vstack([b, np.roll(v, -1, 0), v[5:10]])
    ref = shapely.covers(m.free_space, shapely.linestrings(np.stack([a, b], axis=1)))
    np.testing.assert_array_equal(m.segment_free(a, b), ref)


def test_reflex_vertices():
    m = PolygonMap([(0, 0), (4, 0), (4, 4), (2, 2), (0, 4)], holes=[[(1, 0.5), (2, 0.5), (1.5, 1)]])
    # the border's notch (2, 2) and the three corners of the triangular hole
    assert sorted(map(tuple, m.vertices[m.reflex_vertices()].tolist())) == [(1.0, 0.5), (1.5, 1.0), (2.0, 0.5), (2.0, 2.0)]


@pytest.mark.parametrize("border,holes,match", [
    ([(0, 0), (1, 1), (1, 0), (0, 1)], (), "border is not a simple polygon"),
    ([(0, 0), (1, 0)], (), "border needs at least 3"),
    ([(0, 0), (4, 0), (4, 4), (0, 4)], ([(1, 1), (2, 2), (2, 1), (1, 2)],), r"holes\[0\] is not a simple"),
    ([(0, 0), (4, 0), (4, 4), (0, 4)], ([(5, 5), (6, 5), (6, 6)],), r"holes\[0\] lies outside"),
    ([(0, 0), (4, 0), (4, 4), (0, 4)], ([(-1, -1), (5, -1), (5, 5), (-1, 5)],), "no valid free space"),
    ([(0, 0), (4, 0), (float("nan"), 4)], (), "not finite"),
])
def test_bad_maps(border, holes, match):
    with pytest.raises(ValueError, match=match):
        PolygonMap(border, holes=holes)


def test_overlapping_holes_are_merged():
    m = PolygonMap.rectangle(10, 10, holes=[[(2, 2), (5, 2), (5, 5), (2, 5)], [(4, 4), (7, 4), (7, 7), (4, 7)]])
    assert m.n_holes == 1 and np.isclose(m.area, 100 - 9 - 9 + 1)
    assert not m.contains([(4.5, 4.5)])[0]


def test_round_trip_dict():
    m = two_walls()
    m2 = PolygonMap.from_dict(m.to_dict())
    assert np.array_equal(m2.vertices, m.vertices) and m2.area == m.area


def test_random_free_points_seeded():
    m = two_walls()
    a, b = m.random_free_points(20, seed=5), m.random_free_points(20, seed=5)
    assert np.array_equal(a, b) and m.contains(a).all()


def test_sensing_locations_cover_the_map_at_range():
    from formulations.geometry.partition import sensing_locations

    m = two_walls()
    rho = 2.0
    goals = sensing_locations(m, rho)
    assert m.contains(goals).all()
    # every sample point of W is visible from some goal within rho
    pts = m.random_free_points(150 if QUICK else 600, seed=9)
    d = np.linalg.norm(pts[:, None] - goals[None], axis=2)
    ok = np.zeros(len(pts), dtype=bool)
    for j in range(len(goals)):
        near = np.flatnonzero((d[:, j] <= rho + 1e-9) & ~ok)
        if near.size:
            ok[near] = m.segment_free(pts[near], np.repeat(goals[j][None], near.size, 0))
    assert ok.all()
    assert len(sensing_locations(m, 1.0)) > len(goals) > len(sensing_locations(m, float("inf"))) - 1


def test_potholes_sensing_locations(shared_instances):
    from formulations.geometry.partition import sensing_locations

    m = PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")
    n2 = len(sensing_locations(m, 2.0))
    # the thesis's potholes_2 has 68 goals (A1 Table 2); our placement is of the same order
    assert 50 <= n2 <= 150
