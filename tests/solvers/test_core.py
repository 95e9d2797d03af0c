"""The registry, results and ``solve()``: names, refusals, messages, gaps; and each back-end's own
refusals and options."""

from __future__ import annotations

import numpy as np
import pytest

from solvers import (BackendUnavailable, FlowNetwork, LinearProgram, Result, SolverError, Status, UnsupportedForm,
                     Verdict, flow_to_lp, relative_gap, solve)
from solvers.registry import Backend, all_backends, backend_names, backends_for, find_backend, split_method
from tests.conftest import installed

from .reference_problems import FLOW_CASES, LP_CASES

LP = LP_CASES[0].form          # lp_two_rows, optimum -2.8
MILP = next(c.form for c in LP_CASES if c.name == "milp_differs_from_lp")  # optimum -4
NET = FLOW_CASES[0].form       # flow_two_paths, optimum 7


# --- registry ----------------------------------------------------------------------------------------

def test_every_backend_entry_is_well_formed_and_unique():
    seen = set()
    for b in all_backends():
        assert (b.name, b.form) not in seen, b
        seen.add((b.name, b.form))
        assert b.kind in ("exact", "heuristic", "bound")
        assert ":" in b.function and b.description
    assert {"highs", "scipy", "cvxpy", "pyomo"} <= {b.name for b in backends_for(LinearProgram, installed_only=False)}
    assert {"networkx", "ortools"} <= {b.name for b in backends_for(FlowNetwork, installed_only=False)}


def test_backends_are_loadable_when_installed():
    for b in all_backends():
        if b.installed:
            assert callable(b.load())


def test_split_method():
    assert split_method("cvxpy:SCIP") == ("cvxpy", "SCIP")
    assert split_method("highs") == ("highs", None)


def test_find_backend_refusals():
    with pytest.raises(ValueError, match="known back-ends: .*highs"):
        find_backend("no-such-solver", LinearProgram)
    with pytest.raises(UnsupportedForm, match="FlowNetwork"):
        find_backend("networkx", LinearProgram)
    assert find_backend("ortools", FlowNetwork).function.startswith("solvers.backends.ortools_flow")


def test_unavailable_backend_names_the_extra():
    b = Backend("phantom", LinearProgram, "nowhere:solve", ("navopt_no_such_package",), "phantom-extra")
    assert not b.installed
    with pytest.raises(BackendUnavailable, match=r"navopt_no_such_package.*navopt\[phantom-extra\]"):
        b.load()


def test_unknown_method_lists_names():
    with pytest.raises(ValueError) as err:
        solve(LP, "simplex-by-hand")
    for name in backend_names():
        assert name in str(err.value)


# --- results -----------------------------------------------------------------------------------------

def test_relative_gap_and_result_gap():
    assert relative_gap(110.0, 100.0) == pytest.approx(10 / 110)
    assert relative_gap(0.0, 0.0) == 0.0
    assert relative_gap(None, 1.0) is None
    r = Result(Status.FEASIBLE, objective=10.0, bound=8.0)
    assert r.gap == pytest.approx(0.2)
    assert Result(Status.NO_SOLUTION, bound=8.0).gap is None
    assert "gap=0.2" in repr(r)


def test_ensure_optimal():
    ok = Result(Status.OPTIMAL, objective=1.0, bound=1.0)
    assert ok.ensure_optimal() is ok
    with pytest.raises(SolverError, match="(?i)infeasible"):
        Result(Status.INFEASIBLE, method="highs").ensure_optimal()


def test_status_and_verdict():
    assert {s for s in Status if s.has_solution} == {Status.OPTIMAL, Status.FEASIBLE}
    assert bool(Verdict(True, 1.0)) and not Verdict(False, None, ("x < 0",))


# --- solve() -----------------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, field", [({"time_limit": 0}, "time_limit"), ({"time_limit": float("nan")}, "time_limit"),
                                           ({"seed": -1}, "seed"), ({"threads": 0}, "threads")])
def test_solve_rejects_bad_common_options(kwargs, field):
    with pytest.raises(ValueError, match=field):
        solve(LP, "highs", **kwargs)


def test_solve_rejects_non_problems():
    with pytest.raises(TypeError, match="model or form"):
        solve(np.eye(2), "highs")


def test_solve_fills_method_timing_and_bound():
    r = solve(NET, "networkx")
    assert r.method == "networkx" and r.timings["solve"] >= 0
    assert r.bound == r.objective == 7.0


# --- per-back-end refusals and options ---------------------------------------------------------------

@pytest.mark.skipif(not installed("cvxpy"), reason="cvxpy is not installed")
def test_cvxpy_refusals_and_names():
    with pytest.raises(UnsupportedForm, match="CLARABEL cannot take integer"):
        solve(MILP, "cvxpy:CLARABEL")
    with pytest.raises(BackendUnavailable, match="NO_SUCH_SOLVER.*installed: "):
        solve(LP, "cvxpy:no_such_solver")
    r = solve(LP, "cvxpy:highs")  # inner names are case-insensitive
    assert r.status is Status.OPTIMAL and "cvxpy:HIGHS" in r.message
    assert r.objective == pytest.approx(-2.8)


@pytest.mark.skipif(not installed("pyomo"), reason="pyomo is not installed")
def test_pyomo_unavailable_solver_says_what_to_install():
    from solvers.backends.pyomo_backend import inner_solvers

    missing = [s for s in ("cbc", "glpk") if s not in inner_solvers()]
    if not missing:
        pytest.skip("cbc and glpk are both installed here")
    with pytest.raises(BackendUnavailable, match="apt-get install"):
        solve(LP, f"pyomo:{missing[0]}")


@pytest.mark.skipif(not installed("pyomo"), reason="pyomo is not installed")
def test_pyomo_model_is_built_blockwise():
    from solvers.backends.pyomo_backend import build_model

    m = build_model(LP_CASES[1].form)  # free columns, one equality and one >= row
    assert [m.x[j].bounds for j in range(2)] == [(None, None), (None, None)]
    assert m.rows[0].equality and not m.rows[1].equality and m.rows[1].lower == -4


@pytest.mark.parametrize("method", ["highs", "scipy", "cvxpy", "pyomo"])
def test_lp_back_ends_take_seeds_and_threads(method):
    a = solve(MILP, method, seed=3, threads=1)
    b = solve(MILP, method, seed=3, threads=1)
    assert a.status is Status.OPTIMAL and a.objective == b.objective == -4.0
    assert np.array_equal(a.solution, b.solution)


def test_flow_back_ends_take_rational_data_in_their_own_units():
    net = FlowNetwork(3, tail=[0, 1, 0], head=[1, 2, 2], capacity=[0.75, 0.75, 1 / 3], weight=[0.5, 0.5, 1.25],
                      supply=[1, 0, -1])
    ref = solve(flow_to_lp(net), "highs")
    for method in ("networkx", "ortools"):
        r = solve(net, method)
        assert r.status is Status.OPTIMAL
        assert net.residual(r.solution) <= 1e-12
        assert r.objective == pytest.approx(ref.objective, abs=1e-12)


@pytest.mark.parametrize("method", ["networkx", "ortools", "scipy"])
def test_back_ends_without_inner_solvers_refuse_one(method):
    form = LP if method == "scipy" else NET
    with pytest.raises(UnsupportedForm, match="no inner solvers"):
        solve(form, f"{method}:fast")


def test_flow_back_ends_refuse_unknown_options():
    for method in ("networkx", "ortools"):
        with pytest.raises(TypeError, match="unknown options"):
            solve(NET, method, pivot_rule="dantzig")


def test_flow_back_ends_refuse_costs_that_would_overflow():
    net = FlowNetwork(2, tail=[0], head=[1], capacity=[1e6], weight=[1e15], supply=[1e6, -1e6])
    for method in ("networkx", "ortools"):
        with pytest.raises(UnsupportedForm, match="overflow"):
            solve(net, method)
    assert solve(flow_to_lp(net), "highs").objective == pytest.approx(1e21)
