"""The overlay arrangement ``A`` of the translates and the reference points ``Q`` and ``Q'`` (§4.1–§4.3, §5.4).

Translate ``P_j = P - p_j`` puts hypothesis ``p_j`` at the origin (the robot frame).  ``A`` is the
arrangement of the boundaries of every ``P_j`` and of their visibility edges (Def. 4.2), computed by
shapely's noding and polygonize.  Each cell ``C`` gets, for each translate, a *view class*: ``-1``
when ``C`` lies outside ``P_j``, otherwise the class of ``V(c + p_j) - p_j`` at a point ``c`` inside
``C`` among the translates (equal views, equal class).  ``C`` *distinguishes* ``p_i`` from ``p_j``
when their classes differ (§4.3).

Reference point ``q_{C,j}`` is the point of ``C`` nearest the origin by geodesic distance inside
``P_j`` (:class:`.paths.Geodesics`, exact).  The robot probes at ``q'_{C,j}``: ``q_{C,j}`` moved
``probe_offset · diam(P)`` into the open cell (a point on ``C``'s boundary sees what a neighbouring
cell sees); its distance ``d_j(q')`` is the exact geodesic distance to the probe, the length of the
path the robot actually travels (within ``probe_offset · diam(P)`` of ``d_j(q)``).

References
----------
Dudek, Romanik, Whitesides 1998, Def. 4.2, §4.3 (``Q``), §5.4 (``Q'``, ``|Q'| <= k(k-1)``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import Polygon

from ..geometry.mesh import visibility_polygon
from ..geometry.polygon_map import PolygonMap
from .cells import VisibilityCells, extended, polygon_faces, same_signature, view_signatures, visibility_edges
from .paths import Geodesics
from .views import map_scale

__all__ = ["OverlayArrangement", "ReferencePoints", "overlay_arrangement", "reference_points", "reduced_reference_points"]


@dataclass(frozen=True)
class OverlayArrangement:
    """The overlay arrangement of the ``k`` translates (robot frame).

    Attributes
    ----------
    cells : tuple of shapely.Polygon
    inside : ndarray of bool, shape (C, k)
        ``inside[c, j]``: cell ``c`` lies in translate ``P_j``.
    labels : ndarray of int, shape (C, k)
        View class of translate ``j`` at cell ``c`` (``-1`` outside ``P_j``).
    points : ndarray, shape (C, 2)
        A point inside each cell (where the labels were computed).
    n_segments : int
        Segments overlaid (translate edges and visibility edges).
    """
    cells: tuple
    inside: np.ndarray
    labels: np.ndarray
    points: np.ndarray
    n_segments: int

    def __len__(self) -> int:
        return len(self.cells)

    def distinguishes(self, cell: int, i: int, j: int) -> bool:
        """True when cell ``cell`` distinguishes ``p_i`` from ``p_j``."""
        return bool(self.labels[cell, i] != self.labels[cell, j])

    def plot(self, ax=None, *, hypotheses=None):
        """Draw the cells (robot frame) coloured by the partition of ``H`` they induce."""
        import matplotlib.pyplot as plt

        ax = ax or plt.gca()
        parts = [self.partition(c) for c in range(len(self))]
        keys = list(dict.fromkeys(parts))
        cmap = plt.get_cmap("tab20")
        shown = set()
        for c, cell in enumerate(self.cells):
            key = parts[c]
            i = keys.index(key)
            xy = np.asarray(cell.exterior.coords)
            one = len(key) == 1
            label = None
            if i not in shown and len(shown) < 12:
                label = "{" + " | ".join(",".join(f"p{h + 1}" for h in g) for g in key) + "}"
                shown.add(i)
            ax.fill(xy[:, 0], xy[:, 1], color="0.92" if one else cmap(i % 20), ec="0.6", lw=0.2, label=label)
        ax.plot(0, 0, "k*", ms=10, label="origin (every hypothesis)")
        ax.set_xlabel("x − p_j [m]")
        ax.set_ylabel("y − p_j [m]")
        ax.set_aspect("equal")
        ax.set_title(f"overlay arrangement: {len(self)} cells, {len(keys)} partitions of H")
        ax.legend(fontsize=6, loc="best")
        return ax

    def partition(self, cell: int) -> tuple:
        """The partition of ``H`` the cell induces (tuples of hypothesis indices, outside-class last)."""
        lab = self.labels[cell]
        classes = [tuple(np.flatnonzero(lab == v).tolist()) for v in sorted(set(lab.tolist()) - {-1})]
        if (lab == -1).any():
            classes.append(tuple(np.flatnonzero(lab == -1).tolist()))
        return tuple(classes)


def overlay_arrangement(map: PolygonMap, hypotheses: np.ndarray, tol: float) -> OverlayArrangement:
    """Build ``A`` for the translates ``P - p_j`` and label each cell by the partition of ``H`` it induces.

    Examples
    --------
    >>> m = PolygonMap([(0, 0), (5, 0), (5, 1), (4, 1), (4, 2), (3, 2), (3, 1), (2, 1), (2, 2), (1, 2), (1, 1),
    ...                 (0, 1)])
    >>> A = overlay_arrangement(m, np.array([[1.5, 1.8], [3.5, 1.8]]), 1e-7)
    >>> len(A) > 10, bool((A.labels[:, 0] != A.labels[:, 1]).any())
    (True, True)
    """
    H = np.asarray(hypotheses, dtype=float).reshape(-1, 2)
    k = len(H)
    vis_edges = extended(visibility_edges(map), 1e-7 * map_scale(map))
    base = np.concatenate([map.edges, vis_edges]) if len(vis_edges) else map.edges
    segs = np.concatenate([base - p[None, None, :] for p in H])
    border = Polygon(map.border)
    translates = [shapely.affinity.translate(border, -p[0], -p[1]) for p in H]
    region = shapely.union_all(translates)
    cells = polygon_faces(segs, region)
    pts = np.asarray([c.coords[0] for c in shapely.point_on_surface(cells)]) if cells else np.empty((0, 2))
    inside = np.zeros((len(cells), k), dtype=bool)
    for j, p in enumerate(H):
        inside[:, j] = shapely.contains_xy(map.free_space, pts[:, 0] + p[0], pts[:, 1] + p[1])
    labels = np.full((len(cells), k), -1, dtype=int)
    sigs: list[dict] = []
    own = VisibilityCells(tuple(polygon_faces(list(map.edges) + list(vis_edges), map.free_space)), vis_edges)
    for j, p in enumerate(H):
        rows = np.flatnonzero(inside[:, j])
        sigs.append(dict(zip(rows.tolist(), view_signatures(map, pts[rows] + p, offset=p, cells=own))))
    for c in range(len(cells)):
        js = np.flatnonzero(inside[c])
        reps: list[int] = []
        for j in js:
            for r in reps:
                if same_signature(sigs[r][c], sigs[j][c], tol):
                    labels[c, j] = r
                    break
            else:
                reps.append(int(j))
                labels[c, j] = j
    return OverlayArrangement(tuple(cells), inside, labels, pts, len(segs))


@dataclass(frozen=True)
class ReferencePoints:
    """A set of reference points ``q_{C,j}`` with their probes, distances and paths (robot frame).

    Attributes
    ----------
    cell, translate : ndarray of int, shape (N,)
    nearest : ndarray, shape (N, 2)
        ``q_{C,j}``, the point of ``C`` nearest the origin inside ``P_j``.
    probe : ndarray, shape (N, 2)
        ``q'_{C,j}``, where the robot senses (inside the open cell).
    distance : ndarray, shape (N,)
        ``d_j(q')``, the geodesic distance from the origin to the probe inside ``P_j``.
    anchor : ndarray of int, shape (N,)
        Last bend of the path: ``-1`` the origin, else a reflex-vertex node of ``P``.
    """
    cell: np.ndarray
    translate: np.ndarray
    nearest: np.ndarray
    probe: np.ndarray
    distance: np.ndarray
    anchor: np.ndarray

    def __len__(self) -> int:
        return len(self.cell)

    def subset(self, idx) -> "ReferencePoints":
        """The reference points ``idx`` (an index array)."""
        idx = np.asarray(idx, dtype=int)
        return ReferencePoints(self.cell[idx], self.translate[idx], self.nearest[idx], self.probe[idx],
                               self.distance[idx], self.anchor[idx])


def reference_points(map: PolygonMap, hypotheses: np.ndarray, arrangement: OverlayArrangement,
                     geodesics: Geodesics, probe_offset: float) -> ReferencePoints:
    """``Q``: for every cell ``C`` and translate ``P_j`` containing it, ``q_{C,j}`` and its probe.

    Distances are exact: ``min_a g_j(a) + dist(a, C ∩ V(a))`` over the anchors ``a`` (the origin and the
    reflex vertices; see :mod:`.paths`), evaluated first for the anchor with the smallest lower bound
    ``g_j(a) + dist(a, C)``, then for every anchor whose lower bound beats that value.
    """
    H = np.asarray(hypotheses, dtype=float)
    cells = np.array(arrangement.cells, dtype=object)
    nodes = geodesics.nodes
    node_vis = [visibility_polygon(map, v) for v in nodes]
    delta = probe_offset * map_scale(map)
    out = {k: [] for k in ("cell", "translate", "nearest", "probe", "distance", "anchor")}
    for j, p in enumerate(H):
        cj = np.flatnonzero(arrangement.inside[:, j])
        if len(cj) == 0:
            continue
        g, _ = geodesics.to_nodes(p)
        anchors = np.vstack([np.zeros((1, 2)), nodes - p]) if len(nodes) else np.zeros((1, 2))
        gain = np.r_[0.0, g]
        vis = [shapely.affinity.translate(visibility_polygon(map, p), -p[0], -p[1])] + \
              [shapely.affinity.translate(v, -p[0], -p[1]) for v in node_vis]
        vis = np.array(vis, dtype=object)
        apts = shapely.points(anchors)
        C = cells[cj]
        lb = gain[None, :] + shapely.distance(C[:, None], apts[None, :])
        lb = np.where(np.isfinite(gain)[None, :], lb, np.inf)
        ci, ai = np.nonzero(lb < np.inf)
        exact = np.full(lb.shape, np.inf)
        first = np.argmin(lb, axis=1)
        rows = np.arange(len(C))
        exact[rows, first] = _exact(C[rows], vis[first], apts[first], gain[first])
        ub = exact.min(axis=1)
        cand = (lb < ub[:, None] - 1e-12) & ~np.isfinite(exact)
        ci, ai = np.nonzero(cand)
        if len(ci):
            exact[ci, ai] = _exact(C[ci], vis[ai], apts[ai], gain[ai])
        best = np.argmin(exact, axis=1)
        dist = exact[rows, best]
        ok = np.isfinite(dist)
        rows, best, dist = rows[ok], best[ok], dist[ok]
        near_part = shapely.intersection(C[rows], vis[best])
        bad = shapely.is_empty(near_part)          # a sliver cell covered by V(a) whose intersection vanished
        near_part[bad] = C[rows][bad]
        q = np.asarray([np.asarray(ln.coords)[1] for ln in shapely.shortest_line(apts[best], near_part)])
        shrunk = shapely.buffer(C[rows], -delta)
        probe = q.copy()
        usable = ~shapely.is_empty(shrunk)
        if usable.any():
            lines = shapely.shortest_line(shapely.points(q[usable]), shrunk[usable])
            probe[usable] = np.asarray([np.asarray(ln.coords)[1] for ln in lines])
        if (~usable).any():
            probe[~usable] = np.asarray([c.coords[0] for c in shapely.point_on_surface(C[rows][~usable])])
        out["cell"].append(cj[rows])
        out["translate"].append(np.full(len(rows), j))
        out["nearest"].append(q)
        out["probe"].append(probe)
        out["distance"].append(geodesics.from_point(p, probe + p)[0])
        out["anchor"].append(best - 1)
    cat = {k: (np.concatenate(v) if v else np.empty((0, 2) if k in ("nearest", "probe") else 0))
           for k, v in out.items()}
    return ReferencePoints(cat["cell"].astype(int), cat["translate"].astype(int), cat["nearest"], cat["probe"],
                           cat["distance"].astype(float), cat["anchor"].astype(int))


def _exact(cells, vis, apts, gain):
    """``gain + dist(anchor, cell ∩ V(anchor))``: a cell inside ``V(a)`` needs no intersection, a cell
    apart from it is unreachable through ``a``; only the cells ``V(a)``'s boundary cuts are intersected."""
    d = np.full(len(cells), np.inf)
    if len(cells) == 0:
        return d
    shapely.prepare(vis)
    whole = shapely.covers(vis, cells)
    d[whole] = shapely.distance(apts[whole], cells[whole])
    cut = ~whole & shapely.intersects(vis, cells)
    if cut.any():
        part = shapely.intersection(cells[cut], vis[cut])
        dc = shapely.distance(apts[cut], part)
        d[cut] = np.where(shapely.is_empty(part) | ~np.isfinite(dc), np.inf, dc)
    return gain + d


def reduced_reference_points(Q: ReferencePoints, arrangement: OverlayArrangement, k: int) -> np.ndarray:
    """Indices into ``Q`` of the reduced set ``Q' = ∪ Q_i`` of §5.4 (``|Q_i| <= k - 1``).

    ``Q_i`` scans translate ``i``'s reference points by increasing distance and keeps a point when it
    splits the class of ``p_i`` in the partition induced by the points kept so far.
    """
    keep = []
    for i in range(k):
        idx = np.flatnonzero(Q.translate == i)
        idx = idx[np.argsort(Q.distance[idx], kind="stable")]
        alive = np.ones(k, dtype=bool)
        for q in idx:
            if alive.sum() == 1:
                break
            lab = arrangement.labels[Q.cell[q]]
            same = lab == lab[i]
            if (alive & ~same).any():
                keep.append(q)
                alive &= same
    return np.array(sorted(keep), dtype=int)
