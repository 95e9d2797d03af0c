"""Undesirability of a landmark selection seen from a path point (seed 000 §5): the bearing dilution of
precision, Sutherland & Thompson's relative-angle error measure (first order and the exact region), and
the threshold crossings that §5 step 2 inserts among the window endpoints."""

from __future__ import annotations

import numpy as np


# ====================================================================== undesirability
def bearing_dilution_of_precision(landmarks: np.ndarray, robot: np.ndarray, cap: float = 1e6) -> np.ndarray:
    r"""Dilution of precision of a position fix from bearings to the selected landmarks.

    With absolute bearings ``θ_i`` (a compass) to landmarks at distance ``d_i``, the fix's Jacobian
    has rows ``h_i = (-\sin θ_i, \cos θ_i) / d_i`` and the position error per radian of bearing error is

    .. math:: \operatorname{DOP} = \sqrt{\operatorname{tr}\,(H^\top H)^{-1}} .

    It is large when the landmarks and the robot are nearly collinear (the badly conditioned
    selections of §5) and when the landmarks are far.  One landmark (``k = 1``, range and bearing)
    gives ``d``, the cross-range error per radian.  Singular geometries give ``cap``.

    Parameters
    ----------
    landmarks : array_like, shape (..., k, 2)
        Landmark positions of each selection.
    robot : array_like, shape (..., 2)
        Robot positions (broadcast against the selections).
    cap : float
        Value returned for singular or degenerate geometries.

    Returns
    -------
    numpy.ndarray, shape (...)

    Examples
    --------
    >>> round(float(bearing_dilution_of_precision([[10, 0], [0, 10]], [0, 0])), 6)
    14.142136
    >>> float(bearing_dilution_of_precision([[10, 0], [20, 0]], [0, 0]))  # collinear: no fix
    1000000.0

    References
    ----------
    Deng, Milios, Mirzaian §5 (usefulness of a selection), after Sutherland & Thompson (1994).
    """
    Lm = np.asarray(landmarks, dtype=float)[..., :2]
    X = np.asarray(robot, dtype=float)[..., :2]
    v = Lm - X[..., None, :]
    d2 = np.einsum("...i,...i->...", v, v)
    if Lm.shape[-2] == 1:
        out = np.sqrt(d2[..., 0])
        return np.where(d2[..., 0] > 0, out, cap)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.stack([-v[..., 1], v[..., 0]], -1) / d2[..., None]
        M = np.einsum("...ki,...kj->...ij", h, h)
        det = M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] ** 2
        tr = M[..., 0, 0] + M[..., 1, 1]
        scale = tr * tr
        dop = np.sqrt(tr / det)
    bad = ~np.isfinite(dop) | (det <= 1e-12 * scale) | (d2.min(axis=-1) <= 0)
    return np.where(bad, cap, np.minimum(dop, cap))


def _bearing_gradients(landmarks: np.ndarray, robot: np.ndarray) -> np.ndarray:
    """``∇θ_i`` at the robot for the bearing ``θ_i = atan2(y_i - y, x_i - x)`` of each landmark."""
    v = landmarks - robot[..., None, :]
    d2 = np.einsum("...i,...i->...", v, v)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.stack([v[..., 1], -v[..., 0]], -1) / d2[..., None]


def relative_angle_error_area(landmarks, robot, angular_error: float = np.radians(1.0), cap: float = 1e6):
    r"""Sutherland & Thompson's measure: the area of the region where the robot may be, given the angles
    between landmarks measured with error :math:`\pm\varepsilon` (first order).

    For three landmarks in bearing order, the visual angles :math:`\alpha = \theta_2 - \theta_1` and
    :math:`\beta = \theta_3 - \theta_2` locate the robot without a compass; each pair of values within
    :math:`\pm\varepsilon` of the measured ones bounds a quadrilateral of area

    .. math:: A = \frac{(2\varepsilon)^2}{\lvert\det[\nabla\alpha;\ \nabla\beta]\rvert},
              \qquad \nabla\theta_i = \frac{(y_i - y,\; -(x_i - x))}{d_i^2},

    the first-order size of the exact region (:func:`relative_angle_error_region`, tested against it).
    Large when the robot and the landmarks are near one circle (the configurations of §5 to avoid).
    With two landmarks the robot uses absolute bearings (a compass): ``det[∇θ_1; ∇θ_2]``.  With more than
    three, the best triple of the selection counts.  Singular geometries give ``cap``.

    Parameters
    ----------
    landmarks : array_like, shape (..., k, 2)
        The selection's landmarks (``k >= 2``).
    robot : array_like, shape (..., 2)
        Robot positions (broadcast against the selections).
    angular_error : float
        :math:`\varepsilon` in radians.
    cap : float
        Value for singular geometries.

    Returns
    -------
    numpy.ndarray, shape (...)
        Area in the squared units of the coordinates.

    Examples
    --------
    >>> L = [[10, 0], [0, 10], [-10, 0]]
    >>> round(float(relative_angle_error_area(L, [0, -5], np.radians(1))), 3)     # inside the circle: good
    0.286
    >>> round(float(relative_angle_error_area(L, [0, -9.8], np.radians(1))), 1)   # near the landmarks' circle
    23.2

    References
    ----------
    K. T. Sutherland, W. B. Thompson, "Localizing in unstructured environments: dealing with the errors",
    IEEE Trans. Robotics and Automation 10(6), 1994 (seed 000's [23]); seed 000 §5.
    """
    Lm = np.asarray(landmarks, dtype=float)[..., :2]
    X = np.asarray(robot, dtype=float)[..., :2]
    k = Lm.shape[-2]
    if k < 2:
        raise ValueError(f"the relative-angle measure needs at least 2 landmarks per selection, got k = {k}")
    if not np.isfinite(angular_error) or angular_error <= 0:
        raise ValueError(f"angular_error must be a positive number of radians, got {angular_error!r}")
    g = _bearing_gradients(Lm, X)  # (..., k, 2)
    four_e2 = 4.0 * angular_error ** 2
    if k == 2:
        det = g[..., 0, 0] * g[..., 1, 1] - g[..., 0, 1] * g[..., 1, 0]
    else:
        from itertools import combinations

        v = Lm - X[..., None, :]
        theta = np.arctan2(v[..., 1], v[..., 0])
        best = None
        for tri in combinations(range(k), 3):
            idx = np.array(tri)
            order = np.argsort(theta[..., idx], axis=-1)
            gi = np.take_along_axis(g[..., idx, :], order[..., None], axis=-2)
            ga, gb = gi[..., 1, :] - gi[..., 0, :], gi[..., 2, :] - gi[..., 1, :]
            d = np.abs(ga[..., 0] * gb[..., 1] - ga[..., 1] * gb[..., 0])
            best = d if best is None else np.maximum(best, d)
        det = best
    with np.errstate(divide="ignore", invalid="ignore"):
        area = four_e2 / np.abs(det)
    bad = ~np.isfinite(area)
    return np.where(bad, cap, np.minimum(area, cap))


def relative_angle_error_region(landmarks, robot, angular_error: float, resolution: int = 256):
    """The exact uncertainty region of three landmarks (angles only) around ``robot``: the points whose two
    visual angles are within ``±angular_error`` of the robot's, as a shapely geometry (the component that
    contains the robot).  Each band is the difference of two disk segments bounded by the circles through
    the landmark pair on which the visual angle is constant.

    Examples
    --------
    >>> L = [[10, 0], [0, 10], [-10, 0]]
    >>> exact = relative_angle_error_region(L, [0, -5], np.radians(0.5)).area
    >>> approx = float(relative_angle_error_area(L, [0, -5], np.radians(0.5)))
    >>> abs(exact / approx - 1) < 0.05
    True
    """
    from shapely.geometry import Point, Polygon

    Lm = np.asarray(landmarks, dtype=float)[:, :2]
    p = np.asarray(robot, dtype=float)[:2]
    if Lm.shape != (3, 2):
        raise ValueError(f"the exact region takes three landmarks, got shape {Lm.shape}")
    v = Lm - p
    Lm = Lm[np.argsort(np.arctan2(v[:, 1], v[:, 0]))]
    span = 4.0 * float(np.abs(np.concatenate([Lm, p[None]])).max() + 1.0) * 10

    def band(a, b):
        c = float(np.hypot(*(b - a)))
        u = (b - a) / c
        nrm = np.array([-u[1], u[0]])
        side = 1.0 if np.dot(p - a, nrm) > 0 else -1.0
        ang = np.arccos(np.clip(np.dot((a - p) / np.hypot(*(a - p)), (b - p) / np.hypot(*(b - p))), -1, 1))
        mid = (a + b) / 2
        half = Polygon([a - span * u, b + span * u, b + span * u + side * span * nrm, a - span * u + side * span * nrm])

        def seen_at_least(angle):  # the disk segment on the robot's side where the chord subtends >= angle
            angle = float(np.clip(angle, 1e-9, np.pi - 1e-9))
            centre = mid + side * nrm * (c / 2) / np.tan(angle)
            return Point(centre).buffer(c / (2 * np.sin(angle)), quad_segs=resolution).intersection(half)

        return seen_at_least(ang - angular_error).difference(seen_at_least(ang + angular_error))

    region = band(Lm[0], Lm[1]).intersection(band(Lm[1], Lm[2]))
    parts = getattr(region, "geoms", [region])
    return min(parts, key=lambda g: g.distance(Point(p)))


def threshold_crossings(function, start: float, end: float, threshold: float, samples: int = 64,
                        tolerance: float = 1e-9) -> np.ndarray:
    """The points of ``[start, end]`` where a continuous undesirability ``function(s)`` (vectorised over
    arclength ``s``) equals ``threshold``: sign changes on ``samples`` points, each refined by bisection
    (seed 000 §5 step 2 inserts them among the window endpoints).  An excursion across the threshold
    narrower than the sampling step ``(end - start) / (samples - 1)`` can be missed: choose ``samples``
    for the finest feature of the measure along the path.

    Examples
    --------
    >>> threshold_crossings(lambda s: (s - 2.0) ** 2, 0.0, 5.0, 1.0).round(6).tolist()
    [1.0, 3.0]
    """
    s = np.linspace(start, end, samples)
    f = np.asarray(function(s), dtype=float) - threshold
    out = []
    for i in np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0):
        a, b, fa = s[i], s[i + 1], f[i]
        while b - a > tolerance * max(1.0, abs(end - start)):
            m = (a + b) / 2
            fm = float(np.asarray(function(np.array([m])), dtype=float)[0]) - threshold
            if np.sign(fm) == np.sign(fa):
                a, fa = m, fm
            else:
                b = m
        out.append((a + b) / 2)
    out += [float(x) for x in s[f == 0]]
    return np.unique(np.asarray(out, dtype=float))
