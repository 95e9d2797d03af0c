"""Undesirability of a landmark pair seen from a path point (seed 000 §5): the bearing dilution of precision."""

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
