r"""Motion and sensing uncertainty: the linearised LQG navigation cycle of Beinhofer et al. (appendix).

A robot with state :math:`\mathbf x = [x, y, \theta]` follows a desired trajectory
:math:`(\mathbf x^\star_t, \mathbf u^\star_t)`.  Its noisy motion model
:math:`\mathbf x_{t} = f(\mathbf x_{t-1}, \mathbf u_{t-1}, \mathbf m_t)` (:class:`DifferentialDrive`,
:class:`HolonomicDrive`), a range-bearing landmark sensor
:math:`\mathbf z = h(\mathbf x, L) + \mathbf n` with a circular field of view
(:class:`RangeBearingSensor`), a Kalman filter linearised around the desired trajectory and the LQR
feedback of eq. (19) give the a-priori covariance of the deviation :math:`\hat S_t^{\mathcal A}`
through the recursion of eqs. (20)–(21) (:class:`LinearizedNavigation`).  Landmarks count as
observed at time :math:`t` only under the conservative observability of eq. (6): from every pose in
the disk of radius :math:`c\sqrt{\epsilon_t}` around :math:`\mathbf x^\star_t`, with
:math:`c^2 = \chi^2_{3}(1-\delta)` (:func:`conservative_observability`).

Because the landmarks enter the Kalman filter only through the information
:math:`J_t(\mathcal A) = \sum_{L} H_{t,L}^\top N^{-1} H_{t,L}` (information form), the recursion is
evaluated for many landmark sets at once (numpy, batched over sets).  Two equivalent recursions are
offered: the paper's joint :math:`6\times 6` recursion of :math:`\hat R_t` (eqs. 20–21) and the
:math:`3\times 3` one :math:`\hat S_t = \hat U_t + \hat P_t`,
:math:`\hat U_t = (A_t + B_t L_{t-1}) \hat U_{t-1} (\cdot)^\top + \hat P^-_t - \hat P_t`
(orthogonality of the estimate and its error in the linear system); the tests check they agree.

:func:`monte_carlo` simulates the non-linear robot with an EKF (vectorised over runs) to check the
linearisation, as in the paper's §VI-A, with an LQR or an input-constrained MPC controller
(:class:`MPCController`, QPs solved through :mod:`solvers.backends.qpsolvers_backend`).

References
----------
M. Beinhofer, J. Müller, A. Krause, W. Burgard, "Robust Landmark Selection for Mobile Robot
Navigation", IROS 2013: §III (eq. 1), §IV-A (eq. 6, Fig. 2), §VI (5 m range, δ = 1 %), appendix
(eqs. 15–21).  J. van den Berg, P. Abbeel, K. Goldberg, "LQG-MP", RSS 2010.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

__all__ = [
    "DifferentialDrive", "HolonomicDrive", "RangeBearingSensor", "Trajectory", "lqr_gains",
    "observability_radius", "visibility_matrix", "conservative_observability", "LinearizedNavigation",
    "sweeping_trajectory", "surveillance_trajectory", "random_goal_trajectory", "LQRController",
    "MPCController", "MonteCarloResult", "monte_carlo", "wrap_angle", "confidence_ellipse",
]

STATE_DIM = 3


def wrap_angle(a):
    """Angles wrapped to :math:`[-\\pi, \\pi)`.

    Examples
    --------
    >>> round(float(wrap_angle(3 * np.pi / 2)), 6)
    -1.570796
    """
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def _inv3_last(M: np.ndarray) -> np.ndarray:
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


def _sandwich(a: np.ndarray, M: np.ndarray) -> np.ndarray:
    """:math:`a M a^\\top` for a (3, 3) matrix and a stack (3, 3, batch) of symmetric matrices."""
    nb = M.shape[2]
    X = (a @ M.reshape(3, -1)).reshape(3, 3, nb)
    return (a @ X.transpose(1, 0, 2).reshape(3, -1)).reshape(3, 3, nb)


def check_spd(name: str, M) -> np.ndarray:
    M = np.atleast_2d(np.asarray(M, dtype=float))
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
def _check_drive(drive) -> None:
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
        _check_drive(self)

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
        _check_drive(self)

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


# ------------------------------------------------------------------------------------- sensor
@dataclass(frozen=True)
class RangeBearingSensor:
    r"""Range-bearing landmark sensor with a circular field of view (paper §VI: 5 m range).

    :math:`h(\mathbf x, L) = [\lVert L - p\rVert,\ \operatorname{atan2}(L_y - y, L_x - x) - \theta]`,
    noise :math:`\mathbf n \sim \mathcal N(0, N)`, :math:`N = \operatorname{diag}(\sigma_r^2, \sigma_b^2)`
    per observed landmark.

    Parameters
    ----------
    sensor_range : float
        Metres (5 in the paper).
    range_noise, bearing_noise : float
        Standard deviations :math:`\sigma_r` (m) and :math:`\sigma_b` (rad).
    field_of_view : float
        Opening angle in radians; :math:`2\pi` is the paper's circular (360°) field of view.

    Examples
    --------
    >>> s = RangeBearingSensor()
    >>> s.measure(np.array([0.0, 0.0, 0.0]), np.array([[3.0, 4.0]])).round(4).tolist()
    [[5.0, 0.9273]]
    """

    sensor_range: float = 5.0
    range_noise: float = 0.5
    bearing_noise: float = 0.15
    field_of_view: float = 2 * np.pi

    def __post_init__(self):
        for nm in ("sensor_range", "range_noise", "bearing_noise"):
            v = getattr(self, nm)
            if not (isinstance(v, (int, float)) and v > 0 and math.isfinite(v)):
                raise ValueError(f"{nm} must be a positive number, got {v!r}")
        if not 0 < self.field_of_view <= 2 * np.pi + 1e-12:
            raise ValueError(f"field_of_view must be in (0, 2 pi], got {self.field_of_view!r}")

    @property
    def noise(self) -> np.ndarray:
        """:math:`N` for one landmark."""
        return np.diag([self.range_noise ** 2, self.bearing_noise ** 2])

    def measure(self, x, landmarks):
        """Noise-free :math:`h`, shape ``x.shape[:-1] + (len(landmarks), 2)``."""
        x = np.asarray(x, dtype=float)
        L = np.asarray(landmarks, dtype=float)
        dx = L[:, 0] - x[..., 0, None]
        dy = L[:, 1] - x[..., 1, None]
        return np.stack([np.hypot(dx, dy), wrap_angle(np.arctan2(dy, dx) - x[..., 2, None])], axis=-1)

    def jacobian(self, x, landmarks):
        """:math:`H = \\partial h/\\partial \\mathbf x`, shape ``x.shape[:-1] + (len(L), 2, 3)``."""
        x = np.asarray(x, dtype=float)
        L = np.asarray(landmarks, dtype=float)
        dx = L[:, 0] - x[..., 0, None]
        dy = L[:, 1] - x[..., 1, None]
        q = np.maximum(dx * dx + dy * dy, 1e-12)
        r = np.sqrt(q)
        H = np.zeros(dx.shape + (2, 3))
        H[..., 0, 0] = -dx / r
        H[..., 0, 1] = -dy / r
        H[..., 1, 0] = dy / q
        H[..., 1, 1] = -dx / q
        H[..., 1, 2] = -1.0
        return H

    def information(self, x, landmarks):
        """:math:`H^\\top N^{-1} H` per (state, landmark), shape ``(..., len(L), 3, 3)``."""
        H = self.jacobian(x, landmarks)
        w = np.array([1 / self.range_noise ** 2, 1 / self.bearing_noise ** 2])
        return np.einsum("...ki,k,...kj->...ij", H, w, H)


# ------------------------------------------------------------------------------------- trajectories
@dataclass(frozen=True, eq=False)
class Trajectory:
    r"""A desired trajectory :math:`((\mathbf x^\star_1, \mathbf u^\star_1), \dots, (\mathbf x^\star_T, \mathbf u^\star_T))`.

    ``controls[t]`` is applied from step ``t`` to ``t + 1`` (the last row is unused);
    ``states[t + 1] = drive.motion(states[t], controls[t])`` holds exactly.

    Examples
    --------
    >>> tr = Trajectory.from_waypoints([(0, 0), (2, 0), (2, 2)], DifferentialDrive(dt=0.5), speed=1.0)
    >>> tr.num_steps, tr.states[-1].round(6).tolist()
    (13, [2.0, 2.0, 1.570796])
    """

    states: np.ndarray
    controls: np.ndarray
    drive: Any

    def __post_init__(self):
        s = np.asarray(self.states, dtype=float)
        u = np.asarray(self.controls, dtype=float)
        if s.ndim != 2 or s.shape[1] != 3 or s.shape[0] < 2:
            raise ValueError(f"states must have shape (T, 3) with T >= 2, got {s.shape}")
        if u.shape != (s.shape[0], self.drive.control_dim):
            raise ValueError(f"controls must have shape ({s.shape[0]}, {self.drive.control_dim}), got {u.shape}")
        if not (np.isfinite(s).all() and np.isfinite(u).all()):
            raise ValueError("states and controls must be finite")
        s.setflags(write=False)
        u.setflags(write=False)
        object.__setattr__(self, "states", s)
        object.__setattr__(self, "controls", u)

    @property
    def num_steps(self) -> int:
        """:math:`T`."""
        return int(self.states.shape[0])

    @property
    def length(self) -> float:
        """Path length in metres."""
        return float(np.hypot(*np.diff(self.states[:, :2], axis=0).T).sum())

    @classmethod
    def from_waypoints(cls, waypoints, drive=None, speed: float = 0.5, turn_rate: float = 1.0,
                       initial_heading: float | None = None) -> "Trajectory":
        """Turn in place towards the next waypoint, then drive straight to it; each turn and each
        straight is split into equal steps of at most ``turn_rate * dt`` rad and ``speed * dt`` m
        (constant speed per segment, fixed time step)."""
        drive = DifferentialDrive() if drive is None else drive
        if not speed > 0 or not turn_rate > 0:
            raise ValueError(f"speed and turn_rate must be positive, got {speed!r}, {turn_rate!r}")
        wp = np.asarray(waypoints, dtype=float)
        if wp.ndim != 2 or wp.shape[1] != 2 or len(wp) < 2:
            raise ValueError(f"waypoints must have shape (n >= 2, 2), got {wp.shape}")
        dt = drive.dt
        th = math.atan2(wp[1, 1] - wp[0, 1], wp[1, 0] - wp[0, 0]) if initial_heading is None else initial_heading
        states = [np.array([wp[0, 0], wp[0, 1], th])]
        controls = []

        def push(u):
            u_full = np.zeros(drive.control_dim)
            u_full[0] = u[0]
            u_full[-1] = u[1]
            controls.append(u_full)
            states.append(drive.motion(states[-1], u_full))

        for a, b in zip(wp[:-1], wp[1:]):
            d = float(np.hypot(*(b - a)))
            if d < 1e-12:
                continue
            turn = float(wrap_angle(math.atan2(b[1] - a[1], b[0] - a[0]) - states[-1][2]))
            if abs(turn) > 1e-9:
                n = math.ceil(abs(turn) / (turn_rate * dt) - 1e-9)
                for _ in range(n):
                    push((0.0, turn / (n * dt)))
            n = math.ceil(d / (speed * dt) - 1e-9)
            for _ in range(n):
                push((d / (n * dt), 0.0))
        controls.append(np.zeros(drive.control_dim))
        return cls(np.array(states), np.array(controls), drive)

    def plot(self, ax=None, **kw):
        """Draw the path."""
        import matplotlib.pyplot as plt

        ax = ax if ax is not None else plt.gca()
        ax.plot(self.states[:, 0], self.states[:, 1], color=kw.pop("color", "tab:blue"), lw=kw.pop("lw", 1.2), **kw)
        ax.set_aspect("equal")
        return ax


def sweeping_trajectory(width: float = 12.0, height: float = 10.0, lane_spacing: float = 2.0, margin: float = 1.0,
                        drive=None, speed: float = 0.5) -> Trajectory:
    """Boustrophedon sweeping pattern over ``width × height`` (paper Fig. 3 left; the scene is not
    given numerically in the paper and is built to its description).

    Examples
    --------
    >>> sweeping_trajectory().num_steps > 100
    True
    """
    ys = np.arange(margin, height - margin + 1e-9, lane_spacing)
    wps = []
    for i, y in enumerate(ys):
        xs = (margin, width - margin) if i % 2 == 0 else (width - margin, margin)
        wps += [(xs[0], y), (xs[1], y)]
    return Trajectory.from_waypoints(wps, drive, speed=speed)


def surveillance_trajectory(drive=None, speed: float = 0.5) -> Trajectory:
    """A patrol loop around the two obstacles of the surveillance scene (paper Fig. 3 right; built
    to its description) in a 14 m × 10 m room.

    Examples
    --------
    >>> surveillance_trajectory().num_steps > 100
    True
    """
    wps = [(1.5, 1.5), (12.5, 1.5), (12.5, 8.5), (7.0, 8.5), (7.0, 1.5), (7.0, 8.5), (1.5, 8.5), (1.5, 1.5)]
    return Trajectory.from_waypoints(wps, drive, speed=speed)


def random_goal_trajectory(seed: int, num_goals: int = 6, size: float = 15.0, margin: float = 1.0,
                           drive=None, speed: float = 0.5) -> Trajectory:
    """Straight segments connecting ``num_goals`` goals sampled uniformly in a ``size × size`` area
    (paper §VI-B: six goals in 15 m × 15 m); seeded.

    Examples
    --------
    >>> a, b = random_goal_trajectory(3), random_goal_trajectory(3)
    >>> bool(np.array_equal(a.states, b.states))
    True
    """
    rng = np.random.default_rng(seed)
    goals = rng.uniform(margin, size - margin, size=(num_goals, 2))
    return Trajectory.from_waypoints(goals, drive, speed=speed)


# ------------------------------------------------------------------------------------- control
def lqr_gains(A, B, C, D):
    r"""The finite-horizon LQR feedback matrices of eq. (19).

    :math:`E_T = C`, :math:`L_t = -(B_{t+1}^\top E_{t+1} B_{t+1} + D)^{-1} B_{t+1}^\top E_{t+1} A_{t+1}`,
    :math:`E_t = C + A_{t+1}^\top E_{t+1} A_{t+1} + A_{t+1}^\top E_{t+1} B_{t+1} L_t`.

    Parameters
    ----------
    A, B : array_like, shape (T, 3, 3) and (T, 3, nu)
        ``A[t]``, ``B[t]`` are the Jacobians of the step from ``t - 1`` to ``t`` (``A[0]`` unused).
    C, D : array_like
        Positive-definite state and input weights.

    Returns
    -------
    numpy.ndarray, shape (T, nu, 3)
        ``L[t]`` for ``t = 0 .. T - 2`` (``L[T - 1] = 0``).

    Examples
    --------
    >>> A = np.tile(np.eye(3), (3, 1, 1)); B = np.tile(np.eye(3), (3, 1, 1))
    >>> L = lqr_gains(A, B, np.eye(3), np.eye(3))
    >>> round(float(L[1, 0, 0]), 3)
    -0.5
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    T, nu = A.shape[0], B.shape[2]
    E = np.array(C, dtype=float)
    L = np.zeros((T, nu, 3))
    for t in range(T - 2, -1, -1):
        a, b = A[t + 1], B[t + 1]
        L[t] = -np.linalg.solve(b.T @ E @ b + D, b.T @ E @ a)
        E = C + a.T @ E @ a + a.T @ E @ b @ L[t]
        E = 0.5 * (E + E.T)
    return L


# ------------------------------------------------------------------------------------- observability
def observability_radius(epsilon, delta: float = 0.01, dim: int = STATE_DIM):
    r"""Radius :math:`c\sqrt{\epsilon_t}` of the sphere K of eq. (6), :math:`c^2 = \chi^2_{\dim}(1-\delta)`.

    Every Gaussian whose covariance has trace at most :math:`\epsilon` puts at least
    :math:`1-\delta` of its mass in this sphere.

    Examples
    --------
    >>> round(float(observability_radius(0.05)), 4)
    0.7531
    """
    from scipy.stats import chi2

    if not 0 < delta < 1:
        raise ValueError(f"delta must be in (0, 1), got {delta!r}")
    return np.sqrt(chi2.ppf(1 - delta, dim)) * np.sqrt(np.asarray(epsilon, dtype=float))


def obstacle_union(obstacles, erosion: float = 1e-3):
    import shapely
    from shapely.geometry import Polygon
    from shapely.ops import unary_union

    geoms = []
    for i, ob in enumerate(obstacles or ()):
        g = ob if hasattr(ob, "geom_type") else Polygon(np.asarray(ob, dtype=float))
        if not g.is_valid:
            raise ValueError(f"obstacles[{i}] is not a valid polygon ({shapely.is_valid_reason(g)})")
        geoms.append(g)
    if not geoms:
        return None, None
    u = unary_union(geoms)
    blocker = u.buffer(-erosion) if erosion > 0 else u
    shapely.prepare(blocker)
    return u, blocker


def visibility_matrix(points, landmarks, sensor_range: float, obstacles=(), *, headings=None,
                      field_of_view: float = 2 * np.pi, margin=0.0, occlusion: bool = True,
                      disk_vertices: int = 16) -> np.ndarray:
    """Which landmarks are observable from every position within ``margin`` of each point.

    A landmark is observable from point ``i`` when (a) it is within ``sensor_range - margin_i``,
    (b) for a limited field of view, inside the opening angle around ``headings[i]`` reduced by the
    heading uncertainty ``margin_i`` and the angular radius of the disk, and (c) with occlusion, the
    convex hull of the disk of radius ``margin_i`` and the landmark (the shaded area of Fig. 2) does
    not meet the interior of the obstacles (a landmark on a wall is seen from its free side).

    Returns
    -------
    numpy.ndarray of bool, shape (len(points), len(landmarks))

    Examples
    --------
    >>> from shapely.geometry import box
    >>> pts = np.array([[0.0, 0.0]]); lms = np.array([[4.0, 0.0], [0.0, 3.0]])
    >>> visibility_matrix(pts, lms, 5.0, [box(1.8, -1, 2.2, 1)]).tolist()
    [[False, True]]
    >>> visibility_matrix(pts, lms, 5.0, margin=1.5).tolist()
    [[False, True]]
    """
    import shapely

    P = np.asarray(points, dtype=float)[:, :2]
    Lm = np.asarray(landmarks, dtype=float).reshape(-1, 2)
    marg = np.broadcast_to(np.asarray(margin, dtype=float), (P.shape[0],))
    dx = Lm[None, :, 0] - P[:, None, 0]
    dy = Lm[None, :, 1] - P[:, None, 1]
    dist = np.hypot(dx, dy)
    vis = dist + marg[:, None] <= sensor_range
    if field_of_view < 2 * np.pi - 1e-12:
        if headings is None:
            raise ValueError("a limited field_of_view needs headings")
        hd = np.asarray(headings, dtype=float)
        off = np.abs(wrap_angle(np.arctan2(dy, dx) - hd[:, None]))
        ang = np.arcsin(np.clip(marg[:, None] / np.maximum(dist, 1e-12), 0, 1))
        vis &= off + marg[:, None] + ang <= field_of_view / 2
        vis &= dist > marg[:, None]
    if occlusion and obstacles is not None and len(obstacles):
        _, blocker = obstacle_union(obstacles)
        ii, jj = np.nonzero(vis)
        if ii.size:
            k = disk_vertices
            ang = 2 * np.pi * np.arange(k) / k
            rad = marg[ii] / np.cos(np.pi / k)  # circumscribed polygon: conservative
            ring = P[ii, None, :] + rad[:, None, None] * np.stack([np.cos(ang), np.sin(ang)], -1)[None]
            coords = np.concatenate([ring, Lm[jj, None, :]], axis=1)
            hulls = shapely.convex_hull(shapely.multipoints(coords))
            blocked = shapely.intersects(hulls, blocker)
            vis[ii[blocked], jj[blocked]] = False
    return vis


def conservative_observability(trajectory: Trajectory, landmarks, sensor: RangeBearingSensor, epsilon,
                               delta: float = 0.01, obstacles=(), occlusion: bool = True) -> np.ndarray:
    r""":math:`\widehat{obs}(t, L)` of eq. (6): landmark ``L`` counts as observed at step ``t`` when it
    is observable from every pose within :math:`c\sqrt{\epsilon_t}` of :math:`\mathbf x^\star_t`.

    Returns a boolean array of shape ``(T, len(landmarks))``.

    Examples
    --------
    >>> tr = Trajectory.from_waypoints([(0, 0), (4, 0)], DifferentialDrive(dt=1.0), speed=1.0)
    >>> conservative_observability(tr, [[2.0, 4.0]], RangeBearingSensor(), 0.05)[:, 0].tolist()
    [False, True, True, True, False]
    """
    eps = np.broadcast_to(np.asarray(epsilon, dtype=float), (trajectory.num_steps,))
    rad = observability_radius(eps, delta)
    return visibility_matrix(trajectory.states[:, :2], landmarks, sensor.sensor_range, obstacles,
                             headings=trajectory.states[:, 2], field_of_view=sensor.field_of_view,
                             margin=rad, occlusion=occlusion)


# ------------------------------------------------------------------------------------- linearised system
@dataclass(eq=False)
class LinearizedNavigation:
    r"""The linearised navigation cycle (appendix, eqs. 15–21) for a fixed trajectory, candidate set
    :math:`\mathcal V` and observability mask, evaluated for many landmark subsets at once.

    Parameters
    ----------
    trajectory : Trajectory
    landmarks : array_like, shape (n, 2)
        Candidate locations :math:`\mathcal V`.
    sensor : RangeBearingSensor
    observable : array_like of bool, shape (T, n)
        :math:`\widehat{obs}(t, L)` (from :func:`conservative_observability`).
    state_weight, input_weight : array_like
        LQR weights :math:`C` (3 × 3) and :math:`D` (nu × nu), positive definite.
    initial_covariance : array_like, shape (3, 3)
        :math:`\hat P_1`.

    Examples
    --------
    >>> tr = Trajectory.from_waypoints([(0, 0), (6, 0)], DifferentialDrive(), speed=0.5)
    >>> lms = np.array([[3.0, 2.0], [30.0, 30.0]])
    >>> obs = conservative_observability(tr, lms, RangeBearingSensor(), 0.05)
    >>> sys = LinearizedNavigation(tr, lms, RangeBearingSensor(), obs)
    >>> tr_none, tr_one = sys.traces([[], [0]]).max(axis=0)
    >>> bool(tr_one < tr_none)
    True
    """

    trajectory: Trajectory
    landmarks: np.ndarray
    sensor: RangeBearingSensor
    observable: np.ndarray
    state_weight: Any = None
    input_weight: Any = None
    initial_covariance: Any = None
    evaluations: int = field(default=0, init=False)

    def __post_init__(self):
        tr = self.trajectory
        drive = tr.drive
        T = tr.num_steps
        self.landmarks = np.asarray(self.landmarks, dtype=float).reshape(-1, 2)
        n = self.landmarks.shape[0]
        obs = np.asarray(self.observable, dtype=bool)
        if obs.shape != (T, n):
            raise ValueError(f"observable must have shape ({T}, {n}), got {obs.shape}")
        self.observable = obs
        self.state_weight = check_spd("state_weight", np.eye(3) if self.state_weight is None else self.state_weight)
        nu = drive.control_dim
        self.input_weight = check_spd("input_weight", np.eye(nu) if self.input_weight is None else self.input_weight)
        if self.input_weight.shape != (nu, nu):
            raise ValueError(f"input_weight must be {nu} x {nu}, got {self.input_weight.shape}")
        P1 = np.diag([0.01, 0.01, 0.001]) if self.initial_covariance is None else self.initial_covariance
        self.initial_covariance = check_spd("initial_covariance", P1)
        A, B, V = drive.jacobians(tr.states[:-1], tr.controls[:-1])
        # A[t] is the Jacobian of the step t-1 -> t; index 0 is padding
        self.A = np.concatenate([np.eye(3)[None], A])
        self.B = np.concatenate([np.zeros((1, 3, nu)), B])
        Vt = np.concatenate([np.zeros((1, 3, drive.noise_dim)), V])
        self.Q = Vt @ drive.motion_noise @ np.swapaxes(Vt, 1, 2)  # V_t M_t V_t^T
        self.L = lqr_gains(self.A, self.B, self.state_weight, self.input_weight)
        self.closed_loop = self.A + self.B @ np.concatenate([np.zeros((1, nu, 3)), self.L[:-1]])  # A_t + B_t L_{t-1}
        info = self.sensor.information(tr.states, self.landmarks)  # (T, n, 3, 3)
        info = np.where(obs[:, :, None, None], info, 0.0)
        # one padding landmark with zero information, used to pad ragged subsets
        self.information = np.concatenate([info, np.zeros((T, 1, 3, 3))], axis=1)

    @property
    def num_steps(self) -> int:
        return self.trajectory.num_steps

    @property
    def num_candidates(self) -> int:
        return int(self.landmarks.shape[0])

    def _index(self, subsets) -> np.ndarray:
        subsets = [np.asarray(list(s), dtype=np.int64) for s in subsets]
        width = max([s.size for s in subsets] + [1])
        idx = np.full((len(subsets), width), self.num_candidates, dtype=np.int64)
        for b, s in enumerate(subsets):
            idx[b, :s.size] = s
        return idx

    def _information_sums(self, subsets) -> np.ndarray:
        """:math:`J_t(\mathcal A)` for every t and subset, shape (T, 3, 3, nb) (one sparse product)."""
        import scipy.sparse as sp

        idx = self._index(subsets)
        nb = idx.shape[0]
        T, n1 = self.num_steps, self.num_candidates + 1
        rows = np.repeat(np.arange(nb), idx.shape[1])
        sel = sp.csr_matrix((np.ones(idx.size), (rows, idx.ravel())), shape=(nb, n1))
        flat = self.information.transpose(1, 0, 2, 3).reshape(n1, T * 9)
        return np.ascontiguousarray(np.asarray(sel @ flat).reshape(nb, T, 3, 3).transpose(1, 2, 3, 0))

    def traces(self, subsets, return_covariances: bool = False):
        r"""``tr(Ŝ_t^A)`` for every ``t`` and every landmark subset ``A`` in ``subsets``.

        Uses the 3 × 3 recursion :math:`\hat S_t = \hat U_t + \hat P_t` (equal to the upper-left block
        of eq. 20–21's :math:`\hat R_t`), batched over subsets (matrices stored as (3, 3, batch)).

        Returns
        -------
        numpy.ndarray, shape (T, len(subsets))  (and the covariances, shape (T, len(subsets), 3, 3))
        """
        subsets = list(subsets)
        nb = len(subsets)
        self.evaluations += nb
        T = self.num_steps
        Jall = self._information_sums(subsets)
        P = np.repeat(self.initial_covariance[:, :, None], nb, axis=2)
        U = np.zeros((3, 3, nb))
        out = np.empty((T, nb))
        out[0] = np.trace(self.initial_covariance)
        covs = np.empty((T, nb, 3, 3)) if return_covariances else None
        if covs is not None:
            covs[0] = self.initial_covariance
        for t in range(1, T):
            Pm = _sandwich(self.A[t], P) + self.Q[t][:, :, None]
            P = _inv3_last(_inv3_last(Pm) + Jall[t])
            U = _sandwich(self.closed_loop[t], U) + (Pm - P)
            out[t] = U[0, 0] + U[1, 1] + U[2, 2] + P[0, 0] + P[1, 1] + P[2, 2]
            if covs is not None:
                covs[t] = (U + P).transpose(2, 0, 1)
        return (out, covs) if return_covariances else out

    def joint_covariances(self, subset) -> np.ndarray:
        r"""The paper's joint covariance :math:`\hat R_t^{\mathcal A}` (6 × 6) of eqs. (20)–(21) for one
        subset, shape (T, 6, 6): :math:`\hat R_t = F_t \hat R_{t-1} F_t^\top + G_t\,\mathrm{diag}(M_t, N_t)\,G_t^\top`.

        The Kalman gain is formed explicitly, :math:`K_t = P^-_t H_t^\top (H_t P^-_t H_t^\top + N_t)^{-1}`,
        with :math:`H_t` stacking the observed landmarks' Jacobians.
        """
        tr = self.trajectory
        drive = tr.drive
        subset = np.asarray(list(subset), dtype=np.int64)
        T = self.num_steps
        P = self.initial_covariance.copy()
        R = np.zeros((T, 6, 6))
        R[0, :3, :3] = P
        Hall = self.sensor.jacobian(tr.states, self.landmarks)  # (T, n, 2, 3)
        _, _, Vall = drive.jacobians(tr.states[:-1], tr.controls[:-1])
        M = drive.motion_noise
        for t in range(1, T):
            a, b, v = self.A[t], self.B[t], Vall[t - 1]
            Lprev = self.L[t - 1]
            Pm = a @ P @ a.T + v @ M @ v.T
            seen = subset[self.observable[t, subset]] if subset.size else subset
            if seen.size:
                H = Hall[t, seen].reshape(-1, 3)
                Nt = np.kron(np.eye(seen.size), self.sensor.noise)
                K = Pm @ H.T @ np.linalg.inv(H @ Pm @ H.T + Nt)
                P = (np.eye(3) - K @ H) @ Pm
            else:
                H = np.zeros((0, 3))
                Nt = np.zeros((0, 0))
                K = np.zeros((3, 0))
                P = Pm
            KH = K @ H
            F = np.block([[a, b @ Lprev], [KH @ a, a + b @ Lprev - KH @ a]])
            W = np.eye(K.shape[1])
            G = np.block([[v, np.zeros((3, K.shape[1]))], [KH @ v, K @ W]])
            noise = np.zeros((G.shape[1], G.shape[1]))
            noise[:M.shape[0], :M.shape[0]] = M
            noise[M.shape[0]:, M.shape[0]:] = Nt
            R[t] = F @ R[t - 1] @ F.T + G @ noise @ G.T
        return R


def confidence_ellipse(cov2, probability: float = 0.99, num: int = 60) -> np.ndarray:
    """Boundary points (num × 2, centred at 0) of the ``probability`` confidence ellipse of a 2-D
    Gaussian with covariance ``cov2``.

    Examples
    --------
    >>> e = confidence_ellipse(np.eye(2), 0.99)
    >>> round(float(np.hypot(*e[0])), 3)
    3.035
    """
    from scipy.stats import chi2

    w, V = np.linalg.eigh(np.asarray(cov2, dtype=float))
    r = np.sqrt(chi2.ppf(probability, 2))
    a = np.linspace(0, 2 * np.pi, num)
    return (V @ (np.sqrt(np.maximum(w, 0))[:, None] * np.stack([np.cos(a), np.sin(a)]))).T * r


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

        from solvers import solve
        from solvers.forms import QuadraticProgram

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


@dataclass(frozen=True, eq=False)
class MonteCarloResult:
    """Outcome of :func:`monte_carlo`.

    Attributes
    ----------
    traces : numpy.ndarray, shape (T,)
        :math:`tr_{MC}(S_t)`: trace of the empirical covariance of :math:`\\mathbf x_t - \\mathbf x^\\star_t`.
    max_translational_deviation : numpy.ndarray, shape (runs,)
        Per run, :math:`\\max_t \\lVert (x_t, y_t) - (x^\\star_t, y^\\star_t)\\rVert`.
    hidden : tuple of int
        Landmarks hidden in this simulation.
    deviations : numpy.ndarray, shape (T, runs, 3) or None
    """

    traces: np.ndarray
    max_translational_deviation: np.ndarray
    hidden: tuple[int, ...] = ()
    deviations: np.ndarray | None = None

    @property
    def max_trace(self) -> float:
        """:math:`\\max_t tr_{MC}(S_t)`."""
        return float(self.traces.max())

    def deviation_quantile(self, q: float = 0.99) -> float:
        """The ``q`` quantile of the per-run maximum translational deviation (m)."""
        return float(np.quantile(self.max_translational_deviation, q))


def _segments_blocked(p, q, edges) -> np.ndarray:
    """For segments p[i]→q[i] (…, 2): does any obstacle edge (E, 2, 2) cross them properly?"""
    if edges is None or len(edges) == 0:
        return np.zeros(p.shape[:-1], dtype=bool)
    a, b = edges[:, 0], edges[:, 1]
    p = p[..., None, :]
    q = q[..., None, :]

    def cross(o, u, v):
        return (u[..., 0] - o[..., 0]) * (v[..., 1] - o[..., 1]) - (u[..., 1] - o[..., 1]) * (v[..., 0] - o[..., 0])

    d1 = cross(p, q, a)
    d2 = cross(p, q, b)
    d3 = cross(a, b, p)
    d4 = cross(a, b, q)
    tol = 1e-9
    return (((d1 > tol) & (d2 < -tol)) | ((d1 < -tol) & (d2 > tol))).__and__(
        ((d3 > tol) & (d4 < -tol)) | ((d3 < -tol) & (d4 > tol))).any(axis=-1)


def _obstacle_edges(obstacles):
    union, _ = obstacle_union(obstacles, erosion=0.0)
    if union is None:
        return None, None
    geoms = getattr(union, "geoms", [union])
    edges = []
    for g in geoms:
        for ring in [g.exterior, *g.interiors]:
            c = np.asarray(ring.coords)
            edges.append(np.stack([c[:-1], c[1:]], axis=1))
    return np.concatenate(edges), union


def monte_carlo(system: LinearizedNavigation, landmark_set, *, runs: int = 1000, hidden=(), obstacles=(),
                controller=None, seed: int | None = 0, occlusion: bool = True,
                keep_deviations: bool = False) -> MonteCarloResult:
    r"""Simulate the non-linear robot with an EKF along the trajectory (paper §VI-A), vectorised over runs.

    Each run starts at :math:`\mathbf x_1 \sim \mathcal N(\mathbf x^\star_1, \hat P_1)` with the filter at
    :math:`\boldsymbol\mu_1 = \mathbf x^\star_1`; at every step the controller picks the input from the
    filter mean, the true state moves with control noise :math:`\mathcal N(0, M)`, and the robot observes
    (range-bearing, noise :math:`N`) the landmarks of ``landmark_set`` not in ``hidden`` that are
    actually visible from its *true* pose (sensor range, field of view, line of sight), updating the
    EKF with Jacobians at its mean.

    Parameters
    ----------
    system : LinearizedNavigation
        Trajectory, robot, sensor and controller weights.
    landmark_set : sequence of int
        Indices into ``system.landmarks``.
    runs : int
        Number of simulated executions (1,000 in the paper).
    hidden : sequence of int
        Landmarks of the set that are missing during operation.
    obstacles : sequence of polygons
        Blocking the line of sight (ignored for ceiling landmarks: pass ``occlusion=False``).
    controller : LQRController or MPCController, optional
        Default LQR.
    seed : int, optional

    Returns
    -------
    MonteCarloResult

    Examples
    --------
    >>> tr = Trajectory.from_waypoints([(0, 0), (4, 0)], DifferentialDrive(), speed=0.5)
    >>> lms = np.array([[2.0, 2.0]])
    >>> sys = LinearizedNavigation(tr, lms, RangeBearingSensor(), np.ones((tr.num_steps, 1), bool))
    >>> mc = monte_carlo(sys, [0], runs=200, seed=1)
    >>> mc.traces.shape == (tr.num_steps,)
    True
    """
    rng = np.random.default_rng(seed)
    controller = LQRController() if controller is None else controller
    tr = system.trajectory
    drive = tr.drive
    sensor = system.sensor
    active = np.array(sorted(set(int(j) for j in landmark_set) - set(int(j) for j in hidden)), dtype=np.int64)
    lms = system.landmarks[active]
    edges, _ = _obstacle_edges(obstacles) if occlusion else (None, None)
    T = tr.num_steps
    Mchol = np.linalg.cholesky(drive.motion_noise)
    sig = np.array([sensor.range_noise, sensor.bearing_noise])
    P1 = system.initial_covariance
    x = tr.states[0] + rng.standard_normal((runs, 3)) @ np.linalg.cholesky(P1).T
    mu = np.tile(tr.states[0], (runs, 1))
    P = np.tile(P1, (runs, 1, 1))
    dev = np.empty((T, runs, 3))
    dev[0] = x - tr.states[0]
    dev[0, :, 2] = wrap_angle(dev[0, :, 2])
    Rinv = np.diag(1.0 / sig ** 2)
    for t in range(1, T):
        err = mu - tr.states[t - 1]
        err[:, 2] = wrap_angle(err[:, 2])
        u = controller.controls(system, t - 1, err)
        m = rng.standard_normal((runs, drive.noise_dim)) @ Mchol.T
        x = drive.motion(x, u, m)
        # EKF prediction at the mean
        A, _, V = drive.jacobians(mu, u)
        mu = drive.motion(mu, u)
        P = A @ P @ np.swapaxes(A, 1, 2) + V @ drive.motion_noise @ np.swapaxes(V, 1, 2)
        if active.size:
            z_true = sensor.measure(x, lms)  # (runs, nl, 2)
            seen = z_true[..., 0] <= sensor.sensor_range
            if sensor.field_of_view < 2 * np.pi - 1e-12:
                seen &= np.abs(z_true[..., 1]) <= sensor.field_of_view / 2
            if edges is not None:
                p = np.broadcast_to(x[:, None, :2], lms.shape[:0] + (runs, lms.shape[0], 2))
                qq = np.broadcast_to(lms[None], (runs, lms.shape[0], 2))
                seen &= ~_segments_blocked(p, qq, edges)
            if seen.any():
                z = z_true + rng.standard_normal(z_true.shape) * sig
                zhat = sensor.measure(mu, lms)
                innov = z - zhat
                innov[..., 1] = wrap_angle(innov[..., 1])
                H = sensor.jacobian(mu, lms)  # (runs, nl, 2, 3)
                w = seen[..., None, None]
                info = np.einsum("rlki,kk,rlkj->rij", H * w, Rinv, H)
                grad = np.einsum("rlki,kk,rlk->ri", H * w, Rinv, innov * seen[..., None])
                Pn = np.linalg.inv(np.linalg.inv(P) + info)
                # iterated-free EKF in information form: mu += Pn H^T N^-1 innov
                mu = mu + np.einsum("rij,rj->ri", Pn, grad)
                P = 0.5 * (Pn + np.swapaxes(Pn, 1, 2))
        d = x - tr.states[t]
        d[:, 2] = wrap_angle(d[:, 2])
        dev[t] = d
    centred = dev - dev.mean(axis=1, keepdims=True)
    traces = np.einsum("trk,trk->t", centred, centred) / max(runs - 1, 1)
    maxdev = np.hypot(dev[..., 0], dev[..., 1]).max(axis=0)
    return MonteCarloResult(traces, maxdev, tuple(int(h) for h in hidden), dev if keep_deviations else None)
