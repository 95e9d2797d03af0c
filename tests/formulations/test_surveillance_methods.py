"""SurveillanceTour: bad input, verify(), the methods, the exact Pareto front against brute force,
heuristics never better than the exact optimum, the replay simulation."""

from __future__ import annotations

import itertools
import pickle

import numpy as np
import pytest

from formulations.geometry import PolygonMap
from formulations.surveillance import (NoiseModel, SurveillanceRoute, SurveillanceTour, a7_square, a8_park_analogue,
                                       a8_rectangle, closed_path_limit, pareto_front, replay)
from formulations.surveillance.covariance import apply_transfer, localisation_error
from formulations.surveillance.exact import dominated, stage_transfers
from solvers import Status


def random_problem(seed, n=4, k=6, radius=6.0, power=2):
    rng = np.random.default_rng(seed)
    goals = rng.uniform(0, 60, (n, 2))
    return SurveillanceTour(goals, 0, radius, k, noise=NoiseModel(0.1, 0.1, 20.0, power))


# ---- bad input ----------------------------------------------------------------------------------
BOX = PolygonMap.rectangle(20, 20, holes=[[(8, 8), (12, 8), (12, 12), (8, 12)]])
SPLIT = PolygonMap.rectangle(20, 20, holes=[[(9, -1), (11, -1), (11, 21), (9, 21)]])


@pytest.mark.parametrize("kw, exc, msg", [
    (dict(goals=[(0, 0)]), ValueError, "at least 2 goals"),
    (dict(goals=[(0, 0), (np.nan, 1)]), ValueError, "goals"),
    (dict(goals=[(0, 0), (0, 0)]), ValueError, "coincide"),
    (dict(perimeter_radius=0.0), ValueError, "perimeter_radius"),
    (dict(perimeter_radius=float("inf")), ValueError, "perimeter_radius"),
    (dict(start=5), ValueError, "start"),
    (dict(waypoints_per_goal=0), ValueError, "waypoints_per_goal"),
    (dict(noise="loud"), TypeError, "noise"),
    (dict(criterion="fast"), ValueError, "criterion"),
    (dict(length_budget=-3.0), ValueError, "length_budget"),
    (dict(map=BOX, goals=[(2, 2), (10, 10)]), ValueError, "goals\\[1\\].*free space"),
    (dict(map=SPLIT, goals=[(2, 2), (18, 2)]), ValueError, "cannot be reached"),
    (dict(map=BOX, goals=[(2, 2), (18, 18)], perimeter_radius=30.0), ValueError, "no waypoint inside the map"),
])
def test_bad_input(kw, exc, msg):
    args = dict(goals=[(2, 2), (18, 2), (18, 18)], start=0, perimeter_radius=3.0)
    args.update(kw)
    with pytest.raises(exc, match=msg):
        SurveillanceTour(**args)


# ---- verify -------------------------------------------------------------------------------------
def test_verify_recomputes_and_rejects_broken_routes():
    p = a7_square(waypoints_per_goal=8)
    r = p.solve("simple")
    assert r.status is Status.FEASIBLE and r.verdict.feasible
    assert r.solution.length == pytest.approx(200.0) and r.objective == pytest.approx(r.solution.e_max)
    good = r.solution
    broken = SurveillanceRoute(good.polyline[:-1], good.visits.copy())          # not closed
    assert not p.verify(broken).feasible
    v = good.visits.copy()
    v[1] = 0                                                                       # goal 1 not at vertex 0
    assert "goal 1" in " ".join(p.verify(SurveillanceRoute(good.polyline, v)).violations)
    tight = SurveillanceTour(p.goals, 0, 19.0, 8, noise=p.noise, length_budget=150.0)
    assert "length_budget" in " ".join(tight.verify(SurveillanceRoute(good.polyline, good.visits)).violations)
    q = a8_park_analogue(waypoints_per_goal=8)
    straight = SurveillanceRoute(np.vstack([q.goals, q.goals[:1]]), np.r_[len(q.goals), 1:len(q.goals)])
    assert "free space" in " ".join(q.verify(straight).violations)
    assert pickle.loads(pickle.dumps(p)).n == 4


def test_simple_is_the_tsp_and_single_perim_makes_right_angles():
    p = random_problem(1, n=6)
    r = p.solve("simple")
    best = min(sum(np.linalg.norm(p.goals[list(o)] - p.goals[list(o[1:]) + [o[0]]], axis=1))
               for o in ([0] + list(q) for q in itertools.permutations(range(1, 6))))
    assert r.solution.length == pytest.approx(best)
    s = p.solve("single-perim", seed=3).solution
    order = r.metrics["order"]
    for prev, g in zip(order, order[1:] + order[:1]):
        w = s.waypoints[g]
        if np.isfinite(w).all():
            assert np.dot(p.goals[prev] - w, p.goals[g] - w) == pytest.approx(0.0, abs=1e-7)
            assert np.hypot(*(w - p.goals[g])) == pytest.approx(6.0)
    assert p.solve("single-perim", seed=3).objective == p.solve("single-perim", seed=3).objective


# ---- the exact front ----------------------------------------------------------------------------
def brute_front(p, order, direct=False):
    L, E = np.zeros(1), np.zeros(1)
    A = np.zeros((1, 2, 2))
    for prev, g in zip(order, list(order[1:]) + [order[0]]):
        Phi, Q, ell, _ = stage_transfers(p, prev, g, direct)
        A = apply_transfer(A[:, None], Phi[None], Q[None]).reshape(-1, 2, 2)
        E = np.maximum(E[:, None], localisation_error(A).reshape(len(L), -1)).ravel()
        L = (L[:, None] + ell[None]).ravel()
    d = dominated(L, E)
    o = np.argsort(L[~d])
    return L[~d][o], E[~d][o]


@pytest.mark.parametrize("seed", range(4))
def test_fixed_order_front_equals_brute_force(seed):
    p = random_problem(seed, n=4, k=7)
    order = [0, 2, 1, 3]
    f = pareto_front(p, order=order)
    L, E = brute_front(p, order)
    assert np.allclose(f.lengths, L) and np.allclose(f.errors, E)
    fd = pareto_front(p, order=order, direct=True)
    Ld, Ed = brute_front(p, order, direct=True)
    assert np.allclose(fd.lengths, Ld) and np.allclose(fd.errors, Ed)


def test_all_orders_front_merges_the_order_fronts_and_routes_verify():
    p = random_problem(7, n=4, k=6)
    f = pareto_front(p)
    pts = [brute_front(p, [0] + list(q)) for q in itertools.permutations(range(1, 4))]
    L, E = np.concatenate([x[0] for x in pts]), np.concatenate([x[1] for x in pts])
    d = dominated(L, E)
    o = np.argsort(L[~d])
    assert np.allclose(f.lengths, L[~d][o]) and np.allclose(f.errors, E[~d][o])
    for k in range(len(f)):
        route = p.route(f.orders[k], f.choices[k])
        v = p.verify(route)
        assert v.feasible and route.length == pytest.approx(f.lengths[k]) and route.e_max == pytest.approx(f.errors[k])


def test_exact_with_a_budget_is_the_front_reading():
    p = random_problem(2, n=5, k=6)
    f = pareto_front(p)
    budget = float(np.median(f.lengths))
    q = SurveillanceTour(p.goals, 0, 6.0, 6, noise=p.noise, length_budget=budget)
    r = q.solve("exact")
    assert r.status is Status.OPTIMAL and r.verdict.feasible
    assert r.objective == pytest.approx(f.best_error_within(budget))
    assert r.solution.length <= budget * (1 + 1e-9)
    tiny = SurveillanceTour(p.goals, 0, 6.0, 6, noise=p.noise, length_budget=1.0)
    assert tiny.solve("exact").status is Status.INFEASIBLE


@pytest.mark.parametrize("seed", range(3))
def test_heuristics_in_the_route_class_are_never_better_than_exact(seed):
    p = random_problem(10 + seed, n=5, k=8)
    ex = p.solve("exact")
    f = ex.raw
    for name, opts in [("single-perim", dict(snap=True)), ("dadapt-perim", dict(perimeter_points="selected"))]:
        r = p.solve(name, seed=seed, **opts)
        assert r.verdict.feasible
        assert r.objective >= ex.objective - 1e-9
        assert f.excess(r.solution.length, r.solution.e_max) >= -1e-9


def test_dadapt_is_seeded_and_verifies_in_plane_and_map():
    p = a7_square(waypoints_per_goal=16)
    for name in ("dadapt-ring", "dadapt-perim"):
        a, b = p.solve(name, seed=4), p.solve(name, seed=4)
        assert a.verdict.feasible and a.objective == b.objective
        assert a.solution.e_max < p.solve("simple").solution.e_max     # the uncertainty goes down
    q = a8_park_analogue(waypoints_per_goal=8)
    r = q.solve("dadapt-perim", seed=0, max_epochs=40)
    assert r.verdict.feasible and q.map.polyline_free(r.solution.polyline)
    with pytest.raises(TypeError, match="unknown option"):
        p.solve("dadapt-ring", sigma=3)


def test_local_landmark_model_changes_the_prediction():
    glob, loc = a8_rectangle("global", waypoints_per_goal=8), a8_rectangle("points", waypoints_per_goal=8)
    route = glob.solve("simple").solution
    assert glob.verify(route).feasible and loc.verify(SurveillanceRoute(route.polyline, route.visits)).feasible
    e_glob = glob.verify(route).objective
    e_loc = loc.verify(SurveillanceRoute(route.polyline, route.visits)).objective
    assert e_glob != pytest.approx(e_loc)


# ---- replay --------------------------------------------------------------------------------------
def test_replay_matches_the_covariances_and_the_closed_path_limit():
    p = a7_square(waypoints_per_goal=8)
    r = p.solve("single-perim", seed=0)
    st = replay(p, r.solution, runs=20000, seed=1)
    rms = np.sqrt((st.errors ** 2).mean(axis=0))
    assert np.allclose(rms, np.sqrt(np.trace(r.solution.goal_covariances, axis1=1, axis2=2)), rtol=0.03)
    assert 0 <= st.overall_success <= 1 and st.success_rate.shape == (4,)
    a = replay(p, r.solution, runs=500, seed=5).errors
    assert np.array_equal(a, replay(p, r.solution, runs=500, seed=5).errors)
    lim = closed_path_limit(r.solution.polyline, p.noise)
    many = replay(p, r.solution, runs=20000, loops=30, seed=2)
    assert np.sqrt((many.errors[:, p.start] ** 2).mean()) == pytest.approx(np.sqrt(np.trace(lim.C)), rel=0.03)
    with pytest.raises(ValueError, match="success_radius"):
        replay(p, r.solution, success_radius=0)


def test_a7_square_trade_off_at_the_19_m_perimeter():
    # A7 §V-A: > 2x lower E_max at about +30 % length; lowest E_max 1.94 m at 19 m (the side of 50 m is
    # inferred from that optimum, so only the ratio claims are independent)
    p = a7_square(19.0, 48)
    simple, single = p.solve("simple"), p.solve("single-perim", seed=0)
    assert simple.solution.e_max / single.solution.e_max > 2
    assert 1.25 <= single.solution.length / simple.solution.length <= 1.35
    assert single.solution.e_max == pytest.approx(1.94, abs=0.01)


def test_exact_front_search_stops_at_its_time_limit():
    import time
    p = random_problem(3, n=7, k=12)
    t0 = time.perf_counter()
    f = pareto_front(p, time_limit=1.0)
    assert time.perf_counter() - t0 < 1.0 * 1.1 + 1 + 1.0   # one stage's transfers may finish first
    assert not f.complete or len(f) > 0
