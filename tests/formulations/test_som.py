"""The SOM machinery: convex partition, approximate node-goal paths (va-0, va-1, pa), ring
helpers, and the misprint readings of digest §13."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import formulations as F
from formulations.geometry.polygon_map import PolygonMap
from formulations.geometry.visibility_graph import VisibilityGraph
from formulations.geometry.partition import ApproximatePaths, ConvexPartition
from formulations.som import coadaptive_net, inspection_som, sme
from formulations.som.ring import hull_ring, neighbourhood, order_by_winners, ring_distance
from solvers import Status


def maze():
    return PolygonMap([(0, 0), (12, 0), (12, 8), (6, 8), (6, 6), (0, 6)],
                      holes=[[(2, 1), (3, 1), (3, 5), (2, 5)], [(7, 2), (9, 2), (9, 3), (7, 3)],
                             [(4, 3), (5, 2.5), (5.5, 4)]])


def test_partition_is_convex_and_covers_the_map():
    m = maze()
    cp = ConvexPartition(m)
    polys = cp.cell_polygons()
    assert all(np.isclose(p.area, p.convex_hull.area) for p in polys)
    assert np.isclose(sum(p.area for p in polys), m.area)
    assert np.isclose(shapely.union_all(polys).area, m.area)
    assert cp.n_cells < len(cp.triangles)
    pts = m.random_free_points(200, seed=0)
    cells = cp.locate(pts)
    assert all(polys[c].covers(shapely.Point(p)) for p, c in zip(pts, cells))


def test_potholes_partition_size(shared_instances):
    m = PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")
    # A1 Table 1: N_C = 75 cells for Seidel's partition; ours (merged triangulation) is close
    assert 60 <= ConvexPartition(m).n_cells <= 90


@pytest.fixture(scope="module")
def oracles():
    m = maze()
    goals = m.random_free_points(6, seed=1)
    cp, vg = ConvexPartition(m), VisibilityGraph(m)
    return m, goals, {r: ApproximatePaths(m, goals, r, partition=cp, graph=vg) for r in ("va-0", "va-1", "pa")}


def test_refinements_bound_the_geodesic(oracles):
    m, goals, ap = oracles
    nodes = m.random_free_points(150, seed=2)
    cells = ap["pa"].locate(nodes)
    exact = VisibilityGraph(m).point_paths(np.vstack([goals, nodes])).lengths[:len(goals), len(goals):]
    for g in range(len(goals)):
        d0, d1, dp = (ap[r].node_goal_distance(nodes, cells, g) for r in ("va-0", "va-1", "pa"))
        assert (dp >= exact[g] - 1e-9).all()
        assert (d1 <= d0 + 1e-9).all() and (dp <= d1 + 1e-9).all()
    # full refinement is close to exact on average
    assert np.mean(dp / exact[g]) < 1.05


def test_paths_lie_in_free_space_and_movement_follows_them(oracles):
    m, goals, ap = oracles
    nodes = m.random_free_points(60, seed=3)
    for r, o in ap.items():
        cells = o.locate(nodes)
        for k in range(0, 60, 7):
            path = o.node_goal_path(nodes[k], cells[k], 2)
            assert m.polyline_free(path)
            assert np.isclose(np.linalg.norm(np.diff(path, axis=0), axis=1).sum(),
                              o.node_goal_distance(nodes[k:k + 1], cells[k:k + 1], 2)[0])
        half, hc = o.move_towards(nodes, cells, 2, np.full(60, 0.5))
        assert shapely.distance(m.free_space, shapely.points(half)).max() < 1e-9
        assert (hc >= 0).all()
        full, _ = o.move_towards(nodes, cells, 2, np.ones(60))
        assert np.allclose(full, goals[2])
        # the node moved along its own path, to the point at half its length
        for k in range(0, 60, 5):
            path = o.node_goal_path(nodes[k], cells[k], 2)
            seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
            line = shapely.LineString(path)
            assert line.distance(shapely.Point(half[k])) < 1e-9
            assert np.isclose(line.project(shapely.Point(half[k])), 0.5 * seg.sum())


def test_ring_helpers():
    assert ring_distance(5, 0).tolist() == [0, 1, 2, 2, 1]
    assert neighbourhood([0, 3], 2.0, 3).tolist() == [1.0, 0.0]
    assert order_by_winners([2, 2, 0], [0.5, 0.1, 0.0]) == [2, 1, 0]


def test_hull_ring_lies_on_free_paths():
    m = maze()
    p = F.MultiGoalTour(m, m.random_free_points(9, seed=4))
    nodes = hull_ring(p, 18, np.random.default_rng(0))
    assert len(nodes) == 18
    assert shapely.distance(m.free_space, shapely.points(nodes)).max() < 1e-9


@pytest.mark.parametrize("root", [3, 4])
def test_zhang_bai_hu_learning_rate_both_readings(root):
    """Digest §13.3: mu = 1/cbrt(k) (A1, default) or 1/k^(1/4) (A2/A3); both give valid tours."""
    m = maze()
    p = F.MultiGoalTour(m, m.random_free_points(8, seed=5))
    r = sme(p, variant="modified", seed=2, learning_rate_root=root)
    assert r.status is Status.FEASIBLE and p.verify(r.solution).feasible


def test_learning_rate_readings_differ():
    m = maze()
    p = F.MultiGoalTour(m, m.random_free_points(12, seed=6))
    s3, s4 = [], []
    sme(p, variant="modified", seed=2, learning_rate_root=3, snapshots=s3, max_epochs=3)
    sme(p, variant="modified", seed=2, learning_rate_root=4, snapshots=s4, max_epochs=3)
    assert np.allclose(s3[0][1], s4[0][1])  # epoch 1: mu = 1 in both readings
    assert not np.allclose(s3[1][1], s4[1][1])


@pytest.mark.parametrize("refinement", ["va-0", "va-1", "pa"])
def test_sme_with_every_refinement(refinement):
    m = maze()
    p = F.MultiGoalTour(m, m.random_free_points(8, seed=7))
    r = sme(p, variant="modified", seed=0, refinement=refinement)
    assert p.verify(r.solution).feasible


def test_snapshots_record_the_ring():
    m = maze()
    p = F.MultiGoalTour(m, m.random_free_points(6, seed=8))
    snaps = []
    coadaptive_net(p, variant="modified", seed=0, snapshots=snaps)
    assert snaps and snaps[0][1].shape == (15, 2)
    snaps = []
    inspection_som(p, seed=0, snapshots=snaps)
    assert snaps


def test_bad_variant():
    p = F.MultiGoalTour(None, [(0, 0), (1, 0), (0, 1)])
    with pytest.raises(ValueError, match="variant"):
        sme(p, variant="fancy")
    with pytest.raises(ValueError, match="learning_rate_root"):
        sme(p, learning_rate_root=5)
    with pytest.raises(ValueError, match="refinement"):
        ApproximatePaths(maze(), [(1, 1)], refinement="va-2")
