"""Generalised TSP back-ends: "gtsp" (branch-and-cut on HiGHS) and "gtsp-lkh" (Noon–Bean + LKH).

Exactness is checked against brute-force enumeration of every cluster order and node choice.
"""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from solvers import Status, TourProblem, solve
from solvers.reductions.noon_bean import decode_atsp_order, noon_bean_matrix
from solvers.tours.gtsp import best_nodes_for_cluster_order, heuristic_gtsp_tour
from tests.conftest import QUICK, installed

needs_lkh = pytest.mark.skipif(not installed("elkai"), reason="elkai (LKH) is not installed")


def brute_force(d, clusters):
    m = len(clusters)
    best = np.inf
    for perm in itertools.permutations(range(1, m)):
        order = (0,) + perm
        for nodes in itertools.product(*[clusters[k] for k in order]):
            t = np.asarray(nodes)
            best = min(best, float(d[t, np.roll(t, -1)].sum()))
    return best


def random_gtsp(seed, m, size, symmetric=True):
    rng = np.random.default_rng(seed)
    n = m * size
    if symmetric:
        p = rng.uniform(0, 100, (n, 2))
        d = np.round(np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1)))
    else:
        d = rng.integers(1, 100, (n, n)).astype(float)
    perm = rng.permutation(n)
    clusters = [np.sort(perm[k * size:(k + 1) * size]) for k in range(m)]
    return d, clusters


@settings(max_examples=10 if QUICK else 25, deadline=None)
@given(seed=st.integers(0, 10_000), m=st.integers(3, 5), symmetric=st.booleans())
def test_branch_and_cut_matches_brute_force(seed, m, symmetric):
    d, clusters = random_gtsp(seed, m, 2, symmetric)
    tp = TourProblem(d, clusters=clusters)
    r = solve(tp, "gtsp")
    assert r.status is Status.OPTIMAL
    assert r.objective == pytest.approx(brute_force(d, clusters))
    chosen = sorted(int(np.flatnonzero([v in c for c in clusters])[0]) for v in r.solution)
    assert chosen == list(range(m))
    assert r.bound == pytest.approx(r.objective)


def test_plain_tsp_without_clusters():
    d, _ = random_gtsp(3, 7, 1)
    r = solve(TourProblem(d), "gtsp")
    assert r.status is Status.OPTIMAL
    assert r.objective == pytest.approx(brute_force(d, [np.array([v]) for v in range(7)]))


def test_time_limit_gives_feasible_with_bound_or_optimal():
    d, clusters = random_gtsp(11, 12, 4)
    r = solve(TourProblem(d, clusters=clusters), "gtsp", time_limit=0.5)
    assert r.status in (Status.FEASIBLE, Status.OPTIMAL)
    assert r.bound is None or r.bound <= r.objective + 1e-9
    assert len(r.solution) == 12


def test_open_tours_are_refused():
    from solvers import UnsupportedForm

    with pytest.raises(UnsupportedForm):
        solve(TourProblem(np.ones((4, 4)), closed=False), "gtsp")


def test_best_nodes_for_cluster_order_is_exact_for_the_order():
    d, clusters = random_gtsp(5, 4, 3)
    tour = best_nodes_for_cluster_order(d, clusters, [0, 1, 2, 3])
    best = min(float(d[list(t), np.roll(list(t), -1)].sum()) for t in itertools.product(*clusters))
    t = np.asarray(tour)
    assert float(d[t, np.roll(t, -1)].sum()) == pytest.approx(best)
    h = heuristic_gtsp_tour(d, clusters)
    owners = sorted(k for v in h for k, c in enumerate(clusters) if v in c)
    assert owners == [0, 1, 2, 3]


def test_noon_bean_decoding_of_a_feasible_atsp_tour():
    d, clusters = random_gtsp(2, 3, 2)
    mat, scale = noon_bean_matrix(d, clusters)
    # an ATSP tour: enter cluster k at its first node, walk the cluster cycle, leave to the next
    order = [int(v) for c in clusters for v in c]
    tour = decode_atsp_order(order, clusters, len(d))
    assert tour == [int(clusters[1][0]), int(clusters[2][0]), int(clusters[0][0])]
    cost = sum(mat[a, b] for a, b in zip(order, order[1:] + order[:1]))
    gtsp_len = sum(d[a, b] for a, b in zip(tour, tour[1:] + tour[:1]))
    big_m = mat[order[1], order[2]] - round(d[order[0], order[2]] * scale)
    assert cost - 3 * big_m == pytest.approx(round(gtsp_len * scale), abs=3)


@needs_lkh
@pytest.mark.parametrize("seed", [0, 1])
def test_lkh_is_never_better_than_the_optimum(seed):
    d, clusters = random_gtsp(seed, 6, 3)
    tp = TourProblem(d, clusters=clusters)
    opt = solve(tp, "gtsp")
    r = solve(tp, "gtsp-lkh", seed=seed)
    assert r.status is Status.FEASIBLE
    assert r.objective >= opt.objective - 1e-9
    assert r.objective == pytest.approx(opt.objective)  # LKH finds these small optima
    assert solve(tp, "gtsp-lkh", seed=seed).solution == r.solution  # same seed, same answer


def test_tiny_glns_file(shared_instances):
    from instances.gtsplib import read_gtsplib

    tp = read_gtsplib(shared_instances / "gtsp" / "glns_examples" / "tiny.gtsp").tour_problem()
    assert solve(tp, "gtsp").objective == brute_force(tp.distances, tp.clusters)


@needs_lkh
def test_lkh_finds_the_39rat195_optimum_854(shared_instances):
    from instances.gtsplib import read_gtsplib

    tp = read_gtsplib(shared_instances / "gtsp" / "glns_examples" / "39rat195.gtsp").tour_problem()
    r = solve(tp, "gtsp-lkh", seed=1)
    assert r.objective == 854


def test_branch_and_cut_proves_39rat195_optimum_854(shared_instances):
    """GTSPLIB 39rat195 (195 nodes, 39 clusters; best known 854, proven by FST 1997): the root
    bound of the exact back-end reaches 854 (about 10 s here, so it runs in quick mode too)."""
    from instances.gtsplib import gtsplib_best_known, read_gtsplib

    inst = read_gtsplib(shared_instances / "gtsp" / "glns_examples" / "39rat195.gtsp")
    r = solve(inst.tour_problem(), "gtsp", time_limit=600)
    assert r.status is Status.OPTIMAL
    assert r.objective == 854 == gtsplib_best_known()["39rat195"]
    assert r.bound == 854
    owner = np.empty(inst.n, dtype=np.int64)
    for k, c in enumerate(inst.clusters):
        owner[c] = k
    assert sorted(owner[r.solution].tolist()) == list(range(39))  # one node of every cluster
    t = np.asarray(r.solution)
    assert float(inst.distances[t, np.roll(t, -1)].sum()) == 854


@pytest.mark.parametrize("seed", [12, 28, 61])
def test_asymmetric_instances_that_reduced_cost_fixing_once_got_wrong(seed):
    d, clusters = random_gtsp(seed, 5, 2, symmetric=False)
    r = solve(TourProblem(d, clusters=clusters), "gtsp")
    assert r.status is Status.OPTIMAL
    assert r.objective == pytest.approx(brute_force(d, clusters))


def _tour_vectors(model, m):
    """Every generalised tour of a small model as a 0/1 vector over its columns (links, then nodes)."""
    vectors = []
    for perm in itertools.permutations(range(1, m)):
        order = (0,) + perm
        if model.symmetric and perm[0] > perm[-1]:
            continue  # the reversed tour is the same edge set
        for nodes in itertools.product(*[model.clusters[k] for k in order]):
            vectors.append(_point(model, [list(nodes)]))
    return np.array(vectors)


def _point(model, cycles, weight=1.0):
    """The 0/1 (times ``weight``) column vector of node cycles."""
    v = np.zeros(model.L + model.n)
    for c in cycles:
        a = np.asarray(c)
        b = np.roll(a, -1)
        if model.symmetric:
            a, b = np.minimum(a, b), np.maximum(a, b)
        v[np.searchsorted(model.keys, a * model.n + b)] += weight
        v[model.L + np.asarray(c)] += weight
    return v


@pytest.mark.parametrize("symmetric", [True, False])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_separated_cut_holds_for_every_tour(seed, symmetric):
    """The cut families of the root (cluster subtours, fans, generalised subtour elimination cuts,
    cluster-graph blossoms) are valid: each row found at points with subtours and at fractional
    points is satisfied by every generalised tour, and each is violated where it was found."""
    from solvers.backends._gtsp_model import GtspCutModel, gsec_by_gomory_hu, violated_cluster_combs

    m = 6
    d, clusters = random_gtsp(seed, m, 2, symmetric)
    model = GtspCutModel(TourProblem(d, clusters=clusters), tuple(clusters))
    tours = _tour_vectors(model, m)
    rng = np.random.default_rng(seed)
    first = [int(rng.choice(c)) for c in clusters]
    second = [int(rng.choice(c)) for c in clusters]
    points = [
        _point(model, [first[:3], first[3:]]),                                     # two subtours
        0.5 * _point(model, [first[:3], first[3:]]) + 0.5 * _point(model, [second]),  # half tour, half not
        0.5 * _point(model, [first]) + 0.5 * _point(model, [second[:3], second[3:]]),
        0.5 * _point(model, [[first[0], first[1], first[2]], first[3:]])
        + 0.5 * _point(model, [[second[0], second[3], second[1], second[4], second[2], second[5]]]),
        # a fan point: v (half visited) has half an edge to each node of cluster 1 (for edges)
        _point(model, [[first[0], clusters[1][0], first[2], clusters[1][1]]], 0.5)
        + _point(model, [[first[3], first[4], first[5]]]),
        # the Petersen-like blossom point on the clusters: two half triangles joined by three whole edges
        _point(model, [first[:3], first[3:]], 0.5) + _links(model, [(first[0], first[3]), (first[1], first[4]),
                                                                   (first[2], first[5])]),
    ]
    if not symmetric:
        points = points[:-1]  # the blossom point has no directed counterpart with in = out degrees
    found = {"subtour": 0, "gsec": 0, "fan": 0, "blossom": 0, "comb": 0}
    for x in points:
        rows = [("subtour", model.cut_row(mask)) for mask in model.separate(x)]
        rows += [("gsec", model.gsec_row(ins, a, b)) for ins, a, b in model.separate_gsec(x)[0]]
        for v, k in model.violated_fans(x):
            idx = model.fan_row(v, k)
            rows.append(("fan", (np.concatenate([idx, [model.L + v]]), np.concatenate([np.ones(idx.size), [-1.0]]),
                                 0.0)))
        rows += [("blossom", row) for row in model.violated_cluster_blossoms(x)]
        rows += [("comb", row) for row in violated_cluster_combs(model, x, model.cluster_of[first])]
        gh = gsec_by_gomory_hu(model, x)
        rows += [("gsec", model.gsec_row(ins, a, b)) for ins, a, b in gh]
        if _node_form_violated(model, x):  # the Gomory-Hu tree finds one whenever one exists
            assert gh
        for kind, (cols, vals, upper) in rows:
            assert x[cols] @ vals > upper + 1e-6  # violated where it was separated
            assert (tours[:, cols] @ vals <= upper + 1e-9).all(), kind  # valid for every tour
            found[kind] += 1
    # (for arcs, fans are implied by the out-degree equations and the blossom point does not exist)
    assert all(found[k] > 0 for k in (["subtour", "gsec"] + (["fan", "blossom", "comb"] if symmetric else []))), found


def _node_form_violated(model, x) -> bool:
    """Brute force over every node set: is some x(delta(S)) < 2 (y_i + y_j - 1), i in S, j not?"""
    xs, y = x[: model.L], x[model.L:]
    for bits in range(1, 2 ** (model.n - 1)):
        ins = (bits >> np.arange(model.n)) & 1 == 1
        crossing = (ins[model.i] != ins[model.j]) if model.symmetric else (ins[model.i] & ~ins[model.j])
        k = 2.0 if model.symmetric else 1.0
        if xs[crossing].sum() < k * (y[ins].max() + y[~ins].max() - 1.0) - 1e-5:
            return True
    return False


@pytest.mark.parametrize("search", ["tree", "mip"])
def test_the_search_after_a_short_root_matches_brute_force(search):
    """With the root cut loop stopped after two LP rounds, the branch-and-cut tree (branching on y
    first, cuts at every node) and the MIP search both reach the brute-force optimum; the tree
    branches on some of these instances (7 clusters of 2: with 5 clusters of 3 its first node's cuts
    close every one)."""
    branched = 0
    for seed in range(4 if QUICK else 10):
        for symmetric in (True, False):
            d, clusters = random_gtsp(seed, 7, 2, symmetric)
            tp = TourProblem(d, clusters=clusters)
            r = solve(tp, "gtsp", search=search, max_root_rounds=2, lkh_runs=0)
            assert r.status is Status.OPTIMAL, r.message
            assert r.objective == pytest.approx(brute_force(d, clusters)) == r.bound
            assert tp.length(r.solution) == pytest.approx(r.objective)
            branched += r.metrics.get("nodes", 0) > 1
    assert search == "mip" or branched > 0


def _links(model, pairs):
    """The column vector with 1 on the links (edges) of ``pairs``."""
    v = np.zeros(model.L + model.n)
    for a, b in pairs:
        a, b = (min(a, b), max(a, b)) if model.symmetric else (a, b)
        v[np.searchsorted(model.keys, a * model.n + b)] = 1.0
    return v


def test_time_limit_in_the_root_of_39rat195_gives_a_valid_bound(shared_instances):
    from instances.gtsplib import read_gtsplib

    tp = read_gtsplib(shared_instances / "gtsp" / "glns_examples" / "39rat195.gtsp").tour_problem()
    r = solve(tp, "gtsp", time_limit=1.0)
    assert r.status in (Status.FEASIBLE, Status.OPTIMAL)
    assert r.objective >= 854
    assert r.bound is not None and r.bound <= 854 + 1e-9  # a proven lower bound on the optimum


@pytest.mark.parametrize("symmetric", [True, False])
def test_tight_time_limits_give_a_tour_never_an_error(symmetric):
    """A time limit that runs out anywhere (root loop, between MILP rounds, inside HiGHS) ends with
    the incumbent tour and a valid bound, not an ERROR.  The untimed solve first initialises HiGHS's
    process-wide scheduler with every core; ``threads=1`` afterwards made HiGHS refuse to run ('Not
    Set') until the back-end reset the scheduler."""
    for seed in range(3 if QUICK else 8):
        d, clusters = random_gtsp(seed, 12, 4, symmetric)
        tp = TourProblem(d, clusters=clusters)
        exact = solve(tp, "gtsp")
        for tl in (0.002, 0.01, 0.04, 0.16):
            r = solve(tp, "gtsp", time_limit=tl, threads=1)
            assert r.status in (Status.FEASIBLE, Status.OPTIMAL), (seed, tl, r.message)
            assert r.objective >= exact.objective - 1e-9
            assert r.bound is None or r.bound <= exact.objective + 1e-9


BUILT = [("u159", 22664)] + ([] if QUICK else [("d198", 10557), ("brg180", 4420)])


@pytest.mark.parametrize("tsp, known", BUILT)
def test_proves_gtsplib_optima_of_instances_built_like_gtsplib(shared_instances, tsp, known):
    """GTSPLIB-style instances built from TSPLIB by FST 1997's clustering (32u159, 40d198, 36brg180):
    the proven optimum equals GTSPLIB's published value of the instance of the same name
    (glns_reference_bks.csv), and the tour is checked against the distances."""
    from instances.gtsplib import gtsp_from_tsplib, gtsplib_best_known

    inst = gtsp_from_tsplib(shared_instances / "tsplib" / f"{tsp}.tsp")
    assert gtsplib_best_known()[inst.name] == known
    r = solve(inst.tour_problem(), "gtsp")
    assert r.status is Status.OPTIMAL and r.bound == r.objective == known
    t = np.asarray(r.solution)
    assert float(inst.distances[t, np.roll(t, -1)].sum()) == known


def test_time_limited_run_on_107si535_returns_its_bound_in_time(shared_instances):
    """Issue 19 item 5: a time-limited run ends within limit * 1.1 + 1 s with FEASIBLE, termination
    'time_limit' and a proven bound at most GTSPLIB's optimum 13502 (the tour at least that)."""
    import time

    from instances.gtsplib import read_gtsplib

    tp = read_gtsplib(shared_instances / "gtsp" / "glns_examples" / "107si535.gtsp").tour_problem()
    limit = 20.0  # (fixed costs - LKH's child, the model, the answer's hand-over - weigh less in a longer run)
    t0 = time.perf_counter()
    r = solve(tp, "gtsp", time_limit=limit)
    elapsed = time.perf_counter() - t0
    assert r.status is Status.FEASIBLE and r.termination == "time_limit", r.message
    assert r.bound is not None and r.bound <= 13502 <= r.objective
    assert elapsed <= 1.1 * limit + 1.0, (elapsed, r.message)


def test_degree_bound_is_below_every_tour():
    from solvers.backends._gtsp_model import GtspCutModel, degree_bound

    for symmetric in (True, False):
        d, clusters = random_gtsp(4, 5, 2, symmetric)
        model = GtspCutModel(TourProblem(d, clusters=clusters), tuple(clusters))
        assert 0 < degree_bound(model) <= brute_force(d, clusters) + 1e-9


@pytest.mark.parametrize("symmetric", [True, False])
def test_flow_rows_keep_every_tour_and_cut_off_subtours(symmetric):
    """The single-commodity flow rows of the MIP: the MIP over them alone (no subtour cut) already
    has the brute-force optimum."""
    import highspy

    from solvers.backends._gtsp_model import GtspCutModel
    from solvers.backends._gtsp_search import add_flow_rows
    from solvers.backends._shared import new_highs

    d, clusters = random_gtsp(7, 5, 2, symmetric)
    model = GtspCutModel(TourProblem(d, clusters=clusters), tuple(clusters))
    cost, A, lo, hi = model.base_lp()
    h = new_highs()
    k = model.L + model.n
    h.addVars(k, np.zeros(k), np.ones(k))
    h.changeColsCost(k, np.arange(k, dtype=np.int32), cost)
    A = A.tocsr()
    h.addRows(A.shape[0], lo, hi, A.nnz, A.indptr[:-1].astype(np.int32), A.indices.astype(np.int32), A.data)
    add_flow_rows(h, model, np.arange(model.L), np.arange(k))
    h.changeColsIntegrality(k, np.arange(k, dtype=np.int32), np.full(k, highspy.HighsVarType.kInteger))
    h.run()
    assert h.getInfo().objective_function_value == pytest.approx(brute_force(d, clusters))




def test_a_failed_lp_in_the_tree_is_reported_not_called_the_time_limit():
    # HiGHS stopped by its iteration limit on every LP (also the cold repeat of GtspLP.run): the tree
    # stops at its first node, well before its 30 s, and says why; the bound stays valid
    d, clusters = random_gtsp(0, 7, 2, True)
    tp = TourProblem(d, clusters=clusters)
    r = solve(tp, "gtsp", search="tree", max_root_rounds=2, lkh_runs=0, simplex_iteration_limit=3, time_limit=30)
    assert r.status is Status.FEASIBLE and r.termination == "other"
    assert "stopped before the time limit: HiGHS returned 'Iteration limit reached' on the LP of node 1" in r.message
    assert "time limit in" not in r.message
    assert r.bound <= brute_force(d, clusters) <= r.objective == pytest.approx(tp.length(r.solution))


@pytest.mark.parametrize("symmetric", [True, False])
def test_lagrangian_bound_is_the_lp_value_and_below_every_tour_in_the_box(symmetric):
    """GtspLP.lagrangian_bound, which the tree prunes with and the root fixes columns with: the LP's
    optimum and HiGHS's reduced costs at an optimal solve, and below every generalised tour inside the
    columns' bounds, also at the duals of an LP stopped early (whose objective is no bound)."""
    from solvers.backends._gtsp_lp import GtspLP
    from solvers.backends._gtsp_model import GtspCutModel

    m = 6
    d, clusters = random_gtsp(3, m, 2, symmetric)
    model = GtspCutModel(TourProblem(d, clusters=clusters), tuple(clusters))
    lp = GtspLP(model, None, 0, {}, lambda: None)
    tours = _tour_vectors(model, m)
    cost = tours @ lp.base[0]
    for _ in range(3):
        assert lp.run() == "optimal"
        if not lp.separate_round(lp.solution_values()):
            break
    assert lp.run() == "optimal"
    bound, red = lp.lagrangian_bound()
    assert bound == pytest.approx(lp.objective(), abs=1e-6) and bound <= cost.min() + 1e-6
    assert red == pytest.approx(np.asarray(lp.h.getSolution().col_dual), abs=1e-7)
    y = lp.solution_values()[model.L:]
    v = int(np.argmin(np.abs(y - 0.5)))  # a branching child: y_v = 1
    lp.set_bounds([model.L + v], [1.0], [1.0])
    assert lp.run() == "optimal"
    inside = tours[:, model.L + v] == 1
    child = lp.lagrangian_bound()[0]
    assert child == pytest.approx(lp.objective(), abs=1e-6) and child <= cost[inside].min() + 1e-6
    # primal simplex stopped after 20 iterations: its row duals have signs no optimal dual has
    lp.h.clearSolver()
    lp.h.setOptionValue("simplex_strategy", 4)
    lp.h.setOptionValue("simplex_iteration_limit", 20)
    lp.h.run()
    assert lp.status() != "optimal"
    stopped = lp.lagrangian_bound()[0]
    assert np.isfinite(stopped) and stopped <= cost[inside].min() + 1e-6
