"""Polylines: closing, removing repeated vertices, length, samples along (written once for every family)."""

from __future__ import annotations

import numpy as np

__all__ = ["closed_polyline", "drop_repeats", "polyline_length", "samples_along"]


def closed_polyline(poly: np.ndarray) -> np.ndarray:
    """Close a polyline (append its first point unless it already ends there)."""
    poly = np.asarray(poly, dtype=float).reshape(-1, 2)
    if len(poly) > 1 and not np.array_equal(poly[0], poly[-1]):
        poly = np.vstack([poly, poly[:1]])
    return poly


def drop_repeats(poly: np.ndarray) -> np.ndarray:
    """Remove consecutive duplicate vertices (keeps at least one)."""
    poly = np.asarray(poly, dtype=float).reshape(-1, 2)
    if len(poly) < 2:
        return poly
    keep = np.r_[True, np.any(np.diff(poly, axis=0) != 0, axis=1)]
    return poly[keep]


def polyline_length(poly: np.ndarray) -> float:
    poly = np.asarray(poly, dtype=float).reshape(-1, 2)
    return float(np.linalg.norm(np.diff(poly, axis=0), axis=1).sum()) if len(poly) > 1 else 0.0


def samples_along(poly: np.ndarray, spacing: float, vertices_first: bool = False) -> np.ndarray:
    """The vertices of a polyline plus points on every segment at most ``spacing`` apart, in order
    along it; with ``vertices_first`` the polyline's vertices come first (in order), then the points
    between them.

    Examples
    --------
    >>> samples_along([(0, 0), (2, 0), (2, 1)], 1.0).tolist()
    [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0]]
    >>> samples_along([(0, 0), (2, 0), (2, 1)], 1.0, vertices_first=True).tolist()
    [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 0.0]]
    """
    poly = np.asarray(poly, dtype=float).reshape(-1, 2)
    if len(poly) < 2:
        return poly.copy()
    a, b = poly[:-1], poly[1:]
    seg = np.linalg.norm(b - a, axis=1)
    k = np.maximum(1, np.ceil(seg / spacing).astype(np.int64))
    owner = np.repeat(np.arange(len(seg)), k)
    start = np.repeat(np.cumsum(k) - k, k)
    t = (np.arange(owner.size) - start) / k[owner]
    pts = np.vstack([a[owner] + t[:, None] * (b[owner] - a[owner]), poly[-1:]])
    if not vertices_first:
        return pts
    is_vertex = np.zeros(len(pts), dtype=bool)
    is_vertex[np.cumsum(k) - k] = True
    is_vertex[-1] = True
    return np.vstack([pts[is_vertex], pts[~is_vertex]])
