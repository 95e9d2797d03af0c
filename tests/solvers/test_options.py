"""Issue 14, items 2-4: one spelling of statuses, unknown options refused alike by every method, and
``verbose=True`` showing the solver's own log for every back-end."""

from __future__ import annotations

import inspect
import os

import numpy as np
import pytest

from formulations.app.suites import load_suite
from solvers import LinearProgram, Status, TourProblem, all_backends, solve
from solvers.compare import compare
from solvers.errors import BackendUnavailable, UnsupportedForm

LP = LinearProgram(c=[1.0, 1.0], A=[[1.0, 2.0]], row_lower=[2.0], row_upper=[float("inf")], integrality=[True, True])


# --- item 2: statuses ------------------------------------------------------------------------------
def test_a_status_prints_as_it_compares():
    for s in Status:
        assert str(s) == s.value == f"{s}" and s == s.value
    assert str(Status.OPTIMAL) == "optimal" and "optimal" in repr(solve(LP, "highs"))


def test_the_status_column_holds_the_status_values():
    df = compare({"tiny": LP}, ["highs", "scipy"], executor="inline", progress=False)
    assert set(df.status) == {"optimal"}
    assert (df.status == Status.OPTIMAL).all()


def test_gaps_are_computed_from_the_status_values():
    df = compare({"tiny": LP}, ["highs", "scipy"], executor="inline", progress=False)
    assert df.gap_to_best.notna().all() and (df.gap_to_best == 0).all()


# --- item 3: unknown options -----------------------------------------------------------------------
@pytest.mark.parametrize("method", ["highs", "cvxpy", "pyomo", "scipy", "networkx", "ssp", "ortools"])
def test_a_misspelt_option_of_a_back_end_is_a_type_error_naming_it(method):
    problem = LP if method in ("highs", "cvxpy", "pyomo", "scipy") else None
    if problem is None:
        from solvers import FlowNetwork

        problem = FlowNetwork(2, tail=[0], head=[1], capacity=[1.0], weight=[1.0], supply=[1.0, -1.0])
    if method == "ortools" and isinstance(problem, LinearProgram):
        pytest.skip("covered by the flow form")
    try:
        with pytest.raises(TypeError, match=r"time_limt.*did you mean 'time_limit'.*accepts time_limit, seed"):
            solve(problem, method, time_limt=5)
    except BackendUnavailable as exc:
        pytest.skip(str(exc))


@pytest.mark.parametrize("method, option, value", [("highs-bc", "search", "tree"), ("highs-bc", "upper_bound", "LKH"),
                                                   ("gtsp", "search", "cut")])
def test_a_choice_option_out_of_its_set_is_a_value_error_naming_field_and_value(method, option, value):
    d = np.array([[0, 3, 4, 7], [3, 0, 6, 5], [4, 6, 0, 4], [7, 5, 4, 0]], float)
    with pytest.raises(ValueError, match=rf"{option} must be .*got '{value}'"):
        solve(TourProblem(d), method, **{option: value})


def _model_cases():
    out = []
    for inst in load_suite("models", quick=True):
        seen = set()
        for method in sorted(inst.problem.methods()):
            if method not in seen:
                seen.add(method)
                out.append(pytest.param(inst.problem, method, id=f"{inst.name}-{method}"))
    return out


@pytest.fixture(scope="module")
def model_cases():
    return _model_cases()


def test_every_method_of_every_model_refuses_an_unknown_option(model_cases):
    """``greedy(bogus=1)`` and ``solve(p, "highs", time_limt=5)`` used to succeed silently."""
    quiet = []
    for case in model_cases:
        problem, method = case.values
        try:
            solve(problem, method, time_limit=5, bogus_option=1)
        except (BackendUnavailable, UnsupportedForm):  # (UnsupportedForm is a TypeError)
            continue
        except TypeError as exc:
            assert "bogus_option" in str(exc) and "accepts" in str(exc), (case.id, str(exc))
        else:
            quiet.append(case.id)
    assert not quiet, f"methods that took an unknown option silently: {quiet}"


def test_methods_details_show_the_options():
    from formulations import KDisjointPaths  # noqa: F401  (the suite builds it)

    inst = next(i for i in load_suite("models", quick=True) if type(i.problem).__name__ == "RobustLandmarkPlacement")
    from solvers.model import method_details

    details = method_details(inst.problem)
    assert "lazy" in details["greedy"]["options"] and details["greedy"]["kind"] == "heuristic"
    assert "time_limit" in details["highs"]["options"] if "highs" in details else True


# --- item 4: solver logs ---------------------------------------------------------------------------
def test_every_back_end_takes_verbose():
    missing = []
    for b in all_backends():
        if not b.installed:
            continue
        if "verbose" not in inspect.signature(b.load()).parameters:
            missing.append(b.name)
    assert not missing, f"back-ends without a verbose option: {missing}"


def _tour():
    rng = np.random.default_rng(0)
    p = rng.random((12, 2))
    return TourProblem(np.linalg.norm(p[:, None] - p[None], axis=2))


@pytest.mark.parametrize("method,problem", [("highs", LP), ("cvxpy", LP), ("pyomo", LP), ("scipy", LP),
                                            ("ortools", "tour"), ("highs-bc", "tour")])
def test_verbose_shows_the_solver_log_and_is_quiet_otherwise(method, problem, capfd):
    problem = _tour() if problem == "tour" else problem
    try:
        solve(problem, method, time_limit=5)
    except BackendUnavailable as exc:
        pytest.skip(str(exc))
    quiet = capfd.readouterr()
    assert quiet.out.strip() == "", quiet.out[:300]
    solve(problem, method, time_limit=5, verbose=True)
    loud = capfd.readouterr()
    assert len((loud.out + loud.err).strip().splitlines()) >= 2, (method, loud.out[:300], loud.err[:300])


def test_the_routing_log_shows_after_a_cp_sat_solve_in_the_process(capfd):
    """A CP-SAT solve (the local-cut oracle) initialises absl's logging, after which OR-Tools' INFO log,
    where the routing search log is, no longer reached stderr: ``verbose=True`` showed nothing."""
    pytest.importorskip("ortools")
    from solvers.tours.local_cuts import TourOracle

    P = np.random.default_rng(0).random((16, 2))
    assert TourOracle(16, engine="cp-sat").tour(np.round(100 * np.hypot(*(P[:, None] - P[None]).transpose(2, 0, 1))))
    capfd.readouterr()
    solve(_tour(), "ortools", time_limit=5, verbose=True)
    loud = capfd.readouterr()
    assert len((loud.out + loud.err).strip().splitlines()) >= 2, loud.err[:300]
    solve(_tour(), "ortools", time_limit=5)
    quiet = capfd.readouterr()
    assert (quiet.out + quiet.err).strip() == "", (quiet.out + quiet.err)[:300]


def test_verbose_must_be_a_bool():
    with pytest.raises(TypeError, match="verbose"):
        solve(LP, "highs", verbose="yes")


def test_no_banner_leaks_when_quiet(capfd):
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    solve(LP, "highs")
    assert capfd.readouterr().out == ""
