"""Strict input coercion (issue 13 item 1): the probe's reproduction lines are regression tests,
and a hypothesis property test feeds every model of the 'models' suite random bad field values:
construction raises only ValueError/TypeError naming the field, or the model is fine and solving
it gives a verified answer."""

from __future__ import annotations

import dataclasses
import math
import tracemalloc

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import formulations as F
from formulations.app.suites import load_suite
from formulations.geometry import PolygonMap
from solvers import VerificationError, solve

from ..conftest import QUICK


# ---------------------------------------------------------------------------- the probe's lines
@pytest.mark.parametrize("coverage, where", [([[-1, 1], [-1, 0]], r"coverage\[0, 0\] = -1"),
                                             ([[np.nan, 1]], r"coverage\[0, 0\] = nan"),
                                             ([[0.3, 1]], r"coverage\[0, 0\] = 0.3"),
                                             (sp.csr_matrix([[2.0, 1.0]]), r"coverage\[0, 0\] = 2")])
def test_set_cover_coverage_must_be_zero_one(coverage, where):
    with pytest.raises(ValueError, match=where):
        F.SetCoverPlacement([1, 5], coverage)


def test_set_cover_from_sets_rejects_fractional_indices():
    with pytest.raises(ValueError, match=r"covers\[0\]\[0\] = 0.7 is not an integer"):
        F.SetCoverPlacement.from_sets([1, 1], [[0.7, 1]])
    with pytest.raises(TypeError, match=r"covers\[0\]\[1\] = True is a boolean"):
        F.SetCoverPlacement.from_sets([1, 1], [[0, True]])


def test_set_cover_big_boolean_coverage_is_not_densified():
    rng = np.random.default_rng(0)
    m, n = (300, 100_000) if QUICK else (1000, 300_000)
    dense = np.zeros((m, n), dtype=bool)
    dense[np.arange(m), rng.integers(0, n, m)] = True
    tracemalloc.start()
    p = F.SetCoverPlacement(np.ones(n), dense)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert p.coverage.nnz == m
    assert peak < 0.5 * dense.nbytes + 32 * n, f"peak {peak / 2**20:.0f} MiB for a {dense.nbytes / 2**20:.0f} MiB input"


def test_multi_robot_fractional_start_and_string_closed():
    D = np.ones((4, 4))
    with pytest.raises(ValueError, match=r"robots\[1\] = 1.7 is not an integer"):
        F.MultiRobotAssignment(D, [0, 1.7], [2, 3])
    with pytest.raises(TypeError, match=r"robots\[0\] = True is a boolean"):
        F.MultiRobotAssignment(D, [True], [2, 3])
    with pytest.raises(TypeError, match="closed must be True or False, got 'no'"):
        F.MultiRobotAssignment(D, [0], [2, 3], closed="no")


def test_landmark_selection_unknown_cost_key():
    W = [("A", 0, 6), ("B", 4, 10), ("C", 0, 10)]
    with pytest.raises(ValueError, match="detection_cost has the unknown key 'ZZ'"):
        F.LandmarkSelection(W, k=1, detection_cost={"A": 1, "B": 1, "C": 1, "ZZ": 0})
    with pytest.raises(ValueError, match="tracking_cost has the unknown key 'ZZ'"):
        F.LandmarkSelection(W, k=1, tracking_cost={"A": 1, "B": 1, "C": 1, "ZZ": 0})


def test_multigoal_tour_too_large_is_refused_before_allocating(monkeypatch):
    monkeypatch.setenv("NAVOPT_MEMORY_LIMIT_GIB", "4")
    p = F.MultiGoalTour(None, np.random.default_rng(0).random((60_000, 2)) * 100)
    with pytest.raises(ValueError, match=r"too large for this method: n = 60000, needs ≈ 80.5 GiB"):
        p.distances


def test_watchman_tiny_range_refused_huge_range_is_unlimited():
    m = PolygonMap.rectangle(10, 6, holes=[[(2, 2), (4, 2), (4, 4), (2, 4)]])
    with pytest.raises(ValueError, match="visibility_range = 0.001 m is too small.*too large for these methods"):
        F.WatchmanRoute(m, 1e-3)
    p = F.WatchmanRoute(PolygonMap.rectangle(4, 3), 1e155)
    assert p.visibility_range == math.inf
    assert p.verify(F.WatchmanTour(np.array([[2.0, 1.5]]))).feasible  # was an empty range polygon


def test_check_memory_message():
    from formulations.common.validation import check_memory

    with pytest.raises(ValueError, match=r"too large for this method: n = 3000, needs ≈ 22.4 GiB"):
        check_memory("SetCoverPlacement (dense coverage as float)", 3000, 8.0 * 3000 * 10 ** 6, limit=2 ** 30)


# ---------------------------------------------------------------------------- property test
NASTY = [float("nan"), float("inf"), -float("inf"), -1, 0, 1.7, True, False, "no", None, [], [[]], 1e308,
         -1e308, 10 ** 12, (1.5, 2.5), {"ZZ": 0}, [float("nan"), 1.0], object()]


def _bases():
    out, seen = [], set()
    for inst in load_suite("models", quick=True):
        kind = type(inst.problem).__name__
        if kind not in seen:
            seen.add(kind)
            out.append(inst)
    return out


BASES = _bases()
CHEAP = ("greedy", "ssp", "2opt", "decoupled", "som-interior", "iterative")


def _init_fields(p):
    return [f.name for f in dataclasses.fields(p) if f.init]


@settings(max_examples=25 if QUICK else 200, deadline=None, suppress_health_check=list(HealthCheck))
@given(which=st.integers(0, 10 ** 6), field_pick=st.integers(0, 100), value=st.sampled_from(range(len(NASTY))))
def test_random_bad_field_gives_named_error_or_correct_answer(which, field_pick, value):
    base = BASES[which % len(BASES)].problem
    names = _init_fields(base)
    field = names[field_pick % len(names)]
    kwargs = {n: getattr(base, n) for n in names}
    kwargs[field] = NASTY[value]
    try:
        p = type(base)(**kwargs)
    except (ValueError, TypeError) as exc:
        msg = str(exc)
        assert field in msg or field.rstrip("s") in msg, f"{type(base).__name__}.{field} = {NASTY[value]!r}: {msg}"
        return
    # accepted: then it must be a sound model -- a cheap method's answer verifies (solve() raises
    # VerificationError otherwise)
    methods = list(p.methods())
    name = next((m for m in CHEAP if m in methods), methods[0] if methods else None)
    if name is None:
        return
    try:
        r = solve(p, name, time_limit=3, seed=0)
    except VerificationError as exc:  # pragma: no cover - the failure this test looks for
        pytest.fail(f"{type(base).__name__}.{field} = {NASTY[value]!r} accepted, answer fails verify: {exc}")
    except (ValueError, TypeError) as exc:
        assert field in str(exc), f"{type(base).__name__}.{field} = {NASTY[value]!r}: solve raised {exc}"
        return
    if r.solution is not None and r.status.has_solution:
        assert p.verify(r.solution).feasible


def test_disjoint_paths_node_weight_must_be_a_number():
    import networkx as nx

    g = nx.path_graph(4)
    for bad in ("1.5", True, "abc"):
        g.nodes[1]["weight"] = bad
        with pytest.raises(TypeError, match="weight of node 1"):
            F.KDisjointPaths(g, source=0, target=3, k=1)


def test_distance_and_visibility_matrices_refused_before_allocating(monkeypatch):
    monkeypatch.setenv("NAVOPT_MEMORY_LIMIT_GIB", "1")
    big = np.random.default_rng(0).random((20_000, 2))
    with pytest.raises(ValueError, match="too large for this method: n = 20000"):
        F.MultiRobotAssignment.with_depot(big, salesmen=2)
    with pytest.raises(TypeError, match="salesmen must be an integer"):
        F.MultiRobotAssignment.with_depot(big[:5], salesmen=1.5)
    with pytest.raises(ValueError, match="too large for this method"):
        F.SetCoverPlacement.from_geometry(big, big, sensor_range=1.0)


def test_huge_coordinates_are_refused():
    with pytest.raises(ValueError, match=r"regions\[0\]: disk center"):
        F.TSPN(None, [F.Disk((1e308, 0.0), 1.0), F.Disk((0.0, 0.0), 1.0)])
    with pytest.raises(ValueError, match=r"goals\[1\] = \[1e\+200, 0.0\] is not finite \(or beyond 1e15\)"):
        F.MultiGoalTour(None, [(0.0, 0.0), (1e200, 0.0)])
