"""Monte-Carlo simulation of the non-linear robot with an EKF (vectorised over runs) to check the
linearisation (§VI-A)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .control import LQRController
from .motion import wrap_angle
from .navigation import LinearizedNavigation
from .sensing import obstacle_union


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
    >>> from formulations.uncertainty import RangeBearingSensor
    >>> from formulations.uncertainty import DifferentialDrive
    >>> from formulations.uncertainty import Trajectory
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
