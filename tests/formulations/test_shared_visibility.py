"""The goal–vertex visibility computed once (issue 19 item 6, T_init): the path sets that reuse the goal
matrix (``PointPaths.concatenate``) and the graph's vertex paths (``VisibilityGraph.vertex_paths``) hold
the same arrays, to the last bit, as the path set computed from scratch, and the SOMs' oracle built on
the goal matrix answers as one built without it."""

from __future__ import annotations

import numpy as np
import pytest

import formulations as F
from formulations.geometry.partition import ApproximatePaths
from formulations.geometry.polygon_map import PolygonMap
from formulations.geometry.visibility_graph import PointPaths, VisibilityGraph
from formulations.som.ring import oracle_for
from instances import shared_instances_dir

ARRAYS = ("points", "direct", "_e_pn", "to_nodes", "_first", "_last", "lengths", "_use_direct")


def maps():
    out = [("maze", PolygonMap([(0, 0), (12, 0), (12, 8), (6, 8), (6, 6), (0, 6)],
                               holes=[[(2, 1), (3, 1), (3, 5), (2, 5)], [(7, 2), (9, 2), (9, 3), (7, 3)],
                                      [(4, 3), (5, 2.5), (5.5, 4)]])),
           ("rectangle", PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]]))]
    base = shared_instances_dir()
    if base is not None:
        out.append(("potholes", PolygonMap.read(base / "polygon_maps" / "potholes.txt")))
    return out


def same_arrays(a: PointPaths, b: PointPaths) -> None:
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert x.tobytes() == y.tobytes(), f"{name} differs"


@pytest.mark.parametrize("name,m", maps(), ids=[n for n, _ in maps()])
def test_goal_matrix_plus_vertex_paths_equal_the_paths_from_scratch(name, m):
    vg = VisibilityGraph(m)
    goals = m.random_free_points(25, seed=3)
    # a goal on a map vertex (a reflex one and any other) and a repeated goal: ties and zero lengths
    goals = np.vstack([goals, m.vertices[m.reflex_vertices()[:1]], m.vertices[:1], goals[:1]])
    scratch = vg.point_paths(np.vstack([goals, m.vertices]))
    joined = PointPaths.concatenate(vg.point_paths(goals), vg.vertex_paths)
    same_arrays(joined, scratch)
    same_arrays(vg.vertex_paths, vg.point_paths(m.vertices))
    # the shortest paths themselves, through the parts' predecessors
    for i, j in [(0, 1), (3, len(goals) + 5), (len(goals) + 2, 7), (len(goals) - 1, 0)]:
        assert np.array_equal(joined.path(i, j), scratch.path(i, j))


def test_concatenate_refuses_two_graphs():
    m = maps()[1][1]
    with pytest.raises(ValueError, match="different visibility graphs"):
        PointPaths.concatenate(VisibilityGraph(m).point_paths([(1, 1)]), VisibilityGraph(m).point_paths([(9, 9)]))


def test_goal_paths_must_hold_the_goals():
    m = maps()[1][1]
    vg = VisibilityGraph(m)
    with pytest.raises(ValueError, match="goal_paths hold other points"):
        ApproximatePaths(m, [(8, 5)], graph=vg, goal_paths=vg.point_paths([(8, 4)]))
    with pytest.raises(ValueError, match="another visibility graph"):
        ApproximatePaths(m, [(8, 5)], graph=vg, goal_paths=VisibilityGraph(m).point_paths([(8, 5)]))


@pytest.mark.parametrize("name,m", maps(), ids=[n for n, _ in maps()])
def test_som_oracle_on_the_goal_matrix_answers_as_without_it(name, m):
    p = F.MultiGoalTour(m, m.random_free_points(30, seed=8))
    shared = oracle_for(p, "pa").base
    alone = ApproximatePaths(m, p.goals, refinement="pa")  # its own graph, goal paths and vertex paths
    for attr in ("vertex_goal", "goal_goal", "next_vertex", "goal_cell"):
        assert getattr(shared, attr).tobytes() == getattr(alone, attr).tobytes(), attr
    assert shared.goal_goal.tobytes() == p.distances.tobytes()
    nodes = m.random_free_points(40, seed=9)
    cells = shared.locate(nodes)
    for g in (0, 7, 29):
        assert shared.node_goal_distance(nodes, cells, g).tobytes() == alone.node_goal_distance(nodes, cells, g).tobytes()
