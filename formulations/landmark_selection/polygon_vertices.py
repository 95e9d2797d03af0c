r"""Seed 000 Appendix B: uniform landmark selection in a simple polygon whose vertices are the landmarks,
in :math:`O(n \log n)`.

The robot follows the shortest path ``SP(s, t)`` inside the simple polygon ``P`` between two vertices
``s`` and ``t``.  By Lemma B.3 each vertex ``v`` sees one connected stretch ``(l(v), r(v))`` of
``SP(s, t)``.  From the two shortest-path trees ``T(s)`` and ``T(t)``
(:func:`formulations.geometry.polygon_spt.shortest_path_tree`):

* ``v_s`` (``v_t``) is the vertex of ``SP(s, t)`` where ``SP(s, v)`` (``SP(t, v)``) leaves it;
* ``v`` is *useful* — it sees an open stretch of the path — iff the first edges ``e_1(v)`` of
  ``SP(v, v_s)`` and ``e_2(v)`` of ``SP(v, v_t)`` differ (``apex(v) = v``), or ``v`` lies on the path;
* ``l(v)`` and ``r(v)`` are where the extensions of ``e_1(v)`` and ``e_2(v)`` meet the convex subchain
  ``SP(v_s, v_t)``: found by binary search on the chain (Lemma B.4); for a vertex on the path they are
  its two neighbours along it.

The windows then go to the interval GREEDY (§3, Theorem 3.1) through
:class:`formulations.KDisjointPaths`, which is optimal for the uniform problem (Theorem B.5).

Examples
--------
>>> P = [(0, 0), (6, 0), (6, 4), (4, 4), (3, 1), (2, 4), (0, 4)]   # a notch from above at (3, 1)
>>> w = vertex_window_intervals(P, 0, 3)
>>> w.path_vertices, round(w.path_length, 4)
([0, 4, 3], 6.3246)
>>> r = polygon_vertex_greedy(P, 0, 3, k=1)
>>> r.status.name, r.objective
('OPTIMAL', 1.0)

References
----------
X. Deng, E. Milios, A. Mirzaian, "Landmark selection strategies for path execution", Robotics and
Autonomous Systems 17 (1996), Appendix B (Lemmas B.1–B.4, Theorem B.5) and §3 (GREEDY).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solvers import Result

from ..common.windows import WindowIntervals
from ..disjoint_paths import KDisjointPaths
from ..geometry.polygon_spt import shortest_path_tree, simple_polygon_vertices

__all__ = ["PolygonVertexWindows", "vertex_window_intervals", "polygon_vertex_greedy", "random_star_polygon"]


@dataclass(frozen=True, eq=False)
class PolygonVertexWindows:
    """The windows of the useful vertices along ``SP(s, t)`` (seed 000 Appendix B).

    Attributes
    ----------
    vertices : ndarray, shape (n, 2)
        The polygon's vertices, in the caller's order.
    path_vertices : list of int
        ``SP(s, t)`` as vertex indices from ``s`` to ``t``.
    path_length : float
        Its length.
    landmarks : ndarray of int
        The useful vertices, one window each.
    start, end : ndarray
        ``l(v)`` and ``r(v)`` as distances along ``SP(s, t)`` from ``s``.
    """

    vertices: np.ndarray
    path_vertices: list
    path_length: float
    landmarks: np.ndarray
    start: np.ndarray
    end: np.ndarray

    @property
    def path(self) -> np.ndarray:
        """The coordinates of ``SP(s, t)``."""
        return self.vertices[self.path_vertices]

    def windows(self) -> WindowIntervals:
        """The windows as :class:`~formulations.common.windows.WindowIntervals` (landmark = vertex index)."""
        return WindowIntervals([int(v) for v in self.landmarks], self.start, self.end, length=self.path_length)


def _ray_hit(chain_xy: np.ndarray, chain_s: np.ndarray, origin, through) -> float:
    """Arclength where the ray from ``through`` away from ``origin`` first meets the convex ``chain``
    (binary search for the sign change of the side test, then the crossing on that segment)."""
    d = np.asarray(through, float) - np.asarray(origin, float)
    side = d[0] * (chain_xy[:, 1] - through[1]) - d[1] * (chain_xy[:, 0] - through[0])
    if len(chain_xy) == 1 or side[0] == 0:
        return float(chain_s[0])
    s0 = np.sign(side[0])
    lo, hi = 0, len(side) - 1
    if np.sign(side[hi]) == s0:  # no crossing: the ray leaves past the chain's end
        return float(chain_s[hi])
    while hi - lo > 1:  # invariant: side[lo] has sign s0, side[hi] has not
        mid = (lo + hi) // 2
        if np.sign(side[mid]) == s0:
            lo = mid
        else:
            hi = mid
    f = side[lo] / (side[lo] - side[hi])
    return float(chain_s[lo] + f * (chain_s[hi] - chain_s[lo]))


def vertex_window_intervals(polygon, s: int, t: int) -> PolygonVertexWindows:
    """The window interval of every useful vertex of a simple polygon along ``SP(s, t)`` (Lemma B.4).

    Parameters
    ----------
    polygon : shapely Polygon or array_like, shape (n, 2)
        A simple polygon without holes; its vertices are the landmarks.
    s, t : int
        The start and target vertices.

    Returns
    -------
    PolygonVertexWindows
    """
    given = simple_polygon_vertices(polygon)  # validates; the trees keep the caller's order below
    n = len(given)
    for name, v in (("s", s), ("t", t)):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or not 0 <= v < n:
            raise ValueError(f"{name} = {v!r} is not a vertex index in 0..{n - 1}")
    if s == t:
        raise ValueError(f"s and t must differ, got s = t = {s}")
    Ts, Tt = shortest_path_tree(polygon, int(s)), shortest_path_tree(polygon, int(t))
    V = Ts.vertices
    path = Ts.path_to(int(t))
    on_path = np.full(n, -1, dtype=np.int64)
    on_path[path] = np.arange(len(path))
    seg = np.hypot(*np.diff(V[path], axis=0).T)
    arc = np.concatenate([[0.0], np.cumsum(seg)])

    def nearest_path_ancestor(tree):
        out = np.full(n, -1, dtype=np.int64)
        order = np.argsort(tree.distance, kind="stable")  # parents come before their children
        for v in order:
            out[v] = v if on_path[v] >= 0 else out[tree.parent[v]]
        return out

    vs, vt = nearest_path_ancestor(Ts), nearest_path_ancestor(Tt)
    landmarks, start, end = [], [], []
    for v in range(n):
        i = on_path[v]
        if i >= 0:  # on the path: its two neighbours along it (the ends: one neighbour)
            lo, hi = arc[max(i - 1, 0)], arc[min(i + 1, len(path) - 1)]
        else:
            ps, pt = Ts.parent[v], Tt.parent[v]
            if ps == pt:  # apex(v) != v: the two shortest paths share a first edge -> useless
                continue
            a, b = on_path[vs[v]], on_path[vt[v]]
            if a >= b:  # v sees at most one path vertex
                continue
            chain = slice(a, b + 1)
            lo = _ray_hit(V[path][chain], arc[chain], V[v], V[ps])
            hi = _ray_hit(V[path][chain][::-1], arc[chain][::-1], V[v], V[pt])
        if hi - lo > 1e-12 * max(1.0, arc[-1]):
            landmarks.append(v)
            start.append(lo)
            end.append(hi)
    return PolygonVertexWindows(V, [int(v) for v in path], float(arc[-1]), np.asarray(landmarks, dtype=np.int64),
                                np.asarray(start, float), np.asarray(end, float))


def polygon_vertex_greedy(polygon, s: int, t: int, k: int = 1) -> Result:
    """Theorem B.5: the fewest landmark windows keeping ``k`` vertices in view along ``SP(s, t)``, by the
    windows of :func:`vertex_window_intervals` and the interval GREEDY (optimal by Theorem 3.1).

    Returns the :class:`solvers.Result` of ``KDisjointPaths.from_windows(...).solve("greedy")``
    (``INFEASIBLE`` with a certificate where fewer than ``k`` vertices see some stretch; for ``k <= 3``
    a triangulation guarantees feasibility, Lemma B.1 — for vertices seeing open stretches).
    """
    w = vertex_window_intervals(polygon, s, t)
    return KDisjointPaths.from_windows(w.windows(), k).solve("greedy")


def random_star_polygon(n: int, seed: int | None = None, inner: float = 0.35) -> np.ndarray:
    """A random simple polygon with ``n`` vertices, star-shaped about the origin: sorted random angles,
    radii uniform in ``[inner, 1]`` (about half of the vertices reflex), counter-clockwise.

    Examples
    --------
    >>> random_star_polygon(8, seed=0).shape
    (8, 2)
    """
    rng = np.random.default_rng(seed)
    while True:
        a = np.sort(rng.uniform(0.0, 2 * np.pi, n))
        if np.all(np.diff(a) > 1e-9) and 2 * np.pi - a[-1] + a[0] > 1e-9:
            break
    r = rng.uniform(inner, 1.0, n)
    return np.column_stack([r * np.cos(a), r * np.sin(a)])
