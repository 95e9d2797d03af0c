"""Local cuts (``solvers.tours.local_cuts``, issue 19): the oracle against brute force, every cut valid
for every tour of a small graph (all tours enumerated), the weighted set form equal to the cut edge by
edge, and ``highs-bc`` with local cuts proving TSPLIB optima."""

from __future__ import annotations

from itertools import permutations

import numpy as np
import pytest
from scipy.sparse.csgraph import shortest_path

from instances.tsplib import read_tsplib
from solvers import Status, solve
from solvers.tours import local_cuts as lc
from solvers.tours.local_cuts import graphical_tour, local_cuts, separate_shrunk, set_form, shrunk_point


def _brute_graphical_tour(A):
    """The cheapest closed walk through every node: the cheapest Hamiltonian cycle of the shortest-path
    closure (plain triple loop), all orders enumerated."""
    k = A.shape[0]
    D = [[float(A[i][j]) for j in range(k)] for i in range(k)]
    for m in range(k):
        for i in range(k):
            for j in range(k):
                D[i][j] = min(D[i][j], D[i][m] + D[m][j])
    return min(sum(D[t[i]][t[(i + 1) % k]] for i in range(k)) for t in ((0,) + p for p in permutations(range(1, k))))


@pytest.mark.parametrize("seed", range(6))
def test_graphical_tour_is_the_cheapest_closed_walk(seed):
    rng = np.random.default_rng(seed)
    k = 7
    A = rng.integers(0, 9, (k, k)).astype(float)
    A = np.triu(A, 1)
    A = A + A.T
    value, Y = graphical_tour(A)
    assert value == pytest.approx(_brute_graphical_tour(A))
    # the walk: even degrees, connected, every node visited, costing its value
    assert np.all(Y.sum(axis=1) % 2 == 0) and np.all(Y.sum(axis=1) >= 2)
    assert (shortest_path((Y > 0).astype(float), unweighted=True) < np.inf).all()
    assert float((A * Y).sum() / 2) == pytest.approx(value)


@pytest.mark.parametrize("engine", ["cp-sat", "highs"])
@pytest.mark.parametrize("k, seed", [(9, 0), (12, 1), (15, 2)])
def test_the_tour_oracle_agrees_with_held_karp(monkeypatch, k, seed, engine):
    """Above HELD_KARP_MAX nodes the graphical tour comes from TourOracle (CP-SAT's circuit, or HiGHS's MIP
    with subtour rows); on sparse integral and fractional weights it gives Held-Karp's value, with one
    oracle kept across calls as the separation keeps it."""
    rng = np.random.default_rng(seed)
    oracle = lc.TourOracle(k, engine=engine)
    for trial in range(4):
        A = rng.integers(1, 40, (k, k)).astype(float) * (1 if trial % 2 else rng.random())
        A[rng.random((k, k)) < 0.4] = np.inf  # off the support
        A = np.triu(A, 1) + np.tril(np.full((k, k), np.inf))  # the upper triangle's weights, both ways
        A = np.minimum(A, A.T)
        A[np.arange(k - 1), np.arange(1, k)] = A[np.arange(1, k), np.arange(k - 1)] = 50.0  # connected
        monkeypatch.setattr(lc, "HELD_KARP_MAX", 16)
        held_karp, _ = graphical_tour(A)
        monkeypatch.setattr(lc, "HELD_KARP_MAX", 3)
        value, Y = graphical_tour(A, oracle)
        assert value == pytest.approx(held_karp, rel=1e-12)
        assert float((np.where(Y > 0, A, 0) * Y).sum() / 2) == pytest.approx(value)
        assert np.all(Y.sum(axis=1) % 2 == 0) and np.all(Y.sum(axis=1) >= 2)


def _fractional_point():
    """A 9-node point with all degrees 2 and every subtour constraint satisfied that is not a convex
    combination of tours: two triangles of 1/2 joined by a matching of 1s, one matching edge stretched
    into the path 2-6-7-8-5 (the blossom with handle {0, 1, 2} is violated)."""
    edges = [(0, 1, .5), (1, 2, .5), (0, 2, .5), (3, 4, .5), (4, 5, .5), (3, 5, .5), (0, 3, 1), (1, 4, 1),
             (2, 6, 1), (6, 7, 1), (7, 8, 1), (8, 5, 1)]
    u, v, x = (np.array(c) for c in zip(*edges))
    return 9, u.astype(np.int64), v.astype(np.int64), x.astype(float)


def _all_tours(n):
    for p in permutations(range(1, n)):
        if p[0] < p[-1]:
            yield (0,) + p


@pytest.mark.parametrize("shrink", ["path", None])
@pytest.mark.parametrize("held_karp_max", [lc.HELD_KARP_MAX, 3])
def test_local_cuts_are_violated_and_valid_for_every_tour(shrink, held_karp_max, monkeypatch):
    """Held-Karp's oracle, and (``held_karp_max`` 3) the MIP oracle with its 2-opt / Or-opt walks first."""
    monkeypatch.setattr(lc, "HELD_KARP_MAX", held_karp_max)
    n, u, v, x = _fractional_point()
    cuts = local_cuts(n, u, v, x, size=6 if shrink else 9, shrink=shrink)
    assert cuts  # not vacuous
    tours = np.array(list(_all_tours(n)))
    for classes, a, b in cuts:
        lab = np.empty(n, dtype=np.int64)
        for c, members in enumerate(classes):
            lab[members] = c
        assert sorted(np.concatenate(classes).tolist()) == list(range(n))
        K = a[lab[:, None], lab[None, :]]  # the cut's coefficient of every edge
        lhs = K[tours, np.roll(tours, -1, axis=1)].sum(axis=1)
        assert lhs.min() >= b - 1e-9  # valid: no tour violates it
        X = shrunk_point(lab, len(classes), u, v, x)
        assert float((a * X).sum() / 2) < b - 1e-6  # violated by the point
        assert np.array_equal(a, np.round(a)) and b == round(b)


def test_separation_finds_no_cut_for_a_tour():
    X = np.zeros((6, 6))
    for i in range(6):
        X[i, (i + 1) % 6] = X[(i + 1) % 6, i] = 1.0
    _, value = separate_shrunk(X)
    assert value >= 1 - 1e-6


def test_set_form_is_the_cut_edge_by_edge():
    """The weighted sets give every edge the coefficient -a(class, class) (0 inside a class), exactly, in
    the rows of the LP (``cut_coefficients``), so a column priced in later is right too."""
    from solvers.backends._tour_lp import SetCut, cut_coefficients

    rng = np.random.default_rng(3)
    n = 12
    lab = np.array([0, 0, 0, 1, 2, 2, 3, 4, 4, 4, 0, 3])
    classes = [np.flatnonzero(lab == c) for c in range(5)]
    a = rng.integers(0, 5, (5, 5)).astype(float)
    a = np.triu(a, 1)
    a = a + a.T
    sets, w, r = set_form(classes, a, 7.0)
    cut = SetCut(sets, r, "local", weights=w)
    iu, iv = np.triu_indices(n, 1)
    got = cut_coefficients([cut], n, iu, iv).toarray()[0]
    assert np.array_equal(got, -a[lab[iu], lab[iv]])
    assert cut.rhs == -7.0 and not cut.unit


@pytest.mark.parametrize("name, size", [("pr76", 11), ("kroA100", 11), ("pr76", 20), ("kroA100", (11, 20))])
def test_highs_bc_with_local_cuts_proves_the_tsplib_optimum(shared_instances, name, size, monkeypatch):
    """With local cuts on at the root, they are used (counted among the cut families: the check is not
    vacuous) and TSPLIB's optimum is proven; ``size`` 20 takes the MIP oracle above Held-Karp's 13, and
    ``(11, 20)`` asks for 20 classes only where 11 found nothing."""
    from solvers.backends import _tour_bc
    from solvers.backends.highs_tour import solve_branch_and_cut

    monkeypatch.setattr(_tour_bc, "LOCAL_CUTS", 12)
    monkeypatch.setattr(_tour_bc, "LOCAL_CUTS_SIZE", size)
    monkeypatch.setattr(_tour_bc, "LOCAL_CUTS_LARGE_MIN_N", 0)
    monkeypatch.setattr(_tour_bc, "ROOT_TAIL_ROUNDS", 1)  # stall early, so that local cuts are asked for
    inst = read_tsplib(shared_instances / "tsplib" / f"{name}.tsp")
    r = solve_branch_and_cut(inst.to_tour_problem(), time_limit=120, seed=0)
    assert r.status is Status.OPTIMAL, r.message
    assert inst.tour_length(r.solution) == inst.known_optimum == r.objective == r.bound
    assert r.metrics["cut_families"].get("local", 0) > 0


def test_highs_bc_with_local_cuts_at_tree_nodes_proves_the_tsplib_optimum(shared_instances, monkeypatch):
    """``TREE_LOCAL_ROUNDS`` (an experiment, off by default): with the root's local cuts off, every local cut
    in the pool comes from a tree node (counted: the check is not vacuous), and TSPLIB's optimum is proven."""
    from solvers.backends import _tour_bc
    from solvers.backends.highs_tour import solve_branch_and_cut

    monkeypatch.setattr(_tour_bc, "LOCAL_CUTS_ROUNDS", 0)
    monkeypatch.setattr(_tour_bc, "TREE_LOCAL_ROUNDS", 1)
    monkeypatch.setattr(_tour_bc, "TREE_LOCAL_SECONDS", 0.5)
    inst = read_tsplib(shared_instances / "tsplib" / "pr76.tsp")
    r = solve_branch_and_cut(inst.to_tour_problem(), time_limit=120, seed=0)
    assert r.status is Status.OPTIMAL, r.message
    assert inst.tour_length(r.solution) == inst.known_optimum == r.objective == r.bound
    assert r.metrics["nodes"] > 1 and r.metrics["cut_families"].get("local", 0) > 0


def test_local_cut_rows_price_and_bound_like_the_set_form(monkeypatch):
    """Local cuts as LP rows (weighted sets, crossing forms among them): HiGHS's rows equal the set form minus
    the shift on a tour, its reduced costs equal the recomputed ones, and the Lagrangian bound is the LP
    optimum once nothing prices out."""
    import scipy.sparse as sp

    from solvers.backends import _tour_bc
    from solvers.backends._tour_lp import cut_coefficients
    from tests.solvers.test_highs_bc_sparse import _root_lp

    monkeypatch.setattr(_tour_bc, "LOCAL_CUTS", 30)
    lp, x, obj = _root_lp(n=80, seed=1)
    cuts = _tour_bc.separate_local(lp, x, None)
    assert cuts and all(c.family == "local" and not c.unit for c in cuts)
    lp.add_cuts(cuts)
    assert any(c.delta.any() for c in cuts)  # some set in the crossing form
    state, _, obj2 = _tour_bc.cut_loop(lp, lambda: None, None, local_rounds=5)
    assert state == "ok" and obj2 > obj + 1e-6  # the local cuts raise the bound
    R = lp.full_reduced_costs()
    while lp.price(R):
        state, _, obj2 = _tour_bc.cut_loop(lp, lambda: None, None)
        R = lp.full_reduced_costs()
    assert lp.lagrangian_bound(R) == pytest.approx(obj2, abs=1e-6)
    assert np.allclose(np.asarray(lp.h.getSolution().col_dual), R[lp.u, lp.v], atol=1e-6)
    order = np.arange(lp.N)
    lp.add_edges(np.column_stack([order, np.roll(order, -1)]))
    tour = np.zeros(lp.u.size)
    tour[lp.col[order, np.roll(order, -1)]] = 1.0
    rows = lp.h.getLp().a_matrix_
    A_h = sp.csc_matrix((rows.value_, rows.index_, rows.start_), shape=(lp.N + len(lp.cuts), lp.u.size))
    shift = np.array([c.shift for c in lp.cuts])
    assert np.allclose(A_h[lp.N:] @ tour, cut_coefficients(lp.cuts, lp.N, lp.u, lp.v) @ tour - shift, atol=1e-7)


@pytest.mark.parametrize("sizes, min_n", [((4, 11), 0), ((11, 16), 0), ((4, 11), 10**6)])
def test_larger_shrunk_graphs_are_tried_only_where_the_smaller_found_nothing(monkeypatch, sizes, min_n):
    """``LOCAL_CUTS_SIZE`` as a tuple: the sizes in turn, stopping at the first that gives cuts; below
    ``LOCAL_CUTS_LARGE_MIN_N`` nodes only the first."""
    from solvers.backends import _tour_bc
    from tests.solvers.test_highs_bc_sparse import _root_lp

    calls = []
    real = _tour_bc.local_cuts

    def counted(*args, size, **kw):
        out = real(*args, size=size, **kw)
        calls.append((size, len(out)))
        return out

    monkeypatch.setattr(_tour_bc, "local_cuts", counted)
    monkeypatch.setattr(_tour_bc, "LOCAL_CUTS", 30)
    monkeypatch.setattr(_tour_bc, "LOCAL_CUTS_SIZE", sizes)
    monkeypatch.setattr(_tour_bc, "LOCAL_CUTS_LARGE_MIN_N", min_n)
    lp, x, _ = _root_lp(n=80, seed=1)
    cuts = _tour_bc.separate_local(lp, x, None)
    assert [c for c, _ in calls] == list(sizes[:len(calls)]) and calls[0][0] == sizes[0]
    assert len(calls) == (1 if calls[0][1] or min_n > lp.N else 2)  # the larger size only after nothing
    assert len(cuts) == calls[-1][1]


def test_a_starting_walk_off_the_support_does_not_change_the_separation():
    """A starting walk through pairs outside the support (a tour's image) enters the LP along support paths:
    the blocker minimum is the same as without it (it would be higher if the walk cut off blocker points)."""
    n, u, v, x = _fractional_point()
    X = shrunk_point(np.arange(n), n, u, v, x)
    order = np.array([0, 3, 4, 1, 2, 6, 7, 8, 5])  # uses 5-0, off the support
    Y = np.zeros((n, n))
    for p, q in zip(order, np.roll(order, -1)):
        Y[p, q] += 1
        Y[q, p] += 1
    assert Y[5, 0] > 0 and X[5, 0] == 0
    _, plain = separate_shrunk(X)
    _, started = separate_shrunk(X, walks=[Y])
    assert started == pytest.approx(plain, abs=1e-7) and plain < 1 - 1e-3


def test_local_cuts_stop_at_the_deadline():
    import time

    n, u, v, x = _fractional_point()
    assert local_cuts(n, u, v, x, size=9, shrink=None, deadline=time.perf_counter()) == []
    X = shrunk_point(np.arange(n), n, u, v, x)
    assert separate_shrunk(X, deadline=time.perf_counter() - 1.0) is None  # it needs more than 20 walks here


def test_highs_bc_with_local_cuts_holds_a_short_time_limit(shared_instances, monkeypatch):
    """ts225's root stalls at once, so local cuts run, here with 90 % of the time theirs; the run still ends
    within limit * 1.1 + 1 s with a valid bound."""
    import time

    from solvers.backends import _tour_bc

    monkeypatch.setattr(_tour_bc, "LOCAL_CUTS_SHARE", 0.9)
    inst = read_tsplib(shared_instances / "tsplib" / "ts225.tsp")
    t0 = time.perf_counter()
    r = solve(inst.to_tour_problem(), "highs-bc", time_limit=10.0, seed=0)
    elapsed = time.perf_counter() - t0
    assert elapsed <= 10.0 * 1.1 + 1.0, elapsed
    assert r.status is Status.FEASIBLE and r.bound <= inst.known_optimum
    assert r.metrics["cut_families"].get("local", 0) > 0


def test_no_local_cuts_once_the_lp_value_proves_the_incumbent(monkeypatch):
    """cut_loop asks for local cuts when the other families find nothing, except once ``proven(obj)``
    holds (the root passes its proof test, so a proven root spends no time on them)."""
    from solvers.backends import _tour_bc
    from tests.solvers.test_highs_bc_sparse import _root_lp

    lp, _, _ = _root_lp(n=80, seed=1)  # the families are exhausted at this point
    asked = []
    monkeypatch.setattr(_tour_bc, "separate_local", lambda *a, **kw: asked.append(1) or [])
    for proven, want in ((lambda obj: True, 0), (lambda obj: False, 1), (None, 1)):
        asked.clear()
        state, _, _ = _tour_bc.cut_loop(lp, lambda: None, None, local_rounds=5, proven=proven)
        assert state == "ok" and len(asked) == want


def test_dual_conversion_with_crossing_sets_whose_shifts_cancel():
    """A weighted row whose crossing-form sets shift its right-hand side by 0 in all (+|S| - |T| with
    |S| = |T|) still has its duals turned back: HiGHS's reduced costs equal the recomputed ones (the
    conversion used to run only when some row had a nonzero shift)."""
    from solvers.backends._tour_lp import SetCut, cut_coefficients
    from tests.solvers.test_highs_bc_sparse import _root_lp

    lp, x, _ = _root_lp(n=60, seed=2)
    lp.purge(max_age=-1)  # drop every other row, so this one alone decides the conversion
    S, T = np.arange(0, 50), np.arange(10, 60)
    probe = SetCut([S, T], 0.0, "probe", weights=[1.0, -1.0])
    act = float((cut_coefficients([probe], lp.N, lp.u, lp.v) @ x)[0])
    row = SetCut([S, T], act - 0.5, "probe", weights=[1.0, -1.0])  # binding: not a TSP cut, a test row
    lp.add_cuts([row])
    assert row.delta.all() and row.shift == 0.0 and len(lp.cuts) == 1
    lp.run(None)
    R = lp.full_reduced_costs()
    assert abs(lp.duals()[1][0]) > 1e-6  # the row binds
    assert np.allclose(np.asarray(lp.h.getSolution().col_dual), R[lp.u, lp.v], atol=1e-6)


def test_bad_input_is_refused_before_any_separation():
    n, u, v, x = _fractional_point()
    with pytest.raises(ValueError, match="shrink"):
        local_cuts(n, u, v, x, shrink="tigth")
    with pytest.raises(ValueError, match="size"):
        local_cuts(n, u, v, x, size=60)  # above MAX_CLASSES (48)
    with pytest.raises(ValueError, match="square"):
        graphical_tour(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="16 x 16"):
        lc.TourOracle(16).tour(np.zeros((15, 15)))
    with pytest.raises(ValueError, match="engine must be 'cp-sat' or 'highs', got 'gurobi'"):
        lc.TourOracle(16, engine="gurobi")


@pytest.mark.parametrize("engine", ["cp-sat", "highs"])
def test_an_oracle_out_of_time_gives_no_tour(engine):
    """A solve stopped by the oracle's ``seconds`` before its proof is no tour (None), and the graphical
    tour built on it has no value (nan), for both engines."""
    rng = np.random.default_rng(0)
    P = rng.random((30, 2))
    D = np.round(1000 * np.hypot(*(P[:, None] - P[None]).transpose(2, 0, 1)))
    oracle = lc.TourOracle(30, seconds=1e-6, engine=engine)
    assert oracle.tour(D) is None
    value, Y = graphical_tour(D, oracle)
    assert np.isnan(value) and not Y.any()
