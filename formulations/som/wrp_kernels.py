r"""Compiled coverage bookkeeping of the d-WRP SOM (issue 19 item 6: ``som-wrp`` at compiled speed).

:class:`~formulations.som.wrp_coverage.WrpCoverage` keeps, for every ring segment, the cells it passes
through: the triangles of a mesh (the goal mesh for A2's cover-set rule, the probe mesh for
``coverage="reach"``) that the segment's path meets, mapped to cells.  On the Python path that is a
visibility test (:meth:`PolygonMap.segment_free
<formulations.geometry.polygon_map.PolygonMap.segment_free>`), then a shapely ``STRtree`` query with
the predicate *intersects* and a sparse product, per update.  :func:`segment_cells` answers the same
for a batch of straight segments in one compiled loop, deciding only what is certain:

* **visibility** by :func:`~formulations.som.kernels.segment_verdict` (the ring kernels' certified
  test against the map's edges), with the start certainly in ``W`` when it lies robustly inside a
  mesh triangle;
* **which triangles the closed segment meets**, for the candidates of a uniform grid over the
  triangles' bounding boxes (:func:`~formulations.som.kernels.triangle_grid`), by the separating-axis
  test of :func:`segment_meets_triangle` with margins: *meets* when the projections overlap by more
  than the margin on all four axes (the segment's normal and the triangle's three edge normals),
  *misses* when one axis separates them by more than the margin, else not certain.

A segment with any uncertain verdict, or blocked (its path then bends at map vertices), goes to the
Python path whole, so the cells, the coverage and the tours are the same, bit for bit
(``tests/formulations/test_som_wrp_kernels.py``).

References
----------
Faigl & Přeučil 2011 (A2) §3.5 (coverage of the ring's segments); digest §3.
"""

from __future__ import annotations

import numpy as np

from .jit import njit
from .kernels import FAIL, grid_cell, orient, segment_verdict, triangle_grid

__all__ = ["segment_meets_triangle", "segment_cells", "gather_cells", "pair_visibility", "segments_free",
           "coverage_compiled", "CoverageKernel"]


@njit
def segment_meets_triangle(ax, ay, bx, by, T, t, tol):
    """1: the closed segment ``a -> b`` (a point when ``a == b``) meets the closed triangle ``T[t]``
    for certain; 0: certainly not; FAIL: not certain (margin ``tol`` on every orientation)."""
    x0, y0, x1, y1, x2, y2 = T[t, 0, 0], T[t, 0, 1], T[t, 1, 0], T[t, 1, 1], T[t, 2, 0], T[t, 2, 1]
    area = orient(x0, y0, x1, y1, x2, y2)
    if abs(area) <= tol:
        return FAIL
    sgn = 1.0 if area > 0 else -1.0  # inside: left of every edge of the counter-clockwise order
    unsure = False
    for j in range(3):
        if j == 0:
            px, py, qx, qy = x0, y0, x1, y1
        elif j == 1:
            px, py, qx, qy = x1, y1, x2, y2
        else:
            px, py, qx, qy = x2, y2, x0, y0
        oa = sgn * orient(px, py, qx, qy, ax, ay)
        ob = sgn * orient(px, py, qx, qy, bx, by)
        if oa < -tol and ob < -tol:
            return 0  # the edge's line separates
        if not (oa > tol or ob > tol):
            unsure = True
    if not (ax == bx and ay == by):  # the segment's normal
        o0 = orient(ax, ay, bx, by, x0, y0)
        o1 = orient(ax, ay, bx, by, x1, y1)
        o2 = orient(ax, ay, bx, by, x2, y2)
        if (o0 > tol and o1 > tol and o2 > tol) or (o0 < -tol and o1 < -tol and o2 < -tol):
            return 0
        if not (max(o0, max(o1, o2)) > tol and min(o0, min(o1, o2)) < -tol):
            unsure = True
    return FAIL if unsure else 1


@njit
def _robustly_inside(x, y, T, t, tol):
    area = orient(T[t, 0, 0], T[t, 0, 1], T[t, 1, 0], T[t, 1, 1], T[t, 2, 0], T[t, 2, 1])
    if abs(area) <= tol:
        return False
    sgn = 1.0 if area > 0 else -1.0
    for j in range(3):
        k = (j + 1) % 3
        if not sgn * orient(T[t, j, 0], T[t, j, 1], T[t, k, 0], T[t, k, 1], x, y) > tol:
            return False
    return True


@njit
def _add_cells(t, key, stamp, cptr, cidx, out, n_out):
    """Append the cells of triangle ``t`` not stamped ``key`` yet to ``out[:n_out]`` (grown when full)."""
    for q in range(cptr[t], cptr[t + 1]):
        cell = cidx[q]
        if stamp[cell] != key:
            stamp[cell] = key
            if n_out == out.size:
                grown = np.empty(2 * out.size, dtype=np.int64)
                grown[:n_out] = out[:n_out]
                out = grown
            out[n_out] = cell
            n_out += 1
    return out, n_out


@njit
def segment_cells(A, B, T, grid, ptr, items, cptr, cidx, n_cells, E, params, status, counts):
    """For segments ``A[k] -> B[k]``: ``status[k]`` 1 (the segment lies in ``W``; its cells are
    certain), 0 (blocked) or FAIL (not certain), and the cells met by each segment of status 1
    (``counts[k]`` of them, consecutive in the returned array, in segment order).  ``T``: the mesh
    triangles (grid ``grid, ptr, items``); ``cptr, cidx``: CSR rows triangle -> cells."""
    tol, eps = params[0], params[1]
    nx = int(grid[3])
    pad = params[2]
    stamp_t = np.zeros(T.shape[0], dtype=np.int64)
    stamp_c = np.zeros(n_cells, dtype=np.int64)
    out = np.empty(max(16, 4 * A.shape[0]), dtype=np.int64)
    unsure = np.empty(T.shape[0], dtype=np.int64)
    n_out = 0
    for k in range(A.shape[0]):
        ax, ay, bx, by = A[k, 0], A[k, 1], B[k, 0], B[k, 1]
        counts[k] = 0
        start = n_out
        c0 = grid_cell(min(ax, bx) - pad, min(ay, by) - pad, grid)
        c1 = grid_cell(max(ax, bx) + pad, max(ay, by) + pad, grid)
        ok = True
        a_in = False
        n_unsure = 0
        for i in range(c0 // nx, c1 // nx + 1):
            for j in range(c0 % nx, c1 % nx + 1):
                c = i * nx + j
                for s in range(ptr[c], ptr[c + 1]):
                    t = items[s]
                    if stamp_t[t] == k + 1:
                        continue
                    stamp_t[t] = k + 1
                    r = segment_meets_triangle(ax, ay, bx, by, T, t, tol)
                    if r == FAIL:  # immaterial when its cells are met anyway (checked below)
                        unsure[n_unsure] = t
                        n_unsure += 1
                    if r == 1:
                        if not a_in and _robustly_inside(ax, ay, T, t, tol):
                            a_in = True
                        out, n_out = _add_cells(t, k + 1, stamp_c, cptr, cidx, out, n_out)
        for u in range(n_unsure):  # a triangle not decided: certain only if its cells are in already
            t = unsure[u]
            for q in range(cptr[t], cptr[t + 1]):
                if stamp_c[cidx[q]] != k + 1:
                    ok = False
        if ok and (ax != bx or ay != by):
            v = segment_verdict(ax, ay, bx, by, a_in, False, E, tol, eps)
            ok = v != FAIL
            if v == 0:
                status[k] = 0
                n_out = start
                continue
        elif ok and not a_in:
            ok = False  # a point: in W only when robustly inside a triangle
        if not ok:
            status[k] = FAIL
            n_out = start
            continue
        status[k] = 1
        counts[k] = n_out - start
    return out[:n_out]


@njit
def gather_cells(si, ti, n_paths, cptr, cidx, n_cells, counts):
    """The union of the cells of triangles ``ti[k]`` per path ``si[k]`` (``si`` non-decreasing, as an
    ``STRtree`` query returns it): ``counts[p]`` cells of path ``p``, consecutive in the result."""
    stamp = np.full(n_cells, -1, dtype=np.int64)
    out = np.empty(max(16, 4 * si.size), dtype=np.int64)
    n_out = 0
    counts[:] = 0
    for k in range(si.size):
        before = n_out
        out, n_out = _add_cells(ti[k], si[k], stamp, cptr, cidx, out, n_out)
        counts[si[k]] += n_out - before
    return out[:n_out]


@njit
def pair_visibility(A, B, T, tri, E, params, out):
    """``out[k]``: :func:`~formulations.som.kernels.segment_verdict` of the segment ``A[k] -> B[k]``
    (1 free, 0 blocked, FAIL not certain), where ``A[k]`` counts as certainly in ``W`` when it lies
    robustly inside mesh triangle ``T[tri[k]]`` (e.g. that triangle's centroid)."""
    tol, eps = params[0], params[1]
    for k in range(A.shape[0]):
        a_in = _robustly_inside(A[k, 0], A[k, 1], T, tri[k], tol)
        out[k] = segment_verdict(A[k, 0], A[k, 1], B[k, 0], B[k, 1], a_in, False, E, tol, eps)


def segments_free(map, A, B, T, tri) -> np.ndarray:
    """``map.segment_free(A, B)``, the certain answers of :func:`pair_visibility` first and the exact
    test for the rest (``A[k]`` in mesh triangle ``T[tri[k]]``).

    Examples
    --------
    >>> import numpy as np
    >>> from formulations.geometry import PolygonMap
    >>> from formulations.geometry.mesh import triangulate
    >>> m = PolygonMap.rectangle(6, 4, holes=[[(2, 1), (4, 1), (4, 3), (2, 3)]])
    >>> mesh = triangulate(m)
    >>> A = mesh.centroids[[0, 1]]
    >>> B = np.array([[5.5, 2.0], [0.5, 2.0]])
    >>> bool((segments_free(m, A, B, mesh.triangles, np.array([0, 1])) == m.segment_free(A, B)).all())
    True
    """
    A = np.ascontiguousarray(A, dtype=float).reshape(-1, 2)
    B = np.ascontiguousarray(B, dtype=float).reshape(-1, 2)
    S = max(1.0, float(np.abs(map.vertices).max()), float(np.abs(A).max()) if len(A) else 1.0,
            float(np.abs(B).max()) if len(B) else 1.0)
    out = np.empty(len(A), dtype=np.int64)
    pair_visibility(A, B, np.ascontiguousarray(T, dtype=float), np.ascontiguousarray(tri, dtype=np.int64),
                    np.ascontiguousarray(map.edges, dtype=float).reshape(-1, 4),
                    np.array([max(1e-9, 1e-13 * S * S), 1e-8 * S]), out)
    free = out == 1
    unsure = np.flatnonzero(out == FAIL)
    if unsure.size:
        free[unsure] = map.segment_free(A[unsure], B[unsure])
    return free


def coverage_compiled() -> bool:
    """Whether the coverage kernels are compiled (or loaded from numba's cache) in this process.

    Examples
    --------
    >>> isinstance(coverage_compiled(), bool)
    True
    """
    return all(bool(getattr(f, "signatures", None)) for f in (segment_cells, gather_cells))


def split(flat: np.ndarray, counts: np.ndarray) -> list:
    """``flat`` cut into consecutive pieces of ``counts`` entries (``np.split`` without its overhead)."""
    ends = np.cumsum(counts).tolist()
    return [flat[a:b] for a, b in zip([0] + ends[:-1], ends)]


class CoverageKernel:
    """:func:`segment_cells` bound to one coverage mesh and its triangle -> cell relation.

    Parameters
    ----------
    map : PolygonMap
        The map (its edges for the visibility verdicts).
    triangles : ndarray, shape (T, 3, 2)
        The mesh whose triangles the segments are located in (the ``STRtree`` of the Python path).
    contains : scipy.sparse.csr_matrix, shape (T, cells)
        The cells a segment through each triangle visits.

    Examples
    --------
    >>> import numpy as np, scipy.sparse as sp
    >>> from formulations.geometry import PolygonMap
    >>> from formulations.geometry.mesh import triangulate
    >>> m = PolygonMap.rectangle(4, 2)
    >>> mesh = triangulate(m)
    >>> k = CoverageKernel(m, mesh.triangles, sp.identity(mesh.n_triangles, format="csr"))
    >>> status, cells = k.cells(np.array([[0.5, 0.5]]), np.array([[3.5, 1.5]]))
    >>> status.tolist(), sorted(set(cells[0].tolist())) == sorted(cells[0].tolist())
    ([1], True)
    """

    def __init__(self, map, triangles, contains):
        T = np.ascontiguousarray(triangles, dtype=float)
        V = T.reshape(-1, 2)
        S = max(1.0, float(np.abs(V).max()) if len(V) else 1.0, float(np.abs(map.vertices).max()))
        self.T = T
        self.grid, self.ptr, self.items = triangle_grid(V, np.arange(len(V), dtype=np.int64).reshape(-1, 3))
        contains = contains.tocsr()
        self.cptr = np.ascontiguousarray(contains.indptr, dtype=np.int64)
        self.cidx = np.ascontiguousarray(contains.indices, dtype=np.int64)
        self.n_cells = contains.shape[1]
        self.E = np.ascontiguousarray(map.edges, dtype=float).reshape(-1, 4)
        # orientation margin, distance margin (as the ring kernels), grid padding of the candidates
        self.params = np.array([max(1e-9, 1e-13 * S * S), 1e-8 * S, 1e-6])

    def cells(self, A, B) -> tuple[np.ndarray, list]:
        """``(status, cells)``: per segment ``A[k] -> B[k]`` the status of :func:`segment_cells` and
        the cell indices it meets (an empty array where the status is not 1)."""
        A = np.ascontiguousarray(A, dtype=float).reshape(-1, 2)
        B = np.ascontiguousarray(B, dtype=float).reshape(-1, 2)
        status = np.empty(len(A), dtype=np.int64)
        counts = np.empty(len(A), dtype=np.int64)
        flat = segment_cells(A, B, self.T, self.grid, self.ptr, self.items, self.cptr, self.cidx, self.n_cells,
                             self.E, self.params, status, counts)
        return status, split(flat, counts)

    def gather(self, si, ti, n_paths: int) -> list:
        """Per path, the cells of the triangles an ``STRtree`` query found for it (:func:`gather_cells`)."""
        counts = np.empty(n_paths, dtype=np.int64)
        order = np.argsort(si, kind="stable")
        flat = gather_cells(np.ascontiguousarray(si[order], dtype=np.int64),
                            np.ascontiguousarray(ti[order], dtype=np.int64), n_paths, self.cptr, self.cidx,
                            self.n_cells, counts)
        return split(flat, counts)
