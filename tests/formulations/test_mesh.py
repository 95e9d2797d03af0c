"""Triangular meshes, convex cover sets and visibility polygons (formulations.geometry.mesh)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from formulations.geometry.polygon_map import PolygonMap
from formulations.geometry.mesh import convex_cover_set, covered_region, triangulate, visibility_polygon

ROOMS = PolygonMap.rectangle(12, 8, holes=[[(3, 0), (3.5, 0), (3.5, 5), (3, 5)],
                                           [(7, 3), (7.5, 3), (7.5, 8), (7, 8)],
                                           [(9, 1), (10, 1), (10, 2), (9, 2)]])


def _potholes(shared_instances):
    return PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")


@pytest.mark.parametrize("max_edge", [None, 3.0, 1.0])
def test_mesh_partitions_free_space(max_edge):
    mesh = triangulate(ROOMS, max_edge)
    assert mesh.areas.min() > 0
    assert math.isclose(mesh.areas.sum(), ROOMS.area, rel_tol=1e-12)
    # triangles do not overlap: their union has the map's area too
    assert math.isclose(shapely.union_all(mesh.polygons()).area, ROOMS.area, rel_tol=1e-9)
    if max_edge is not None:
        assert mesh.longest_edges.max() <= max_edge + 1e-12
    # adjacency is symmetric and every triangle has a neighbour in a connected map
    assert (mesh.adjacency != mesh.adjacency.T).nnz == 0
    assert np.diff(mesh.adjacency.indptr).min() >= 1
    pts = ROOMS.random_free_points(50, seed=3)
    loc = mesh.locate(pts)
    assert (loc >= 0).all()
    assert all(mesh.polygon(t).buffer(1e-9).covers(shapely.Point(p)) for t, p in zip(loc, pts))
    assert mesh.locate([(-1, -1)]).tolist() == [-1]


@pytest.mark.parametrize("d", [math.inf, 4.0, 2.0])
def test_convex_cover_set_properties(d):
    mesh = triangulate(ROOMS, None if d == math.inf else d)
    cover = convex_cover_set(mesh, d)
    free = ROOMS.free_space.buffer(1e-7)
    for poly, members in zip(cover.polygons, cover.members):
        assert abs(poly.convex_hull.area - poly.area) < 1e-9
        assert free.covers(poly)
        hull = np.asarray(poly.exterior.coords)
        assert np.sqrt(((hull[:, None] - hull[None]) ** 2).sum(-1)).max() <= d + 1e-9
        assert math.isclose(mesh.areas[members].sum(), poly.area, rel_tol=1e-9)
    assert all(len(c) >= 1 for c in cover.covering)
    assert math.isclose(shapely.union_all(list(cover.polygons)).area, ROOMS.area, rel_tol=1e-9)


def test_convex_cover_set_errors():
    mesh = triangulate(ROOMS)
    with pytest.raises(ValueError, match="max_edge <= 1"):
        convex_cover_set(mesh, 1.0)
    with pytest.raises(ValueError, match="diameter"):
        convex_cover_set(mesh, -1.0)
    with pytest.raises(ValueError, match="max_edge"):
        triangulate(ROOMS, 0.0)
    with pytest.raises(ValueError, match="PolygonMap"):
        triangulate("map")
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="radius"):
            visibility_polygon(ROOMS, (1.0, 1.0), bad)


@pytest.mark.parametrize("radius", [math.inf, 3.0])
def test_visibility_polygon_agrees_with_segment_tests(radius):
    rng = np.random.default_rng(5)
    viewers = ROOMS.random_free_points(6, seed=11)
    viewers = np.vstack([viewers, ROOMS.vertices[[4, 9]]])   # two viewpoints on obstacle corners
    for p in viewers:
        vis = visibility_polygon(ROOMS, p, radius)
        assert vis.area > 0
        q = ROOMS.random_free_points(400, seed=int(rng.integers(1 << 30)))
        inside = shapely.contains_xy(vis.buffer(1e-6), q[:, 0], q[:, 1])
        truth = ROOMS.segment_free(np.repeat(p[None], len(q), 0), q) & (np.linalg.norm(q - p, axis=1) <= radius)
        # points within 1e-3 of the region's boundary may go either way (sampling the boundary)
        far = shapely.distance(vis.boundary, shapely.points(q)) > 1e-3
        assert (inside[far] == truth[far]).all()


def test_visibility_in_convex_map_and_coverage():
    box = PolygonMap.rectangle(4, 3)
    assert math.isclose(visibility_polygon(box, (1, 1)).area, 12.0, rel_tol=1e-9)
    disk = visibility_polygon(box, (2, 1.5), 1.0)
    assert math.pi * 0.999 < disk.area <= math.pi
    assert visibility_polygon(box, (9, 9)).is_empty
    full = covered_region(ROOMS, [(1, 6), (5, 1), (10, 6), (11, 0.5)])
    assert math.isclose(full.area, ROOMS.area, rel_tol=1e-9)
    partial = covered_region(ROOMS, [(1, 6)])
    assert partial.area < 0.5 * ROOMS.area


def test_potholes_cover_set(shared_instances):
    m = _potholes(shared_instances)
    cover = convex_cover_set(triangulate(m), math.inf)
    # A4 Table 5 reports 75 convex polygons for potholes (a convex partition); ours is a greedy
    # cover by unions of Delaunay triangles, so only the order of magnitude is comparable
    assert 40 <= len(cover) <= 150
    assert math.isclose(shapely.union_all(list(cover.polygons)).area, m.area, rel_tol=1e-9)
