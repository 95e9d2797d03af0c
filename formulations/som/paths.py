r"""The SOMs' node–goal path oracle, specialised for the inner loop: the same answers as
:class:`~formulations.geometry.partition.ApproximatePaths`, bit for bit, with fewer numpy and shapely
calls per adaptation step (issue 19 item 6: SOMs at the speed of the thesis's C++).

What is saved, and why the answers stay identical:

* **Visibility** in the ``va-1``/``pa`` refinement (is the next vertex of the primal path, or the
  goal, visible from the node?) is answered from a per-(triangle, target) table when the whole
  triangle of the partition's triangulation sees the target — the convex hull of the triangle and
  the target lies in ``W`` (one exact shapely test per pair, made the first time the pair is asked)
  — and the node lies in the triangle's interior with a margin of 10⁻⁹ m.  Then the segment lies in
  that hull, so it is free, which is what the exact segment test answers.  Every other segment goes
  to the exact test as before (one node at a time, :mod:`formulations.som.scalar_paths` also asks
  the goal's :class:`VisibilityFan`, which answers only where the answer is certain).
* **Cell location** after a move: the same triangle finder on the same triangulation, and a node
  that ends robustly inside the triangle it started in keeps it (the finder would name it).
* The primal-path minimisation uses the per-cell vertex coordinates and per-goal vertex–goal
  distances gathered once, with the same floating-point operations in the same order.

With numba installed, the ring's winner search and adaptation run compiled on these tables
(:mod:`formulations.som.kernels`, ``self.kernels``); this class and
:mod:`formulations.som.scalar_paths` remain the reference and the path for what a kernel cannot
decide for certain.

Every operation is elementwise over the nodes, so batching nodes differently cannot change a value;
the golden test ``tests/formulations/test_som_golden.py`` checks 50 (instance, method, seed) cases
against tours recorded before these changes.

References
----------
Faigl 2013, A1 §4.3 (va-0, va-1, pa) and Table 11 (T_adapt); digest §1.3, §2.
"""

from __future__ import annotations

import numpy as np
import shapely
from matplotlib.tri import Triangulation

from ..geometry.partition import ApproximatePaths
from .jit import ENABLED, compile_allowed
from .kernels import RingKernels, kernels_compiled, node_hop
from .scalar_paths import ScalarPaths

__all__ = ["FastPaths", "VisibilityFan"]

#: interior margin [m] under which a node counts as robustly inside its cell
INTERIOR_MARGIN = 1e-9


class FastPaths:
    """A faster front of an :class:`~formulations.geometry.partition.ApproximatePaths` (same results).

    Parameters
    ----------
    base : ApproximatePaths
        The oracle whose answers are reproduced; its attributes (``map``, ``goals``, ``partition``,
        ``point_paths``, ``next_vertex``, ...) are shared.

    Examples
    --------
    >>> import numpy as np
    >>> from formulations.geometry import PolygonMap
    >>> from formulations.geometry.partition import ApproximatePaths
    >>> m = PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]])
    >>> ap = ApproximatePaths(m, [(8, 5)], refinement="pa")
    >>> fp = FastPaths(ap)
    >>> nodes = np.array([[2.0, 5.0], [9.0, 9.0]])
    >>> cells = fp.locate(nodes)
    >>> bool((fp.node_goal_distance(nodes, cells, 0) == ap.node_goal_distance(nodes, cells, 0)).all())
    True
    >>> a, _ = fp.move_towards(nodes, cells, 0, np.array([0.5, 0.3]))
    >>> b, _ = ap.move_towards(nodes, cells, 0, np.array([0.5, 0.3]))
    >>> bool((a == b).all())
    True
    """

    def __init__(self, base: ApproximatePaths):
        self.base = base
        self.map = base.map
        self.goals = base.goals
        self.refinement = base.refinement
        self.partition = base.partition
        self.point_paths = base.point_paths
        self.vertex_goal = base.vertex_goal
        self.goal_cell = base.goal_cell
        self.next_vertex = base.next_vertex
        V = np.ascontiguousarray(self.map.vertices, dtype=float)
        self.V = V
        n, NV = len(self.goals), len(V)
        self.NV = NV
        #: vertices plus goals: target id t < NV is a map vertex, NV + g the goal g
        self.targets = np.vstack([V, self.goals])
        cv = self.partition.cell_vertices
        valid = cv >= 0
        self.cvv = np.where(valid, cv, 0)
        self.cell_xy = V[self.cvv]  # (C, k, 2)
        #: per goal and cell, vertex_goal of the cell's vertices, inf for the padding
        self.cell_vg = np.where(valid[None], self.vertex_goal[:, self.cvv], np.inf)  # (n, C, k)
        tri = self.partition.triangles
        self.triangles = tri
        self.triangle_cell = self.partition.triangle_cell
        # the partition's own point location: the same triangle finder on the same triangulation
        self._finder = Triangulation(V[:, 0], V[:, 1], tri).get_trifinder()
        # unit inward normals of the (counter-clockwise) triangles' edges
        A, B = V[tri], V[np.roll(tri, -1, axis=1)]
        e = B - A
        L = np.sqrt((e ** 2).sum(axis=2))
        L = np.where(L > 0, L, 1.0)
        self.hp_x, self.hp_y = -e[..., 1] / L, e[..., 0] / L
        self.hp_c = -(self.hp_x * A[..., 0] + self.hp_y * A[..., 1])
        #: 1: every point of the triangle sees the target; 0: not; -1: not asked yet
        self.sees = np.full((len(tri), NV + n), -1, dtype=np.int8)
        #: the same queries one node at a time, in Python floats (:mod:`formulations.som.scalar_paths`)
        self.scalar = ScalarPaths(self)
        self._kernels = None
        self._plain = False

    @property
    def kernels(self):
        """The compiled winner search and adaptation (:mod:`formulations.som.kernels`), or None
        (the numpy/Python path, same tours): without numba, and while the kernels are neither
        compiled in this process nor allowed to compile (:func:`formulations.som.jit.allow_compile`)."""
        if self._kernels is None and ENABLED and not self._plain and (compile_allowed() or kernels_compiled()):
            self._kernels = RingKernels(self)
        return self._kernels

    @kernels.setter
    def kernels(self, value) -> None:
        """``None`` keeps this oracle on the numpy/Python path (e.g. to compare the two paths)."""
        self._kernels = value
        self._plain = value is None

    # ---- the oracle interface -----------------------------------------------------------------
    def locate(self, points) -> np.ndarray:
        """Convex cell of each point (as :meth:`ConvexPartition.locate`)."""
        return self.partition.locate(points)

    def locate_state(self, points) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(cells, triangles, inside)`` of each point: the cell :meth:`locate` gives, the
        triangle holding the point (-1 where the finder misses) and whether the point lies in that
        triangle's interior with the margin ``INTERIOR_MARGIN``."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        t = np.asarray(self._finder(p[:, 0], p[:, 1]), dtype=np.int64)
        cells = self.triangle_cell[np.maximum(t, 0)]
        miss = t < 0
        if miss.any():
            cells[miss] = self.partition.locate(p[miss])
        return cells, t, self.inside(p, t)

    def node_goal_path(self, node, cell, g: int, tri=None, inside=None) -> np.ndarray:
        """Polyline of the approximate path from one node (in ``cell``; its triangle and interior
        flag, :meth:`locate_state`, found here when not given) to goal ``g``: the node, the hops
        of :meth:`point_hop`, the goal (the base oracle's polyline)."""
        node = np.asarray(node, dtype=float).reshape(2)
        if self.kernels is None:
            return self.base.node_goal_path(node, cell, g)
        if tri is None:
            _, t, i = self.locate_state(node[None])
            tri, inside = t[0], i[0]
        v = self.point_hop(node, cell, tri, inside, g)[0]
        pts = [node]
        while v >= 0:
            pts.append(self.V[v])
            v = int(self.next_vertex[g, v])
        pts.append(self.goals[g])
        return np.array(pts)

    def point_hop(self, point, cell, tri, inside, g: int) -> tuple[int, float]:
        """``(first hop, length)`` of one point's path to goal ``g`` (as :meth:`first_hop`), on the
        compiled kernel where it decides, else :class:`~formulations.som.scalar_paths.ScalarPaths`."""
        x, y = float(point[0]), float(point[1])
        if self.kernels is not None:
            hop, length, ok = node_hop(self.kernels.G, x, y, int(cell), int(tri), bool(inside), int(g))
            if ok:
                return int(hop), float(length)
        return self.scalar.hop(x, y, int(cell), int(tri), bool(inside), int(g))

    def node_goal_distance(self, nodes, cells, g: int, tris=None, inside=None) -> np.ndarray:
        """Approximate path length from each node to goal ``g`` (identical to the base oracle)."""
        if len(nodes) == 0:
            return np.empty(0)
        return self.first_hop(nodes, cells, g, tris, inside)[1]

    def first_hop(self, nodes, cells, g: int, tris=None, inside=None) -> tuple[np.ndarray, np.ndarray]:
        """``(first hop, length)`` of each node's refined path to goal ``g``: the hop is a map vertex
        index, or -1 for the goal itself.  ``tris``/``inside`` are the nodes' triangles and interior
        flags (:meth:`locate_state`), found here when not given."""
        w, length = self.primal(nodes, cells, g)
        if self.refinement == "va-0":
            return w, length
        return self.refine(nodes, w, length, g, tris, inside)

    def primal(self, nodes, cells, g: int) -> tuple[np.ndarray, np.ndarray]:
        """Primal path: best cell vertex (or -1 straight to the goal) and its length."""
        diff = nodes[:, None, :] - self.cell_xy[cells]
        d = np.sqrt((diff * diff).sum(axis=2)) + self.cell_vg[g, cells]
        j = d.argmin(axis=1)
        r = np.arange(len(nodes))
        w = self.cvv[cells, j]
        length = d[r, j]
        same = cells == self.goal_cell[g]
        if same.any():
            gd = nodes[same] - self.goals[g]
            w[same] = -1
            length[same] = np.sqrt((gd * gd).sum(axis=1))
        return w, length

    def refine(self, nodes, w, length, g: int, tris=None, inside=None):
        """Skip primal-path vertices visible from the node (va-1: one step; pa: all)."""
        vg, nv = self.vertex_goal[g], self.next_vertex[g]
        first = w.copy()
        active = np.flatnonzero(first >= 0)
        if active.size and tris is None:
            tris = np.full(len(nodes), -1, dtype=np.int64)
            inside = np.zeros(len(nodes), dtype=bool)
            _, tris[active], inside[active] = self.locate_state(nodes[active])
        steps = 1 if self.refinement == "va-1" else 10 ** 9
        while active.size and steps > 0:
            steps -= 1
            nxt = nv[first[active]]
            tid = np.where(nxt >= 0, nxt, self.NV + g)
            target = self.targets[tid]
            ok = self.visible(nodes[active], tris[active], inside[active], tid, target)
            if not ok.any():
                break
            idx = active[ok]
            no = nxt[ok]
            first[idx] = no
            rest = np.where(no >= 0, vg[np.maximum(no, 0)], 0.0)
            dd = nodes[idx] - target[ok]
            length[idx] = np.sqrt((dd * dd).sum(axis=1)) + rest
            active = idx[no >= 0]
        return first, length

    def move_towards(self, nodes, cells, g: int, fraction, tris=None, inside=None, state: bool = False):
        """Move each node along its path to goal ``g`` by ``fraction`` of its length (as
        :meth:`ApproximatePaths.move_towards`); ``tris``/``inside`` are the nodes' state
        (:meth:`locate_state`), found here when not given.

        Returns the positions and their cells, and with ``state=True`` also their triangles and
        interior flags (:meth:`locate_state`)."""
        nodes = np.asarray(nodes, dtype=float)
        fraction = np.asarray(fraction, dtype=float)
        cells = np.asarray(cells)
        if len(nodes) == 0:
            e = np.empty(0, dtype=np.int64)
            return (nodes.copy(), cells.copy()) + ((e, e.astype(bool)) if state else ())
        hop, length = self.first_hop(nodes, cells, g, tris, inside)
        nv, goal_id = self.next_vertex[g], self.NV + g
        remaining = fraction * length
        cur = nodes.copy()
        active = np.flatnonzero(remaining > 0)
        while active.size:  # along the hops: a vertex, or the goal (target id NV + g)
            h = hop[active]
            target = self.targets[np.where(h >= 0, h, goal_id)]
            diff = target - cur[active]
            seg = np.sqrt((diff * diff).sum(axis=1))
            stop = remaining[active] <= seg
            a_stop = active[stop]
            if a_stop.size:
                ss = seg[stop]
                t = np.where(ss > 0, remaining[a_stop] / np.maximum(ss, 1e-300), 0.0)
                cur[a_stop] = cur[a_stop] + t[:, None] * (target[stop] - cur[a_stop])
            if a_stop.size == active.size:
                break
            go = active[~stop]
            cur[go] = target[~stop]
            remaining[go] -= seg[~stop]
            at_goal = hop[go] < 0
            hop[go] = np.where(at_goal, -1, nv[np.maximum(hop[go], 0)])
            active = go[~at_goal]
        new_cells = cells.copy()
        moved = np.flatnonzero(fraction > 0)
        if not state:
            if moved.size:
                new_cells[moved] = self.partition.locate(cur[moved])
            return cur, new_cells
        new_tris = np.full(len(cur), -1, dtype=np.int64) if tris is None else np.array(tris, dtype=np.int64)
        new_inside = np.zeros(len(cur), dtype=bool) if inside is None else np.array(inside, dtype=bool)
        if moved.size:
            new_cells[moved], new_tris[moved], new_inside[moved] = self.locate_state(cur[moved])
        return cur, new_cells, new_tris, new_inside

    # ---- the savings --------------------------------------------------------------------------
    def inside(self, points, tris) -> np.ndarray:
        """Which points lie in the interior of triangle ``tris`` with the margin ``INTERIOR_MARGIN``
        (False for ``tris < 0``)."""
        t = np.maximum(tris, 0)
        h = self.hp_x[t] * points[:, :1] + self.hp_y[t] * points[:, 1:] + self.hp_c[t]
        return (tris >= 0) & (h.min(axis=1) > INTERIOR_MARGIN)

    def visible(self, points, tris, inside, tid, target) -> np.ndarray:
        """Exact visibility of ``target`` (ids ``tid``) from ``points``: the triangle table for
        points robustly inside their triangle, else the exact segment test."""
        t = np.maximum(tris, 0)
        s = self.sees[t, tid]
        unknown = (s < 0) & inside
        if unknown.any():
            self.learn(t[unknown], tid[unknown])
            s = self.sees[t, tid]
        ok = inside & (s == 1)
        rest = np.flatnonzero(~ok)
        if rest.size:
            to_goal = tid[rest] >= self.NV
            if to_goal.any():  # the goal's visibility fan (all towards the same goal)
                gi = rest[to_goal]
                fan = self.fan(int(tid[gi[0]]) - self.NV)
                if fan is not None:
                    verdict = fan.decide(points[gi])
                    ok[gi] = verdict > 0
                    rest = np.concatenate([rest[~to_goal], gi[verdict == 0]])
            if rest.size:
                ok[rest] = self.map.segment_free(points[rest], target[rest])
        return ok

    def fan(self, g: int):
        """The :class:`VisibilityFan` of goal ``g`` (built on first use; None for a goal within
        10⁻⁶ m of the boundary)."""
        fans = self.__dict__.setdefault("_fans", {})
        if g not in fans:
            fans[g] = VisibilityFan.build(self.map, self.goals[g])
        return fans[g]

    def learn(self, tris, tid) -> None:
        """Fill the (triangle, target) table for the pairs given: does all of the triangle see the
        target (the hull of the triangle and the target lies in ``W``)?"""
        pairs = np.unique(np.column_stack([tris, tid]), axis=0)
        pts = np.concatenate([self.V[self.triangles[pairs[:, 0]]], self.targets[pairs[:, 1]][:, None, :]], axis=1)
        hulls = shapely.convex_hull(shapely.multipoints(pts))
        self.sees[pairs[:, 0], pairs[:, 1]] = shapely.covers(self.map.free_space, hulls).astype(np.int8)


class VisibilityFan:
    r"""The visibility of one point ``c`` as a function of direction: between two consecutive angles
    of map vertices seen from ``c``, the first boundary edge a ray from ``c`` meets is one and the
    same edge, so a point ``p`` sees ``c`` exactly when :math:`|p - c| \le R(\theta)`, the distance
    along the ray to that edge's line.

    :meth:`decide` answers +1 (visible) or -1 (blocked) only with margins — 10⁻⁹ rad from every
    vertex angle, 10⁻⁷ m from ``R``, rays not grazing the edge — where the answer is certain, and 0
    (ask the exact test) otherwise.

    Examples
    --------
    >>> import numpy as np
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(10, 10, holes=[[(4, 4), (6, 4), (6, 6), (4, 6)]])
    >>> VisibilityFan.build(m, (1, 5)).decide(np.array([[9.0, 5.0], [3.0, 5.0], [1.0, 9.0]])).tolist()
    [-1, 1, 1]
    """

    ANGLE_MARGIN = 1e-9
    RANGE_MARGIN = 1e-7
    MIN_INCIDENCE = 1e-6

    def __init__(self, centre, angles, nx, ny, c):
        self.centre, self.angles, self.nx, self.ny, self.c = centre, angles, nx, ny, c
        # angles extended by the wrap-around interval on both sides; interval i of the extended
        # array is interval (i - 1) mod len of the plain one
        k = len(angles)
        self.ext = np.r_[angles[-1] - 2 * np.pi, angles, angles[0] + 2 * np.pi]
        j = (np.arange(k + 1) - 1) % k
        self.ex, self.ey = nx[j], ny[j]
        self.ek = (c - nx * centre[0] - ny * centre[1])[j]  # offset of the edge's line from the centre

    @classmethod
    def build(cls, map, centre):
        """The fan of ``centre`` (a point of ``W``); None when it lies within 10⁻⁶ m of the boundary."""
        g = np.asarray(centre, dtype=float)
        E = map.edges
        a, b = E[:, 0], E[:, 1]
        ab = b - a
        L2 = (ab ** 2).sum(axis=1)
        t = np.clip(((g - a) * ab).sum(axis=1) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
        if np.sqrt((((a + t[:, None] * ab) - g) ** 2).sum(axis=1)).min() < 1e-6:
            return None
        v = map.vertices - g
        ang = np.unique(np.arctan2(v[:, 1], v[:, 0]))
        nxt = np.r_[ang[1:], ang[0] + 2 * np.pi]
        mid = 0.5 * (ang + nxt)
        u = np.stack([np.cos(mid), np.sin(mid)], axis=1)
        w = a - g
        den = u[:, None, 0] * (-ab[None, :, 1]) + u[:, None, 1] * ab[None, :, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            tt = (w[None, :, 0] * (-ab[None, :, 1]) + w[None, :, 1] * ab[None, :, 0]) / den
            ss = (u[:, None, 0] * w[None, :, 1] - u[:, None, 1] * w[None, :, 0]) / den
        hit = np.isfinite(tt) & (tt > 0) & (ss > 0) & (ss < 1)
        first = np.where(hit, tt, np.inf).argmin(axis=1)
        L = np.sqrt(L2[first])
        nx, ny = -ab[first, 1] / L, ab[first, 0] / L
        return cls(g, ang, nx, ny, nx * a[first, 0] + ny * a[first, 1])

    def decide(self, points) -> np.ndarray:
        """+1 visible, -1 blocked, 0 undecided, for each point."""
        d = points - self.centre
        dx, dy = d[:, 0], d[:, 1]
        r = np.sqrt(dx * dx + dy * dy)
        th = np.arctan2(dy, dx)
        i = np.minimum(np.searchsorted(self.ext, th, side="right") - 1, len(self.ext) - 2)
        proj = self.ex[i] * dx + self.ey[i] * dy  # = r cos(angle between the ray and the edge normal)
        K = self.ek[i]
        # R = K r / proj (distance to the edge's line along the ray); certain only away from vertex
        # angles and from grazing rays
        sure = (th - self.ext[i] > self.ANGLE_MARGIN) & (self.ext[i + 1] - th > self.ANGLE_MARGIN) & \
            (np.abs(proj) > self.MIN_INCIDENCE * r) & (r > 1e-9)
        R = np.where(sure, K * r / np.where(sure, proj, 1.0), 0.0)
        sure &= R > 0
        return np.where(sure & (r < R - self.RANGE_MARGIN), 1, np.where(sure & (r > R + self.RANGE_MARGIN), -1, 0))
