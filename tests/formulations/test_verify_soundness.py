"""verify() is sound (issue 13 item 2): a mutated solution is rejected unless it is still feasible,
and verify() never raises from a geometry library -- a Verdict names the violation instead.

The probe's reproduction lines are regression tests; a hypothesis property test mutates a correct
solution of every family of the 'models' suite (non-integral, boolean or out-of-range indices,
NaN / 1e308 / far-away vertices) and checks the verdict.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import formulations as F
from formulations.app.suites import load_suite
from formulations.geometry import PolygonMap
from solvers import solve

from ..conftest import QUICK

INDEX_FIELDS = ("chosen", "order", "routes", "tracked")
POINT_FIELDS = ("polyline", "points")
PREFERRED = ("greedy", "ssp", "2opt", "decoupled", "som-interior", "iterative", "gtsp")


def _solved():
    out, seen = [], set()
    for inst in load_suite("models", quick=True):
        p = inst.problem
        if type(p).__name__ in seen:
            continue
        methods = list(p.methods())
        name = next((m for m in PREFERRED if m in methods), methods[0])
        r = solve(p, name, time_limit=5, seed=0)
        if r.solution is None or not r.status.has_solution:
            continue
        seen.add(type(p).__name__)
        out.append((inst.name, p, r.solution, r.objective))
    return out


SOLVED = _solved()


def _with(sol, attr, value):
    c = copy.copy(sol)
    object.__setattr__(c, attr, value)
    return c


def _index_mutation(value, kind: str, pos: int):
    """A copy of an index container with one entry replaced: never a valid index."""
    if isinstance(value, np.ndarray):
        arr = value.astype(object)
        flat = arr.ravel()
        i = pos % flat.size
        flat[i] = {"half": flat[i] + 0.5, "bool": bool(flat[i] == 1) if flat[i] == 1 else flat[i] + 0.5,
                   "negative": -1, "huge": 10 ** 9}[kind]
        return flat.reshape(value.shape)
    seq = list(value)
    if seq and isinstance(seq[0], (tuple, list)):  # routes: mutate inside one non-empty route
        routes = [list(r) for r in seq]
        nonempty = [k for k, r in enumerate(routes) if r]
        if not nonempty:
            return None
        k = nonempty[pos % len(nonempty)]
        routes[k] = list(_index_mutation(routes[k], kind, pos))
        return tuple(tuple(r) for r in routes)
    if not seq:
        return None
    i = pos % len(seq)
    x = seq[i]
    seq[i] = {"half": x + 0.5, "bool": True if x == 1 else x + 0.5, "negative": -1, "huge": 10 ** 9}[kind]
    return tuple(seq)


def _point_mutation(value, kind: str, pos: int):
    P = np.array(value, dtype=float, copy=True)
    i = pos % len(P)
    if kind == "nan":
        P[i, 0] = np.nan
    elif kind == "huge":
        P[i, 1] = 1e308
    else:
        P[i] += 100.0
    return P


@pytest.mark.skipif(not SOLVED, reason="no family solved")
@settings(max_examples=12 if QUICK else 60, deadline=None, suppress_health_check=list(HealthCheck))
@given(case=st.integers(0, 10 ** 6), field_pick=st.integers(0, 10), pos=st.integers(0, 10 ** 6),
       kind=st.integers(0, 3))
def test_mutated_solutions_are_rejected(case, field_pick, pos, kind):
    name, p, sol, objective = SOLVED[case % len(SOLVED)]
    fields = [f for f in INDEX_FIELDS + POINT_FIELDS if getattr(sol, f, None) is not None
              and not callable(getattr(sol, f)) and len(getattr(sol, f)) > 0]
    if not fields:
        return
    attr = fields[field_pick % len(fields)]
    if attr in INDEX_FIELDS:
        k = ("half", "bool", "negative", "huge")[kind]
        new = _index_mutation(getattr(sol, attr), k, pos)
        if new is None:
            return
        v = p.verify(_with(sol, attr, new))
        assert not v.feasible, f"{name}: {attr} mutated ({k}) accepted: {v}"
    else:
        k = ("nan", "huge", "far", "far")[kind]
        v = p.verify(_with(sol, attr, _point_mutation(getattr(sol, attr), k, pos)))
        if k in ("nan", "huge"):
            assert not v.feasible, f"{name}: {attr} with a {k} vertex accepted: {v}"
        elif v.feasible:  # a detour can stay feasible, but never shortens the route
            assert v.objective is not None and math.isfinite(v.objective)
            assert v.objective >= objective - 1e-6 * max(1.0, abs(objective)), name
    if v.objective is not None:
        assert not math.isnan(v.objective), f"{name}: objective NaN"


# ---------------------------------------------------------------------------- the probe's lines
def test_set_cover_rejects_non_integral_and_boolean_indices():
    p = F.SetCoverPlacement.from_sets([1, 1, 1], [[0, 1], [1, 2], [0, 2]])
    assert p.verify(F.SetCoverSolution((0, 1))).feasible
    for chosen in [(0.5, 1), (0, 2.9), (True, 2), (0, 1.0000001)]:
        v = p.verify(F.SetCoverSolution(chosen))
        assert not v.feasible and "chosen[" in v.violations[0], chosen


def test_robust_placement_rejects_a_fractional_index():
    p = next(i.problem for i in load_suite("models", quick=True)
             if isinstance(i.problem, F.RobustLandmarkPlacement))
    r = solve(p, "greedy")
    chosen = list(r.solution.chosen)
    chosen[0] = chosen[0] + 0.5
    v = p.verify(tuple(chosen))
    assert not v.feasible and "is not an integer" in v.violations[0]


def test_tour_polyline_with_nan_or_huge_vertex_is_rejected():
    m = PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]])
    p = F.MultiGoalTour(m, [(2, 5), (8, 5), (5, 9), (5, 1)])
    r = solve(p, "2opt")
    for bad in (np.nan, 1e308):
        poly = np.array(r.solution.polyline, copy=True)
        poly[1, 0] = bad
        v = p.verify(_with(r.solution, "polyline", poly))
        assert not v.feasible and v.objective is None, v
    nomap = F.MultiGoalTour(None, [(2, 5), (8, 5), (5, 9), (5, 1)])
    r = solve(nomap, "2opt")
    poly = np.vstack([r.solution.polyline[:1], [[3.0, np.nan]], r.solution.polyline[1:]])
    v = nomap.verify(_with(r.solution, "polyline", poly))
    assert not v.feasible and v.objective is None


def test_watchman_route_with_nan_vertex_is_a_verdict():
    p = F.WatchmanRoute(PolygonMap.rectangle(4, 3), math.inf)
    v = p.verify(F.WatchmanTour(np.array([[2.0, 1.5], [np.nan, 1.0], [2.0, 1.5]])))
    assert not v.feasible


def test_tspn_point_outside_the_map_and_nan_vertex():
    p = next(i.problem for i in load_suite("models", quick=True) if i.name == "tspn-map")
    r = solve(p, "gtsp", time_limit=10)
    assert p.verify(r.solution).feasible
    pts = np.array(r.solution.points, copy=True)
    pts[0] = pts[0] + [100.0, 0.0]  # 100 m outside the map (polyline unchanged)
    v = p.verify(_with(r.solution, "points", pts))
    assert not v.feasible and any("outside" in s for s in v.violations), v
    poly = np.array(r.solution.polyline, copy=True)
    poly[1] = np.nan  # was a GEOSException from the free-space test
    v = p.verify(_with(r.solution, "polyline", poly))
    assert not v.feasible and "not finite" in v.violations[0]


def test_multi_robot_verify_rejects_fractional_and_boolean_goals():
    D = np.abs(np.subtract.outer(np.arange(5.0), np.arange(5.0)))
    p = F.MultiRobotAssignment(D, [0], [1, 2, 3, 4])
    assert p.verify(((1, 2, 3, 4),)).feasible
    for routes in [((1.5, 2, 3, 4),), ((True, 2, 3, 4),)]:
        assert not p.verify(routes).feasible
