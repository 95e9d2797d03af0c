"""The reference battery against every installed back-end, cross-solver agreement, time limits,
LP file round trips and the NETGEN instance."""

from __future__ import annotations

import threading

import highspy
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solvers import FlowNetwork, LinearProgram, Status, UnsupportedForm, flow_to_lp, solve
from solvers.registry import backends_for
from tests.conftest import QUICK, installed

from solvers.forms import CoveringTourProblem

from .reference_problems import COVERING_CASES, FLOW_CASES, LP_CASES, NETGEN_OPTIMUM, market_split, netgen_network

#: cvxpy inner solvers that are exact enough for the battery (first-order SCS/OSQP/PDLP are not)
CVXPY_ACCURATE = ("HIGHS", "SCIP", "SCIPY", "GLOP", "CLARABEL")

#: OR-Tools model_builder inner solvers exact enough for the battery (PDLP is first-order)
ORTOOLS_ACCURATE = ("glop", "scip", "sat")

#: an INFEASIBLE or UNBOUNDED case may also be reported as INFEASIBLE_OR_UNBOUNDED
ACCEPTED = {
    Status.OPTIMAL: {Status.OPTIMAL},
    Status.INFEASIBLE: {Status.INFEASIBLE, Status.INFEASIBLE_OR_UNBOUNDED},
    Status.UNBOUNDED: {Status.UNBOUNDED, Status.INFEASIBLE_OR_UNBOUNDED},
}


def method_names(form_cls, mip: bool = False) -> list[tuple[str, str]]:
    """``(method, kind)`` of every installed back-end for ``form_cls``, with cvxpy's and Pyomo's
    installed inner solvers spelled out."""
    out = []
    for b in backends_for(form_cls):
        if b.name == "cvxpy":
            from solvers.backends.cvxpy_backend import inner_solvers

            out += [(f"cvxpy:{s}", b.kind) for s in inner_solvers(mip=mip) if s in CVXPY_ACCURATE]
        elif b.name == "ortools" and form_cls is LinearProgram:
            out += [(f"ortools:{s}", b.kind) for s in ORTOOLS_ACCURATE if ((s != "glop") if mip else (s != "sat"))]
        elif b.name == "pyomo":
            from solvers.backends.pyomo_backend import inner_solvers

            out += [(f"pyomo:{s}", b.kind) for s in inner_solvers()]
        else:
            out.append((b.name, b.kind))
    return out


LP_METHODS = method_names(LinearProgram, mip=False)
MILP_METHODS = method_names(LinearProgram, mip=True)
FLOW_METHODS = method_names(FlowNetwork)
COVERING_METHODS = method_names(CoveringTourProblem)


def solve_or_skip(form, method, **kw):
    try:
        return solve(form, method, **kw)
    except UnsupportedForm as exc:  # a back-end may refuse an instance it cannot take (stated reason)
        pytest.skip(f"{method} refuses this instance: {exc}")


def check(case_form, case_status, case_objective, res, kind, residual_of=None):
    residual_of = residual_of or case_form.residual
    tol = 1e-6 * max(1.0, abs(case_objective or 0.0))
    if kind != "exact":
        if case_status is Status.OPTIMAL and res.status.has_solution:
            assert res.objective >= case_objective - tol
        return
    assert res.status in ACCEPTED[case_status], (res, res.message)
    if case_status is Status.OPTIMAL:
        assert res.solution is not None
        assert residual_of(res.solution) <= 1e-6, res.message
        assert res.objective == pytest.approx(case_objective, rel=1e-6, abs=1e-6)
        assert res.bound is not None and res.bound <= res.objective + tol
        assert res.gap is not None and res.gap <= 1e-4
    else:
        assert res.solution is None or not res.status.has_solution


def _lp_params():
    return [pytest.param(case, m, kind, id=f"{case.name}-{m}")
            for case in LP_CASES for m, kind in (MILP_METHODS if case.form.is_mip else LP_METHODS)]


@pytest.mark.parametrize("case, method, kind", _lp_params())
def test_lp_battery(case, method, kind):
    res = solve_or_skip(case.form, method)
    check(case.form, case.status, case.objective, res, kind)
    assert res.method == method


@pytest.mark.parametrize("case, method, kind",
                         [pytest.param(c, m, k, id=f"{c.name}-{m}") for c in FLOW_CASES for m, k in FLOW_METHODS])
def test_flow_battery(case, method, kind):
    res = solve_or_skip(case.form, method)
    check(case.form, case.status, case.objective, res, kind)


@pytest.mark.parametrize("case, method, kind",
                         [pytest.param(c, m, k, id=f"{c.name}-lp-{m}") for c in FLOW_CASES for m, k in LP_METHODS])
def test_flow_battery_through_lp(case, method, kind):
    lp = flow_to_lp(case.form)
    res = solve_or_skip(lp, method)
    check(lp, case.status, case.objective, res, kind, residual_of=case.form.residual)


@pytest.mark.parametrize("case, method, kind", [pytest.param(c, m, k, id=f"{c.name}-{m}")
                                                for c in COVERING_CASES for m, k in COVERING_METHODS])
def test_covering_tour_battery(case, method, kind):
    res = solve_or_skip(case.form, method, seed=0)
    assert res.status.has_solution, (res, res.message)
    assert case.form.violations(res.solution) == [], res.message
    assert res.objective == pytest.approx(case.form.length(res.solution))
    if kind == "exact":
        assert res.status is Status.OPTIMAL, res.message
        assert res.objective == pytest.approx(case.objective, abs=1e-9)
        assert res.bound == pytest.approx(case.objective, abs=1e-9)
    else:
        assert res.objective >= case.objective - 1e-9

# --- agreement on random instances -------------------------------------------------------------------

@st.composite
def feasible_bounded_lps(draw):
    """A random LP with a known feasible point inside a finite box (so it is feasible and bounded)."""
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 7)), int(rng.integers(0, 6))
    A = rng.integers(-4, 5, (m, n)).astype(float)
    lower = rng.integers(-5, 1, n).astype(float)
    upper = lower + rng.integers(0, 8, n)
    x0 = lower + rng.random(n) * (upper - lower)
    ax = A @ x0
    kind = rng.integers(0, 4, m)  # 0: equality, 1: >=, 2: <=, 3: ranged
    slack = rng.random(m) * 3
    row_lower = np.where(kind == 2, -np.inf, np.where(kind == 0, ax, ax - slack))
    row_upper = np.where(kind == 1, np.inf, np.where(kind == 0, ax, ax + slack))
    mip = bool(draw(st.booleans()))
    integ = (rng.random(n) < 0.5) if mip else None
    if mip:  # keep the known point feasible: round it and re-centre the rows on it
        x0 = np.where(integ, np.round(x0), x0)
        ax = A @ x0
        row_lower = np.where(kind == 2, -np.inf, np.where(kind == 0, ax, ax - slack))
        row_upper = np.where(kind == 1, np.inf, np.where(kind == 0, ax, ax + slack))
    c = rng.integers(-5, 6, n).astype(float)
    return LinearProgram(c=c, A=A.reshape(m, n), row_lower=row_lower, row_upper=row_upper, col_lower=lower,
                         col_upper=upper, integrality=integ, c0=float(rng.integers(-3, 4)))


@settings(max_examples=8 if QUICK else 25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(feasible_bounded_lps())
def test_lp_back_ends_agree(lp):
    reference = solve(lp, "highs")
    assert reference.status is Status.OPTIMAL
    for method, kind in (MILP_METHODS if lp.is_mip else LP_METHODS):
        try:
            res = solve(lp, method)
        except UnsupportedForm:  # CP-SAT takes all-integer programs only
            continue
        if lp.is_mip and _scipy_milp_solve_error(method, res):
            continue  # scipy's bundled HiGHS fails on some tiny MILPs; see the regression test below
        assert res.status is Status.OPTIMAL, (method, res.message)
        assert lp.residual(res.solution) <= 1e-6, method
        assert res.objective == pytest.approx(reference.objective, rel=1e-6, abs=1e-6), method


def _scipy_milp_solve_error(method, res) -> bool:
    """scipy.optimize.milp (its bundled HiGHS, scipy 1.17) reported 'Solve error': the back-ends
    turn it into an ERROR status, which is the contract for a solver's failure."""
    return (method in ("scipy", "cvxpy:SCIPY") and res.status is Status.ERROR
            and ("Solve error" in res.message or "Solver 'SCIPY' failed" in res.message))


def test_scipy_milp_solve_error_becomes_a_status():
    """A 3-variable MILP (found by the property test above) that scipy.milp 1.17 cannot solve
    ("HiGHS Status 4: Solve error", with or without presolve) while HiGHS 1.16 and SCIP agree:
    the scipy back-ends report ERROR (or, once scipy is fixed, the same optimum), never raise."""
    lp = LinearProgram(c=np.array([5.0, -2.0, 3.0]), A=np.array([[-3.0, 2.0, 2.0]]),
                       row_lower=np.array([-5.8744935]), row_upper=np.array([-5.8744935]),
                       col_lower=np.array([-1.0, -3.0, -3.0]), col_upper=np.array([3.0, -2.0, 1.0]),
                       integrality=np.array([True, False, True]), c0=3.0)
    reference = solve(lp, "highs")
    assert reference.status is Status.OPTIMAL and reference.objective == pytest.approx(-3.1255075)
    for method in ("scipy", "cvxpy:SCIPY"):
        if method not in dict(MILP_METHODS):
            continue
        res = solve(lp, method)
        assert res.status in (Status.ERROR, Status.OPTIMAL), (method, res.status)
        if res.status is Status.OPTIMAL:
            assert res.objective == pytest.approx(reference.objective, abs=1e-6)
        else:
            assert _scipy_milp_solve_error(method, res), res.message


@st.composite
def feasible_flows(draw):
    """A random network whose supplies come from a known flow within the capacities; negative costs
    only on finite arcs, so it is bounded."""
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 8))
    E = int(rng.integers(1, 16))
    tail, head = rng.integers(0, n, E), rng.integers(0, n, E)
    capacity = rng.integers(0, 6, E).astype(float)
    infinite = rng.random(E) < 0.2
    flow0 = np.floor(rng.random(E) * (capacity + 1)).clip(0, capacity)
    capacity[infinite] = np.inf
    weight = rng.integers(-3, 10, E).astype(float)
    weight[infinite] = np.abs(weight[infinite])
    net = FlowNetwork(n, tail, head, capacity, weight, np.zeros(n))
    supply = net.incidence() @ np.where(infinite, flow0 + 2, flow0)
    return FlowNetwork(n, tail, head, capacity, weight, supply)


@settings(max_examples=10 if QUICK else 25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(feasible_flows())
def test_flow_back_ends_agree(net):
    reference = solve(flow_to_lp(net), "highs")
    assert reference.status is Status.OPTIMAL
    for method, kind in FLOW_METHODS:
        try:
            res = solve(net, method)
        except UnsupportedForm:
            continue
        if kind != "exact":
            assert res.objective >= reference.objective - 1e-6
            continue
        assert res.status is Status.OPTIMAL, (method, res.message)
        assert net.residual(res.solution) <= 1e-9, method
        assert res.objective == pytest.approx(reference.objective, abs=1e-6), method
    lp = flow_to_lp(net)
    for method, kind in LP_METHODS:
        res = solve(lp, method)
        assert res.status is Status.OPTIMAL, (method, res.message)
        assert net.residual(res.solution) <= 1e-6, method
        assert res.objective == pytest.approx(reference.objective, abs=1e-6), method


# --- time limits -------------------------------------------------------------------------------------

@pytest.mark.parametrize("method", [m for m, _ in MILP_METHODS])
def test_tiny_time_limit_on_hard_milp(method):
    lp = market_split()
    res = solve_or_skip(lp, method, time_limit=0.01)
    assert res.status in (Status.FEASIBLE, Status.NO_SOLUTION), (res, res.message)
    if res.status is Status.FEASIBLE:
        assert lp.residual(res.solution) <= 1e-6
        assert res.objective >= 0
        if res.bound is not None:
            assert res.bound <= res.objective + 1e-6


def _large_random_flow(arcs: int, seed: int = 1) -> FlowNetwork:
    rng = np.random.default_rng(seed)
    n = arcs // 10
    tail = np.r_[np.arange(n - 1), rng.integers(0, n, arcs - n + 1)]
    head = np.r_[np.arange(1, n), rng.integers(0, n, arcs - n + 1)]  # a path 0 -> n-1 keeps it feasible
    supply = np.zeros(n)
    supply[0], supply[-1] = 50, -50
    return FlowNetwork(n, tail, head, np.full(arcs, np.inf), rng.integers(1, 100, arcs), supply)


def test_networkx_time_limit_stops_the_worker():
    net = _large_random_flow(20_000)
    res = solve(net, "networkx", time_limit=0.01)
    assert res.status is Status.NO_SOLUTION and res.solution is None
    alive = [t for t in threading.enumerate() if t.name == "navopt-flow-worker"]
    for t in alive:
        t.join(5.0)
    assert not any(t.is_alive() for t in alive)


@pytest.mark.skipif(not any(m == "ortools" for m, _ in FLOW_METHODS), reason="ortools is not installed")
def test_ortools_time_limit_kills_the_child():
    import multiprocessing

    from solvers.backends._shared import integer_flow_data
    from solvers.backends.ortools_flow import _run_with_deadline

    net = _large_random_flow(100_000)  # ~0.3 s for SimpleMinCostFlow
    assert _run_with_deadline(integer_flow_data(net), net.num_nodes, 0.005) is None
    assert not multiprocessing.active_children()  # the child was killed and reaped
    res = solve(net, "ortools", time_limit=0.005)
    assert res.status is Status.NO_SOLUTION
    small = FLOW_CASES[0]
    res = solve(small.form, "ortools", time_limit=30)  # the child-process path returns the optimum
    assert res.status is Status.OPTIMAL and res.objective == small.objective


# --- files, refusals, NETGEN -------------------------------------------------------------------------

def _writers():
    from solvers.backends.highs import write_model as highs_write

    out = [("highs", highs_write)]
    if installed("pyomo"):
        from solvers.backends.pyomo_backend import write_model as pyomo_write

        out.append(("pyomo", pyomo_write))
    if installed("ortools"):
        from solvers.backends.ortools_flow import write_model as ortools_write

        out.append(("ortools", ortools_write))
    return out


@pytest.mark.parametrize("writer", _writers(), ids=lambda w: w[0])
@pytest.mark.parametrize("suffix", [".mps", ".lp"])
@pytest.mark.parametrize("case", [c for c in LP_CASES if c.status is Status.OPTIMAL and c.form.num_cols],
                         ids=lambda c: c.name)
def test_written_file_read_back_by_highs(case, suffix, writer, tmp_path):
    path = tmp_path / f"{case.name}{suffix}"
    writer[1](case.form, str(path))
    text = path.read_text()
    assert text.strip()
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    # Pyomo's MPS writes an integer column's infinite upper bound as 10E20: HiGHS reads it as infinite
    # with a warning.  OR-Tools' LP writer leaves out columns used nowhere: HiGHS then sees an empty model.
    assert h.readModel(str(path)) in (highspy.HighsStatus.kOk, highspy.HighsStatus.kWarning)
    h.run()
    assert h.getModelStatus() in (highspy.HighsModelStatus.kOptimal, highspy.HighsModelStatus.kModelEmpty)
    assert h.getInfo().objective_function_value == pytest.approx(case.objective, abs=1e-6)


@pytest.mark.parametrize("method", [m for m in ("networkx", "ortools") if any(m == n for n, _ in FLOW_METHODS)])
def test_flow_back_ends_refuse_irrational_data(method):
    net = FlowNetwork(2, tail=[0], head=[1], capacity=[2], weight=[np.sqrt(2)], supply=[1, -1])
    with pytest.raises(UnsupportedForm, match="weight"):
        solve(net, method)


@pytest.mark.parametrize("method", [m for m in ("networkx", "ortools", "ssp") if any(m == n for n, _ in FLOW_METHODS)]
                         + ["highs"])
def test_netgen_instance(method):
    net = netgen_network()
    res = solve(flow_to_lp(net) if method == "highs" else net, method)
    assert res.status is Status.OPTIMAL, res.message
    assert res.objective == NETGEN_OPTIMUM
    assert net.residual(res.solution) <= 1e-6


def _ortools_in_daemon(queue):  # runs in a daemonic child, which may not fork again
    from tests.solvers.reference_problems import FLOW_CASES as cases

    r = solve(cases[0].form, "ortools", time_limit=30)
    queue.put((r.status.name, r.objective))


@pytest.mark.skipif(not any(m == "ortools" for m, _ in FLOW_METHODS), reason="ortools is not installed")
def test_ortools_time_limit_inside_a_daemonic_worker():
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_ortools_in_daemon, args=(queue,), daemon=True)
    proc.start()
    status, objective = queue.get(timeout=60)
    proc.join(10)
    assert (status, objective) == ("OPTIMAL", FLOW_CASES[0].objective)


@settings(max_examples=10 if QUICK else 25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(feasible_flows(), st.booleans())
def test_ssp_agrees_on_nonnegative_costs(net, simple):
    """ssp on non-negative costs, with parallel / antiparallel arcs and (``simple``) without them:
    the two code paths of its residual-graph construction."""
    w = np.abs(net.weight)
    tail, head, cap = net.tail, net.head, net.capacity
    if simple:  # keep one arc per unordered node pair, no loops
        key = np.minimum(tail, head) * net.num_nodes + np.maximum(tail, head)
        keep = np.unique(key, return_index=True)[1]
        keep = keep[tail[keep] != head[keep]]
        tail, head, cap, w = tail[keep], head[keep], cap[keep], w[keep]
        if not tail.size:
            return
    flow0 = FlowNetwork(net.num_nodes, tail, head, cap, w, np.zeros(net.num_nodes))
    x0 = np.where(np.isinf(cap), 1.0, np.floor(cap / 2))
    net2 = FlowNetwork(net.num_nodes, tail, head, cap, w, flow0.incidence() @ x0)
    reference = solve(flow_to_lp(net2), "highs")
    res = solve(net2, "ssp")
    assert res.status is Status.OPTIMAL, res.message
    assert net2.residual(res.solution) <= 1e-9
    assert res.objective == pytest.approx(reference.objective, abs=1e-6)
