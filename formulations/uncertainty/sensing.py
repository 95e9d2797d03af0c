"""The range-bearing landmark sensor with a circular field of view and the conservative observability
of eq. (6): visibility of landmarks from the poses of a disk around the desired trajectory."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .motion import STATE_DIM, wrap_angle
from .trajectories import Trajectory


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
    >>> from formulations.uncertainty import DifferentialDrive
    >>> from formulations.uncertainty import Trajectory
    >>> tr = Trajectory.from_waypoints([(0, 0), (4, 0)], DifferentialDrive(dt=1.0), speed=1.0)
    >>> conservative_observability(tr, [[2.0, 4.0]], RangeBearingSensor(), 0.05)[:, 0].tolist()
    [False, True, True, True, False]
    """
    eps = np.broadcast_to(np.asarray(epsilon, dtype=float), (trajectory.num_steps,))
    rad = observability_radius(eps, delta)
    return visibility_matrix(trajectory.states[:, :2], landmarks, sensor.sensor_range, obstacles,
                             headings=trajectory.states[:, 2], field_of_view=sensor.field_of_view,
                             margin=rad, occlusion=occlusion)
