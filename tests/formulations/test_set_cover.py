"""SetCoverPlacement: MILP on every LP/MILP back-end, greedy and local search never beat the optimum,
bounds are valid, OR-Library optima, geometry coverage, bad input, infeasibility."""

import json

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings, strategies as st

import formulations as F
from solvers import LinearProgram, Status, backends_for, solve
from solvers.errors import VerificationError
from tests.conftest import QUICK

MILP_BACKENDS = [b.name for b in backends_for(LinearProgram)]
OPTIMA = {"scp41": 429, "scp42": 512, "scp61": 138, "scpe1": 5}
QUICK_FILES = ["scp41", "scp42"] if QUICK else ["scp41", "scp42", "scp61", "scpe1"]


def random_instance(seed, m=15, n=12, r=1):
    rng = np.random.default_rng(seed)
    A = rng.random((m, n)) < 0.3
    A[np.arange(m), rng.integers(0, n, m)] = True
    for i in range(m):  # make multicover feasible
        while A[i].sum() < r:
            A[i, rng.integers(0, n)] = True
    return F.SetCoverPlacement(rng.integers(1, 10, n), sp.csr_matrix(A), r)


@pytest.mark.parametrize("backend", MILP_BACKENDS)
def test_milp_on_every_backend(backend):
    p = F.SetCoverPlacement.from_sets([3, 2, 2, 5], [[0, 1], [1, 2], [0, 2, 3], [3]])
    r = solve(p, backend)
    assert r.status is Status.OPTIMAL
    assert r.objective == 7.0 and p.verify(r.solution).feasible


def test_golden_lp_text():
    p = F.SetCoverPlacement.from_sets([1, 2], [[0], [0, 1]], requirement=[1, 2])
    lp, _ = p.compile(LinearProgram)
    text = lp.to_lp_text()
    assert "cover[0]: chosen[0] >= 1" in text
    assert "cover[1]: chosen[0] + chosen[1] >= 2" in text
    assert "General" in text and "0 <= chosen[1] <= 1" in text


@settings(max_examples=20 if QUICK else 25, deadline=None)
@given(seed=st.integers(0, 10_000), r=st.integers(1, 3))
def test_heuristics_never_beat_the_optimum(seed, r):
    p = random_instance(seed, r=r)
    opt = solve(p, "highs")
    assert opt.status is Status.OPTIMAL
    g = solve(p, "greedy")
    ls = solve(p, "local-search", seed=seed, iterations=5)
    lp = solve(p, "lp-rounding")
    assert g.verdict.feasible and ls.verdict.feasible and lp.verdict.feasible
    assert opt.objective <= ls.objective <= g.objective + 1e-9
    assert g.bound <= opt.objective + 1e-9  # cost / H(d) is a lower bound
    assert lp.bound <= opt.objective + 1e-9 and opt.objective <= lp.objective + 1e-9


def test_broken_solution_fails_verify():
    p = random_instance(1, r=2)
    r = solve(p, "highs")
    worse = r.solution.chosen[1:]
    v = p.verify(F.SetCoverSolution(worse))
    assert not v.feasible and "covered" in v.violations[0]


def test_local_search_is_deterministic():
    p = random_instance(7, m=40, n=30)
    a = solve(p, "local-search", seed=3, iterations=10)
    b = solve(p, "local-search", seed=3, iterations=10)
    assert a.solution.chosen == b.solution.chosen


def test_multicover_requirement_above_cover_is_infeasible():
    p = F.SetCoverPlacement.from_sets([1, 1], [[0], [0, 1]], requirement=2)
    for m in ("highs", "greedy", "lp-rounding"):
        r = solve(p, m)
        assert r.status is Status.INFEASIBLE, m
    assert p.verify_certificate(p.infeasibility_certificate()).feasible


@pytest.mark.parametrize("kwargs, match", [
    (dict(costs=[1, np.nan], coverage=[[1, 1]]), "costs\\[1\\]"),
    (dict(costs=[1, -2], coverage=[[1, 1]]), "negative"),
    (dict(costs=[1, 2], coverage=[[1, 1], [0, 0]]), "row 1 is empty"),
    (dict(costs=[1, 2], coverage=[[1, 1]], requirement=0), "at least 1"),
    (dict(costs=[1, 2, 3], coverage=[[1, 1]]), "columns"),
    (dict(costs=[], coverage=np.zeros((1, 0))), "empty"),
])
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        F.SetCoverPlacement(**kwargs)


def test_geometry_with_obstacle_and_robustness():
    from shapely.geometry import box

    path = np.column_stack([np.linspace(0, 10, 21), np.zeros(21)])
    cands = np.array([(x, y) for x in range(0, 11, 2) for y in (-2.0, 2.0)])
    wall = box(4.5, 0.5, 5.5, 3.0)
    p = F.SetCoverPlacement.from_geometry(cands, path, sensor_range=3.0, obstacles=[wall], requirement=2)
    j = int(np.flatnonzero((cands == [6.0, 2.0]).all(axis=1))[0])
    i = 6  # point (3, 0): the wall blocks (6, 2)
    assert not p.coverage[i, j]
    r = solve(p, "highs")
    assert r.status is Status.OPTIMAL and (p.cover_counts(r.solution.chosen) >= 2).all()
    ax = r.solution.plot()
    assert ax is not None


def test_json_round_trip():
    from formulations.app.serialize import model_from_json, model_to_json

    p = random_instance(3, r=2)
    q = model_from_json(model_to_json(p))
    assert solve(q, "highs").objective == solve(p, "highs").objective
    json.loads(model_to_json(p))


@pytest.mark.parametrize("name", QUICK_FILES)
def test_orlib_optimum_reached_and_greedy_gap(shared_instances, name):
    p = F.SetCoverPlacement.from_orlib(shared_instances / "setcover" / f"{name}.txt")
    r = solve(p, "highs")
    assert r.status is Status.OPTIMAL and r.objective == OPTIMA[name]
    g = solve(p, "greedy")
    assert g.objective >= OPTIMA[name] and g.bound <= OPTIMA[name]
    ls = solve(p, "local-search", iterations=5)
    assert OPTIMA[name] <= ls.objective <= g.objective
