r"""The touring-regions problem: optimal visiting points for a fixed order of convex regions.

For a cyclic sequence of stops (fixed points, disks, convex polygons) in the obstacle-free plane,
find one point :math:`p_k` in each stop minimising the closed polyline length — a second-order cone
program:

.. math::

    \min \sum_k t_k \quad\text{s.t.}\quad \|p_{k+1} - p_k\|_2 \le t_k,\qquad
    \|p_k - c_k\|_2 \le r_k \;(\text{disk}),\qquad A_k p_k \le b_k \;(\text{polygon}),\qquad
    p_k = q_k \;(\text{fixed point}).

This is A4's reference refinement (the touring-polygons step after the centroid TSP) solved exactly
instead of by sampling the borders, and the node bound of the branch-and-bound of
:mod:`formulations.tspn`.  It is solved by Clarabel directly from sparse matrices (fast enough for
thousands of branch-and-bound nodes) or, as a cross-check, through cvxpy with Clarabel named.

Examples
--------
>>> stops = [Stop.point((0, 0)), Stop.disk((4, 0), 1), Stop.disk((4, 3), 1)]
>>> res = touring_points(stops)
>>> round(res.length, 4)
9.0
>>> res.points.shape
(3, 2)

References
----------
M. Dror, A. Efrat, A. Lubiw, J. S. B. Mitchell, "Touring a sequence of polygons", STOC 2003.
J. Faigl, V. Vonásek, L. Přeučil, "Visiting convex regions in a polygonal map", Robotics and
Autonomous Systems 61(10), 2013, §4 (the TSP + TPP reference); digest_003.md §5.
W. P. Coutinho, R. Q. do Nascimento, A. A. Pessoa, A. Subramanian, "A branch-and-bound algorithm
for the close-enough traveling salesman problem", INFORMS J. Computing 28(4), 2016 (SOCP node bound).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

__all__ = ["Stop", "TouringResult", "touring_points"]


@dataclass(frozen=True, eq=False)
class Stop:
    """One stop of a touring sequence: ``kind`` is ``"point"``, ``"disk"`` or ``"polygon"``.

    A point has ``center``; a disk ``center`` and ``radius``; a convex polygon the half-planes
    ``A p <= b``.
    """

    kind: str
    center: np.ndarray | None = None
    radius: float = 0.0
    A: np.ndarray | None = None
    b: np.ndarray | None = None

    @staticmethod
    def point(q) -> "Stop":
        """A fixed point."""
        return Stop("point", np.asarray(q, dtype=float))

    @staticmethod
    def disk(center, radius: float) -> "Stop":
        """A closed disk."""
        return Stop("disk", np.asarray(center, dtype=float), float(radius))

    @staticmethod
    def polygon(vertices) -> "Stop":
        """A convex polygon from its vertices (either orientation)."""
        v = np.asarray(vertices, dtype=float)
        if np.allclose(v[0], v[-1]):
            v = v[:-1]
        area2 = np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
        if area2 < 0:
            v = v[::-1]
        e = np.roll(v, -1, axis=0) - v
        normals = np.column_stack([e[:, 1], -e[:, 0]])  # outward for a counter-clockwise polygon
        norms = np.linalg.norm(normals, axis=1)
        keep = norms > 1e-15
        normals = normals[keep] / norms[keep, None]
        return Stop("polygon", v.mean(axis=0), A=normals, b=np.einsum("ij,ij->i", normals, v[keep]))

    def project(self, p: np.ndarray) -> np.ndarray:
        """The nearest point of the stop to ``p`` (exact for points and disks, for polygons by the
        shapely nearest point when ``p`` lies outside)."""
        if self.kind == "point":
            return self.center.copy()
        if self.kind == "disk":
            d = p - self.center
            nd = float(np.hypot(*d))
            return p.copy() if nd <= self.radius else self.center + d * (self.radius / nd)
        if np.all(self.A @ p <= self.b + 1e-12):
            return p.copy()
        from shapely.geometry import Point, Polygon
        from shapely.ops import nearest_points

        verts = _polygon_vertices(self)
        return np.asarray(nearest_points(Polygon(verts), Point(p))[0].coords[0])


def _polygon_vertices(stop: Stop) -> np.ndarray:
    """Vertices of a polygon stop (intersections of consecutive edge lines)."""
    A, b = stop.A, stop.b
    k = A.shape[0]
    out = []
    for i in range(k):
        j = (i + 1) % k
        M = np.array([A[i], A[j]])
        out.append(np.linalg.solve(M, [b[i], b[j]]))
    return np.asarray(out)


@dataclass
class TouringResult:
    """Optimal visiting points of a touring sequence.

    Attributes
    ----------
    points : numpy.ndarray, shape (k, 2)
        The visiting point of every stop, in sequence order (projected onto the stop).
    length : float
        Length of the closed polyline through ``points``.
    status : str
        The conic solver's status.
    """

    points: np.ndarray
    length: float
    status: str


def _closed_length(points: np.ndarray) -> float:
    if len(points) < 2:
        return 0.0
    return float(np.linalg.norm(np.roll(points, -1, axis=0) - points, axis=1).sum())


def touring_points(stops, closed: bool = True, solver: str = "clarabel") -> TouringResult:
    """Shortest closed (or open) polyline through a sequence of convex stops, by SOCP.

    Parameters
    ----------
    stops : sequence of Stop
        The sequence (cyclic when ``closed``).
    closed : bool
        Return to the first stop.
    solver : {"clarabel", "cvxpy"}
        Clarabel on matrices built here, or cvxpy with ``solver=CLARABEL`` (slower; a cross-check).

    Returns
    -------
    TouringResult
    """
    k = len(stops)
    if k == 0:
        return TouringResult(np.zeros((0, 2)), 0.0, "empty")
    if k == 1:
        s = stops[0]
        p = s.center.copy() if s.center is not None else _polygon_vertices(s).mean(axis=0)
        return TouringResult(p[None, :], 0.0, "trivial")
    if solver == "cvxpy":
        pts, status = _solve_cvxpy(stops, closed)
    elif solver == "clarabel":
        pts, status = _solve_clarabel(stops, closed)
    else:
        raise ValueError(f"solver must be 'clarabel' or 'cvxpy', got {solver!r}")
    pts = np.asarray([s.project(p) for s, p in zip(stops, pts)])
    length = _closed_length(pts) if closed else float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    return TouringResult(pts, length, status)


def _solve_clarabel(stops, closed: bool):
    import clarabel

    k = len(stops)
    legs = k if closed else k - 1
    nvar = 2 * k + legs
    P = sp.csc_matrix((nvar, nvar))
    q = np.concatenate([np.zeros(2 * k), np.ones(legs)])
    zero_rows, zero_b = [], []
    nonneg_rows, nonneg_b = [], []
    soc_blocks = []  # (rows (3 x nvar) as coo pieces, b (3,))
    for i, s in enumerate(stops):
        if s.kind == "point":
            for c in range(2):
                row = np.zeros(nvar)
                row[2 * i + c] = 1.0
                zero_rows.append(row)
                zero_b.append(s.center[c])
        elif s.kind == "polygon":
            for a, bb in zip(s.A, s.b):
                row = np.zeros(nvar)
                row[2 * i: 2 * i + 2] = a
                nonneg_rows.append(row)
                nonneg_b.append(bb)
        else:
            M = np.zeros((3, nvar))
            M[1, 2 * i] = -1.0
            M[2, 2 * i + 1] = -1.0
            soc_blocks.append((M, np.array([s.radius, -s.center[0], -s.center[1]])))
    for leg in range(legs):
        i, j = leg, (leg + 1) % k
        M = np.zeros((3, nvar))
        M[0, 2 * k + leg] = -1.0
        M[1, 2 * j] -= 1.0
        M[1, 2 * i] += 1.0
        M[2, 2 * j + 1] -= 1.0
        M[2, 2 * i + 1] += 1.0
        soc_blocks.append((M, np.zeros(3)))
    blocks, rhs, cones = [], [], []
    if zero_rows:
        blocks.append(np.asarray(zero_rows))
        rhs.append(np.asarray(zero_b))
        cones.append(clarabel.ZeroConeT(len(zero_rows)))
    if nonneg_rows:
        blocks.append(np.asarray(nonneg_rows))
        rhs.append(np.asarray(nonneg_b))
        cones.append(clarabel.NonnegativeConeT(len(nonneg_rows)))
    for M, bb in soc_blocks:
        blocks.append(M)
        rhs.append(bb)
        cones.append(clarabel.SecondOrderConeT(3))
    A = sp.csc_matrix(np.vstack(blocks))
    b = np.concatenate(rhs)
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = 1e-9
    settings.tol_gap_rel = 1e-9
    solution = clarabel.DefaultSolver(P, q, A, b, cones, settings).solve()
    x = np.asarray(solution.x)
    return x[: 2 * k].reshape(k, 2), str(solution.status)


def _solve_cvxpy(stops, closed: bool):
    import cvxpy as cp

    k = len(stops)
    p = cp.Variable((k, 2))
    cons = []
    for i, s in enumerate(stops):
        if s.kind == "point":
            cons.append(p[i] == s.center)
        elif s.kind == "disk":
            cons.append(cp.norm(p[i] - s.center) <= s.radius)
        else:
            cons.append(s.A @ p[i] <= s.b)
    nxt = list(range(1, k)) + ([0] if closed else [])
    cur = list(range(k)) if closed else list(range(k - 1))
    objective = cp.sum(cp.norm(p[nxt] - p[cur], axis=1))
    prob = cp.Problem(cp.Minimize(objective), cons)
    prob.solve(solver=cp.CLARABEL)
    return np.asarray(p.value), str(prob.status)
