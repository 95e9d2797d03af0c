"""Controllers for the Monte-Carlo check: the LQR feedback of eq. (19) and an input-constrained MPC
whose QPs are solved through a ``solvers`` back-end."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solvers import solve
from solvers.forms import QuadraticProgram

from .navigation import LinearizedNavigation


# ------------------------------------------------------------------------------------- Monte-Carlo
@dataclass(frozen=True)
class LQRController:
    """The closed-form LQR feedback of eq. (18): :math:`\\mathbf u_t = \\mathbf u^\\star_t + L_t(\\boldsymbol\\mu_t - \\mathbf x^\\star_t)`,
    clipped to the robot's input limits when ``clip`` is set."""
    clip: bool = False
    name = "LQR"

    def controls(self, system: LinearizedNavigation, t: int, deviation_estimates: np.ndarray) -> np.ndarray:
        u = system.trajectory.controls[t] + deviation_estimates @ system.L[t].T
        if self.clip:
            lo, hi = system.trajectory.drive.control_limits
            u = np.clip(u, lo, hi)
        return u


@dataclass(frozen=True)
class MPCController:
    r"""Input-constrained model-predictive control on the linearised deviation dynamics.

    At step ``t``, for every run, minimise :math:`\sum_{i=1}^{H} \Delta\mathbf x_{t+i}^\top C\,\Delta\mathbf x_{t+i}
    + \Delta\mathbf u_{t+i-1}^\top D\,\Delta\mathbf u_{t+i-1}` subject to
    :math:`\Delta\mathbf x_{t+i} = A_{t+i}\Delta\mathbf x_{t+i-1} + B_{t+i}\Delta\mathbf u_{t+i-1}`,
    :math:`\Delta\mathbf x_t = \boldsymbol\mu_t - \mathbf x^\star_t` and the input limits
    :math:`u_{\min} \le \mathbf u^\star + \Delta\mathbf u \le u_{\max}`; apply the first input.  The QPs
    of all runs are stacked block-diagonally into one :class:`solvers.quadratic.QuadraticProgram`
    per step and solved with ``method`` (default ``"qpsolvers:osqp"``).
    """

    horizon: int = 8
    method: str = "qpsolvers:osqp"
    name = "MPC"

    def __post_init__(self):
        if not (isinstance(self.horizon, int) and self.horizon >= 1):
            raise ValueError(f"horizon must be a positive integer, got {self.horizon!r}")

    def controls(self, system: LinearizedNavigation, t: int, deviation_estimates: np.ndarray) -> np.ndarray:
        import scipy.sparse as sp


        tr = system.trajectory
        nu = tr.drive.control_dim
        T = tr.num_steps
        H = min(self.horizon, T - 1 - t)
        if H <= 0:
            return np.tile(tr.controls[t], (deviation_estimates.shape[0], 1))
        C, D = system.state_weight, system.input_weight
        # condensed prediction: dx_{i} = Phi_i dx_0 + sum_j Gam_{i,j} du_j  (i = 1..H)
        Phi = np.zeros((H, 3, 3))
        Gam = np.zeros((H, H, 3, nu))
        cur = np.eye(3)
        for i in range(H):
            a, b = system.A[t + i + 1], system.B[t + i + 1]
            cur = a @ cur
            Phi[i] = cur
            for j in range(i):
                Gam[i, j] = a @ Gam[i - 1, j]
            Gam[i, i] = b
        Gm = Gam.transpose(0, 2, 1, 3).reshape(3 * H, nu * H)
        Pm = Phi.reshape(3 * H, 3)
        Cb = np.kron(np.eye(H), C)
        Db = np.kron(np.eye(H), D)
        Hq = Gm.T @ Cb @ Gm + Db
        Hq = 0.5 * (Hq + Hq.T)
        F = Gm.T @ Cb @ Pm  # q = F dx0
        n = deviation_estimates.shape[0]
        q = (deviation_estimates @ F.T).ravel()
        lo, hi = tr.drive.control_limits
        ustar = tr.controls[t:t + H]
        lb = np.tile((lo - ustar).ravel(), n)
        ub = np.tile((hi - ustar).ravel(), n)
        lb = np.minimum(lb, 0.0)
        ub = np.maximum(ub, 0.0)
        qp = QuadraticProgram(P=sp.kron(sp.eye(n), sp.csr_matrix(Hq), format="csc"), q=q, lb=lb, ub=ub)
        res = solve(qp, self.method)
        if not res.status.has_solution:
            raise RuntimeError(f"MPC QP at step {t} ended with {res.status.name}: {res.message}")
        du = np.asarray(res.solution).reshape(n, H, nu)[:, 0, :]
        return tr.controls[t] + du
