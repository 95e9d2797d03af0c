"""Polygonal maps with holes: the domain ``W`` of the multi-goal path planning problems.

``W`` is a closed, multiply connected region whose boundary is ``h + 1`` closed polygonal cycles:
an outer border and ``h`` obstacles (holes).  Paths are polylines that lie in ``W`` (touching the
boundary is allowed).

References
----------
J. Faigl, *Multi-Goal Path Planning in Mobile Robotic Tasks*, habilitation thesis, CTU Prague 2013,
commentary §2 and paper A1 §2 (digest ``seeds/digest_003.md`` §1.1).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

from instances.polygon_maps import read_polygon_map
from solvers.timebound import timed_chunks

__all__ = ["PolygonMap"]


def _ring_array(points, name: str) -> np.ndarray:
    try:
        a = np.array(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a sequence of (x, y) points: {exc}") from None
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"{name} must have shape (k, 2), got {a.shape}")
    if a.shape[0] >= 2 and np.allclose(a[0], a[-1]):
        a = a[:-1]  # drop an explicit closing point
    if a.shape[0] < 3:
        raise ValueError(f"{name} needs at least 3 vertices, got {a.shape[0]}")
    if not np.isfinite(a).all():
        raise ValueError(f"{name} has a coordinate that is not finite")
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class PolygonMap:
    r"""A polygonal map ``W``: an outer border with obstacles (holes), in metres.

    Free space is the closed region inside ``border`` and outside every hole.  The map is validated
    at construction: every polygon must be simple (not self-intersecting, non-zero area), every hole
    must overlap the border.  Obstacles that overlap or touch each other or the border are merged:
    ``W`` is the border minus their union, which may fall apart into several components (goals in
    different components cannot reach each other).

    Parameters
    ----------
    border : array_like, shape (k, 2)
        Vertices of the outer boundary, in order (either orientation; a repeated closing vertex is
        dropped).
    holes : sequence of array_like, shape (k_i, 2)
        Vertices of each obstacle.
    name : str
        A label (e.g. ``"potholes"``).

    Attributes
    ----------
    free_space : shapely.Polygon
        The region ``W`` (a Polygon, or a MultiPolygon when obstacles cut it apart; prepared for
        fast repeated predicates).
    components : tuple of shapely.Polygon
        The connected components of ``W``.
    vertices : ndarray, shape (N_V, 2)
        All map vertices: border first, then each hole in order.
    edges : ndarray, shape (N_V, 2, 2)
        All boundary segments.

    Raises
    ------
    ValueError
        A polygon with fewer than 3 vertices, a self-intersecting or degenerate polygon (the message
        names it: ``border`` or ``holes[i]``), a hole outside the border, obstacles covering
        everything.

    Examples
    --------
    >>> m = PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)], holes=[[(4, 4), (6, 4), (6, 6), (4, 6)]])
    >>> m.n_vertices, m.n_holes, m.area
    (8, 1, 96.0)
    >>> m.contains([(1, 1), (5, 5), (4, 5)]).tolist()
    [True, False, True]
    >>> m.segment_free([(1, 5)], [(9, 5)]).tolist()
    [False]

    References
    ----------
    Faigl 2013, commentary §2, A1 §2 (digest §1.1).
    """

    border: np.ndarray
    holes: tuple = ()
    name: str = ""
    free_space: Polygon = field(init=False, repr=False, compare=False)
    components: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        border = _ring_array(self.border, "border")
        if isinstance(self.holes, np.ndarray) and self.holes.ndim == 2:
            raise TypeError("holes must be a sequence of polygons (each a (k, 2) array), not one array")
        holes = tuple(_ring_array(h, f"holes[{i}]") for i, h in enumerate(self.holes))
        outer = Polygon(border)
        if not outer.is_valid or outer.area <= 0:
            raise ValueError(f"border is not a simple polygon: {shapely.is_valid_reason(outer)}")
        hole_polys = []
        for i, h in enumerate(holes):
            p = Polygon(h)
            if not p.is_valid or p.area <= 0:
                raise ValueError(f"holes[{i}] is not a simple polygon: {shapely.is_valid_reason(p)}")
            if not outer.intersection(p).area > 0:
                raise ValueError(f"holes[{i}] lies outside the border")
            hole_polys.append(p)
        if hole_polys and (shapely.union_all(hole_polys).area < sum(p.area for p in hole_polys) - 1e-9
                           or not all(outer.contains(p) for p in hole_polys)
                           or any(outer.exterior.intersects(p) for p in hole_polys)
                           or len(shapely.STRtree(hole_polys).query(hole_polys, predicate="intersects")[0])
                           > len(hole_polys)):
            # obstacles that overlap, touch each other or the border: W is border minus their union
            free = shapely.make_valid(outer.difference(shapely.union_all(hole_polys)))
            free = shapely.normalize(free)
        else:
            free = Polygon(border, [h for h in holes])
        if free.geom_type == "GeometryCollection":
            free = shapely.MultiPolygon([g for g in free.geoms if g.geom_type == "Polygon"]
                                        + [q for g in free.geoms if g.geom_type == "MultiPolygon" for q in g.geoms])
        if free.is_empty or free.area <= 0 or not free.is_valid:
            raise ValueError(f"the obstacles leave no valid free space: {shapely.is_valid_reason(free)}")
        comps = list(free.geoms) if free.geom_type == "MultiPolygon" else [free]
        rings, is_hole = [], []
        for c in comps:
            rings.append(np.asarray(c.exterior.coords, dtype=float)[:-1])
            is_hole.append(False)
            for r in c.interiors:
                rings.append(np.asarray(r.coords, dtype=float)[:-1])
                is_hole.append(True)
        shapely.prepare(free)
        verts = np.concatenate(rings)
        edges = np.concatenate([np.stack([r, np.roll(r, -1, axis=0)], axis=1) for r in rings])
        verts.setflags(write=False)
        edges.setflags(write=False)
        object.__setattr__(self, "_vertices", verts)
        object.__setattr__(self, "_edges", edges)
        object.__setattr__(self, "_rings", tuple(rings))
        object.__setattr__(self, "_ring_is_hole", tuple(is_hole))
        object.__setattr__(self, "components", tuple(comps))
        object.__setattr__(self, "border", border)
        object.__setattr__(self, "holes", holes)
        object.__setattr__(self, "free_space", free)

    # ---- construction ------------------------------------------------------------------------
    @classmethod
    def rectangle(cls, width: float, height: float, holes: Sequence = (), name: str = "") -> "PolygonMap":
        """A ``width`` x ``height`` rectangle with its lower left corner at the origin.

        Examples
        --------
        >>> PolygonMap.rectangle(4, 3).area
        12.0
        """
        return cls([(0, 0), (width, 0), (width, height), (0, height)], holes=tuple(holes), name=name)

    @classmethod
    def read(cls, path) -> "PolygonMap":
        """Read a map file: the thesis's ``[SCALE]``/``[BORDER]``/``[OBSTACLE]`` text format or JSON
        (see :mod:`instances.polygon_maps`).

        Raises
        ------
        instances.ParseError
            A malformed file (the message names the file and the line).
        ValueError
            A file that parses but describes an invalid map (self-intersecting polygon, ...).
        """
        data = read_polygon_map(path)
        try:
            return cls.from_dict(data)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None

    # ---- basic data --------------------------------------------------------------------------
    @property
    def rings(self) -> tuple[np.ndarray, ...]:
        """The boundary cycles of the free space, each a (k, 2) vertex array: per connected
        component its outer cycle, then its holes (equal to the border and the holes when the
        obstacles are disjoint and inside the border)."""
        return self._rings

    @property
    def n_components(self) -> int:
        """Number of connected components of the free space (1 unless obstacles cut it apart)."""
        return len(self.components)

    def component_of(self, points) -> np.ndarray:
        """Index of the free-space component holding each point (-1 outside the free space)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        out = np.full(len(p), -1, dtype=np.int64)
        for k, c in enumerate(self.components):
            inside = shapely.intersects_xy(c, p[:, 0], p[:, 1]) & (out < 0)
            out[inside] = k
        return out

    @property
    def vertices(self) -> np.ndarray:
        """All map vertices, ring after ring (read-only)."""
        return self._vertices

    @property
    def edges(self) -> np.ndarray:
        """All boundary segments, shape (N_V, 2, 2) (read-only)."""
        return self._edges

    @property
    def n_vertices(self) -> int:
        """Number of map vertices ``N_V``."""
        return int(sum(len(r) for r in self.rings))

    @property
    def n_holes(self) -> int:
        """Number of obstacles ``N_H`` (holes of the free space)."""
        return int(sum(self._ring_is_hole))

    @property
    def area(self) -> float:
        """Area of the free space."""
        return float(self.free_space.area)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the border."""
        return tuple(float(v) for v in self.free_space.bounds)

    def reflex_vertices(self) -> np.ndarray:
        """Indices (into :attr:`vertices`) of the vertices where ``W`` is locally non-convex.

        Shortest paths among polygonal obstacles bend only at these vertices: the convex vertices of
        the holes and the reflex vertices of the border.
        """
        out, offset = [], 0
        for ring, hole in zip(self.rings, self._ring_is_hole):
            prev, nxt = np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0)
            cross = (ring[:, 0] - prev[:, 0]) * (nxt[:, 1] - ring[:, 1]) - (ring[:, 1] - prev[:, 1]) * (nxt[:, 0] - ring[:, 0])
            ccw = Polygon(ring).exterior.is_ccw
            left_turn = cross > 0 if ccw else cross < 0
            # border: free space is inside, reflex = right turn in ccw order; holes: free space is outside
            sel = left_turn if hole else ~left_turn
            sel &= np.abs(cross) > 1e-12
            out.append(offset + np.flatnonzero(sel))
            offset += len(ring)
        return np.concatenate(out)

    # ---- predicates (vectorised) -------------------------------------------------------------
    def contains(self, points) -> np.ndarray:
        """Boolean array: which points lie in the free space (boundary included)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return shapely.intersects_xy(self.free_space, p[:, 0], p[:, 1])

    def segment_free(self, a, b, chunk: int = 16384) -> np.ndarray:
        """Boolean array: which segments ``a[i] -> b[i]`` lie entirely in the free space.

        Exact (shapely's robust predicates) with a vectorised numpy pre-filter that rejects segments
        properly crossing a boundary edge; ``chunk`` segments at a time, with the enclosing call's
        time bound checked between chunks (:func:`solvers.timebound.timed_chunks`).
        """
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        if a.shape != b.shape:
            raise ValueError(f"segment end arrays differ in shape: {a.shape} and {b.shape}")
        # the numpy pre-filter pays off for large batches only
        ok = ~self._properly_crossing(a, b) if len(a) > 256 else np.ones(len(a), dtype=bool)
        left = np.flatnonzero(ok)
        for k in timed_chunks(left.size, chunk, f"the visibility test of {len(a)} segments"):
            idx = left[k]
            same = np.all(a[idx] == b[idx], axis=1)
            lines = np.empty(idx.size, dtype=object)
            lines[~same] = shapely.linestrings(np.stack([a[idx[~same]], b[idx[~same]]], axis=1))
            lines[same] = shapely.points(a[idx[same]])
            ok[idx] = shapely.covers(self.free_space, lines)
        return ok

    def _properly_crossing(self, a: np.ndarray, b: np.ndarray, chunk: int = 4096) -> np.ndarray:
        e = self.edges
        p, q = e[:, 0], e[:, 1]
        out = np.zeros(len(a), dtype=bool)
        for k in timed_chunks(len(a), chunk, f"the boundary-crossing test of {len(a)} segments"):
            A, B = a[k, None, :], b[k, None, :]
            d1 = _orient(A, B, p[None])
            d2 = _orient(A, B, q[None])
            d3 = _orient(p[None], q[None], A)
            d4 = _orient(p[None], q[None], B)
            tol = 1e-9
            cross = ((d1 > tol) & (d2 < -tol) | (d1 < -tol) & (d2 > tol)) & \
                    ((d3 > tol) & (d4 < -tol) | (d3 < -tol) & (d4 > tol))
            out[k] = cross.any(axis=1)
        return out

    def polyline_free(self, polyline) -> bool:
        """True when the whole polyline lies in the free space (exact, shapely)."""
        pts = np.asarray(polyline, dtype=float).reshape(-1, 2)
        if len(pts) == 1:
            return bool(self.contains(pts)[0])
        return bool(self.free_space.covers(LineString(pts)))

    def random_free_points(self, n: int, seed: int | None = None, margin: float = 0.0) -> np.ndarray:
        """``n`` points uniformly distributed in the free space (rejection sampling), seeded.

        ``margin`` keeps the points at least that far from the boundary.
        """
        if n < 0:
            raise ValueError(f"n must be >= 0, got {n}")
        rng = np.random.default_rng(seed)
        region = self.free_space.buffer(-margin) if margin > 0 else self.free_space
        if region.is_empty:
            raise ValueError(f"margin = {margin} leaves no free space")
        shapely.prepare(region)
        x0, y0, x1, y1 = region.bounds
        out = np.empty((0, 2))
        while len(out) < n:
            k = max(16, 2 * (n - len(out)))
            cand = np.column_stack([rng.uniform(x0, x1, k), rng.uniform(y0, y1, k)])
            keep = shapely.contains_xy(region, cand[:, 0], cand[:, 1])
            out = np.concatenate([out, cand[keep]])
        return out[:n]

    # ---- drawing and serialisation -----------------------------------------------------------
    def plot(self, ax=None, *, face="#f4f4f4", obstacle="#555555"):
        """Draw the map (free space light, obstacles dark); returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(5, 5))
        ax.fill(*self.border.T, color=obstacle, zorder=0)
        for ring, hole in zip(self.rings, self._ring_is_hole):
            ax.fill(*ring.T, color=obstacle if hole else face, zorder=1 if hole else 0.5)
        ax.plot(*np.vstack([self.border, self.border[:1]]).T, color="k", lw=1, zorder=2)
        ax.set_aspect("equal")
        return ax

    def to_dict(self) -> dict:
        """Plain JSON data: ``{"border": [[x, y], ...], "holes": [[[x, y], ...], ...], "name": ...}``."""
        return {"border": self.border.tolist(), "holes": [h.tolist() for h in self.holes], "name": self.name}

    @classmethod
    def from_dict(cls, data: dict) -> "PolygonMap":
        """Inverse of :meth:`to_dict`."""
        if not isinstance(data, dict) or "border" not in data:
            raise ValueError("a polygon map dict needs a 'border' key")
        return cls(data["border"], holes=tuple(data.get("holes", ())), name=data.get("name", ""))

    def __repr__(self) -> str:
        return f"PolygonMap(name={self.name!r}, vertices={self.n_vertices}, holes={self.n_holes}, area={self.area:.4g})"


def _orient(a, b, c):
    """Twice the signed area of triangle (a, b, c), broadcast over leading axes."""
    return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])


def two_holes_map():
    """A 10 × 6 m rectangle with two 1 × 2 m holes: the small map of the suites and tests."""
    return PolygonMap.rectangle(10, 6, holes=[[(3, 2), (4, 2), (4, 4), (3, 4)], [(6, 2), (7, 2), (7, 4), (6, 4)]],
                                name="two-holes")
