"""The covering tour form (:class:`solvers.forms.CoveringTourProblem`), its exact back-end
``"highs-cover"``, its heuristic ``"cover-local"`` and the reduction ``covering_gtsp``.

Ground truth is brute force: every node subset that contains the depot and covers every group, in
every order.  Regenerate the golden files only after reading their diff:
``NAVOPT_REGOLD=1 pytest tests/solvers/test_covering_tour.py``.
"""

from __future__ import annotations

import itertools
import os
import time
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import maximum_flow

from solvers import Status, UnsupportedForm, solve
from solvers.backends._covering_cuts import gomory_hu_cuts
from solvers.backends.highs_covering import best_small_tour, shortcut_nodes
from solvers.forms import CoveringTourProblem
from solvers.reductions import REDUCTIONS, covering_gtsp
from tests.conftest import QUICK

GOLDEN = Path(__file__).parent / "golden"


def brute_force(cp: CoveringTourProblem) -> float:
    """The optimum by enumeration of every feasible subset and every order of it (first node fixed)."""
    best = np.inf
    nodes = range(cp.n)
    for size in range(1, cp.n + 1):
        for subset in itertools.combinations(nodes, size):
            if cp.depot is not None and cp.depot not in subset:
                continue
            if cp.violations(list(subset)):
                continue
            first, rest = subset[0], subset[1:]
            for perm in itertools.permutations(rest):
                best = min(best, cp.length([first, *perm]))
    return best


def random_instance(seed: int, n_max: int = 8, metric: bool | None = None) -> CoveringTourProblem:
    """Random small instance: Euclidean (rounded or not) or random symmetric (non-metric) distances,
    1–4 overlapping groups of 1–3 nodes, a depot half of the time."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, n_max + 1))
    if metric is None:
        metric = bool(rng.random() < 0.7)
    if metric:
        p = rng.random((n, 2)) * 10
        d = np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1))
        if rng.random() < 0.4:
            d = np.round(d)
    else:
        d = rng.integers(0, 10, (n, n)).astype(float)
        d = d + d.T
    m = int(rng.integers(1, 5))
    groups = [rng.choice(n, size=int(rng.integers(1, min(n, 3) + 1)), replace=False) for _ in range(m)]
    depot = int(rng.integers(n)) if rng.random() < 0.5 else None
    return CoveringTourProblem(d, groups, depot)


def euclidean_disk_instance(n: int, seed: int, depot: bool = True) -> CoveringTourProblem:
    """Random points in a 100 x 100 square, groups = the nodes inside random disks (overlapping)."""
    rng = np.random.default_rng(seed)
    p = rng.random((n, 2)) * 100
    d = np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1))
    centres = rng.random((max(3, n // 5), 2)) * 100
    radius = 250 / np.sqrt(n)
    groups = []
    for c in centres:
        dist = np.hypot(*(p - c).T)
        g = np.flatnonzero(dist <= radius)
        groups.append(g if g.size else np.array([int(np.argmin(dist))]))
    return CoveringTourProblem(d, groups, 0 if depot else None)


SEEDS = range(30 if QUICK else 80)


# --- the exact back-end against brute force -----------------------------------------------------------

@pytest.mark.parametrize("seed", SEEDS)
def test_highs_cover_equals_brute_force(seed):
    cp = random_instance(seed)
    optimum = brute_force(cp)
    r = solve(cp, "highs-cover")
    assert r.status is Status.OPTIMAL, r.message
    assert not cp.violations(r.solution)
    assert r.objective == pytest.approx(optimum, abs=1e-6)
    assert r.objective == pytest.approx(cp.length(r.solution))
    assert r.bound == pytest.approx(r.objective)


@pytest.mark.parametrize("seed", SEEDS)
def test_cover_local_never_beats_the_optimum_and_verifies(seed):
    cp = random_instance(seed)
    optimum = solve(cp, "highs-cover").objective
    r = solve(cp, "cover-local", seed=seed)
    assert r.status in (Status.FEASIBLE, Status.OPTIMAL)
    assert not cp.violations(r.solution)
    assert r.objective == pytest.approx(cp.length(r.solution))
    assert r.objective >= optimum - 1e-9
    if r.status is Status.OPTIMAL:
        assert r.objective == 0.0


def test_small_tours_of_one_and_two_nodes():
    d = np.array([[0, 3, 5, 1], [3, 0, 2, 4], [5, 2, 0, 6], [1, 4, 6, 0]], float)
    # one node covers everything: length 0
    r = solve(CoveringTourProblem(d, groups=[[1, 2], [2]]), "highs-cover")
    assert (r.status, r.objective, r.solution) == (Status.OPTIMAL, 0.0, [2])
    # the depot alone covers everything
    r = solve(CoveringTourProblem(d, groups=[[0, 1]], depot=0), "highs-cover")
    assert (r.objective, r.solution) == (0.0, [0])
    # two nodes: out and back, 2 * d[0, 3]
    r = solve(CoveringTourProblem(d, groups=[[3, 2]], depot=0), "highs-cover")
    assert (r.objective, sorted(r.solution)) == (2.0, [0, 3])
    assert best_small_tour(CoveringTourProblem(d, groups=[[1], [2], [3]])) is None
    # one node only
    r = solve(CoveringTourProblem([[0]], groups=[[0]]), "highs-cover")
    assert (r.status, r.objective, r.solution) == (Status.OPTIMAL, 0.0, [0])


def test_non_metric_distances_can_use_nodes_of_no_group():
    """Without the triangle inequality a node of no group can be a shortcut: 0-1 costs 10, via 2 costs 2."""
    d = np.array([[0, 10, 1, 1], [10, 0, 1, 1], [1, 1, 0, 10], [1, 1, 10, 0]], float)
    cp = CoveringTourProblem(d, groups=[[1]], depot=0)
    r = solve(cp, "highs-cover")
    assert r.objective == pytest.approx(brute_force(cp)) == 4.0
    assert solve(cp, "cover-local").objective >= 4.0


def test_nodes_of_no_group_are_left_out_when_the_triangle_inequality_holds():
    rng = np.random.default_rng(4)
    p = rng.random((8, 2)) * 10
    d = np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1))
    cp = CoveringTourProblem(d, groups=[[1, 2], [3], [4, 5]], depot=0)
    assert shortcut_nodes(cp).tolist() == [6, 7]
    r = solve(cp, "highs-cover")
    assert "2 nodes of no group left out" in r.message and r.metrics["nodes_left_out"] == 2
    assert r.objective == pytest.approx(brute_force(cp)) and not cp.violations(r.solution)
    # an initial tour through a left-out node is shortcut
    assert solve(cp, "highs-cover", initial_tour=[0, 6, 1, 3, 4]).objective == pytest.approx(r.objective)


# --- disjoint groups: the GTSP ------------------------------------------------------------------------

@pytest.mark.parametrize("seed, depot", [(s, dep) for s in range(3 if QUICK else 8) for dep in (False, True)])
def test_disjoint_groups_equal_gtsp(seed, depot):
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(8, 16))
    p = rng.random((n, 2)) * 100
    d = np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1))
    labels = np.concatenate([np.arange(4), rng.integers(0, 4, n - 4)])
    groups = [np.flatnonzero(labels == k) for k in range(4)]
    cp = CoveringTourProblem(d, groups, depot=int(rng.integers(n)) if depot else None)
    tp, invert = covering_gtsp.apply(cp)
    g = solve(tp, "gtsp")
    r = solve(cp, "highs-cover")
    assert g.status is Status.OPTIMAL and r.status is Status.OPTIMAL
    order = invert(g.solution)
    assert not cp.violations(order)
    assert cp.length(order) == pytest.approx(g.objective)
    assert r.objective == pytest.approx(g.objective, rel=1e-9, abs=1e-6)


def tour_text(tp) -> str:
    head = f"TourProblem n={tp.n} closed={tp.closed} salesmen={tp.salesmen}"
    clusters = "clusters " + " | ".join(" ".join(str(v) for v in c) for c in tp.clusters)
    rows = [" ".join(f"{v:g}" for v in row) for row in np.asarray(tp.distances)]
    return "\n".join([head, clusters, *rows])


def check_golden(name: str, text: str) -> None:
    path = GOLDEN / name
    if os.environ.get("NAVOPT_REGOLD"):
        path.write_text(text.strip() + "\n")
    assert text.strip() == path.read_text().strip(), f"{name} changed:\n{text}"


def metric_closure(d: np.ndarray) -> np.ndarray:
    """Shortest-path distances (Floyd–Warshall): a matrix that satisfies the triangle inequality."""
    d = np.array(d, dtype=float)
    for k in range(d.shape[0]):
        d = np.minimum(d, d[:, k, None] + d[None, k, :])
    return d


PARTITION = metric_closure([[0, 1, 4, 6, 3], [1, 0, 3, 2, 4], [4, 3, 0, 5, 2], [6, 2, 5, 0, 5], [3, 4, 2, 5, 0]])


def test_covering_gtsp_golden_and_invert():
    assert any(name == "covering_gtsp" for name, *_ in REDUCTIONS)
    cp = CoveringTourProblem(PARTITION, groups=[[0, 1], [2, 4], [3]])
    tp, invert = covering_gtsp.apply(cp)
    check_golden("covering_gtsp.txt", tour_text(tp))
    order = invert(solve(tp, "gtsp").solution)
    assert not cp.violations(order)
    assert cp.length(order) == pytest.approx(solve(cp, "highs-cover").objective)
    # with a depot the other nodes of its group leave the GTSP
    cpd = CoveringTourProblem(PARTITION, groups=[[0, 1], [2, 4], [3]], depot=0)
    tpd, invertd = covering_gtsp.apply(cpd)
    check_golden("covering_gtsp_depot.txt", tour_text(tpd))
    orderd = invertd(solve(tpd, "gtsp").solution)
    assert not cpd.violations(orderd)
    assert cpd.length(orderd) == pytest.approx(solve(cpd, "highs-cover").objective)


@pytest.mark.parametrize("groups, match", [([[0, 1], [1, 2], [3, 4]], "node 1 is in 2 groups"),
                                           ([[0, 1], [3, 4]], "node 2 is in no group")])
def test_covering_gtsp_refuses_overlaps_and_gaps(groups, match):
    with pytest.raises(ValueError, match=match):
        covering_gtsp.apply(CoveringTourProblem(PARTITION, groups=groups))


# --- validation and solutions -------------------------------------------------------------------------

D3 = np.array([[0, 1, 2], [1, 0, 1], [2, 1, 0]], float)


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(distances=np.ones((2, 3)), groups=[[0]]), ValueError, r"distances must be a non-empty square.*\(2, 3\)"),
    (dict(distances=np.where(np.eye(3) > 0, 0, np.nan), groups=[[0]]), ValueError, r"distances\[0, 1\] = nan"),
    (dict(distances=D3 + np.where(np.eye(3) > 0, 0, np.inf), groups=[[0]]), ValueError, r"distances\[0, 1\] = inf"),
    (dict(distances=-D3, groups=[[0]]), ValueError, r"distances\[0, 1\] = -1.0 is negative"),
    (dict(distances=D3, groups=[[0], []]), ValueError, r"groups\[1\] is empty"),
    (dict(distances=D3, groups=[[0, 3]]), ValueError, r"groups\[0\] holds node 3, not a node in 0..2"),
    (dict(distances=D3, groups=[[-1]]), ValueError, r"groups\[0\] holds node -1"),
    (dict(distances=D3, groups=[[0.5]]), ValueError, r"groups\[0\] holds 0.5, not an integral"),
    (dict(distances=D3, groups=[["a"]]), TypeError, r"groups\[0\]"),
    (dict(distances=D3, groups=[[0]], depot=3), ValueError, r"depot = 3 is not a node in 0..2"),
    (dict(distances=D3, groups=[[0]], depot=1.5), ValueError, r"depot = 1.5 is not an integral"),
    (dict(distances=D3, groups=[]), ValueError, r"groups is empty and there is no depot"),
])
def test_bad_input_names_the_field(kwargs, error, match):
    with pytest.raises(error, match=match):
        CoveringTourProblem(**kwargs)


def test_valid_input_is_normalised():
    cp = CoveringTourProblem(D3 + 5 * np.eye(3), groups=[[2, 2.0, 1], np.int64(0)], depot=np.int64(1))
    assert [g.tolist() for g in cp.groups] == [[1, 2], [0]]
    assert cp.depot == 1 and type(cp.depot) is int
    assert np.all(np.diag(cp.distances) == 0) and not cp.distances.flags.writeable
    assert CoveringTourProblem(D3, groups=[], depot=0).violations([0]) == []


def test_broken_solutions_fail_violations():
    cp = euclidean_disk_instance(20, seed=3)
    r = solve(cp, "highs-cover")
    tour = list(r.solution)
    assert cp.violations(tour) == []
    assert cp.solution_objective(tour) == pytest.approx(r.objective)
    without_depot = [v for v in tour if v != cp.depot]
    assert "the depot 0 is not in the tour" in cp.violations(without_depot)
    assert any("appears 2 times" in v for v in cp.violations(tour + tour[:1]))
    assert any("is not a node" in v for v in cp.violations(tour + [cp.n]))
    # drop the nodes of a group one by one: some group ends up unvisited
    g = cp.groups[0]
    assert any("has no node in the tour" in v for v in cp.violations([v for v in tour if v not in set(g)]))
    assert cp.violations([0.5]) and cp.violations("x")


# --- options, refusals, limits ------------------------------------------------------------------------

def test_asymmetric_is_refused_by_the_exact_back_end_only():
    d = np.array([[0, 1, 5], [2, 0, 1], [1, 5, 0]], float)
    cp = CoveringTourProblem(d, groups=[[1], [2]], depot=0)
    assert not cp.is_symmetric
    with pytest.raises(UnsupportedForm, match="symmetric"):
        solve(cp, "highs-cover")
    r = solve(cp, "cover-local")
    assert r.objective == pytest.approx(brute_force(cp)) == 3.0


@pytest.mark.parametrize("method", ["highs-cover", "cover-local"])
def test_unknown_option_is_a_type_error_listing_the_accepted_ones(method):
    cp = CoveringTourProblem(D3, groups=[[1], [2]], depot=0)
    with pytest.raises(TypeError, match=rf"unknown options for method '{method}': 'bogus'; it accepts time_limit"):
        solve(cp, method, bogus=1)
    with pytest.raises(TypeError, match=r"'restart' \(did you mean 'restarts'\?\)"):
        solve(cp, "cover-local", restart=3)


def test_verbose_shows_the_highs_log(capfd):
    cp = euclidean_disk_instance(15, seed=2)
    assert "LP rounds" in solve(cp, "highs-cover").message  # HiGHS ran
    assert "HiGHS" not in capfd.readouterr().out
    solve(cp, "highs-cover", verbose=True)
    assert "HiGHS" in capfd.readouterr().out


def test_cover_local_is_deterministic_per_seed():
    cp = euclidean_disk_instance(60, seed=5, depot=False)
    a, b = solve(cp, "cover-local", seed=7), solve(cp, "cover-local", seed=7)
    assert a.solution == b.solution
    assert a.termination in ("converged", "iteration_limit")


@pytest.mark.parametrize("method", ["highs-cover", "cover-local"])
def test_time_limited_solve_returns_within_the_bound(method):
    cp = euclidean_disk_instance(150, seed=11, depot=False)
    limit = 1.5
    t0 = time.perf_counter()
    r = solve(cp, method, time_limit=limit)
    elapsed = time.perf_counter() - t0
    assert elapsed <= limit * 1.1 + 1.0, elapsed
    assert r.status in (Status.OPTIMAL, Status.FEASIBLE, Status.NO_SOLUTION), r.message
    if r.status.has_solution:
        assert not cp.violations(r.solution)
        if r.bound is not None:
            assert r.bound <= r.objective + 1e-6


# --- the Gomory-Hu separation -------------------------------------------------------------------------

def test_gomory_hu_cuts_hold_every_pairwise_minimum_cut():
    rng = np.random.default_rng(0)
    for _ in range(40 if QUICK else 150):
        k = int(rng.integers(2, 9))
        e = int(rng.integers(1, 20))
        u, v = rng.integers(0, k, e), rng.integers(0, k, e)
        keep = u != v
        u, v = u[keep], v[keep]
        w = rng.integers(1, 5, u.size) / 2.0
        cuts = gomory_hu_cuts(k, u, v, w)
        assert len(cuts) == k - 1
        for side, value in cuts:
            assert value == pytest.approx(w[side[u] != side[v]].sum())
        cap = np.round(w * 1e6).astype(np.int32)
        C = sp.csr_matrix((np.concatenate([cap, cap]), (np.concatenate([u, v]), np.concatenate([v, u]))),
                          shape=(k, k))
        C.sum_duplicates()
        for a in range(k):
            for b in range(a + 1, k):
                flow = maximum_flow(C, a, b).flow_value / 1e6 if u.size else 0.0
                assert min(c for s, c in cuts if s[a] != s[b]) == pytest.approx(flow)
