r"""Exact vectorised geometric tests against a triangle mesh: segment–triangle crossings, the view
cone of a triangle from a point (separating-axis test), triangle–box overlap, points inside the
obstacles (ray parity).

These are the *independent* checks: :meth:`Inspection3D.verify` and the tests use them, never the
covering-space tables.

References
----------
T. Möller, B. Trumbore, "Fast, minimum storage ray-triangle intersection", JGT 2(1), 1997;
the separating axis theorem for convex polytopes (Gottschalk et al., OBBTree, SIGGRAPH 1996);
T. Akenine-Möller, "Fast 3D triangle-box overlap testing", JGT 6(1), 2001.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["segment_triangle_pairs_hit", "segments_hit_mesh", "view_cone_clear", "triangle_box_overlap",
           "points_inside", "sees_object"]

_CHUNK = 1 << 20


def segment_triangle_pairs_hit(p, q, tri, eps: float = 1e-12) -> np.ndarray:
    """Whether each segment ``p[i]q[i]`` meets the closed triangle ``tri[i]`` (Möller–Trumbore).

    Touching counts as a hit (the test is conservative for collision checking); a segment lying in
    the triangle's plane is tested as not crossing it (it cannot pass through a surface it lies in
    without crossing a neighbouring face, which is tested too).

    Examples
    --------
    >>> tri = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], float)
    >>> segment_triangle_pairs_hit(np.array([[.2, .2, -1]]), np.array([[.2, .2, 1]]), tri).tolist()
    [True]
    >>> segment_triangle_pairs_hit(np.array([[.9, .9, -1]]), np.array([[.9, .9, 1]]), tri).tolist()
    [False]
    """
    d = q - p
    e1 = tri[:, 1] - tri[:, 0]
    e2 = tri[:, 2] - tri[:, 0]
    h = np.cross(d, e2)
    a = np.einsum("ij,ij->i", e1, h)
    scale = np.linalg.norm(d, axis=1) * np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1)
    ok = np.abs(a) > 1e-12 * np.maximum(scale, 1e-300)
    f = np.where(ok, 1.0 / np.where(ok, a, 1.0), 0.0)
    s = p - tri[:, 0]
    u = f * np.einsum("ij,ij->i", s, h)
    qv = np.cross(s, e1)
    v = f * np.einsum("ij,ij->i", d, qv)
    t = f * np.einsum("ij,ij->i", e2, qv)
    return ok & (u >= -eps) & (v >= -eps) & (u + v <= 1 + eps) & (t >= -eps) & (t <= 1 + eps)


def segments_hit_mesh(p, q, triangle_points, tree=None, radius=None) -> np.ndarray:
    """Whether each segment ``p[i]q[i]`` meets any triangle of the mesh (``(T, 3, 3)`` corners).

    Broad phase: a kd-tree over the triangles' circumcentres of their bounding spheres (the corner
    mean, radius = farthest corner) gives the candidate triangles within reach of each segment's
    midpoint; narrow phase: :func:`segment_triangle_pairs_hit` on the candidate pairs, in chunks.

    Examples
    --------
    >>> from formulations.inspection3d.scene import city_scene
    >>> s = city_scene(size=(6, 6, 3), n_buildings=1, n_objects=1, seed=0)
    >>> segments_hit_mesh(np.array([[.5, .5, 2.5], [.5, .5, .5]]), np.array([[5.5, 5.5, 2.5], [.5, .5, -.5]]),
    ...                   s.triangle_points).tolist()
    [False, True]
    """
    p = np.atleast_2d(np.asarray(p, float))
    q = np.atleast_2d(np.asarray(q, float))
    centre = triangle_points.mean(axis=1)
    if tree is None:
        tree = cKDTree(centre)
    if radius is None:
        radius = float(np.linalg.norm(triangle_points - centre[:, None], axis=2).max())
    mid = 0.5 * (p + q)
    half = 0.5 * np.linalg.norm(q - p, axis=1)
    hit = np.zeros(len(p), bool)
    step = 200000
    for lo in range(0, len(p), step):
        sl = slice(lo, lo + step)
        reach = float(half[sl].max()) + radius + 1e-9
        pairs = tree.sparse_distance_matrix(cKDTree(mid[sl]), reach, output_type="ndarray")
        tri_idx, seg = pairs["i"].astype(np.int64), pairs["j"].astype(np.int64) + lo
        near = pairs["v"] <= half[seg] + radius + 1e-9
        tri_idx, seg = tri_idx[near], seg[near]
        for a in range(0, len(seg), _CHUNK):
            s_, t_ = seg[a:a + _CHUNK], tri_idx[a:a + _CHUNK]
            h = segment_triangle_pairs_hit(p[s_], q[s_], triangle_points[t_])
            hit[s_[h]] = True
    return hit


def _project(points, axes):
    """Min and max of the projections of polytopes ``(k, n, 3)`` on axes ``(k, a, 3)``."""
    proj = np.einsum("kav,knv->kan", axes, points)
    return proj.min(axis=2), proj.max(axis=2)


def _separated(a_pts, b_pts, axes, tol):
    """True where some axis separates the polytopes (touching within ``tol`` counts as separated)."""
    norm = np.linalg.norm(axes, axis=2, keepdims=True)
    valid = norm[..., 0] > 1e-12
    axes = axes / np.where(norm > 1e-12, norm, 1.0)
    amin, amax = _project(a_pts, axes)
    bmin, bmax = _project(b_pts, axes)
    sep = ((amax <= bmin + tol) | (bmax <= amin + tol)) & valid
    return sep.any(axis=1)


def view_cone_clear(point, obj, triangle_points, exclude=None, tol: float = 1e-9) -> bool:
    r"""Whether the closed view cone ``conv(point, obj)`` of the triangle ``obj`` from ``point`` meets
    no triangle of the mesh in more than a touching contact — exactly: every segment from ``point``
    to every point of ``obj`` is free (the cone is convex, so it is the union of those segments).

    Separating-axis test of the tetrahedron against each candidate triangle (23 axes: 4 tetrahedron
    faces, the triangle's normal, the 6 × 3 edge cross products), vectorised over the triangles
    whose bounding box meets the cone's; ``exclude`` (triangle indices, e.g. the object itself) are
    skipped.  ``tol`` (metres) is the contact allowed along a separating axis.

    Examples
    --------
    >>> wall = np.array([[[0, 0, 0], [0, 1, 0], [0, 0, 1]]], float)
    >>> blocker = np.array([[[.5, -1, -1], [.5, 3, -1], [.5, -1, 3]]], float)
    >>> view_cone_clear(np.array([1.0, .2, .2]), wall[0], np.concatenate([wall, blocker]), exclude=[0])
    False
    >>> view_cone_clear(np.array([1.0, .2, .2]), wall[0], wall, exclude=[0])
    True
    """
    tet = np.vstack([np.asarray(point, float)[None], np.asarray(obj, float)])
    lo, hi = tet.min(0) - tol, tet.max(0) + tol
    box_ok = ((triangle_points.max(1) >= lo) & (triangle_points.min(1) <= hi)).all(1)
    if exclude is not None:
        box_ok[np.asarray(exclude, int)] = False
    cand = triangle_points[box_ok]
    if len(cand) == 0:
        return True
    k = len(cand)
    faces = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]])
    f = tet[faces]
    tet_normals = np.cross(f[:, 1] - f[:, 0], f[:, 2] - f[:, 0])
    tet_edges = tet[[1, 2, 3, 2, 3, 3]] - tet[[0, 0, 0, 1, 1, 2]]
    tri_edges = cand[:, [1, 2, 0]] - cand
    tri_normal = np.cross(tri_edges[:, 0], tri_edges[:, 1])
    cross = np.cross(tet_edges[None, :, None, :], tri_edges[:, None, :, :]).reshape(k, 18, 3)
    axes = np.concatenate([np.broadcast_to(tet_normals, (k, 4, 3)), tri_normal[:, None], cross], axis=1)
    sep = _separated(np.broadcast_to(tet, (k, 4, 3)), cand, axes, tol)
    return bool(sep.all())


def sees_object(point, obj, triangle_points, visibility_range: float, exclude=None, tol: float = 1e-9) -> bool:
    """Whether ``point`` sees all of triangle ``obj`` within ``visibility_range``: every corner is
    within range (then, by convexity, every point is), the point is on the front side of ``obj``'s
    plane, and the view cone is clear (:func:`view_cone_clear`).

    Examples
    --------
    >>> wall = np.array([[[0, 0, 0], [0, 1, 0], [0, 0, 1]]], float)      # normal along +x
    >>> sees_object(np.array([1.0, .2, .2]), wall[0], wall, 2.0, exclude=[0])
    True
    >>> sees_object(np.array([-1.0, .2, .2]), wall[0], wall, 2.0, exclude=[0])      # behind it
    False
    """
    point = np.asarray(point, float)
    obj = np.asarray(obj, float)
    if np.linalg.norm(obj - point, axis=1).max() > visibility_range:
        return False
    normal = np.cross(obj[1] - obj[0], obj[2] - obj[0])
    if normal @ (point - obj[0]) <= tol * np.linalg.norm(normal):
        return False
    return view_cone_clear(point, obj, triangle_points, exclude, tol)


def triangle_box_overlap(tri, box_lo, box_hi, tol: float = 1e-9) -> np.ndarray:
    """Whether each triangle ``tri[i]`` overlaps the box ``[box_lo[i], box_hi[i]]`` by more than a
    touching contact (13-axis separating-axis test, Akenine-Möller 2001).

    Examples
    --------
    >>> tri = np.array([[[0, 0, 0], [2, 0, 0], [0, 2, 0]]], float)
    >>> triangle_box_overlap(np.repeat(tri, 2, 0), np.array([[0, 0, -.5], [0, 0, 0]]),
    ...                      np.array([[1, 1, .5], [1, 1, 1]])).tolist()      # crossing, touching
    [True, False]
    """
    k = len(tri)
    c = 0.5 * (box_lo + box_hi)
    corners = np.array([[i, j, l] for i in (0, 1) for j in (0, 1) for l in (0, 1)], float)
    box = box_lo[:, None] + corners[None] * (box_hi - box_lo)[:, None]
    edges = tri[:, [1, 2, 0]] - tri
    normal = np.cross(edges[:, 0], edges[:, 1])
    unit = np.eye(3)
    cross = np.cross(unit[None, :, None, :], edges[:, None, :, :]).reshape(k, 9, 3)
    axes = np.concatenate([np.broadcast_to(unit, (k, 3, 3)), normal[:, None], cross], axis=1)
    return ~_separated(box - c[:, None], tri - c[:, None], axes, tol)


def points_inside(points, triangle_points, direction=(1.3e-4, 2.1e-4, 1.0)) -> np.ndarray:
    """Whether each point is inside the obstacles: an odd number of mesh triangles crossed by the ray
    from the point along ``direction`` (a generic, almost vertical ray; the obstacles are closed by
    the mesh together with the workspace floor, so an upward ray leaves them through a roof).

    Examples
    --------
    >>> from formulations.inspection3d.scene import city_scene
    >>> s = city_scene(size=(6, 6, 3), n_buildings=1, n_objects=1, seed=0)
    >>> points_inside(np.array([[0.5, 0.5, 0.5], [2.5, 2.5, 0.5]]), s.triangle_points).tolist()
    [False, True]
    """
    pts = np.atleast_2d(np.asarray(points, float))
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    far = 4.0 * float(np.ptp(triangle_points.reshape(-1, 3), axis=0).max() + np.abs(pts).max() + 1.0)
    count = np.zeros(len(pts), int)
    step = max(1, _CHUNK // max(1, len(triangle_points)))
    lo_xy, hi_xy = triangle_points[..., :2].min(1), triangle_points[..., :2].max(1)
    for a in range(0, len(pts), step):
        sl = pts[a:a + step]
        reach = np.abs(d[:2]) * far
        ok = ((sl[:, None, :2] >= lo_xy[None] - reach) & (sl[:, None, :2] <= hi_xy[None] + reach)).all(2)
        ok &= triangle_points[None, :, :, 2].max(2) >= sl[:, None, 2]
        pi, ti = np.nonzero(ok)
        h = segment_triangle_pairs_hit(sl[pi], sl[pi] + far * d, triangle_points[ti], eps=0.0)
        count[a:a + step] += np.bincount(pi[h], minlength=len(sl))
    return count % 2 == 1
