"""Motion models with noise: the differential drive and the holonomic robot (Beinhofer et al., appendix
eqs. 15–16), angle wrapping and the small linear-algebra helpers of the recursion."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

STATE_DIM = 3


def wrap_angle(a):
    """Angles wrapped to :math:`[-\\pi, \\pi)`.

    Examples
    --------
    >>> round(float(wrap_angle(3 * np.pi / 2)), 6)
    -1.570796
    """
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def inv3_last(M: np.ndarray) -> np.ndarray:
    """Inverse of symmetric 3 × 3 matrices stored as (3, 3, batch) (six cofactors on contiguous rows)."""
    a, b, c = M[0, 0], M[0, 1], M[0, 2]
    e, f, i = M[1, 1], M[1, 2], M[2, 2]
    A_ = e * i - f * f
    B_ = c * f - b * i
    C_ = b * f - c * e
    inv_det = 1.0 / (a * A_ + b * B_ + c * C_)
    out = np.empty_like(M)
    out[0, 0] = A_ * inv_det
    out[0, 1] = out[1, 0] = B_ * inv_det
    out[0, 2] = out[2, 0] = C_ * inv_det
    out[1, 1] = (a * i - c * c) * inv_det
    out[1, 2] = out[2, 1] = (b * c - a * f) * inv_det
    out[2, 2] = (a * e - b * b) * inv_det
    return out


def sandwich(a: np.ndarray, M: np.ndarray) -> np.ndarray:
    """:math:`a M a^\\top` for a (3, 3) matrix and a stack (3, 3, batch) of symmetric matrices."""
    nb = M.shape[2]
    X = (a @ M.reshape(3, -1)).reshape(3, 3, nb)
    return (a @ X.transpose(1, 0, 2).reshape(3, -1)).reshape(3, 3, nb)


def check_spd(name: str, M) -> np.ndarray:
    """``M`` as a symmetric positive-definite float matrix; errors name ``name`` (a scalar or a boolean
    array is not a matrix).

    Examples
    --------
    >>> check_spd("Q", np.eye(2)).shape
    (2, 2)
    >>> check_spd("Q", 1.7)
    Traceback (most recent call last):
    ...
    TypeError: Q must be a matrix, got the scalar 1.7
    """
    raw = np.asarray(M)
    if raw.ndim == 0:
        raise TypeError(f"{name} must be a matrix, got the scalar {M!r}")
    if raw.dtype == bool or not np.issubdtype(raw.dtype, np.number):
        raise TypeError(f"{name} must be a numeric matrix, got dtype {raw.dtype}")
    M = np.atleast_2d(raw.astype(float))
    if M.ndim != 2 or M.shape[0] != M.shape[1]:
        raise ValueError(f"{name} must be a square matrix, got shape {M.shape}")
    if not np.isfinite(M).all():
        raise ValueError(f"{name} has a non-finite entry")
    if not np.allclose(M, M.T, atol=1e-12 * max(1.0, np.abs(M).max())):
        raise ValueError(f"{name} must be symmetric")
    ev = np.linalg.eigvalsh(M)
    if ev.min() <= 0:
        raise ValueError(f"{name} must be positive definite; smallest eigenvalue is {ev.min():.3g}")
    return M


# ------------------------------------------------------------------------------------- robots
def check_drive(drive) -> None:
    if not (drive.dt > 0 and math.isfinite(drive.dt)):
        raise ValueError(f"dt must be a positive number of seconds, got {drive.dt!r}")
    M = check_spd("motion_noise", drive.motion_noise)
    if M.shape != (drive.noise_dim, drive.noise_dim):
        raise ValueError(f"motion_noise must be {drive.noise_dim} x {drive.noise_dim} for a {drive.name}, "
                         f"got {M.shape}")
    object.__setattr__(drive, "motion_noise", M)


@dataclass(frozen=True)
class DifferentialDrive:
    r"""Differential-drive robot: control :math:`\mathbf u = [v, \omega]` held for ``dt`` seconds,
    motion noise :math:`\mathbf m \sim \mathcal N(0, M)` added to the controls.

    .. math:: x' = x + (v + m_v)\,\Delta t \cos\theta,\quad y' = y + (v + m_v)\,\Delta t\sin\theta,
              \quad \theta' = \theta + (\omega + m_\omega)\,\Delta t .

    Parameters
    ----------
    dt : float
        Time step in seconds.
    motion_noise : array_like, shape (2, 2)
        :math:`M` (covariance of the control noise, (m/s)² and (rad/s)²); positive definite.
    max_speed, max_turn_rate : float
        Input limits (used by the MPC controller).

    Examples
    --------
    >>> r = DifferentialDrive(dt=1.0)
    >>> r.motion(np.array([[0.0, 0.0, 0.0]]), np.array([[1.0, 0.0]])).round(3).tolist()
    [[1.0, 0.0, 0.0]]
    """

    dt: float = 0.5
    motion_noise: Any = ((0.1 ** 2, 0.0), (0.0, 0.1 ** 2))
    max_speed: float = 1.0
    max_turn_rate: float = 1.5

    control_dim = 2
    noise_dim = 2
    name = "differential drive"

    def __post_init__(self):
        check_drive(self)

    @property
    def control_limits(self):
        """``(lower, upper)`` arrays of the inputs."""
        return (np.array([-self.max_speed, -self.max_turn_rate]), np.array([self.max_speed, self.max_turn_rate]))

    def motion(self, x, u, m=None):
        """:math:`f(\\mathbf x, \\mathbf u, \\mathbf m)`, vectorised over leading axes."""
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        if m is not None:
            u = u + m
        th = x[..., 2]
        out = np.empty(np.broadcast_shapes(x.shape, u.shape[:-1] + (3,)))
        out[..., 0] = x[..., 0] + u[..., 0] * self.dt * np.cos(th)
        out[..., 1] = x[..., 1] + u[..., 0] * self.dt * np.sin(th)
        out[..., 2] = th + u[..., 1] * self.dt
        return out

    def jacobians(self, x, u):
        """:math:`A = \\partial f/\\partial \\mathbf x`, :math:`B = \\partial f/\\partial \\mathbf u`,
        :math:`V = \\partial f/\\partial \\mathbf m` at ``(x, u, 0)`` (eq. 17), batched over rows."""
        x = np.atleast_2d(x)
        u = np.atleast_2d(u)
        n = x.shape[0]
        th, v, dt = x[:, 2], u[:, 0], self.dt
        A = np.tile(np.eye(3), (n, 1, 1))
        A[:, 0, 2] = -v * dt * np.sin(th)
        A[:, 1, 2] = v * dt * np.cos(th)
        B = np.zeros((n, 3, 2))
        B[:, 0, 0] = dt * np.cos(th)
        B[:, 1, 0] = dt * np.sin(th)
        B[:, 2, 1] = dt
        return A, B, B.copy()


@dataclass(frozen=True)
class HolonomicDrive:
    r"""Holonomic (omnidirectional, e.g. Mecanum) robot: control :math:`[v_x, v_y, \omega]` in the
    robot frame, noise added to the controls.

    .. math:: \begin{bmatrix}x'\\y'\end{bmatrix} = \begin{bmatrix}x\\y\end{bmatrix}
              + \Delta t\, R(\theta) \begin{bmatrix}v_x + m_x\\v_y + m_y\end{bmatrix},\quad
              \theta' = \theta + (\omega + m_\omega)\Delta t .

    Examples
    --------
    >>> r = HolonomicDrive(dt=1.0)
    >>> r.motion(np.array([0.0, 0.0, np.pi / 2]), np.array([1.0, 0.0, 0.0])).round(3).tolist()
    [0.0, 1.0, 1.571]
    """

    dt: float = 0.5
    motion_noise: Any = ((0.1 ** 2, 0, 0), (0, 0.1 ** 2, 0), (0, 0, 0.1 ** 2))
    max_speed: float = 1.0
    max_turn_rate: float = 1.5

    control_dim = 3
    noise_dim = 3
    name = "holonomic drive"

    def __post_init__(self):
        check_drive(self)

    @property
    def control_limits(self):
        s, w = self.max_speed, self.max_turn_rate
        return np.array([-s, -s, -w]), np.array([s, s, w])

    def motion(self, x, u, m=None):
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        if m is not None:
            u = u + m
        th = x[..., 2]
        c, s = np.cos(th), np.sin(th)
        out = np.empty(np.broadcast_shapes(x.shape, u.shape[:-1] + (3,)))
        out[..., 0] = x[..., 0] + self.dt * (c * u[..., 0] - s * u[..., 1])
        out[..., 1] = x[..., 1] + self.dt * (s * u[..., 0] + c * u[..., 1])
        out[..., 2] = th + self.dt * u[..., 2]
        return out

    def jacobians(self, x, u):
        x = np.atleast_2d(x)
        u = np.atleast_2d(u)
        n = x.shape[0]
        th, dt = x[:, 2], self.dt
        c, s = np.cos(th), np.sin(th)
        A = np.tile(np.eye(3), (n, 1, 1))
        A[:, 0, 2] = dt * (-s * u[:, 0] - c * u[:, 1])
        A[:, 1, 2] = dt * (c * u[:, 0] - s * u[:, 1])
        B = np.zeros((n, 3, 3))
        B[:, 0, 0], B[:, 0, 1] = dt * c, -dt * s
        B[:, 1, 0], B[:, 1, 1] = dt * s, dt * c
        B[:, 2, 2] = dt
        return A, B, B.copy()
