r"""Compiled per-node kernels of the SOM ring (issue 19 item 6: SOMs at the thesis's C++ speed).

The winner search (:meth:`Ring.select_winner <formulations.som.ring.Ring.select_winner>`) and the
adaptation (:meth:`Ring.move <formulations.som.ring.Ring.move>`) of a ring on a
:class:`~formulations.som.paths.FastPaths` oracle, one loop per node instead of some hundred small
numpy calls per step.  The arithmetic is :mod:`formulations.som.scalar_paths`' operation for operation
(IEEE doubles, no fused multiply-add, minima with the first index winning), so the values are
bit-identical; what a kernel cannot decide *for certain* it hands back (status ``FAIL``) and the
caller answers that query on the Python path as before.

Visibility of the next vertex of the primal path (or of the goal) from a node is answered by

* for nodes robustly inside their triangle: the (triangle, target) table of
  :class:`~formulations.som.paths.FastPaths` where it says "the whole triangle sees the target",
  else a walk through the triangulation along the segment (free when it reaches the target's
  triangle, blocked when it leaves through a boundary edge; sign tests with margins);
* else a certified segment test against every boundary edge: *blocked* when the segment properly
  crosses an edge with margins (the exact predicate's pre-filter of
  :meth:`PolygonMap.segment_free <formulations.geometry.polygon_map.PolygonMap.segment_free>`);
  *free* when, with margins, it comes no closer than ``eps`` to any edge except at its end vertex
  (there: not collinear with the edge), and one end is certainly in ``W`` — then the open segment
  misses the boundary and lies in ``W``'s interior;
* else ``FAIL`` (near-degenerate cases: exact test on the Python path).

A moved node keeps its triangle when it lies robustly inside it, else gets the triangle that
contains it robustly (the triangle finder names it too); a node on an edge gets the cell of the
triangles around it when they all belong to one cell (:func:`_locate`); else ``FAIL``.

The SME's whole epoch runs in :func:`sme_epoch`, handing single goals back to Python where needed.

References
----------
Faigl 2013, A1 §4.3 (va-0, va-1, pa) and Table 11 (T_adapt); digest §1.3, §2.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.tri import Triangulation

from .jit import njit

__all__ = ["FAIL", "RingKernels", "kernels_compiled", "pack_geometry", "node_hop", "select_winner", "move_nodes", "walk_path", "sme_epoch",
           "segment_verdict", "orient", "grid_cell", "triangle_grid"]

#: status of a query a kernel could not decide for certain
FAIL = -1
#: interior margin [m] of :mod:`formulations.som.paths`
INTERIOR = 1e-9
#: "within rounding of a triangle" [m]: below the partition's locate tolerance (10⁻⁹ max(1, |V|))
NEAR = 5e-10


def pack_geometry(fast):
    """The tables of a :class:`~formulations.som.paths.FastPaths` as the kernels' tuple ``G``."""
    V = fast.V
    S = max(1.0, float(np.abs(V).max()) if len(V) else 1.0, float(np.abs(fast.goals).max()))
    tri = fast.triangles
    nb = np.ascontiguousarray(Triangulation(V[:, 0], V[:, 1], tri).neighbors, dtype=np.int64)
    E = np.ascontiguousarray(fast.map.edges, dtype=float).reshape(-1, 4)
    hp = np.stack([fast.hp_x, fast.hp_y, fast.hp_c], axis=2)  # (T, 3, 3)
    _, t, _ = fast.locate_state(fast.goals)
    gt = np.maximum(t, 0)
    h = hp[gt, :, 0] * fast.goals[:, :1] + hp[gt, :, 1] * fast.goals[:, 1:] + hp[gt, :, 2]
    goal_in = (t >= 0) & (h.min(axis=1) >= 0)  # in a closed triangle of W
    refinement = {"va-0": 0, "va-1": 1, "pa": 2}[fast.refinement]
    # orientation tolerance (rounding of a 2x2 determinant of coordinates up to S is ~1e-15 S^2) and
    # the distance margin (rounding ~1e-15 S)
    params = np.array([max(1e-9, 1e-13 * S * S), 1e-8 * S])
    ints = np.array([refinement, fast.NV], dtype=np.int64)
    grid, ptr, items = triangle_grid(V, tri)
    return (np.ascontiguousarray(V), np.ascontiguousarray(fast.goals, dtype=float),
            np.ascontiguousarray(fast.partition.cell_vertices, dtype=np.int64),
            np.ascontiguousarray(fast.vertex_goal, dtype=float), np.ascontiguousarray(fast.next_vertex, dtype=np.int64),
            np.ascontiguousarray(fast.goal_cell, dtype=np.int64),
            np.ascontiguousarray(fast.triangle_cell, dtype=np.int64), np.ascontiguousarray(hp), nb, fast.sees, E,
            goal_in, params, ints, np.ascontiguousarray(tri, dtype=np.int64), grid, ptr, items)


def triangle_grid(V, tri, pad: float = 1e-6):
    """A uniform grid over the vertices' bounding box listing, per grid cell, the triangles whose
    bounding box widened by ``pad`` overlaps it (CSR: ``ptr``, ``items``); ``grid`` = (x0, y0, h,
    nx).  Every triangle within ``pad`` of a point is listed in the point's grid cell (the cell index
    ``floor((x - x0) / h)`` is monotone in ``x``, here and in :func:`grid_cell`)."""
    lo, hi = V.min(axis=0) - pad, V.max(axis=0) + pad
    nx = int(min(64, max(4, round(1.5 * np.sqrt(len(tri))))))
    h = max(float((hi - lo).max()) / nx, 1e-12)
    P = V[tri]
    a = np.clip(np.floor((P.min(axis=1) - pad - lo) / h).astype(np.int64), 0, nx - 1)
    b = np.clip(np.floor((P.max(axis=1) + pad - lo) / h).astype(np.int64), 0, nx - 1)
    lists = [[] for _ in range(nx * nx)]
    for t in range(len(tri)):
        for i in range(a[t, 0], b[t, 0] + 1):
            for j in range(a[t, 1], b[t, 1] + 1):
                lists[i * nx + j].append(t)
    ptr = np.zeros(nx * nx + 1, dtype=np.int64)
    ptr[1:] = np.cumsum([len(x) for x in lists])
    items = np.array([t for x in lists for t in x], dtype=np.int64)
    return np.array([lo[0], lo[1], h, nx]), ptr, items


@njit
def grid_cell(x, y, grid):
    """Index ``i nx + j`` of the cell of :func:`triangle_grid`'s grid holding ``(x, y)`` (clipped)."""
    nx = int(grid[3])
    i = min(nx - 1, max(0, int(math.floor((x - grid[0]) / grid[2]))))
    j = min(nx - 1, max(0, int(math.floor((y - grid[1]) / grid[2]))))
    return i * nx + j


@njit
def orient(ax, ay, bx, by, px, py):
    """Twice the signed area of the triangle ``a, b, p`` (positive: ``p`` left of ``a -> b``)."""
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax)


@njit
def _point_segment(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    L2 = dx * dx + dy * dy
    t = 0.0
    if L2 > 0:
        t = ((px - ax) * dx + (py - ay) * dy) / L2
        t = min(1.0, max(0.0, t))
    qx, qy = px - (ax + t * dx), py - (ay + t * dy)
    return math.sqrt(qx * qx + qy * qy)


@njit
def segment_verdict(ax, ay, bx, by, a_in, b_in, E, tol, eps):
    """1: the segment ``a -> b`` lies in ``W``; 0: it does not; -1: not certain (see the module
    docstring).  ``a_in``/``b_in``: the end lies within ``NEAR`` of a triangle of ``W``'s
    triangulation (``b_in`` only for a goal)."""
    if ax == bx and ay == by:
        return FAIL
    undecided = False
    xlo, xhi = min(ax, bx) - eps, max(ax, bx) + eps
    ylo, yhi = min(ay, by) - eps, max(ay, by) + eps
    for e in range(E.shape[0]):
        px, py, qx, qy = E[e, 0], E[e, 1], E[e, 2], E[e, 3]
        if (px < xlo and qx < xlo) or (px > xhi and qx > xhi) or (py < ylo and qy < ylo) or (py > yhi and qy > yhi):
            continue
        pb = px == bx and py == by
        qb = qx == bx and qy == by
        if pb or qb:  # an edge at the end b (a map vertex): the segment meets it only at b
            b_in = False
            if pb and qb:
                undecided = True
                continue
            ux, uy = (qx, qy) if pb else (px, py)
            if abs(orient(ax, ay, bx, by, ux, uy)) <= tol or _point_segment(ax, ay, px, py, qx, qy) <= eps:
                undecided = True
            continue
        d1 = orient(ax, ay, bx, by, px, py)
        d2 = orient(ax, ay, bx, by, qx, qy)
        d3 = orient(px, py, qx, qy, ax, ay)
        d4 = orient(px, py, qx, qy, bx, by)
        if ((d1 > tol and d2 < -tol) or (d1 < -tol and d2 > tol)) and \
                ((d3 > tol and d4 < -tol) or (d3 < -tol and d4 > tol)):
            return 0
        if undecided:
            continue  # a later edge may still block for certain
        if not ((d1 > tol and d2 > tol) or (d1 < -tol and d2 < -tol) or (d3 > tol and d4 > tol)
                or (d3 < -tol and d4 < -tol)):
            undecided = True
            continue
        dist = min(min(_point_segment(px, py, ax, ay, bx, by), _point_segment(qx, qy, ax, ay, bx, by)),
                   min(_point_segment(ax, ay, px, py, qx, qy), _point_segment(bx, by, px, py, qx, qy)))
        if dist <= eps:
            undecided = True
    if undecided or not (a_in or b_in):
        return FAIL
    return 1


@njit
def _hmin(x, y, t, hp):
    h = hp[t, 0, 0] * x + hp[t, 0, 1] * y + hp[t, 0, 2]
    for j in range(1, 3):
        hj = hp[t, j, 0] * x + hp[t, j, 1] * y + hp[t, j, 2]
        if hj < h:
            h = hj
    return h


@njit
def _inside(x, y, t, hp):
    """As ``ScalarPaths.inside``: every edge's ``a x + b y + c > 1e-9``."""
    if t < 0:
        return False
    for j in range(3):
        if not hp[t, j, 0] * x + hp[t, j, 1] * y + hp[t, j, 2] > INTERIOR:
            return False
    return True


@njit
def _walk(G, x, y, tri, tid, tx, ty):
    """1 / 0 / FAIL: visibility of target ``(tx, ty)`` (id ``tid``) from a point robustly inside
    triangle ``tri``, by walking the triangulation along the segment: free when it reaches a
    triangle holding the target (or having it as a vertex), blocked when it leaves through a
    boundary edge (no neighbour); FAIL when it passes within the margins of a vertex or edge."""
    V, hp, nb, tris, tol, NV = G[0], G[7], G[8], G[14], G[12][0], G[13][1]
    t = tri
    for _ in range(hp.shape[0]):
        if tid < NV and (tris[t, 0] == tid or tris[t, 1] == tid or tris[t, 2] == tid):
            return 1
        o0 = orient(x, y, tx, ty, V[tris[t, 0], 0], V[tris[t, 0], 1])
        o1 = orient(x, y, tx, ty, V[tris[t, 1], 0], V[tris[t, 1], 1])
        o2 = orient(x, y, tx, ty, V[tris[t, 2], 0], V[tris[t, 2], 1])
        if abs(o0) <= tol or abs(o1) <= tol or abs(o2) <= tol:
            return FAIL
        # the exit edge (P_j, P_j+1) of a counter-clockwise triangle: P_j right of the ray, P_j+1 left
        if o0 < 0 < o1:
            j = 0
        elif o1 < 0 < o2:
            j = 1
        elif o2 < 0 < o0:
            j = 2
        else:
            return FAIL
        h = hp[t, j, 0] * tx + hp[t, j, 1] * ty + hp[t, j, 2]
        if h > INTERIOR:
            return 1  # the target is before the exit edge: in this triangle
        if h >= -INTERIOR:
            return FAIL
        t = nb[t, j]
        if t < 0:
            return 0  # crosses a boundary edge inside it, transversally
    return FAIL


@njit
def _visible(G, x, y, tri, ins, tid, tx, ty, g):
    """1 / 0 / FAIL: does the node see target ``tid`` (a vertex, or ``NV + g`` for the goal)?"""
    sees, E, goal_in, params, NV = G[9], G[10], G[11], G[12], G[13][1]
    if ins:
        if sees[tri, tid] == 1:
            return 1
        v = _walk(G, x, y, tri, tid, tx, ty)
        if v != FAIL:
            return v
    a_in = ins or _near(x, y, tri, G[0], G[14])
    b_in = tid >= NV and goal_in[g]
    return segment_verdict(x, y, tx, ty, a_in, b_in, E, params[0], params[1])


@njit
def node_hop(G, x, y, cell, tri, ins, g):
    """``(first hop, length, ok)`` of the node's refined path to goal ``g`` (``ScalarPaths.hop``)."""
    V, goals, cv, vg, nv, goal_cell = G[0], G[1], G[2], G[3], G[4], G[5]
    refinement, NV = G[13][0], G[13][1]
    if cell == goal_cell[g]:
        dx, dy = x - goals[g, 0], y - goals[g, 1]
        return -1, math.sqrt(dx * dx + dy * dy), True
    best, w = np.inf, -1
    for j in range(cv.shape[1]):
        v = cv[cell, j]
        if v < 0:
            continue
        dx, dy = x - V[v, 0], y - V[v, 1]
        d = math.sqrt(dx * dx + dy * dy) + vg[g, v]
        if d < best or w < 0:
            best, w = d, v
    if refinement == 0:
        return w, best, True
    first, length = w, best
    while first >= 0:
        nxt = nv[g, first]
        if nxt >= 0:
            tid, tx, ty = nxt, V[nxt, 0], V[nxt, 1]
        else:
            tid, tx, ty = NV + g, goals[g, 0], goals[g, 1]
        vis = _visible(G, x, y, tri, ins, tid, tx, ty, g)
        if vis == FAIL:
            return -1, 0.0, False
        if vis == 0:
            break
        first = nxt
        dx, dy = x - tx, y - ty
        length = math.sqrt(dx * dx + dy * dy) + (vg[g, nxt] if nxt >= 0 else 0.0)
        if refinement == 1:
            break
    return first, length, True


@njit
def select_winner(G, nodes, cells, tris, inside, g, excluded, initial, batch, exhaustive):
    """``(node, path length, ok)``: the winner of goal ``g`` exactly as ``Ring.select_winner`` picks it
    (``excluded`` of size 0: none; ``initial`` < 0: none); ``ok`` False: ask the Python path."""
    goals = G[1]
    m = nodes.shape[0]
    gx, gy = goals[g, 0], goals[g, 1]
    eu = np.empty(m)
    for i in range(m):
        dx, dy = nodes[i, 0] - gx, nodes[i, 1] - gy
        eu[i] = math.sqrt(dx * dx + dy * dy)
        if excluded.size and excluded[i]:
            eu[i] = np.inf
    if exhaustive:  # every node not excluded, first minimum in index order
        cand = np.flatnonzero(eu < np.inf)
        w, d, ok = _first_min(G, nodes, cells, tris, inside, g, cand, 0, cand.size, eu, np.inf)
        return w, d, ok
    best, best_i = np.inf, -1
    if initial >= 0 and eu[initial] < np.inf:
        _, d, ok = node_hop(G, nodes[initial, 0], nodes[initial, 1], cells[initial], tris[initial],
                            inside[initial], g)
        if not ok:
            return -1, np.inf, False
        best, best_i = d, initial
    cand = np.flatnonzero(eu < best)
    if cand.size == 0:
        return best_i, best, True
    cand = cand[np.argsort(eu[cand], kind="mergesort")]
    for s in range(0, cand.size, batch):
        kbest, kd, ok = _first_min(G, nodes, cells, tris, inside, g, cand, s, min(s + batch, cand.size), eu, best)
        if not ok:
            return -1, np.inf, False
        if kbest < 0:
            break
        if kd < best:
            best, best_i = kd, kbest
        if s + batch < cand.size and eu[cand[s + batch]] >= best:
            break
    return best_i, best, True


@njit
def _first_min(G, nodes, cells, tris, inside, g, cand, lo, hi, eu, bound):
    """``(node, length, ok)``: the first minimum of the path lengths of nodes ``cand[lo:hi]`` whose
    Euclidean distance is below ``bound`` (node -1: none)."""
    kbest, kd = -1, np.inf
    for c in range(lo, hi):
        i = cand[c]
        if not eu[i] < bound:
            continue
        _, d, ok = node_hop(G, nodes[i, 0], nodes[i, 1], cells[i], tris[i], inside[i], g)
        if not ok:
            return -1, np.inf, False
        if kbest < 0 or d < kd:
            kbest, kd = i, d
    return kbest, kd, True


@njit
def _near(x, y, t, V, tri):
    """The point lies within ``NEAR`` of the closed triangle ``t`` (its true distance, not a half-plane bound)."""
    if t < 0:
        return False
    d = np.inf
    for j in range(3):
        a, b = tri[t, j], tri[t, (j + 1) % 3]
        d = min(d, _point_segment(x, y, V[a, 0], V[a, 1], V[b, 0], V[b, 1]))
    return d <= NEAR


@njit
def _locate(x, y, tri, G):
    """``(triangle, cell, inside)`` of a moved node, or ``(-1, -1, False)`` when not certain.

    The triangle holding the point robustly (the old one, a neighbour, or any) is the finder's
    answer.  Else the point is on (or within rounding of) an edge: when every triangle within 10⁻⁷ m
    of it by its half-planes belongs to one cell and one of them lies within ``NEAR`` of it, the
    finder's triangle (or, where it misses, the partition's nearest triangle within its 10⁻⁹ m
    tolerance) is one of them, so the cell is certain; which of those triangles is kept is
    immaterial, since off the interior (``inside`` False) only the cell is read."""
    V, tri_cell, hp, nb, tris = G[0], G[6], G[7], G[8], G[14]
    if _inside(x, y, tri, hp):
        return tri, tri_cell[tri], True
    if tri >= 0:
        for j in range(3):
            t = nb[tri, j]
            if t >= 0 and _inside(x, y, t, hp):
                return t, tri_cell[t], True
    close, cell = -1, -1
    c = grid_cell(x, y, G[15])
    ptr, items = G[16], G[17]
    for k in range(ptr[c], ptr[c + 1]):
        t = items[k]
        h = _hmin(x, y, t, hp)
        if h > INTERIOR:
            return t, tri_cell[t], True
        if h > -1e-7:
            if cell >= 0 and tri_cell[t] != cell:
                return -1, -1, False
            cell = tri_cell[t]
            if close < 0 and _near(x, y, t, V, tris):
                close = t
    if close < 0:
        return -1, -1, False
    return close, cell, False


@njit
def walk_path(x, y, hop, remaining, V, goals, nv, g):
    """The point ``remaining`` along the path from ``(x, y)`` through first hop ``hop`` (a vertex,
    -1: the goal) and the next hops ``nv[g]`` to goal ``g``, stopping at the goal (shared by
    :func:`move_nodes` and ``ScalarPaths.move``)."""
    cx, cy = x, y
    h = hop
    if remaining > 0:
        while True:
            if h >= 0:
                tx, ty = V[h, 0], V[h, 1]
            else:
                tx, ty = goals[g, 0], goals[g, 1]
            dx, dy = tx - cx, ty - cy
            seg = math.sqrt(dx * dx + dy * dy)
            if remaining <= seg:
                t = remaining / max(seg, 1e-300) if seg > 0 else 0.0
                cx, cy = cx + t * (tx - cx), cy + t * (ty - cy)
                break
            cx, cy = tx, ty
            remaining -= seg
            if h < 0:
                break
            h = nv[g, h]
    return cx, cy


@njit
def move_nodes(G, nodes, cells, tris, inside, idx, g, fraction, failed):
    """Move nodes ``idx`` along their paths to goal ``g`` by ``fraction`` (``ScalarPaths.move``),
    updating the ring's arrays in place; ``failed[k]`` marks a node left untouched for the Python
    path.  Returns the number of failed nodes."""
    V, goals, nv = G[0], G[1], G[4]
    nfail = 0
    for k in range(idx.size):
        i = idx[k]
        f = fraction[k]
        x, y = nodes[i, 0], nodes[i, 1]
        hop, length, ok = node_hop(G, x, y, cells[i], tris[i], inside[i], g)
        failed[k] = False
        if not ok:
            failed[k] = True
            nfail += 1
            continue
        cx, cy = walk_path(x, y, hop, f * length, V, goals, nv, g)
        if not f > 0:
            nodes[i, 0], nodes[i, 1] = cx, cy
            continue
        t, c, ins = _locate(cx, cy, tris[i], G)
        if t < 0:
            failed[k] = True
            nfail += 1
            continue
        nodes[i, 0], nodes[i, 1] = cx, cy
        cells[i], tris[i], inside[i] = c, t, ins
    return nfail


@njit
def sme_epoch(G, nodes, cells, tris, inside, order, start, previous, winner_of, inhibited, offsets, fractions,
              informed, exhaustive, candidates, full, err, failed):
    """The SME's epoch from goal ``order[start]`` on (the loop of :func:`formulations.som.sme.sme`
    with path adaptation and one gain table): winner search, ``err[0]`` = max winner distance,
    adaptation of nodes ``(w + offsets) % m`` by ``fractions``, inhibition.  Returns ``(k, status)``:
    2 the epoch is done; 0 goal ``order[k]``'s winner search needs the Python path (nothing done for
    it); 1 its winner is set but the nodes marked in ``failed`` still have to be moved."""
    m = nodes.shape[0]
    excl = np.empty(m, dtype=np.bool_)
    idx = np.empty(offsets.size, dtype=np.int64)
    for k in range(start, order.size):
        g = order[k]
        prev = previous[g]
        ex = inhibited
        if candidates > 0 and prev >= 0 and candidates < m and not full:  # A1's C* window
            half = candidates // 2
            every = True
            for i in range(m):
                d = abs(i - prev)
                excl[i] = inhibited[i] or min(d, m - d) > half
                every = every and excl[i]
            if not every:
                ex = excl
        w, d, ok = select_winner(G, nodes, cells, tris, inside, g, ex, prev if informed else -1, 8, exhaustive)
        if not ok:
            return k, 0
        err[0] = max(err[0], d)
        for j in range(offsets.size):
            idx[j] = (w + offsets[j]) % m
        nfail = move_nodes(G, nodes, cells, tris, inside, idx, g, fractions, failed)
        inhibited[w] = True
        winner_of[g] = w
        if nfail:
            return k, 1
    return order.size, 2


def kernels_compiled() -> bool:
    """Whether the main kernels are compiled (or loaded from numba's cache) in this process.

    Examples
    --------
    >>> isinstance(kernels_compiled(), bool)
    True
    """
    return all(bool(getattr(f, "signatures", None)) for f in (select_winner, move_nodes, sme_epoch))


class RingKernels:
    """The kernels bound to one :class:`~formulations.som.paths.FastPaths` (its tables packed once).

    Examples
    --------
    >>> import numpy as np
    >>> import formulations as F
    >>> from formulations.som.ring import oracle_for
    >>> p = F.MultiGoalTour(F.PolygonMap.rectangle(8, 6, holes=[[(3, 1), (5, 1), (5, 4), (3, 4)]]), [(7, 2), (1, 5)])
    >>> fp = oracle_for(p)
    >>> k = RingKernels(fp)
    >>> nodes = np.array([[1.0, 2.0], [7.0, 5.0]])
    >>> cells, tris, ins = fp.locate_state(nodes)
    >>> w, d = k.select_winner(nodes, cells, tris, ins, 0, None, -1, 8, False)
    >>> w, bool(d == fp.node_goal_distance(nodes, cells, 0)[1])
    (1, True)
    """

    def __init__(self, fast):
        self.fast = fast
        self.G = pack_geometry(fast)
        self.none = np.zeros(0, dtype=bool)

    def select_winner(self, nodes, cells, tris, inside, g, excluded, initial, batch, exhaustive):
        """``(winner, path length)`` as :meth:`Ring.select_winner <formulations.som.ring.Ring.select_winner>`,
        or None when a query needs the Python path."""
        w, d, ok = select_winner(self.G, nodes, cells, tris, inside, g, self.none if excluded is None else excluded,
                                 initial, batch, exhaustive)
        return (int(w), float(d)) if ok else None

    def sme_epoch(self, ring, order, previous, winner_of, inhibited, gains, informed: bool, exhaustive: bool,
                  candidates, full: bool, step, error: float) -> float:
        """Run one SME epoch with :func:`sme_epoch`; ``step(g, error) -> error`` does goal ``g``'s
        step on the Python path where the kernel hands one back.  Returns the epoch's winner error."""
        err = np.array([error])
        failed = np.empty(len(gains.offsets), dtype=bool)
        args = (np.asarray(previous, dtype=np.int64), winner_of, inhibited, gains.offsets, gains.fractions,
                informed, exhaustive, -1 if candidates is None else int(candidates), full, err, failed)
        k = 0
        while k < len(order):
            k, status = sme_epoch(self.G, ring.nodes, ring.cells, ring.tris, ring.inside, order, k, *args)
            ring.moved_elsewhere()
            if status == 2:
                break
            g = int(order[k])
            if status == 0:
                err[0] = step(g, err[0])
            else:
                left = np.flatnonzero(failed[:len(gains.offsets)])
                idx, frac = gains.at(winner_of[g])
                ring.move(idx[left], g, frac[left], compiled=False)
            k += 1
        return float(err[0])

    def move(self, nodes, cells, tris, inside, idx, g, fraction) -> np.ndarray:
        """Move nodes ``idx`` in place; returns the positions (into ``idx``) left for the Python path."""
        failed = np.empty(len(idx), dtype=bool)
        nfail = move_nodes(self.G, nodes, cells, tris, inside, idx, g, fraction, failed)
        return np.flatnonzero(failed) if nfail else failed[:0].nonzero()[0]
