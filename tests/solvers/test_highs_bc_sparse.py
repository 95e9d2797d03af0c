"""The sparse branch-and-cut of ``"highs-bc"`` (issue 19): proven TSPLIB optima, the reported bound and
cut families, a valid bound at the time limit, non-Euclidean and asymmetric matrices against MTZ."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import shortest_path

from instances.tsplib import read_tsplib
from solvers import Status, TourProblem, solve
from solvers.registry import find_backend
from solvers.tours.combs import segment_cuts, tooth_candidates, violated_combs
from tests.conftest import QUICK

FAST = ["eil51", "berlin52", "st70"] + ([] if QUICK else ["eil76", "rd100", "lin105", "ch130"])


@pytest.mark.parametrize("name", FAST)
def test_proven_optimum_is_tsplib_optimum(shared_instances, name):
    inst = read_tsplib(shared_instances / "tsplib" / f"{name}.tsp")
    r = solve(inst.to_tour_problem(), "highs-bc", time_limit=300, seed=0)
    assert r.status is Status.OPTIMAL, r.message
    assert inst.tour_length(r.solution) == inst.known_optimum == r.objective
    assert r.bound == r.objective  # the proof's bound is the length
    fams = r.metrics["cut_families"]
    known = {"subtour", "subtour-segment", "blossom", "blossom-exact", "comb", "comb-shrunk", "tighten", "local"}
    assert fams and all(k in known for k in fams)
    assert r.metrics["bound_kind"] in {"lp-all-edges", "branch-and-cut tree closed"}
    assert "cuts:" in r.message
    # the start is reported: LKH's tour (elkai is installed with the extras), never longer than the result's
    lkh = find_backend("lkh", TourProblem).installed
    assert r.metrics["start"] == ("lkh" if lkh else "local search (no LKH)")
    assert r.metrics["start_length"] >= r.objective


def test_time_limited_big_instance_returns_valid_bound(shared_instances):
    inst = read_tsplib(shared_instances / "tsplib" / "pr1002.tsp")
    r = solve(inst.to_tour_problem(), "highs-bc", time_limit=8.0, seed=0)
    assert r.status is Status.FEASIBLE
    assert r.termination == "time_limit"
    assert inst.tour_length(r.solution) == r.objective >= inst.known_optimum
    assert r.bound is not None and r.bound <= inst.known_optimum


def _graph_metric(n, seed):
    """Shortest-path distances of a random sparse weighted graph: symmetric, not Euclidean."""
    rng = np.random.default_rng(seed)
    W = np.where(rng.random((n, n)) < 0.3, rng.uniform(1, 10, (n, n)), 0.0)
    W = np.triu(W, 1)
    W = W + W.T
    ring = np.arange(n)
    W[ring, np.roll(ring, 1)] = W[np.roll(ring, 1), ring] = 9.5  # connected
    return shortest_path(W, directed=False)


@pytest.mark.parametrize("seed", [0, 1])
def test_non_euclidean_matrix_matches_mtz(seed):
    D = _graph_metric(11, seed)
    bc = solve(TourProblem(D), "highs-bc", seed=0)
    mtz = solve(TourProblem(D), "mtz")
    assert bc.status is Status.OPTIMAL and mtz.status is Status.OPTIMAL
    assert bc.objective == pytest.approx(mtz.objective, rel=1e-9)
    assert bc.bound == pytest.approx(bc.objective)
    assert TourProblem(D).length(bc.solution) == pytest.approx(bc.objective)


def test_asymmetric_matrix_matches_mtz():
    D = np.random.default_rng(3).uniform(1, 20, (9, 9))
    bc = solve(TourProblem(D), "highs-bc", seed=0)
    mtz = solve(TourProblem(D), "mtz")
    assert bc.status is Status.OPTIMAL
    assert bc.objective == pytest.approx(mtz.objective, rel=1e-9)


def test_combs_and_segment_cuts_are_valid_for_tours():
    """Every cut the comb and segment separators return holds for every tour through the points
    (checked on tours of a random instance: their 0/1 edge vectors satisfy each row)."""
    rng = np.random.default_rng(5)
    n = 14
    p = rng.random((n, 2))
    u, v = np.triu_indices(n, 1)
    x = rng.random(u.size) * 0.6
    order = np.arange(n)
    T, val = tooth_candidates(n, u, v, x, order)
    cuts = violated_combs(n, u, v, x, T, val) + segment_cuts(order, u, v, x)
    assert p.shape == (n, 2)
    for _ in range(30):
        t = rng.permutation(n)
        xt = np.zeros(u.size)
        a, b = np.minimum(t, np.roll(t, -1)), np.maximum(t, np.roll(t, -1))
        idx = {(int(i), int(j)): k for k, (i, j) in enumerate(zip(u, v))}
        for i, j in zip(a, b):
            xt[idx[(int(i), int(j))]] = 1
        for sets, rhs in cuts:
            lhs = sum(xt[np.isin(u, s) & np.isin(v, s)].sum() for s in sets)
            assert lhs <= rhs + 1e-9


def test_rounding_noise_asymmetry_is_solved_symmetric_and_matches_mtz():
    """A matrix asymmetric only by 1e-13 (as shortest-path geodesic matrices are) goes the symmetric
    way (no 2n-node transformation); the optimum equals MTZ's on the original matrix."""
    D = _graph_metric(12, 4)
    noise = np.triu(np.random.default_rng(2).random(D.shape) * 1e-13, 1)
    D = D + noise
    bc = solve(TourProblem(D), "highs-bc", seed=0)
    mtz = solve(TourProblem(D), "mtz")
    assert bc.status is Status.OPTIMAL
    assert bc.metrics["edges_total"] == 12 * 11 // 2  # symmetric: n nodes, not 2n
    assert bc.objective == pytest.approx(mtz.objective, rel=1e-9)
    assert bc.bound <= mtz.objective + 1e-9


def test_potholes_geodesic_goals_match_mtz(shared_instances):
    import formulations as F
    from formulations.geometry.polygon_map import PolygonMap

    m = PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")
    p = F.MultiGoalTour(m, m.random_free_points(10, seed=3))
    bc = solve(p, "highs-bc", seed=0)
    mtz = solve(p, "mtz")
    assert bc.status is Status.OPTIMAL and mtz.status is Status.OPTIMAL
    assert bc.objective == pytest.approx(mtz.objective, rel=1e-9)


def _root_lp(n=60, seed=4):
    """A CutLP on a random Euclidean instance after a root cut loop (crossing-form rows included)."""
    from solvers.backends._tour_bc import candidate_pairs, cut_loop
    from solvers.backends._tour_lp import CutLP

    rng = np.random.default_rng(seed)
    p = rng.uniform(0, 1000, (n, 2))
    C = np.rint(np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1)))
    np.fill_diagonal(C, np.inf)
    lp = CutLP(C, candidate_pairs(C, 6, []), [], 1, 0, {})
    state, x, obj = cut_loop(lp, lambda: None, None)
    assert state == "ok"
    return lp, x, obj


def test_pool_activity_on_the_support_equals_the_cut_by_column_product():
    """The pool's activity at x is summed over x's support from the kept set-by-node matrix (not a cut by
    column matrix, whose building held 15.6 GB in a dsj1000 run); it equals
    the full coefficient product at the root, after more columns, and after more cuts joined the pool."""
    from solvers.backends._tour_bc import separate
    from solvers.backends._tour_lp import cut_coefficients

    lp, x, _ = _root_lp(n=90, seed=2)

    def check(x):
        allc, act = lp._pool_activity(x)
        full = cut_coefficients(allc, lp.N, lp.u, lp.v) @ x - np.array([c.rhs for c in allc])
        assert len(allc) == len(lp.pool) > 0 and np.allclose(act, full, atol=1e-9)
        return len(allc)

    first = check(x)
    iu = np.triu_indices(lp.N, 1)
    lp.add_edges(np.column_stack(iu)[::7])  # more columns, at 0 in x and then fractional ones
    x = np.concatenate([x, np.zeros(lp.u.size - x.size)])
    check(x)
    check(np.random.default_rng(0).uniform(0, 1, lp.u.size))
    lp.h.changeColsBounds(3, np.arange(3, dtype=np.int32), np.zeros(3), np.zeros(3))  # a new point, new cuts
    lp.run(None)
    y = lp.x()
    lp.add_cuts(separate(lp, y, None))
    assert check(y) > first


def test_crossing_form_rows_are_the_set_form_rows_on_the_degree_space():
    """Every LP row in its chosen form equals the x(E(S)) form minus its shift at every x with all degrees 2
    (the LP's point and a tour's), and the crossing form is really used."""
    from solvers.backends._tour_lp import cut_coefficients, lp_coefficients

    lp, x, _ = _root_lp()
    assert lp.cuts and any(c.delta.any() for c in lp.cuts) and any((~c.delta).any() for c in lp.cuts)
    order = np.arange(lp.N)
    lp.add_edges(np.column_stack([order, np.roll(order, -1)]))  # the tour's columns, added after the rows
    x = np.concatenate([x, np.zeros(lp.u.size - x.size)])
    A_lp = lp_coefficients(lp.cuts, lp.N, lp.u, lp.v)
    A_set = cut_coefficients(lp.cuts, lp.N, lp.u, lp.v)
    shift = np.array([c.shift for c in lp.cuts])
    tour = np.zeros(lp.u.size)
    tour[lp.col[order, np.roll(order, -1)]] = 1.0
    for point in (x, tour):
        assert np.allclose(A_lp @ point, A_set @ point - shift, atol=1e-7)
    # the columns added later carry the rows' forms in HiGHS too
    lp_rows = lp.h.getLp().a_matrix_
    A_h = sp.csc_matrix((lp_rows.value_, lp_rows.index_, lp_rows.start_), shape=(lp.N + len(lp.cuts), lp.u.size))
    assert np.allclose(A_h[lp.N:] @ tour, A_set @ tour - shift, atol=1e-7)
    assert A_lp.nnz < A_set.nnz


def test_lagrangian_bound_matches_the_lp_when_priced_out():
    """The duals turned back to the x(E(S)) form give reduced costs whose Lagrangian bound is the LP
    optimum when no edge prices out, and never above it."""
    from solvers.backends._tour_bc import cut_loop

    lp, x, obj = _root_lp()
    assert lp.lagrangian_bound() <= obj + 1e-6
    R = lp.full_reduced_costs()
    while lp.price(R):
        state, x, obj = cut_loop(lp, lambda: None, None)
        R = lp.full_reduced_costs()
    assert lp.lagrangian_bound(R) == pytest.approx(obj, abs=1e-6)
    # the LP's own reduced costs (HiGHS's column duals, crossing-form rows) agree with the recomputed ones
    col_dual = np.asarray(lp.h.getSolution().col_dual)
    assert np.allclose(col_dual, R[lp.u, lp.v], atol=1e-6)


@pytest.mark.parametrize("name", ["pr76", "pr136"])
def test_subtour_branching_proves_the_tsplib_optimum(shared_instances, name, monkeypatch):
    """With ``SUBTOUR_BRANCHING`` on, the tree branches on x(delta(S)) = 2 against >= 4 for some nodes
    (counted in the metrics, so the check is not vacuous) and still proves TSPLIB's optimum."""
    from solvers.backends import _tour_bc
    from solvers.backends.highs_tour import solve_branch_and_cut

    monkeypatch.setattr(_tour_bc, "SUBTOUR_BRANCHING", True)
    inst = read_tsplib(shared_instances / "tsplib" / f"{name}.tsp")
    r = solve_branch_and_cut(inst.to_tour_problem(), time_limit=120, seed=0)
    assert r.status is Status.OPTIMAL, r.message
    assert inst.tour_length(r.solution) == inst.known_optimum == r.objective == r.bound
    assert r.metrics.get("subtour_branches", 0) > 0



@pytest.mark.parametrize("name", ["pr76", "pr136"])
def test_two_stage_strong_branching_proves_the_tsplib_optimum(shared_instances, name, monkeypatch):
    """With ``STRONG_STAGE2`` set, the first stage scores its candidates (counted, so the check is not
    vacuous) and the tree still proves TSPLIB's optimum."""
    from solvers.backends import _tour_bc
    from solvers.backends.highs_tour import solve_branch_and_cut

    calls = []
    scores = _tour_bc.column_branch_scores

    def counted(h, cols, iterations=60):
        calls.append((len(cols), iterations))
        return scores(h, cols, iterations)

    monkeypatch.setattr(_tour_bc, "STRONG_STAGE2", (4, 200))
    monkeypatch.setattr(_tour_bc, "column_branch_scores", counted)
    inst = read_tsplib(shared_instances / "tsplib" / f"{name}.tsp")
    r = solve_branch_and_cut(inst.to_tour_problem(), time_limit=120, seed=0)
    assert r.status is Status.OPTIMAL, r.message
    assert inst.tour_length(r.solution) == inst.known_optimum == r.objective == r.bound
    assert calls and all(it == _tour_bc.STRONG_STAGE1[1] for _, it in calls)


def test_a_failed_lp_is_reported_as_an_error_not_as_the_time_limit():
    # HiGHS stopped by its iteration limit on every solve (also the cold repeat of CutLP.run): the search
    # ends at once, well before its 30 s, and says why instead of claiming the time limit
    p = np.random.default_rng(3).random((40, 2))
    d = np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1))
    r = solve(TourProblem(d), "highs-bc", time_limit=30, seed=0, simplex_iteration_limit=5)
    assert r.termination == "error"
    assert "stopped before the time limit: HiGHS returned 'Iteration limit reached' on the root LP" in r.message
    assert "time limit;" not in r.message
    assert r.status is Status.FEASIBLE  # LKH's start stays the answer
    assert r.metrics["lp_retries"] == 1
    assert r.bound is None or r.bound <= r.objective + 1e-9
    best = solve(TourProblem(d), "highs-bc", time_limit=60, seed=0)
    assert best.status is Status.OPTIMAL and r.objective >= best.objective - 1e-9


def test_column_bound_is_the_node_lp_value():
    """CutLP.column_bound at a branching node's column bounds equals the node LP's optimum (up to the
    LP's tolerances): the tree prunes with it, and it counts the node's fixings."""
    from solvers.backends._tour_bc import cut_loop

    lp, x, obj = _root_lp()
    lo = np.zeros(lp.u.size)
    hi = np.ones(lp.u.size)
    assert lp.column_bound(lo, hi) == pytest.approx(obj, abs=1e-6)
    j = int(np.argmin(np.abs(x - 0.5)))  # the most fractional column, fixed to 1 as a branch would
    lo[j] = 1.0
    lp.h.changeColsBounds(1, np.array([j], dtype=np.int32), np.array([1.0]), np.array([1.0]))
    state, x1, obj1 = cut_loop(lp, lambda: None, None)
    assert state == "ok" and obj1 >= obj - 1e-6
    safe = lp.column_bound(lo, hi)
    assert safe == pytest.approx(obj1, abs=1e-6)
    # the columns' reduced costs alone are the full matrix's on the columns
    assert lp.column_reduced_costs() == pytest.approx(lp.full_reduced_costs()[lp.u, lp.v], abs=1e-9)
    assert lp.column_bound(lo, hi, lp.full_reduced_costs()) == pytest.approx(safe, abs=1e-9)
    # the same multipliers over the looser root box give less: the node's fixing is what counts
    assert lp.column_bound(np.zeros(lp.u.size), hi) < safe - 1e-3


def test_an_infeasible_lp_is_confirmed_from_a_cold_start():
    """run_lp trusts HiGHS's "Infeasible" (which the trees prune on) only from a cold start: an infeasible
    warm solve is repeated after clearSolver, an optimal one is not."""
    import highspy

    from solvers.backends._shared import run_lp

    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.addVars(2, np.zeros(2), np.ones(2))
    h.changeColsCost(2, np.arange(2, dtype=np.int32), np.array([1.0, 1.0]))
    h.addRow(1.0, highspy.kHighsInf, 2, np.array([0, 1], dtype=np.int32), np.array([1.0, 1.0]))
    assert run_lp(h) is False and h.getModelStatus() == highspy.HighsModelStatus.kOptimal
    h.changeColsBounds(2, np.arange(2, dtype=np.int32), np.zeros(2), np.full(2, 0.4))  # x0 + x1 <= 0.8 < 1
    assert run_lp(h) is True and h.getModelStatus() == highspy.HighsModelStatus.kInfeasible
