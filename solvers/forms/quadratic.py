r"""The quadratic-program form: :math:`\min \tfrac12 x^\top P x + q^\top x` under linear constraints.

.. math::

    \min_x\; \tfrac12 x^\top P x + q^\top x + c_0 \quad\text{s.t.}\quad G x \le h,\quad A x = b,\quad
    \ell \le x \le u,

with :math:`P` symmetric positive semidefinite — the shape of :mod:`qpsolvers`.  Solved by the
``"qpsolvers"`` back-end (:mod:`solvers.backends.qpsolvers_backend`); its raw solution is the ``x``
vector.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .base import Form, float_vector

__all__ = ["QuadraticProgram"]


def _matrix(name, M, n):
    if M is None:
        return sp.csc_matrix((0, n))
    M = sp.csc_matrix(M if sp.issparse(M) else np.atleast_2d(np.asarray(M, dtype=float)), dtype=float)
    if M.shape[1] != n:
        raise ValueError(f"{name} has {M.shape[1]} columns, expected {n}")
    if not np.isfinite(M.data).all():
        raise ValueError(f"{name} has a non-finite coefficient")
    return M


@dataclass(frozen=True, eq=False)
class QuadraticProgram(Form):
    r"""A convex quadratic program.

    Parameters
    ----------
    P : scipy.sparse matrix or array_like, shape (n, n)
        Symmetric positive semidefinite Hessian (stored as CSC; symmetry is checked).
    q : array_like, shape (n,)
        Linear term.
    G, h : optional
        Inequalities :math:`G x \le h` (``h`` may hold ``inf``).
    A, b : optional
        Equalities :math:`A x = b`.
    lb, ub : array_like, shape (n,), optional
        Variable bounds (default ``-inf`` / ``inf``).
    c0 : float
        Constant offset.

    Examples
    --------
    >>> qp = QuadraticProgram(P=[[2.0, 0], [0, 2]], q=[-2.0, -4], lb=[0, 0], ub=[1, 1])
    >>> qp.num_vars, qp.objective([1, 1])
    (2, -4.0)
    >>> qp.residual([1.5, 0])
    0.5
    """

    P: sp.csc_matrix
    q: np.ndarray
    G: sp.csc_matrix | None = None
    h: np.ndarray | None = None
    A: sp.csc_matrix | None = None
    b: np.ndarray | None = None
    lb: np.ndarray | None = None
    ub: np.ndarray | None = None
    c0: float = 0.0

    form_name = "qp"

    def __post_init__(self) -> None:
        q = np.asarray(self.q, dtype=float).ravel()
        if not np.isfinite(q).all():
            raise ValueError(f"q[{int(np.flatnonzero(~np.isfinite(q))[0])}] is not finite")
        n = q.size
        P = _matrix("P", self.P, n)
        if P.shape != (n, n):
            raise ValueError(f"P must be {n} x {n}, got {P.shape}")
        asym = abs(P - P.T)
        if asym.nnz and asym.max() > 1e-9 * max(1.0, abs(P).max()):
            raise ValueError("P must be symmetric")
        G = _matrix("G", self.G, n)
        A = _matrix("A", self.A, n)
        object.__setattr__(self, "P", P)
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "G", G)
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "h", float_vector("h", self.h, G.shape[0], np.inf))
        b = float_vector("b", self.b, A.shape[0], 0.0) if A.shape[0] else np.zeros(0)
        if not np.isfinite(b).all():
            raise ValueError("b must be finite")
        object.__setattr__(self, "b", b)
        lb = float_vector("lb", self.lb, n, -np.inf)
        ub = float_vector("ub", self.ub, n, np.inf)
        bad = np.flatnonzero(lb > ub)
        if bad.size:
            raise ValueError(f"lb[{bad[0]}] = {lb[bad[0]]} exceeds ub[{bad[0]}] = {ub[bad[0]]}")
        object.__setattr__(self, "lb", lb)
        object.__setattr__(self, "ub", ub)
        object.__setattr__(self, "c0", float(self.c0))

    @property
    def num_vars(self) -> int:
        """Number of variables."""
        return int(self.q.size)

    def objective(self, x) -> float:
        r""":math:`\tfrac12 x^\top P x + q^\top x + c_0`."""
        x = np.asarray(x, dtype=float)
        return float(0.5 * x @ (self.P @ x) + self.q @ x + self.c0)

    def residual(self, x) -> float:
        """Largest violation of any constraint at ``x`` (0 when feasible)."""
        x = np.asarray(x, dtype=float)
        v = [0.0, float(np.max(self.lb - x, initial=0)), float(np.max(x - self.ub, initial=0))]
        if self.G.shape[0]:
            v.append(float(np.max(self.G @ x - self.h, initial=0)))
        if self.A.shape[0]:
            v.append(float(np.max(np.abs(self.A @ x - self.b), initial=0)))
        return max(v)
