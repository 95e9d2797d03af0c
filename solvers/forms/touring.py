r"""The touring form: optimal visiting points for a fixed sequence of convex stops (a second-order cone
program).

For a sequence of stops (fixed points, disks, convex polygons) in the obstacle-free plane, find one
point :math:`p_k` in each stop minimising the closed (or open) polyline length:

.. math::

    \min \sum_k t_k \quad\text{s.t.}\quad \|p_{k+1} - p_k\|_2 \le t_k,\qquad
    \|p_k - c_k\|_2 \le r_k \;(\text{disk}),\qquad A_k p_k \le b_k \;(\text{polygon}),\qquad
    p_k = q_k \;(\text{fixed point}).

Back-ends: ``"clarabel"`` (Clarabel on sparse matrices built directly, fast enough for thousands of
branch-and-bound nodes) and ``"cvxpy"`` (cvxpy with Clarabel named; a cross-check).  The raw solution is
the ``(k, 2)`` array of visiting points, each projected onto its stop.

References
----------
M. Dror, A. Efrat, A. Lubiw, J. S. B. Mitchell, "Touring a sequence of polygons", STOC 2003.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .base import Form

__all__ = ["Stop", "TouringProblem", "polygon_vertices"]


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
        """The nearest point of the stop to ``p`` (exact: for a polygon outside ``p``, the nearest point
        of its edges)."""
        if self.kind == "point":
            return self.center.copy()
        if self.kind == "disk":
            d = p - self.center
            nd = float(np.hypot(*d))
            return p.copy() if nd <= self.radius else self.center + d * (self.radius / nd)
        if np.all(self.A @ p <= self.b + 1e-12):
            return p.copy()
        verts = polygon_vertices(self)
        a, e = verts, np.roll(verts, -1, axis=0) - verts
        t = np.clip(np.einsum("ij,ij->i", p - a, e) / np.maximum(np.einsum("ij,ij->i", e, e), 1e-300), 0.0, 1.0)
        q = a + t[:, None] * e
        return q[int(np.argmin(np.hypot(*(q - p).T)))].copy()


def polygon_vertices(stop: Stop) -> np.ndarray:
    """Vertices of a polygon stop (intersections of consecutive edge lines)."""
    A, b = stop.A, stop.b
    k = A.shape[0]
    out = []
    for i in range(k):
        j = (i + 1) % k
        M = np.array([A[i], A[j]])
        out.append(np.linalg.solve(M, [b[i], b[j]]))
    return np.asarray(out)


@dataclass(frozen=True, eq=False)
class TouringProblem(Form):
    """Shortest polyline through a fixed sequence of convex :class:`Stop` s.

    Parameters
    ----------
    stops : sequence of Stop
        The sequence (cyclic when ``closed``); at least two.
    closed : bool
        Return to the first stop.

    Examples
    --------
    >>> from solvers import solve
    >>> tp = TouringProblem((Stop.point((0, 0)), Stop.disk((4, 0), 1), Stop.disk((4, 3), 1)))
    >>> r = solve(tp, "clarabel")
    >>> r.status.name, round(r.objective, 4)
    ('OPTIMAL', 9.0)
    """
    stops: Sequence[Stop]
    closed: bool = True

    form_name = "touring"

    def __post_init__(self) -> None:
        stops = tuple(self.stops)
        if len(stops) < 2:
            raise ValueError(f"stops must hold at least two stops, got {len(stops)}")
        for i, s in enumerate(stops):
            if not isinstance(s, Stop):
                raise TypeError(f"stops[{i}] must be a Stop, got {type(s).__name__}")
            if s.kind not in ("point", "disk", "polygon"):
                raise ValueError(f"stops[{i}].kind = {s.kind!r} is not 'point', 'disk' or 'polygon'")
            if s.center is not None and not np.isfinite(s.center).all():
                raise ValueError(f"stops[{i}].center = {s.center} is not finite")
            if s.kind == "disk" and not (np.isfinite(s.radius) and s.radius >= 0):
                raise ValueError(f"stops[{i}].radius = {s.radius} must be finite and >= 0")
        if not isinstance(self.closed, (bool, np.bool_)):
            raise TypeError(f"closed must be a bool, got {self.closed!r}")
        object.__setattr__(self, "stops", stops)

    @property
    def n(self) -> int:
        return len(self.stops)

    def length(self, points) -> float:
        """Length of the polyline through ``points`` (closed when the problem is)."""
        pts = np.asarray(points, dtype=float)
        legs = np.diff(np.vstack([pts, pts[:1]]) if self.closed else pts, axis=0)
        return float(np.hypot(legs[:, 0], legs[:, 1]).sum())

    def violations(self, points, tol: float = 1e-6) -> list[str]:
        """Why ``points`` is not a feasible visiting sequence (empty when it is)."""
        pts = np.asarray(points, dtype=float)
        if pts.shape != (self.n, 2):
            return [f"points must have shape ({self.n}, 2), got {pts.shape}"]
        if not np.isfinite(pts).all():
            return ["points hold a non-finite coordinate"]
        out = []
        for i, (s, p) in enumerate(zip(self.stops, pts)):
            gap = float(np.hypot(*(s.project(p) - p)))
            if gap > tol * max(1.0, float(np.abs(p).max())):
                out.append(f"point {i} lies {gap:.3g} outside its {s.kind}")
        return out

    def solution_objective(self, points) -> float:
        return self.length(points)
