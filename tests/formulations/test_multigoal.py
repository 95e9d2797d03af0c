"""MultiGoalTour: compilation to TourProblem, independent verification on the true geometry, bad
input, unreachable goals, and every SOM method against the exact optimum."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import formulations as F
from formulations.geometry.polygon_map import PolygonMap
from formulations.app.serialize import model_from_json, model_to_json
from solvers import Status, solve
from solvers.errors import VerificationError
from solvers.registry import backends_for
from solvers.forms import TourProblem
from tests.conftest import QUICK

SOMS = ["som", "som-modified", "coadaptive", "coadaptive-modified", "som-inspection"]


def rooms_map():
    return PolygonMap.rectangle(12, 8, holes=[[(3, 0.8), (4, 0.8), (4, 6), (3, 6)],
                                             [(7, 2), (8, 2), (8, 7.2), (7, 7.2)],
                                             [(9.5, 3), (11, 3.5), (10, 4.5)]])


def brute_force_optimum(D: np.ndarray) -> float:
    n = len(D)
    best = np.inf
    for perm in itertools.permutations(range(1, n)):
        o = (0,) + perm
        best = min(best, sum(D[o[k], o[(k + 1) % n]] for k in range(n)))
    return best


@pytest.fixture(scope="module")
def small():
    m = rooms_map()
    return F.MultiGoalTour(m, m.random_free_points(7, seed=11))


def has_backend(name: str) -> bool:
    return any(b.name == name and b.installed for b in backends_for(TourProblem))


def test_compiles_to_geodesic_tour_problem(small):
    ir, decode = small.compile(TourProblem)
    assert isinstance(ir, TourProblem) and ir.n == 7 and ir.is_symmetric
    # geodesic distances are at least the Euclidean ones, strictly more across a wall
    E = np.linalg.norm(small.goals[:, None] - small.goals[None], axis=2)
    assert (ir.distances >= E - 1e-12).all() and (ir.distances > E + 1e-6).any()
    sol = decode(list(range(7)))
    v = small.verify(sol)
    assert v.feasible and np.isclose(v.objective, ir.length(list(range(7))))


@pytest.mark.skipif(not has_backend("highs-bc"), reason="the 'highs-bc' tour back-end is not available")
def test_exact_optimum_matches_brute_force(small):
    r = solve(small, "highs-bc", time_limit=60)
    assert r.status is Status.OPTIMAL
    assert np.isclose(r.objective, brute_force_optimum(small.distances))
    assert small.map.polyline_free(r.solution.polyline)


@pytest.mark.parametrize("method", SOMS)
def test_som_tours_verify_and_never_beat_optimum(small, method):
    opt = brute_force_optimum(small.distances)
    r = solve(small, method, seed=3)
    assert r.status is Status.FEASIBLE and r.verdict.feasible
    assert r.objective >= opt - 1e-9
    assert r.objective <= 1.5 * opt  # a sanity bound: the SOMs are far better than random tours here


@pytest.mark.parametrize("method", SOMS)
def test_same_seed_same_tour(small, method):
    a, b = solve(small, method, seed=5), solve(small, method, seed=5)
    assert a.solution.order == b.solution.order and a.objective == b.objective


def test_start_rotates_the_tour():
    m = rooms_map()
    p = F.MultiGoalTour(m, m.random_free_points(5, seed=2), start=3)
    r = solve(p, "som-modified", seed=0)
    assert r.solution.order[0] == 3
    assert np.allclose(r.solution.polyline[0], p.goals[3])


def test_euclidean_case_is_empty_map():
    rng = np.random.default_rng(0)
    p = F.MultiGoalTour(None, rng.uniform(0, 10, (8, 2)))
    opt = brute_force_optimum(p.distances)
    for method in SOMS:
        r = solve(p, method, seed=1)
        assert r.objective >= opt - 1e-9 and r.objective <= 1.2 * opt


def test_verify_rejects_broken_solutions(small):
    good = small.solution_from_order(list(range(7)))
    assert small.verify(good).feasible
    # straight segments between the goals cross the walls
    straight = F.MultiGoalTourSolution(good.order, np.vstack([small.goals[good.order], small.goals[good.order[:1]]]),
                                       small.goals, small.map)
    v = small.verify(straight)
    assert not v.feasible and "free space" in v.violations[0]
    missing = F.MultiGoalTourSolution(good.order[:-1], good.polyline, small.goals, small.map)
    assert "permutation" in small.verify(missing).violations[0]
    skipped = good.polyline[~np.all(np.isclose(good.polyline, small.goals[good.order[3]]), axis=1)]
    assert not small.verify(F.MultiGoalTourSolution(good.order, skipped, small.goals, small.map)).feasible
    open_line = F.MultiGoalTourSolution(good.order, good.polyline[:-1], small.goals, small.map)
    assert "closed" in small.verify(open_line).violations[0]


def test_unreachable_goal_is_infeasible_naming_the_goal():
    m = PolygonMap.rectangle(10, 10, holes=[[(-1, 4), (11, 4), (11, 6), (-1, 6)]])
    p = F.MultiGoalTour(m, [(1, 1), (9, 1), (5, 8), (2, 2)])
    for method in SOMS + ["highs-bc", "lkh", "highs"]:
        r = solve(p, method, seed=0)
        assert r.status is Status.INFEASIBLE and "goal 2" in r.message, method
        assert p.verify_certificate(r.certificate).feasible
    with pytest.raises(ValueError, match="goal 2"):
        p.compile(TourProblem)


@pytest.mark.parametrize("goals,start,match", [
    ([(1, 1)], None, "at least 2 goals"),
    ([(1, 1), (3.5, 3)], None, r"goals\[1\] .* inside an obstacle"),
    ([(1, 1), (13, 3)], None, r"goals\[1\] .* outside the map"),
    ([(1, 1), (2, 2), (1, 1)], None, r"goals\[0\] and goals\[2\] are the same"),
    ([(1, 1), (float("nan"), 2)], None, "not finite"),
    ([(1, 1), (2, 2)], 2, "start = 2"),
    ([(1, 1, 1), (2, 2, 2)], None, r"shape \(n, 2\)"),
])
def test_bad_input(goals, start, match):
    with pytest.raises(ValueError, match=match):
        F.MultiGoalTour(rooms_map(), goals, start=start)


def test_bad_map_type():
    with pytest.raises(TypeError, match="map must be a PolygonMap"):
        F.MultiGoalTour([(0, 0), (1, 0), (0, 1)], [(0.1, 0.1), (0.2, 0.2)])


def test_unknown_som_option(small):
    with pytest.raises(TypeError, match="unknown option"):
        solve(small, "som", seed=0, bogus=1)


def test_json_round_trip(small):
    p2 = model_from_json(model_to_json(small))
    assert np.array_equal(p2.goals, small.goals) and np.allclose(p2.distances, small.distances)


def test_time_limit_is_honoured():
    m = rooms_map()
    p = F.MultiGoalTour(m, m.random_free_points(30, seed=1))
    r = solve(p, "som", seed=0, time_limit=0.05)
    assert r.status is Status.FEASIBLE and "time limit" in r.message


def test_potholes_soms_against_exact(shared_instances):
    if not has_backend("highs-bc"):
        pytest.skip("the 'highs-bc' tour back-end is not available")
    m = PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")
    p = F.MultiGoalTour(m, m.random_free_points(10 if QUICK else 17, seed=4))
    opt = solve(p, "highs-bc", time_limit=60)
    assert opt.status is Status.OPTIMAL
    for method in SOMS:
        r = solve(p, method, seed=0)
        assert r.verdict.feasible and r.objective >= opt.objective - 1e-9


@pytest.mark.parametrize("method", ["mtz", "2opt", "oropt", "lkh", "ortools"])
def test_tour_backends_through_the_model(small, method):
    if not has_backend(method):
        pytest.skip(f"the {method!r} tour back-end is not available")
    opt = brute_force_optimum(small.distances)
    r = solve(small, method, seed=0, time_limit=2)
    assert r.verdict.feasible and r.objective >= opt - 1e-6
    if method == "mtz":
        assert r.status is Status.OPTIMAL and np.isclose(r.objective, opt)


@pytest.mark.parametrize("method", ["highs", "scipy"])
def test_mtz_milp_on_generic_lp_backends(method):
    from solvers import LinearProgram

    m = rooms_map()
    p = F.MultiGoalTour(m, m.random_free_points(6, seed=12))
    lp, decode = p.compile(LinearProgram)
    assert isinstance(lp, LinearProgram)
    r = solve(lp, method, time_limit=30)
    assert r.status is Status.OPTIMAL
    sol = decode(r.solution)
    v = p.verify(sol)
    assert v.feasible and np.isclose(v.objective, brute_force_optimum(p.distances))


def test_polish_never_lengthens(small):
    a = solve(small, "coadaptive-modified", seed=1)
    b = solve(small, "coadaptive-modified", seed=1, polish=True)
    assert b.verdict.feasible and b.objective <= a.objective + 1e-9 and "polished" in b.message
