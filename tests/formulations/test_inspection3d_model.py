"""3D inspection (thesis A5): the model, verify(), the graph SOM and the exact covering tour."""

import pickle

import matplotlib
import numpy as np
import pytest

from formulations.inspection3d import Inspection3D, InspectionPath, city_scene, suite_examples, tetgen_available
from formulations.inspection3d.examples import city_inspection
from solvers import Status, solve
from solvers.forms import CoveringTourProblem

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def problem():
    return city_inspection(size=(10, 10, 4), n_buildings=4, n_objects=5, seed=3, covering_samples=6)


@pytest.fixture(scope="module")
def exact(problem):
    r = solve(problem, "highs-cover", time_limit=120)
    assert r.status is Status.OPTIMAL
    return r


def test_exact_tour_is_verified_and_matches_the_form(problem, exact):
    assert exact.verdict.feasible and exact.solution.seen.all()
    form, decode = problem.compile(CoveringTourProblem)
    raw = solve(form, "highs-cover")
    assert np.isclose(raw.objective, exact.objective)
    # the path visits a node of every group
    visited = set(exact.solution.nodes.tolist())
    assert all(visited & set(g.tolist()) for g in problem.groups())


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_heuristics_verify_and_are_never_better_than_the_optimum(problem, exact, seed):
    for method in ("graph-som", "cover-local"):
        r = solve(problem, method, seed=seed)
        assert r.verdict.feasible
        assert r.objective >= exact.objective - 1e-6


def test_graph_som_records_epochs_and_is_deterministic(problem):
    a = solve(problem, "graph-som", seed=4, epochs=25, record=(5, 20))
    b = solve(problem, "graph-som", seed=4, epochs=25, record=(5, 20))
    assert a.objective == b.objective
    m = a.metrics
    assert len(m["lengths_by_epoch"]) <= 25 and len(m["epoch_seconds"]) == len(m["lengths_by_epoch"])
    assert np.isclose(a.objective, min(m["lengths_by_epoch"]))
    with pytest.raises(TypeError, match="unknown option"):
        solve(problem, "graph-som", bogus=1)


def test_start_is_the_first_point_and_exact_beats_or_ties_the_som():
    p = city_inspection(size=(10, 10, 4), n_buildings=4, n_objects=4, seed=5, covering_samples=5,
                        start=(0.4, 0.4, 0.3))
    r = solve(p, "highs-cover", time_limit=120)
    assert r.status is Status.OPTIMAL
    start = p.roadmap.positions[p.start_node]
    assert np.allclose(r.solution.points[0], start) and np.allclose(r.solution.points[-1], start)
    s = solve(p, "graph-som", seed=0)
    assert s.verdict.feasible and np.allclose(s.solution.points[0], start)
    assert s.objective >= r.objective - 1e-6


def test_verify_rejects_broken_paths(problem, exact):
    pts = exact.solution.points
    v = problem.verify(InspectionPath(pts[:2]))
    assert not v.feasible and any("not closed" in x for x in v.violations)
    through = InspectionPath(np.array([[0.3, 0.3, 0.3], [9.7, 9.7, 0.3], [0.3, 0.3, 0.3]]))
    v = problem.verify(through)
    assert not v.feasible and any("cross the mesh" in x for x in v.violations)
    idle = InspectionPath(np.array([[0.3, 0.3, 3.7]]))
    v = problem.verify(idle)
    assert not v.feasible and any("not seen" in x for x in v.violations)
    assert not idle.seen.all()
    building = problem.scene.triangle_points[problem.scene.objects[0]].mean(0) - 0.1 * problem.scene.normals[problem.scene.objects[0]]
    v = problem.verify(InspectionPath(np.array([building])))
    assert not v.feasible and any("inside an obstacle" in x for x in v.violations)
    assert not problem.verify(InspectionPath(np.array([[np.nan, 0, 0]]))).feasible


def test_verify_uses_geometry_not_the_tables(problem, exact):
    """A point that sees an object by the exact cone test counts even if no covering tetrahedron
    contains it: a path of covering-tetrahedron corners (not roadmap nodes) still verifies as seen."""
    cs = problem.covering
    e = int(cs.members[0][len(cs.members[0]) // 2])
    corner_mix = 0.7 * problem.mesh.corners[e] + 0.3 * problem.mesh.centroids[e]
    path = InspectionPath(np.vstack([corner_mix[:2], corner_mix[:1]]))
    problem.verify(path)
    assert path.seen[0]


def test_infeasible_when_no_tetrahedron_sees_an_object():
    s = city_scene(size=(8, 8, 3), n_buildings=2, n_objects=2, seed=0)
    p = Inspection3D(s, visibility_range=1.0, voxel_size=0.5)
    r = solve(p, "highs-cover")
    assert r.status is Status.INFEASIBLE and r.certificate == [0, 1]
    assert solve(p, "graph-som").status is Status.INFEASIBLE


@pytest.mark.parametrize("kwargs, error, message", [
    (dict(visibility_range=float("nan")), ValueError, "visibility_range"),
    (dict(visibility_range="2"), TypeError, "visibility_range"),
    (dict(visibility_range=2.0, start=(1, 1)), ValueError, "start"),
    (dict(visibility_range=2.0, start=(-1, 1, 1)), ValueError, "outside the workspace"),
    (dict(visibility_range=2.0, mesher="delaunay"), ValueError, "mesher"),
    (dict(visibility_range=2.0, mesher="tetgen"), ValueError, "tetgen_max_volume"),
    (dict(visibility_range=2.0, voxel_size=0), ValueError, "voxel_size"),
    (dict(visibility_range=2.0, neighbours=-1), ValueError, "neighbours"),
    (dict(visibility_range=2.0, covering_samples=0), ValueError, "covering_samples"),
])
def test_model_rejects_bad_input(kwargs, error, message):
    s = city_scene(size=(6, 6, 3), n_buildings=1, n_objects=1, seed=0)
    with pytest.raises(error, match=message):
        Inspection3D(s, **kwargs)
    with pytest.raises(TypeError, match="scene"):
        Inspection3D("city", 2.0)


def test_pickle_plot_and_suite(problem, exact):
    q = pickle.loads(pickle.dumps(problem))
    assert q.verify(pickle.loads(pickle.dumps(exact.solution))).feasible
    ax = exact.solution.plot(covering_points={0: problem.roadmap.positions[problem.groups()[0]]})
    assert "length" in ax.get_title() and ax.get_zlabel() == "z [m]"
    names = [n for n, _ in suite_examples(True)]
    assert names and all(isinstance(m, Inspection3D) for _, m in suite_examples(True))
    assert {"graph-som", "highs-cover", "cover-local"} <= set(problem.methods())


def test_tetgen_mesher_end_to_end_when_installed():
    if not tetgen_available():
        pytest.skip("tetgen (optional extra, AGPL) is not installed")
    s = city_scene(size=(10, 10, 4), n_buildings=4, n_objects=5, seed=3)
    p = Inspection3D(s, 3.0, mesher="tetgen", tetgen_max_volume=0.1, covering_samples=6)
    assert min(p.covering.sizes) > 0
    r = solve(p, "highs-cover", time_limit=60)
    assert r.status is Status.OPTIMAL and r.verdict.feasible
    som = solve(p, "graph-som", seed=0)
    assert som.verdict.feasible and som.objective >= r.objective - 1e-6
