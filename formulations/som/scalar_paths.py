r"""One node at a time: the node–goal path of :class:`~formulations.som.paths.FastPaths` in plain
Python floats, for the SOMs' many small steps (a winner search over one or two candidates, a
late-epoch adaptation that moves the winner only), where the fixed cost of some hundred numpy calls
per step outweighs the work.

The arithmetic is the numpy version's, operation for operation, in IEEE doubles (``+ - * /`` and
``sqrt`` are correctly rounded in both), so the values are bit-identical; minima are taken with the
first index winning, as ``argmin`` does.  Visibility is decided by the same certificates (triangle
table, visibility fan) with the exact segment test as the fallback.

References
----------
Faigl 2013, A1 §4.3 and Table 11; digest §1.3, §2.
"""

from __future__ import annotations

import math
from bisect import bisect_right

import numpy as np

from .kernels import walk_path

__all__ = ["ScalarPaths"]

_INF = math.inf


class ScalarPaths:
    """Per-node path queries and moves on the tables of a :class:`~formulations.som.paths.FastPaths`.

    Parameters
    ----------
    fast : FastPaths

    Examples
    --------
    >>> import numpy as np
    >>> from formulations.geometry import PolygonMap
    >>> from formulations.geometry.partition import ApproximatePaths
    >>> from formulations.som.paths import FastPaths
    >>> m = PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]])
    >>> fp = FastPaths(ApproximatePaths(m, [(8, 5)], refinement="pa"))
    >>> sp = ScalarPaths(fp)
    >>> nodes = np.array([[2.0, 5.0]])
    >>> cells, tris, ins = fp.locate_state(nodes)
    >>> bool(sp.hop(2.0, 5.0, int(cells[0]), int(tris[0]), bool(ins[0]), 0)[1] == fp.node_goal_distance(nodes, cells, 0)[0])
    True
    >>> x, y, *_ = sp.move(2.0, 5.0, int(cells[0]), int(tris[0]), bool(ins[0]), 0, 0.5)
    >>> bool(np.all(np.array([x, y]) == fp.move_towards(nodes, cells, 0, np.array([0.5]))[0][0]))
    True
    """

    def __init__(self, fast):
        self.fast = fast
        V = fast.V
        self.vx, self.vy = V[:, 0].tolist(), V[:, 1].tolist()
        self.gx, self.gy = fast.goals[:, 0].tolist(), fast.goals[:, 1].tolist()
        self.NV = fast.NV
        self.cells = [[(int(v), float(V[v, 0]), float(V[v, 1])) for v in c] for c in fast.partition.cells]
        self.goal_cell = fast.goal_cell.tolist()
        self.triangle_cell = fast.triangle_cell.tolist()
        self.hp = [list(zip(a, b, c)) for a, b, c in zip(fast.hp_x.tolist(), fast.hp_y.tolist(), fast.hp_c.tolist())]
        self.pa = fast.refinement == "pa"
        self.va0 = fast.refinement == "va-0"
        self._vg: dict[int, list] = {}
        self._nv: dict[int, list] = {}
        self._fan: dict[int, tuple | None] = {}

    def rows(self, g: int):
        """Vertex–goal lengths and next hops towards goal ``g`` as Python lists (built once)."""
        vg = self._vg.get(g)
        if vg is None:
            vg = self._vg[g] = self.fast.vertex_goal[g].tolist()
            self._nv[g] = self.fast.next_vertex[g].tolist()
        return vg, self._nv[g]

    def inside(self, x: float, y: float, tri: int) -> bool:
        """The point lies in triangle ``tri`` with the interior margin."""
        if tri < 0:
            return False
        for a, b, c in self.hp[tri]:
            if not a * x + b * y + c > 1e-9:
                return False
        return True

    def hop(self, x, y, cell, tri, ins, g):
        """``(first hop, length)`` of the node's refined path to goal ``g``."""
        vg, nv = self.rows(g)
        if cell == self.goal_cell[g]:
            dx, dy = x - self.gx[g], y - self.gy[g]
            return -1, math.sqrt(dx * dx + dy * dy)
        best, w = _INF, -1
        for v, px, py in self.cells[cell]:
            dx, dy = x - px, y - py
            d = math.sqrt(dx * dx + dy * dy) + vg[v]
            if d < best or w < 0:
                best, w = d, v
        if self.va0:
            return w, best
        first, length = w, best
        while first >= 0:
            nxt = nv[first]
            if nxt >= 0:
                tid, tx, ty = nxt, self.vx[nxt], self.vy[nxt]
            else:
                tid, tx, ty = self.NV + g, self.gx[g], self.gy[g]
            if not self.visible(x, y, tri, ins, tid, tx, ty, g):
                break
            first = nxt
            dx, dy = x - tx, y - ty
            length = math.sqrt(dx * dx + dy * dy) + (vg[nxt] if nxt >= 0 else 0.0)
            if not self.pa:
                break
        return first, length

    def visible(self, x, y, tri, ins, tid, tx, ty, g) -> bool:
        fast = self.fast
        if ins:
            s = fast.sees[tri, tid]
            if s < 0:
                fast.learn(np.array([tri]), np.array([tid]))
                s = fast.sees[tri, tid]
            if s == 1:
                return True
        if tid >= self.NV:
            verdict = self.fan_decide(g, x, y)
            if verdict:
                return verdict > 0
        return bool(fast.map.segment_free(np.array([[x, y]]), np.array([[tx, ty]]))[0])

    def fan_decide(self, g, x, y) -> int:
        """The visibility fan of goal ``g`` (:class:`~formulations.som.paths.VisibilityFan`) for one point."""
        f = self._fan.get(g, False)
        if f is False:
            fan = self.fast.fan(g)
            f = self._fan[g] = None if fan is None else (
                fan.angles.tolist(), fan.nx.tolist(), fan.ny.tolist(), fan.c.tolist(), float(fan.centre[0]),
                float(fan.centre[1]), fan.ANGLE_MARGIN, fan.RANGE_MARGIN, fan.MIN_INCIDENCE)
        if f is None:
            return 0
        A, NX, NY, C, cx, cy, am, rm, mi = f
        dx, dy = x - cx, y - cy
        r = math.sqrt(dx * dx + dy * dy)
        if not r > 1e-9:
            return 0
        th = math.atan2(dy, dx)
        i = bisect_right(A, th) - 1
        lo = A[i] - (2 * math.pi if i < 0 else 0.0)
        hi = A[i + 1] if i + 1 < len(A) else A[0] + 2 * math.pi
        if not (th - lo > am and hi - th > am):
            return 0
        inc = (NX[i] * dx + NY[i] * dy) / r
        if not abs(inc) > mi:
            return 0
        R = (C[i] - NX[i] * cx - NY[i] * cy) / inc
        if not R > 0:
            return 0
        return 1 if r < R - rm else -1 if r > R + rm else 0

    def move(self, x, y, cell, tri, ins, g, fraction, hop=None, length=None):
        """Move one node along its path to goal ``g`` by ``fraction`` of its length; returns
        ``(x, y, cell, triangle, inside)``."""
        if hop is None:
            hop, length = self.hop(x, y, cell, tri, ins, g)
        fast = self.fast
        cx, cy = walk_path(x, y, hop, fraction * length, fast.V, fast.goals, fast.next_vertex, g)
        if not fraction > 0:
            return cx, cy, cell, tri, ins
        if self.inside(cx, cy, tri):
            return cx, cy, self.triangle_cell[tri], tri, True
        c, t, i = self.fast.locate_state(np.array([[cx, cy]]))
        return cx, cy, int(c[0]), int(t[0]), bool(i[0])
