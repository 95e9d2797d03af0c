"""Hypothesis generation (§2, §2.3): every point of ``P`` whose view is the translate of ``V``.

Guibas, Motwani and Raghavan answer one query in ``O(mn)`` time by matching ``V``'s vertices to
``P``'s; so do we, in its plainest form.  A *real* vertex of ``V`` (one that is a vertex of ``P``;
the others are the spurious vertices at the far end of an edge collinear with the robot, Def. 4.1)
must sit on a vertex ``u`` of ``P``: each ``u`` gives one candidate ``c = u - w`` for a fixed real
vertex ``w``.  A candidate survives a cheap filter (``c`` in ``P``; every real vertex of ``V``
shifted by ``c`` is a vertex of ``P``) and is then checked exactly by recomputing ``V(c) - c`` with
the visibility code and comparing it to ``V`` (:func:`.views.same_view`).  Guibas et al. prove
``k = |H| <= r`` (``r`` the number of reflex vertices) whenever ``k >= 2``; :func:`generate_hypotheses`
reports the check.

References
----------
Dudek, Romanik, Whitesides 1998, §2.2 (hypothesis generation), §2.3 (Guibas–Motwani–Raghavan),
§4.1 (``k <= r``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy.spatial import cKDTree
from shapely.geometry import Point, Polygon

from ..geometry.polygon_map import PolygonMap
from .views import relative_view, same_view

__all__ = ["HypothesisSet", "generate_hypotheses", "real_vertices"]


@dataclass(frozen=True)
class HypothesisSet:
    """The set ``H`` of hypothetical locations and the evidence behind it.

    Attributes
    ----------
    points : ndarray, shape (k, 2)
        The hypothetical locations ``p_1, ..., p_k`` (sorted by x, then y).
    view : shapely.Polygon
        ``V`` in the robot frame (the robot at the origin).
    candidates : int
        Candidate translations tried (one per vertex of ``P``).
    checked : int
        Candidates that passed the vertex filter and had their visibility polygon recomputed.
    reflex : int
        ``r``, the number of reflex vertices of ``P``.
    """
    points: np.ndarray
    view: Polygon
    candidates: int
    checked: int
    reflex: int

    @property
    def k(self) -> int:
        """``|H|``."""
        return len(self.points)

    @property
    def within_reflex_bound(self) -> bool:
        """Guibas et al.'s bound ``k <= r`` (vacuous for ``k = 1``)."""
        return self.k <= max(1, self.reflex)


def real_vertices(view: Polygon, tol: float) -> np.ndarray:
    """The vertices of ``view`` (robot at the origin) that are not spurious (Def. 4.1).

    A vertex ``w`` is spurious when one of its two edges ``w w'`` is collinear with the origin and
    ``w'`` is nearer the origin.

    Examples
    --------
    >>> v = Polygon([(-1, -1), (2, -1), (2, 0), (1, 0), (1, 1), (-1, 1)])
    >>> real_vertices(v, 1e-9).tolist()      # (2, 0) ends the edge from (1, 0) along the robot's ray
    [[-1.0, -1.0], [2.0, -1.0], [1.0, 0.0], [1.0, 1.0], [-1.0, 1.0]]
    """
    xy = np.asarray(view.exterior.coords, dtype=float)[:-1]
    keep = np.ones(len(xy), dtype=bool)
    for shift in (1, -1):
        other = np.roll(xy, -shift, axis=0)
        cross = xy[:, 0] * other[:, 1] - xy[:, 1] * other[:, 0]
        norm = np.linalg.norm(xy, axis=1) * np.linalg.norm(other, axis=1)
        collinear = np.abs(cross) <= tol * np.maximum(norm, 1.0) / max(1.0, float(np.abs(xy).max()))
        same_side = (xy * other).sum(axis=1) > 0
        farther = np.linalg.norm(xy, axis=1) > np.linalg.norm(other, axis=1) + tol
        keep &= ~(collinear & same_side & farther)
    return xy[keep]


def generate_hypotheses(map: PolygonMap, view: Polygon, tol: float) -> HypothesisSet:
    """All points ``c`` of ``P`` with ``V(c) - c = view`` (up to ``tol`` metres).

    Parameters
    ----------
    map : PolygonMap
        ``P`` (a simple polygon).
    view : shapely.Polygon
        ``V`` in the robot frame.
    tol : float
        Tolerance in metres for vertex matching and view equality.

    Returns
    -------
    HypothesisSet
        Empty ``points`` when no point of ``P`` sees ``view``.

    Examples
    --------
    >>> m = PolygonMap([(0, 0), (6, 0), (6, 1), (4, 1), (4, 3), (2, 3), (2, 1), (0, 1)])  # a T
    >>> from formulations.localization.views import relative_view
    >>> generate_hypotheses(m, relative_view(m, (3, 2)), 1e-7).points.round(9).tolist()
    [[3.0, 2.0]]
    """
    verts = map.vertices
    reflex = int(len(map.reflex_vertices()))
    empty = HypothesisSet(np.empty((0, 2)), view, 0, 0, reflex)
    if view.is_empty:
        return empty
    view = shapely.simplify(view, tol)
    real = real_vertices(view, tol)
    if len(real) == 0:
        return empty
    tree = cKDTree(verts)
    w = real[0]
    cands = verts - w
    inside = map.contains(cands) | np.array([map.free_space.covers(Point(c)) for c in cands])
    found, checked = [], 0
    for c in cands[inside]:
        d, _ = tree.query(real + c)
        if np.max(d) > tol:
            continue
        checked += 1
        if same_view(relative_view(map, c, tol), view, tol):
            found.append(c)
    pts = np.array(found, dtype=float).reshape(-1, 2)
    if len(pts):
        pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]
        keep = np.ones(len(pts), dtype=bool)
        for i in range(1, len(pts)):
            keep[i] = np.min(np.linalg.norm(pts[:i][keep[:i]] - pts[i], axis=1)) > tol
        pts = pts[keep]
    return HypothesisSet(pts, view, len(cands), checked, reflex)

