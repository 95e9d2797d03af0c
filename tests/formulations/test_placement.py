"""RobustLandmarkPlacement: greedy (lazy and plain) verifies and is never better than the exact
search, the exact search is checked by brute force, verify() catches a set that fails with k missing,
baselines, bad input, infeasible bounds, serialisation and plotting."""

import itertools

import numpy as np
import pytest
from shapely.geometry import box

import formulations as F
from formulations.landmark_placement import robust_subsets
from formulations.uncertainty import DifferentialDrive, HolonomicDrive, Trajectory, monte_carlo
from solvers import Status, solve


def small_model(k=0, seed=0, n=9, epsilon=0.05, drive=None):
    rng = np.random.default_rng(seed)
    goals = rng.uniform(1, 7, (3, 2))
    tr = Trajectory.from_waypoints(goals, drive or DifferentialDrive(), speed=0.5)
    V = rng.uniform(0, 8, (n, 2))
    return F.RobustLandmarkPlacement(tr, V, epsilon=epsilon, k=k)


def brute_force(model):
    n = model.num_candidates
    for s in range(0, n + 1):
        for c in itertools.combinations(range(n), s):
            if model.verify(c).feasible:
                return s
    return None


@pytest.mark.parametrize("k, seed", [(0, 0), (0, 1), (1, 3)])
def test_greedy_verifies_and_exact_is_optimal(k, seed):
    m = small_model(k, seed)
    ex = solve(m, "exact")
    if ex.status is Status.INFEASIBLE:
        pytest.skip("random instance infeasible")
    assert ex.status is Status.OPTIMAL
    assert ex.objective == brute_force(m)
    for lazy in (True, False):
        g = solve(m, "greedy", lazy=lazy)
        assert g.status is Status.FEASIBLE and g.verdict.feasible
        assert g.objective >= ex.objective
        assert g.bound <= ex.objective  # Wolsey's lower bound (k + 1 at least)


def test_lazy_greedy_needs_fewer_evaluations():
    m = small_model(0, 5, n=30, epsilon=0.03)
    lazy = solve(m, "greedy", lazy=True, batch=1)
    plain = solve(m, "greedy", lazy=False)
    assert lazy.verdict.feasible and plain.verdict.feasible
    assert lazy.raw["objective_evaluations"] < plain.raw["objective_evaluations"]


def test_verify_checks_every_missing_subset():
    m = small_model(1, 2)
    g = solve(m, "greedy")
    A = g.solution.chosen
    assert m.verify(A).feasible
    # the k = 0 model's set is generally not robust; build a set that fails once one landmark is missing
    m0 = F.RobustLandmarkPlacement(m.trajectory, m.candidates, m.epsilon, 0)
    a0 = solve(m0, "exact")
    if a0.objective < g.objective:
        v = m.verify(a0.solution.chosen)
        assert not v.feasible and "missing" in v.violations[0]
    assert len(robust_subsets(A, 1)) == len(A) + 1


def test_holonomic_robot_and_time_varying_bound():
    m = small_model(0, 1, n=16, drive=HolonomicDrive())
    eps = np.full(m.trajectory.num_steps, 0.06)
    eps[: len(eps) // 2] = 0.045
    m2 = F.RobustLandmarkPlacement(m.trajectory, m.candidates, eps, 0)
    g = solve(m2, "greedy")
    assert g.status is Status.FEASIBLE and g.verdict.feasible
    assert (m2.traces([g.solution.chosen])[:, 0] <= eps + 1e-9).all()


def test_infeasible_bound_names_the_worst_time_step():
    m = small_model(0, 0, epsilon=1e-4)
    for meth in ("greedy", "exact"):
        r = solve(m, meth)
        assert r.status is Status.INFEASIBLE
        assert "time step" in r.message and "time_step" in r.certificate
    assert m.verify_certificate(m.infeasibility_certificate()).feasible


def test_baselines_same_size():
    m = small_model(0, 1, n=20)
    g = solve(m, "greedy")
    for meth in ("random", "grid"):
        r = m.solve(meth, size=len(g.solution.chosen), seed=1)
        assert r.status in (Status.FEASIBLE, Status.NO_SOLUTION)
        assert len(r.solution.chosen) == len(g.solution.chosen)
        if r.status is Status.FEASIBLE:
            assert r.verdict.feasible
    a = m.solve("random", size=3, seed=7).solution.chosen
    b = m.solve("random", size=3, seed=7).solution.chosen
    assert a == b


def test_bad_input():
    m = small_model()
    tr, V = m.trajectory, m.candidates
    with pytest.raises(ValueError, match="epsilon"):
        F.RobustLandmarkPlacement(tr, V, epsilon=0.0)
    with pytest.raises(ValueError, match="epsilon"):
        F.RobustLandmarkPlacement(tr, V, epsilon=-1)
    with pytest.raises(ValueError, match="k = -1"):
        F.RobustLandmarkPlacement(tr, V, k=-1)
    with pytest.raises(ValueError, match="k = 9"):
        F.RobustLandmarkPlacement(tr, V, k=9)
    with pytest.raises(ValueError, match="positive definite"):
        F.RobustLandmarkPlacement(tr, V, state_weight=-np.eye(3))
    with pytest.raises(ValueError, match="positive definite"):
        F.RobustLandmarkPlacement(tr, V, input_weight=np.diag([1.0, 0.0]))
    with pytest.raises(ValueError, match="inside an obstacle"):
        F.RobustLandmarkPlacement(tr, np.array([[4.0, 4.0], [0.0, 0.0]]), obstacles=[box(3, 3, 5, 5)],
                                  mounting="wall")
    with pytest.raises(ValueError, match="candidates"):
        F.RobustLandmarkPlacement(tr, np.zeros((0, 2)))
    with pytest.raises(ValueError, match="mounting"):
        F.RobustLandmarkPlacement(tr, V, mounting="floor")
    with pytest.raises(TypeError):
        F.RobustLandmarkPlacement(tr, V, k=1.5)


def test_wall_landmarks_on_obstacle_boundary_are_allowed_and_occluded():
    s = F.surveillance_scene(0, spacing=2.0)
    assert s.mounting == "wall" and s.observable.any()
    r = solve(s, "greedy")
    assert r.verdict.feasible
    mc = monte_carlo(s.system, r.solution.chosen, runs=100, seed=0, obstacles=s.obstacles)
    assert np.isfinite(mc.traces).all()


def test_json_round_trip_and_plot():
    from formulations.app.serialize import model_from_json, model_to_json

    m = small_model(1, 2)
    q = model_from_json(model_to_json(m))
    assert np.allclose(q.traces([[0, 1]]), m.traces([[0, 1]]))
    g = solve(m, "greedy")
    ax = g.solution.plot(highlight=g.solution.chosen[:1])
    assert ax.get_title().endswith("landmarks")


def test_time_limit_is_a_status_and_methods_are_listed():
    m = small_model(1, 3)
    assert {"greedy", "exact", "random", "grid"} <= set(m.methods())
    r = solve(m, "exact", time_limit=1e-6)
    assert r.status in (Status.NO_SOLUTION, Status.OPTIMAL)
    if r.status is Status.NO_SOLUTION:
        assert r.bound is not None and r.bound >= m.k + 1
    g = solve(m, "greedy", time_limit=1e-9)
    assert g.status in (Status.NO_SOLUTION, Status.FEASIBLE)
