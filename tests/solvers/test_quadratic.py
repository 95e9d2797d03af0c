"""QuadraticProgram form and the qpsolvers back-end: validation, agreement of inner solvers with a
closed-form optimum and with each other, infeasibility as a status."""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings, strategies as st

from solvers import Status, solve
from solvers.forms import QuadraticProgram

INNER = ["qpsolvers", "qpsolvers:osqp", "qpsolvers:clarabel"]


@pytest.mark.parametrize("method", INNER)
def test_box_qp_closed_form(method):
    # min (x-3)^2 + (y+1)^2 on [0,1]^2 -> (1, 0)
    qp = QuadraticProgram(P=2 * np.eye(2), q=[-6.0, 2.0], lb=[0, 0], ub=[1, 1], c0=10.0)
    r = solve(qp, method)
    assert r.status is Status.OPTIMAL
    assert np.allclose(r.solution, [1, 0], atol=1e-5)
    assert r.objective == pytest.approx(4 + 1, abs=1e-5)


@pytest.mark.parametrize("method", INNER)
def test_equality_and_inequality(method):
    # min x^2 + y^2 s.t. x + y = 1, x <= 0.2 -> (0.2, 0.8)
    qp = QuadraticProgram(P=2 * np.eye(2), q=[0, 0], G=[[1, 0]], h=[0.2], A=[[1, 1]], b=[1])
    r = solve(qp, method)
    assert r.status is Status.OPTIMAL and np.allclose(r.solution, [0.2, 0.8], atol=1e-5)


@pytest.mark.parametrize("method", INNER)
def test_infeasible_is_a_status(method):
    qp = QuadraticProgram(P=np.eye(2), q=[0, 0], G=[[1, 1]], h=[-5], lb=[0, 0], ub=[1, 1])
    assert solve(qp, method).status is Status.INFEASIBLE


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_inner_solvers_agree(seed):
    rng = np.random.default_rng(seed)
    n = 6
    M = rng.standard_normal((n, n))
    qp = QuadraticProgram(P=sp.csc_matrix(M @ M.T + 0.1 * np.eye(n)), q=rng.standard_normal(n),
                          G=rng.standard_normal((3, n)), h=rng.random(3) + 0.1, lb=-np.ones(n), ub=np.ones(n))
    a, b = solve(qp, "qpsolvers:osqp"), solve(qp, "qpsolvers:clarabel")
    assert a.status is b.status is Status.OPTIMAL
    assert a.objective == pytest.approx(b.objective, abs=1e-5)
    assert qp.residual(a.solution) < 1e-5


@pytest.mark.parametrize("kwargs, match", [
    (dict(P=[[1, 2], [0, 1]], q=[0, 0]), "symmetric"),
    (dict(P=np.eye(2), q=[0, np.inf]), "not finite"),
    (dict(P=np.eye(3), q=[0, 0]), "columns"),
    (dict(P=np.eye(2), q=[0, 0], lb=[1, 1], ub=[0, 2]), "exceeds"),
])
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        QuadraticProgram(**kwargs)


def test_unknown_inner_solver():
    qp = QuadraticProgram(P=np.eye(1), q=[1.0])
    with pytest.raises(ValueError, match="not installed"):
        solve(qp, "qpsolvers:nosuchsolver")
