"""Coverage bookkeeping of the d-WRP SOM (A2 §4; the sound ``reach`` rule and A2's ``cover-set`` rule):
which probe-mesh triangles a ring segment covers."""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
import shapely
import shapely.affinity
from shapely.geometry import LineString, Point

from solvers.timebound import timed_chunks

from ..common.polylines import polyline_length
from ..geometry.mesh import triangulate
from ..geometry.polygon_map import PolygonMap
from .inspection import segment_path
from .jit import ENABLED, compile_allowed
from .wrp_kernels import CoverageKernel, coverage_compiled, segments_free


def default_spacing(map: PolygonMap, d: float) -> float:
    """Sampling step along a route for the coverage check: ``min(d, √A / 4) / 8``."""
    return min(d, math.sqrt(map.area) / 4.0) / 8.0


class WrpCoverage:
    """Which triangles the ring covers, kept per ring segment (A2 §3.5).

    The ring's segments pass through *cells*; a cell covers a set of goal triangles.  A2's rule
    (``reach=None``): the cells are the cover polygons, a segment through mesh triangle ``t``
    visits every cover polygon containing ``t``, and a polygon covers the triangles inside it
    (diameter ``≤ d``: every point of it d-sees all of it).  With ``reach`` (``coverage="reach"``,
    :func:`reach_pairs`) the cells are the triangles of a finer probe mesh, and a probe triangle
    covers every goal triangle that each of its points d-sees whole.  The coverage of the ring is
    the union over its segments; ``seg_polys[i]`` holds the cells visited by segment ``i -> i+1``.
    """

    def __init__(self, cover, oracle, seen=None, reach=None):
        self.cover = cover
        self.oracle = oracle
        mesh = cover.mesh
        T, P = mesh.n_triangles, len(cover.polygons)
        rows = np.concatenate([np.full(len(m), j) for j, m in enumerate(cover.members)])
        cols = np.concatenate(cover.members)
        #: (T, P): triangle t lies in polygon j (A2's cover-set relation)
        in_poly = sp.csr_matrix((np.ones(len(rows), dtype=np.int32), (cols, rows)), shape=(T, P))
        self.in_poly = in_poly
        if reach is None:
            # cells = the cover polygons; a segment through triangle t visits every polygon holding t
            self.tree = mesh._tree()
            #: (triangles of ``tree``, cells): a segment through the triangle visits the cell
            self.contains = in_poly
            #: (T, cells): a segment visiting the cell d-sees all of goal triangle t (A2: t lies in
            #: the polygon; with ``seen``, also the pairs of :func:`seen_pairs`)
            self.tri_poly = in_poly if seen is None else ((in_poly + seen) > 0).astype(np.int32).tocsr()
            #: (T, cells): the cells holding goal triangle t (A2's "incident polygons")
            self.goal_cells = in_poly
            self.cell_geoms = list(cover.polygons)
            tree_triangles = mesh.triangles
        else:
            # cells = the triangles of a finer probe mesh (:func:`reach_pairs`)
            probe, rel, inside = reach
            U = probe.n_triangles
            self.tree = probe._tree()
            self.contains = sp.identity(U, dtype=np.int32, format="csr")
            self.tri_poly = rel
            self.goal_cells = inside
            self.cell_geoms = probe.polygons()
            tree_triangles = probe.triangles
        self.n_cells = self.contains.shape[1]
        self.poly_count = np.zeros(self.n_cells, dtype=np.int64)
        self.seg_polys: list[np.ndarray] = []
        self.seg_paths: list[np.ndarray] = []
        #: the compiled segment -> cells test (:mod:`formulations.som.wrp_kernels`), with the oracle's
        #: kernels and, like them, compiled only where the call's time limit allows it
        #: (:func:`formulations.som.jit.allow_compile`); None: the Python path (same cells)
        self.kernel = None
        if getattr(oracle, "kernels", None) is not None and (compile_allowed() or coverage_compiled()):
            self.kernel = CoverageKernel(oracle.map, tree_triangles, self.contains)

    def segments_of(self, ring, idx) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Paths of the ring segments ``idx`` and the cells each visits: straight segments the
        kernel decides for certain there, the others by :meth:`paths_of` and :meth:`polys_of`."""
        idx = np.asarray(list(idx), dtype=np.int64)
        if self.kernel is None or not idx.size:
            paths = self.paths_of(ring, idx)
            return paths, self.polys_of(paths)
        a, b = ring.nodes[idx], ring.nodes[(idx + 1) % ring.m]
        status, cells = self.kernel.cells(a, b)
        paths = list(np.stack([a, b], axis=1))  # (2, 2) views of one fresh array
        rest = np.flatnonzero(status != 1)
        if rest.size:
            unsure = rest[status[rest] != 0]
            more = dict(zip(unsure.tolist(), self.paths_of(ring, idx[unsure])))
            for k in rest[status[rest] == 0].tolist():  # blocked for certain: around the obstacles
                i, j = idx[k], (idx[k] + 1) % ring.m
                more[k] = segment_path(self.oracle, a[k], ring.cells[i], b[k], ring.cells[j], visible=False)
            for k, poly in zip(more, self.polys_of(list(more.values()))):
                paths[k], cells[k] = more[k], poly
        return paths, cells

    def paths_of(self, ring, idx) -> list[np.ndarray]:
        """Point–point paths of the ring segments ``idx`` (straight when visible, vectorised test)."""
        idx = np.asarray(list(idx), dtype=np.int64)
        if not idx.size:
            return []
        j = (idx + 1) % ring.m
        a, b = ring.nodes[idx], ring.nodes[j]
        vis = self.oracle.map.segment_free(a, b)
        out = []
        for k in range(idx.size):
            if vis[k]:
                out.append(np.array([a[k], b[k]]))
            else:
                out.append(segment_path(self.oracle, a[k], ring.cells[idx[k]], b[k], ring.cells[j[k]], visible=False))
        return out

    def polys_of(self, paths) -> list[np.ndarray]:
        geoms = np.empty(len(paths), dtype=object)
        two = np.array([len(p) == 2 for p in paths], dtype=bool)
        if two.any():
            ends = np.array([p for p, t in zip(paths, two) if t])
            same = np.all(ends[:, 0] == ends[:, 1], axis=1)
            g2 = np.empty(len(ends), dtype=object)
            g2[~same] = shapely.linestrings(ends[~same])
            g2[same] = shapely.points(ends[same, 0])
            geoms[two] = g2
        for k in np.flatnonzero(~two):
            p = paths[k]
            geoms[k] = LineString(p) if len(p) > 1 else Point(p[0])
        si, ti = self.tree.query(geoms, predicate="intersects")
        if not si.size:
            return [np.empty(0, dtype=np.int64) for _ in paths]
        if self.kernel is not None:  # the same union of the triangles' cells, compiled
            return self.kernel.gather(si, ti, len(paths))
        inc = sp.csr_matrix((np.ones(si.size, dtype=np.int32), (si, ti)), shape=(len(paths), self.contains.shape[0]))
        sp_ = (inc @ self.contains).tocsr()
        return [sp_.indices[sp_.indptr[k]:sp_.indptr[k + 1]].astype(np.int64) for k in range(len(paths))]

    def rebuild(self, ring) -> None:
        self.seg_paths, self.seg_polys = self.segments_of(ring, range(ring.m))
        self.poly_count[:] = 0
        for p in self.seg_polys:
            np.add.at(self.poly_count, p, 1)

    def insert(self, pos: int) -> None:
        """A node was inserted before index ``pos``: split segment ``pos-1`` (its old coverage is
        kept until :meth:`update` recomputes both halves)."""
        self.seg_paths.insert(pos, self.seg_paths[pos - 1] if pos > 0 else self.seg_paths[-1])
        p = self.seg_polys[pos - 1] if pos > 0 else self.seg_polys[-1]
        self.seg_polys.insert(pos, p)
        np.add.at(self.poly_count, p, 1)

    def update(self, ring, idx) -> None:
        idx = np.unique(np.asarray(idx, dtype=np.int64) % ring.m).tolist()  # sorted, each segment once
        if not idx:
            return
        paths, polys = self.segments_of(ring, idx)
        np.add.at(self.poly_count, np.concatenate([self.seg_polys[i] for i in idx]), -1)
        np.add.at(self.poly_count, np.concatenate(polys), 1)
        for i, path, p in zip(idx, paths, polys):
            self.seg_polys[i], self.seg_paths[i] = p, path

    def simplify(self, ring, max_passes: int = 3) -> int:
        """Delete ring nodes whose removal keeps every triangle covered and shortens the ring (the
        two segments at the node replaced by the path between its neighbours); returns the number
        of nodes removed.  Not part of A2: a coverage-preserving clean-up of the final ring."""
        removed = 0
        T = self.tri_poly.shape[0]
        lengths = [polyline_length(p) for p in self.seg_paths]
        for _ in range(max_passes):
            before = removed
            i = 0
            while i < ring.m and ring.m > 3:
                m = ring.m
                prev, nxt = (i - 1) % m, (i + 1) % m

                a, b = ring.nodes[prev], ring.nodes[nxt]
                path = (np.array([a, b]) if self.oracle.map.segment_free(a[None], b[None])[0] else
                        segment_path(self.oracle, a, ring.cells[prev], b, ring.cells[nxt]))
                new_len = polyline_length(path)
                if new_len >= lengths[prev] + lengths[i] - 1e-12:
                    i += 1
                    continue
                polys = self.polys_of([path])[0]
                count = self.poly_count.copy()
                np.add.at(count, self.seg_polys[prev], -1)
                np.add.at(count, self.seg_polys[i], -1)
                np.add.at(count, polys, 1)
                if (np.asarray(self.tri_poly @ (count > 0).astype(np.int32)).ravel() > 0).sum() < T:
                    i += 1
                    continue
                self.poly_count = count
                self.seg_paths[prev], self.seg_polys[prev], lengths[prev] = path, polys, new_len
                del self.seg_paths[i], self.seg_polys[i], lengths[i]
                mask = np.zeros(m, dtype=bool)
                mask[i] = True
                ring.delete(mask)
                removed += 1
            if removed == before:
                break
        return removed

    def covered(self) -> np.ndarray:
        return np.asarray(self.tri_poly @ (self.poly_count > 0).astype(np.int32)).ravel() > 0

    def is_covered(self, t: int) -> bool:
        """``covered()[t]``, from row ``t`` of the relation only."""
        row = self.tri_poly.indices[self.tri_poly.indptr[t]:self.tri_poly.indptr[t + 1]]
        return bool((self.poly_count[row] > 0).any())

    def route(self) -> np.ndarray:
        if not self.seg_paths:
            return np.empty((0, 2))
        return np.vstack([p[:-1] for p in self.seg_paths] + [self.seg_paths[-1][-1:]])


def seen_pairs(problem, cover) -> sp.csr_matrix:
    """``(T, P)`` pairs (triangle t, cover polygon j) such that every point of j d-sees all of t:
    the farthest pair of their vertices is at most ``d`` apart (the farthest points of two convex
    polygons are vertices) and the convex hull of both lies in ``W`` (so every segment between
    them does).  A sound extension of A2's coverage, which counts only the triangles inside j."""
    mesh = cover.mesh
    tri = mesh.triangles
    T, P = len(tri), len(cover.polygons)
    verts = [np.asarray(p.exterior.coords)[:-1] for p in cover.polygons]
    kmax = max(len(v) for v in verts)
    pv = np.stack([np.vstack([v, np.repeat(v[:1], kmax - len(v), axis=0)]) for v in verts])  # (P, k, 2)
    d = problem.visibility_range
    rows, cols = [], []
    for s in range(0, P, 64):
        block = pv[s:s + 64]
        far = np.sqrt(((block[:, None, :, None, :] - tri[None, :, None, :, :]) ** 2).sum(-1)).max(axis=(2, 3))
        j, t = np.nonzero(far <= d) if math.isfinite(d) else np.nonzero(np.ones_like(far, dtype=bool))
        rows.append(t)
        cols.append(j + s)
    t, j = np.concatenate(rows), np.concatenate(cols)
    if t.size:
        pts = np.concatenate([pv[j], tri[t]], axis=1)
        hulls = shapely.convex_hull(shapely.multipoints(pts))
        ok = shapely.covers(problem.map.free_space, hulls)
        t, j = t[ok], j[ok]
    return sp.csr_matrix((np.ones(t.size, dtype=np.int32), (t, j)), shape=(T, P))


def probe_edge_length(problem, probe_edge) -> float:
    """The probe mesh's longest edge: ``probe_edge``, by default ``min(d, √A/4)/3``."""
    if probe_edge is None:
        return default_spacing(problem.map, problem.visibility_range) * 8.0 / 3.0
    if isinstance(probe_edge, bool) or not isinstance(probe_edge, (int, float, np.integer, np.floating)) \
            or not (probe_edge > 0 and math.isfinite(probe_edge)):
        raise ValueError(f"probe_edge must be a positive finite number of metres, got {probe_edge!r}")
    return float(probe_edge)


def reach_pairs(problem, mesh, probe_edge: float):
    r"""The sound segment-coverage relation of ``coverage="reach"`` (not in A2).

    A probe mesh of the free space (:func:`~formulations.geometry.mesh.triangulate` with
    ``max_edge = probe_edge``) and the pairs (goal triangle ``t``, probe triangle ``u``) such that
    **every point of u d-sees all of t**: the farthest pair of their vertices is at most
    ``d cos(π/256)`` apart (the farthest points of two convex polygons are vertices; the factor is
    the inscribed 256-gon :meth:`WatchmanRoute.verify` uses for the range disk) and the convex hull
    of both lies in ``W`` (so does every segment between them).  A ring segment that passes through
    ``u`` (a point of it lies in ``u``) therefore d-sees all of ``t``.  A2's convex cover set is the
    special case of cells of diameter ``≤ d`` covering only the triangles inside them; here a probe
    triangle of diameter ``h`` covers the goal triangles up to about ``d − h − diam(t)`` away in
    every visible direction, close to the true range for a fine probe mesh.

    Returns
    -------
    (probe, rel, inside)
        The probe mesh, the ``(T, U)`` relation and the ``(T, U)`` matrix of probe triangles whose
        centroid lies in goal triangle ``t`` (the cells "incident with" the goal).
    """
    from scipy.spatial import cKDTree


    d = problem.visibility_range
    probe = triangulate(problem.map, probe_edge)
    tri, ptri = mesh.triangles, probe.triangles
    T, U = len(tri), len(ptri)
    if math.isfinite(d):
        lim = d * math.cos(math.pi / 256)
        # a pair within range has its centroids within range too
        pairs = cKDTree(mesh.centroids).query_ball_tree(cKDTree(probe.centroids), lim)
        t = np.repeat(np.arange(T), [len(p) for p in pairs])
        u = np.fromiter((x for p in pairs for x in p), dtype=np.int64, count=t.size)
        far = np.sqrt(((tri[t][:, :, None, :] - ptri[u][:, None, :, :]) ** 2).sum(-1)).max(axis=(1, 2))
        keep = far <= lim
        t, u = t[keep], u[keep]
    else:
        t, u = np.repeat(np.arange(T), U), np.tile(np.arange(U), T)
    if t.size:
        # necessary for the hull test (the hull holds the centroids' segment), and much cheaper
        if ENABLED and compile_allowed():  # the certain verdicts compiled, the exact test for the rest
            vis = segments_free(problem.map, mesh.centroids[t], probe.centroids[u], tri, t)
        else:
            vis = problem.map.segment_free(mesh.centroids[t], probe.centroids[u])
        t, u = t[vis], u[vis]
    if t.size:
        free = problem.map.free_space
        shapely.prepare(free)
        ok = np.zeros(t.size, dtype=bool)
        for k in timed_chunks(t.size, 65536, f"the reach relation of {T} goal and {U} probe triangles"):
            ok[k] = shapely.covers(free, shapely.convex_hull(shapely.multipoints(
                np.concatenate([tri[t[k]], ptri[u[k]]], axis=1))))
        t, u = t[ok], u[ok]
    rel = sp.csr_matrix((np.ones(t.size, dtype=np.int32), (t, u)), shape=(T, U))
    loc = mesh.locate(probe.centroids)
    good = loc >= 0
    inside = sp.csr_matrix((np.ones(int(good.sum()), dtype=np.int32), (loc[good], np.flatnonzero(good))),
                           shape=(T, U))
    return probe, rel, inside


def visiting_region(poly, shrink: float):
    """The hull of the (at most four) extreme vertices of a convex polygon, scaled by ``shrink``
    about the polygon's centroid."""
    xy = np.asarray(poly.exterior.coords)[:-1]
    pick = np.unique([xy[:, 0].argmin(), xy[:, 1].argmin(), xy[:, 0].argmax(), xy[:, 1].argmax()])
    sub = shapely.Polygon(xy[np.sort(pick)]) if len(pick) >= 3 else poly
    if not sub.is_valid or sub.area <= 1e-9 * poly.area:
        sub = poly
    c = poly.centroid
    return shapely.affinity.scale(sub, shrink, shrink, origin=c)
