r"""The SURFNav localisation-uncertainty model (thesis A6–A8): per-segment covariance propagation,
the global and the local landmark models, and the closed-path limit.

A robot replaying a taught path of straight segments measures the travelled distance by odometry
and corrects its heading towards landmarks seen ahead.  Its position error ``a`` at a segment's
start maps to ``b = N a + R^T [s ν, ξ]`` at its end (A6 Eq. 8), so the covariance evolves as

.. math::  A_{i+1} = N_i A_i N_i^T + T_i, \qquad N_i = R_i^T M_i R_i, \quad
           M_i = \mathrm{diag}(1, m_i), \quad T_i = R_i^T S_i R_i,

with ``R_i`` the rotation by the segment's azimuth.  Written with the segment's unit direction
``u`` and its lateral unit vector ``v``: :math:`N = u u^T + m\, v v^T`, :math:`T = S_{11} u u^T + τ^2 v v^T`.

``S_i`` (digest §7 and §13 item 2): the JFR paper prints :math:`\mathrm{diag}(s^2ε^2, τ^2)`, A7
prints :math:`\mathrm{diag}(s^2η^2, τ^2)` and A8's footnote says the square on ``s`` is a misprint:
:math:`S_i = \mathrm{diag}(s_i η^2, τ^2)`, as the commentary's Eq. (3).  **We use A8's form by
default** (``NoiseModel(odometry_power=1)``): odometry noise that is independent per metre adds a
variance proportional to the distance, which is the random-walk reading; ``odometry_power=2``
gives the printed JFR/A7 form (a per-segment scale error).  Both ``η`` and ``τ`` are standard
deviations (the JFR paper calls ε and τ variances but squares them).

Landmark models (A8 §II–IV): the **global** ``m = exp(-s/ρ)`` with the mean landmark distance ρ;
the **local** ``m = d/(s + d)`` with ``d = |a_i p|`` for the expected landmark ``p`` of a
:class:`LandmarkMap` — the first hit of the half-line from ``a_{i+1}`` along the segment with a
landmark polygon's edge, or the nearest point landmark ahead of ``a_{i+1}`` inside the camera's
field of view; no landmark found gives ``m = 1`` (a landmark at infinity: no lateral correction).

Closed paths (A6 §3.5–3.7): one loop maps ``C ↦ Ň C Ň^T + Ť`` and the limit solves the discrete
Lyapunov equation :math:`C_∞ = Ň C_∞ Ň^T + Ť` (:func:`scipy.linalg.solve_discrete_lyapunov`).  The
theorem: a finite ``C_∞`` exists iff two conjoined segments are not collinear.

References
----------
T. Krajník et al., "Simple yet stable bearing-only navigation", JFR 27(5), 2010 (A6) §3–4;
J. Faigl et al., ICRA 2012 (A8) Eq. 1–4; digest_003.md §7, §9, §13.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_discrete_lyapunov

from ..common.validation import as_float_array, check_number

__all__ = ["NoiseModel", "LandmarkMap", "segment_transfer", "compose", "propagate", "localisation_error",
           "loewner_leq", "CovarianceLimit", "closed_path_limit", "apply_transfer"]


@dataclass(frozen=True)
class NoiseModel:
    r"""SURFNav's noise parameters.

    Parameters
    ----------
    odometry : float
        ``η`` ≥ 0, the odometry's standard deviation (metres per √metre for ``odometry_power=1``,
        a relative error for ``odometry_power=2``).
    heading : float
        ``τ`` ≥ 0, the lateral standard deviation a segment adds (metres).
    landmark_distance : float
        ``ρ`` > 0, the mean distance of the landmarks ahead (global model, metres).
    odometry_power : {1, 2}
        ``S_11 = s^p η²``: 1 is A8's correction (default), 2 the printed JFR/A7 form.

    Examples
    --------
    >>> NoiseModel(0.1, 0.1, 20.0).longitudinal_variance(np.array([4.0]))
    array([0.04])
    >>> NoiseModel(heading=-1)
    Traceback (most recent call last):
    ...
    ValueError: heading must be >= 0.0, got heading = -1.0
    """
    odometry: float = 0.1
    heading: float = 0.1
    landmark_distance: float = 20.0
    odometry_power: int = 1

    def __post_init__(self):
        object.__setattr__(self, "odometry", check_number("odometry", self.odometry, minimum=0.0))
        object.__setattr__(self, "heading", check_number("heading", self.heading, minimum=0.0))
        object.__setattr__(self, "landmark_distance",
                           check_number("landmark_distance", self.landmark_distance, minimum=0.0,
                                        strict_minimum=True))
        if self.odometry_power not in (1, 2) or isinstance(self.odometry_power, bool):
            raise ValueError(f"odometry_power must be 1 (A8) or 2 (JFR/A7), got {self.odometry_power!r}")

    def longitudinal_variance(self, s: np.ndarray) -> np.ndarray:
        """``S_11 = s^p η²`` for segment lengths ``s``."""
        return np.asarray(s, dtype=float) ** self.odometry_power * self.odometry ** 2

    def global_contraction(self, s: np.ndarray) -> np.ndarray:
        """The global landmark model ``m = exp(-s/ρ)``."""
        return np.exp(-np.asarray(s, dtype=float) / self.landmark_distance)


@dataclass(frozen=True, eq=False)
class LandmarkMap:
    r"""A map of visible landmarks for A8's local model ``m = d/(s + d)``.

    Parameters
    ----------
    polygons : sequence of (k, 2) arrays
        Landmark objects (trees, buildings) as polygons; the expected landmark of a segment
        ``(a, b)`` is the first hit of the half-line from ``b`` along ``b - a`` with their edges.
    points : (q, 2) array
        Point landmarks; the expected one is the nearest to ``b`` that lies ahead of ``b`` (along
        the segment) and inside the field of view of a camera at ``a`` looking at ``b``.
    field_of_view : float
        The camera's full opening angle in radians (default 60°), in (0, π).

    Examples
    --------
    >>> lm = LandmarkMap(points=[[12.0, 0.5]])
    >>> lm.expected_distance(np.array([[0.0, 0.0]]), np.array([[10.0, 0.0]])).round(3).tolist()
    [12.01]
    >>> lm.contraction(np.array([[0.0, 0.0]]), np.array([[0.0, 10.0]])).tolist()   # nothing ahead
    [1.0]
    """
    polygons: tuple = ()
    points: np.ndarray | None = None
    field_of_view: float = np.pi / 3

    def __post_init__(self):
        polys = tuple(as_float_array(f"polygons[{i}]", p, shape=(None, 2)) for i, p in enumerate(self.polygons))
        for i, p in enumerate(polys):
            if len(p) < 2:
                raise ValueError(f"polygons[{i}] needs at least 2 vertices, got {len(p)}")
        object.__setattr__(self, "polygons", polys)
        pts = np.empty((0, 2)) if self.points is None else as_float_array("points", self.points, shape=(None, 2))
        object.__setattr__(self, "points", pts)
        fov = check_number("field_of_view", self.field_of_view, minimum=0.0, strict_minimum=True)
        if fov >= np.pi:
            raise ValueError(f"field_of_view must be below pi radians, got field_of_view = {fov}")
        object.__setattr__(self, "field_of_view", fov)
        if polys:
            e0 = np.vstack([p for p in polys])
            e1 = np.vstack([np.roll(p, -1, axis=0) for p in polys])
        else:
            e0 = e1 = np.empty((0, 2))
        object.__setattr__(self, "_edges", (e0, e1))

    def expected_distance(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``d = |a p|`` of the expected landmark ``p`` of each segment ``(a[i], b[i])`` (inf: none)."""
        a, b = np.atleast_2d(a).astype(float), np.atleast_2d(b).astype(float)
        s = np.linalg.norm(b - a, axis=1)
        u = (b - a) / np.where(s > 0, s, 1.0)[:, None]
        ahead = np.full(len(a), np.inf)              # distance from b to p along the half-line
        e0, e1 = self._edges
        if len(e0):
            w = e1 - e0                              # b + t u = e0 + r w, t >= 0, 0 <= r <= 1
            den = u[:, None, 0] * w[None, :, 1] - u[:, None, 1] * w[None, :, 0]
            q = e0[None] - b[:, None]
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (q[..., 0] * w[None, :, 1] - q[..., 1] * w[None, :, 0]) / den
                r = (q[..., 0] * u[:, None, 1] - q[..., 1] * u[:, None, 0]) / den
            hit = (np.abs(den) > 1e-12) & (t >= 0) & (r >= 0) & (r <= 1)
            ahead = np.minimum(ahead, np.where(hit, t, np.inf).min(axis=1))
        d = np.where(np.isfinite(ahead), s + ahead, np.inf)
        if len(self.points):
            rel_b = self.points[None] - b[:, None]                     # (k, q, 2)
            along = (rel_b * u[:, None]).sum(axis=2)
            rel_a = self.points[None] - a[:, None]
            dist_a = np.linalg.norm(rel_a, axis=2)
            cos_a = (rel_a * u[:, None]).sum(axis=2) / np.where(dist_a > 0, dist_a, 1.0)
            inside = (along >= 0) & (cos_a >= np.cos(self.field_of_view / 2))
            dist_b = np.where(inside, np.linalg.norm(rel_b, axis=2), np.inf)
            j = dist_b.argmin(axis=1) if dist_b.shape[1] else np.zeros(len(a), int)
            found = np.isfinite(dist_b[np.arange(len(a)), j])
            d = np.where(found & (dist_a[np.arange(len(a)), j] < d), dist_a[np.arange(len(a)), j], d)
        return np.where(s > 0, d, np.inf)

    def contraction(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """A8's local model ``m = d/(s + d)``; 1 where no landmark is found (A8 §IV-B)."""
        a, b = np.atleast_2d(a).astype(float), np.atleast_2d(b).astype(float)
        s = np.linalg.norm(b - a, axis=1)
        d = self.expected_distance(a, b)
        with np.errstate(invalid="ignore"):
            m = np.where(np.isfinite(d), d / (s + d), 1.0)
        return np.where(s > 0, m, 1.0)


def segment_transfer(a, b, noise: NoiseModel, landmarks: LandmarkMap | None = None):
    r"""``(N, T, s)`` of the segments ``a[i] → b[i]``: ``N = u u^T + m v v^T``, ``T = S_11 u u^T + τ² v v^T``.

    A zero-length segment is no motion: ``N = I``, ``T = 0``.

    Examples
    --------
    >>> N, T, s = segment_transfer([[0, 0]], [[10, 0]], NoiseModel(0.1, 0.1, 20.0))
    >>> N[0].round(4).tolist(), T[0].round(4).tolist(), s.tolist()
    ([[1.0, 0.0], [0.0, 0.6065]], [[0.1, 0.0], [0.0, 0.01]], [10.0])
    """
    a, b = np.atleast_2d(np.asarray(a, dtype=float)), np.atleast_2d(np.asarray(b, dtype=float))
    d = b - a
    s = np.linalg.norm(d, axis=1)
    moving = s > 0
    u = np.where(moving[:, None], d / np.where(moving, s, 1.0)[:, None], [1.0, 0.0])
    v = np.column_stack([-u[:, 1], u[:, 0]])
    m = noise.global_contraction(s) if landmarks is None else landmarks.contraction(a, b)
    uu, vv = u[:, :, None] * u[:, None, :], v[:, :, None] * v[:, None, :]
    N = uu + m[:, None, None] * vv
    T = noise.longitudinal_variance(s)[:, None, None] * uu + noise.heading ** 2 * vv
    N[~moving] = np.eye(2)
    T[~moving] = 0.0
    return N, T, s


def apply_transfer(A, Phi, Q):
    """``Φ A Φ^T + Q``, broadcast over leading axes."""
    return Phi @ A @ np.swapaxes(Phi, -1, -2) + Q


def compose(N, T):
    r"""The transfer ``(Φ, Q)`` of a chain of segments: ``A_end = Φ A_0 Φ^T + Q``
    (``Φ = N_{k-1} ⋯ N_0``, ``Q`` = the chain propagated from ``A_0 = 0``)."""
    Phi, Q = np.eye(2), np.zeros((2, 2))
    for Ni, Ti in zip(N, T):
        Phi, Q = Ni @ Phi, Ni @ Q @ Ni.T + Ti
    return Phi, Q


def propagate(points, noise: NoiseModel, A0=None, landmarks: LandmarkMap | None = None) -> np.ndarray:
    """Covariances at every vertex of the polyline ``points`` (shape (k, 2, 2)), from ``A0`` (default 0).

    Examples
    --------
    >>> A = propagate([[0, 0], [10, 0], [10, 10]], NoiseModel(0.1, 0.1, 20.0))
    >>> A[-1].round(4).tolist()
    [[0.0468, 0.0], [0.0, 0.11]]
    """
    pts = np.asarray(points, dtype=float)
    N, T, _ = segment_transfer(pts[:-1], pts[1:], noise, landmarks)
    out = np.empty((len(pts), 2, 2))
    out[0] = np.zeros((2, 2)) if A0 is None else np.asarray(A0, dtype=float)
    for i in range(len(N)):
        out[i + 1] = N[i] @ out[i] @ N[i].T + T[i]
    return out


def localisation_error(A) -> np.ndarray:
    r"""``sqrt(λ_max(A))`` of symmetric 2×2 covariances (the standard deviation along the worst axis).

    A7/A8 write ``E = sqrt(‖A‖²)`` with ``‖A‖²`` the largest eigenvalue of ``A A^T``, which read
    literally is ``λ_max(A)`` in square metres; we follow the issue (and the units of the thesis's
    metres) with the square root of ``λ_max(A)``, a length; :func:`localisation_error` squared is
    the literal reading.

    Examples
    --------
    >>> localisation_error(np.diag([4.0, 1.0])).item()
    2.0
    """
    A = np.asarray(A, dtype=float)
    a, b, c = A[..., 0, 0], 0.5 * (A[..., 0, 1] + A[..., 1, 0]), A[..., 1, 1]
    lam = 0.5 * (a + c) + np.sqrt(0.25 * (a - c) ** 2 + b * b)
    return np.sqrt(np.maximum(lam, 0.0))


def loewner_leq(A, B, tol: float = 1e-12) -> np.ndarray:
    r"""``A ⪯ B`` in the Loewner order (``B - A`` positive semidefinite) for 2×2 symmetric matrices,
    broadcast: both diagonal entries and the determinant of ``B - A`` non-negative (up to ``tol``).

    Examples
    --------
    >>> bool(loewner_leq(np.diag([1.0, 1.0]), np.diag([2.0, 1.0]))), bool(loewner_leq(np.diag([1.0, 2.0]), np.diag([2.0, 1.0])))
    (True, False)
    """
    D = np.asarray(B, dtype=float) - np.asarray(A, dtype=float)
    a, b, c = D[..., 0, 0], 0.5 * (D[..., 0, 1] + D[..., 1, 0]), D[..., 1, 1]
    scale = tol * (1.0 + np.abs(a) + np.abs(c))
    return (a >= -scale) & (c >= -scale) & (a * c - b * b >= -scale * (1.0 + np.abs(a) + np.abs(c)))


@dataclass(frozen=True)
class CovarianceLimit:
    """The closed-path limit: ``C`` (inf where none is finite), the loop transfer ``(Ň, Ť)`` and
    ``spectral_radius`` of ``Ň`` (finite iff < 1)."""
    C: np.ndarray
    loop_transfer: np.ndarray
    loop_noise: np.ndarray
    spectral_radius: float

    @property
    def finite(self) -> bool:
        return bool(np.isfinite(self.C).all())

    @property
    def error(self) -> float:
        """``sqrt(λ_max(C_∞))``: A6's predicted repeatability (inf when diverging)."""
        return float(localisation_error(self.C)) if self.finite else np.inf


def closed_path_limit(points, noise: NoiseModel, landmarks: LandmarkMap | None = None,
                      tol: float = 1e-9) -> CovarianceLimit:
    r"""A6's closed-path limit :math:`C_∞ = Ň C_∞ Ň^T + Ť` of the closed polyline ``points`` (the
    last point equal to the first; it is closed if not), at the path start.

    Diverges (``C`` = inf) when the spectral radius of ``Ň`` is 1 within ``tol``: by A6's theorem
    exactly when all segments are collinear.

    Examples
    --------
    >>> sq = [[0, 0], [5, 0], [5, 5], [0, 5], [0, 0]]
    >>> closed_path_limit(sq, NoiseModel(0.1, 0.1, 5.5)).finite
    True
    >>> closed_path_limit([[0, 0], [5, 0], [0, 0]], NoiseModel(0.1, 0.1, 5.5)).finite
    False
    """
    pts = np.asarray(points, dtype=float)
    if not np.allclose(pts[0], pts[-1]):
        pts = np.vstack([pts, pts[:1]])
    N, T, _ = segment_transfer(pts[:-1], pts[1:], noise, landmarks)
    Phi, Q = compose(N, T)
    rho = float(np.max(np.abs(np.linalg.eigvals(Phi))))
    if rho >= 1.0 - tol:
        C = np.full((2, 2), np.inf)
    else:
        C = solve_discrete_lyapunov(Phi, Q)
        C = 0.5 * (C + C.T)
    return CovarianceLimit(C, Phi, Q, rho)
