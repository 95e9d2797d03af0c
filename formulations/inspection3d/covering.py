r"""Covering spaces (thesis A5 Algorithms 1–3): for each object triangle ``m``, the tetrahedra from
which all of ``m`` is seen within the range ``ρ`` — an under-approximation that guarantees coverage.

**Visibility dependencies.**  A ray from a point ``p`` inside tetrahedron ``e`` to a point ``q`` of
``m`` leaves ``e`` through a face whose plane has ``q`` beyond it.  The *dependency faces* of
``(e, m)`` are the faces of ``e`` with some vertex of ``m`` beyond their plane (then some point of
``m`` is; A5 tests the sign of the scalar product of the face normal and the ray).  Every ray from
``e`` to ``m`` leaves ``e`` through a dependency face, into the face neighbour (which must then see
``m`` too), or through a boundary face, which is allowed only when that boundary face is part of
``m`` itself (the ray has arrived).  So ``e`` sees all of ``m`` if no chain of dependencies from ``e``
reaches a *closing* face: a boundary face that is not part of ``m`` (A5 Algorithm 2 collects the
graph ``H`` of these dependencies and the set ``E_close``; Algorithm 3 propagates closure backwards
over ``H``).  Chains that leave the candidate region (tetrahedra near enough to ``m``) are closed
too.  The range condition is A5's: every corner of ``e`` within ``ρ`` of every vertex of ``m`` (by
convexity, then every point of ``e`` is within ``ρ`` of every point of ``m``).

**Implementation.**  Instead of running Algorithm 2 once per tetrahedron, the dependency graph of
all candidate tetrahedra of ``m`` is built at once (vectorised plane tests) and Algorithm 3's
backward closure is one breadth-first search on the reversed graph (``scipy.sparse.csgraph``), so a
covering space costs ``O(k)`` for ``k`` candidates, within A5's ``Θ(n)`` per object.  With
``connected=True`` (A5 Algorithm 1: growth from the tetrahedron incident with ``m`` across shared
faces) only the face-connected part that touches ``m`` is kept; ``connected=False`` keeps every
visible tetrahedron (a superset, still sound).

The result is sound for the segments in general position; a ray that passes exactly through an
edge or a vertex of the mesh is the limit of rays that do not, and obstacles are closed sets.

References
----------
A5 §III, Algorithms 1–3, the O(1) coverage query and the point locator (digest_003.md §6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order, connected_components

from .scene import Scene
from .tetra import FACE_VERTICES, TetMesh

__all__ = ["CoveringSpaces", "covering_space", "covering_spaces", "object_faces"]


def object_faces(mesh: TetMesh, obj, tol: float, among: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The boundary faces ``(tet, face)`` of ``mesh`` that lie inside the triangle ``obj`` (corners
    on its plane within ``tol`` and inside it): the faces through which rays reach the object.
    ``among`` (a boolean mask over the tetrahedra) restricts the search.

    Examples
    --------
    >>> from formulations.inspection3d.scene import city_scene
    >>> from formulations.inspection3d.tetra import voxel_mesh
    >>> s = city_scene(size=(6, 6, 3), n_buildings=1, n_objects=1, seed=0)
    >>> e, f = object_faces(voxel_mesh(s, 0.5), s.object_points[0], 1e-9)
    >>> len(e)                      # a unit triangle is 4 half-size Kuhn faces
    4
    """
    e, f = mesh.boundary_faces()
    if among is not None:
        keep = among[e]
        e, f = e[keep], f[keep]
    a, b, c = np.asarray(obj, float)
    n = np.cross(b - a, c - a)
    n2 = n @ n
    corners = mesh.points[mesh.tets[e[:, None], FACE_VERTICES[f]]]      # (k, 3, 3)
    on_plane = (np.abs((corners - a) @ n) <= tol * np.sqrt(n2)).all(1)
    w = corners - a
    u = np.einsum("kij,j->ki", np.cross(w, c - a), n) / n2                # barycentric of b
    v = np.einsum("kij,j->ki", np.cross(b - a, w), n) / n2                # barycentric of c
    inside = ((u >= -tol) & (v >= -tol) & (u + v <= 1 + tol)).all(1)
    keep = on_plane & inside
    return e[keep], f[keep]


def covering_space(mesh: TetMesh, obj, visibility_range: float, connected: bool = True,
                   tol: float | None = None, candidates: np.ndarray | None = None) -> np.ndarray:
    r"""Indices of the tetrahedra from which all of triangle ``obj`` is seen within ``visibility_range``
    (see the module docstring; sorted).

    Parameters
    ----------
    mesh : TetMesh
        Mesh of the free space; ``obj`` must be a union of its boundary faces to be seen at all.
    obj : (3, 3) array
        The object triangle, normal (right-hand rule) into the free space.
    visibility_range : float
        ``ρ`` in metres.
    connected : bool
        Keep only the part face-connected to ``obj`` (A5 Algorithm 1).
    candidates : array of int, optional
        Tetrahedra considered (default: those whose centroid is within ``ρ`` plus the largest
        centroid–corner distance of every vertex of ``obj``).

    Examples
    --------
    >>> from formulations.inspection3d.scene import city_scene
    >>> from formulations.inspection3d.tetra import voxel_mesh
    >>> s = city_scene(size=(6, 6, 3), n_buildings=1, n_objects=1, seed=0)
    >>> m = voxel_mesh(s, 0.5)
    >>> len(covering_space(m, s.object_points[0], 2.0)) > 0
    True

    References
    ----------
    A5 Algorithms 1–3 (digest_003.md §6).
    """
    rho = float(visibility_range)
    obj = np.asarray(obj, float)
    scale = float(np.ptp(mesh.points, axis=0).max())
    tol = 1e-9 * max(1.0, scale) if tol is None else tol
    normal = np.cross(obj[1] - obj[0], obj[2] - obj[0])
    normal /= np.linalg.norm(normal)
    if candidates is None:
        cent = mesh.centroids
        reach = float(np.linalg.norm(mesh.corners - cent[:, None], axis=2).max())
        d = np.linalg.norm(cent[:, None, :] - obj[None], axis=2).max(1)
        candidates = np.flatnonzero(d <= rho + reach)
    kidx = np.asarray(candidates, np.int64)
    k = len(kidx)
    if k == 0:
        return kidx
    local = np.full(mesh.n_tets, -1, np.int64)
    local[kidx] = np.arange(k)
    beyond = np.einsum("kfd,jd->kfj", mesh.normals[kidx], obj) - mesh.offsets[kidx][..., None]
    dep = beyond.max(2) > tol                                   # (k, 4) dependency faces
    nb = mesh.neighbours[kidx]
    nb_local = np.where(nb >= 0, local[np.maximum(nb, 0)], -1)
    ok_face = np.zeros((k, 4), bool)
    oe, of = object_faces(mesh, obj, tol, among=local >= 0)
    ok_face[local[oe], of] = True
    closing = dep & (((nb < 0) & ~ok_face) | ((nb >= 0) & (nb_local < 0)))
    direct = closing.any(1)
    src, fc = np.nonzero(dep & (nb_local >= 0))
    dst = nb_local[src, fc]
    # reversed dependency graph plus a super node k -> every directly closed tetrahedron
    rows = np.concatenate([dst, np.full(int(direct.sum()), k)])
    cols = np.concatenate([src, np.flatnonzero(direct)])
    rev = sp.csr_matrix((np.ones(len(rows), np.int8), (rows, cols)), shape=(k + 1, k + 1))
    closed = np.zeros(k + 1, bool)
    closed[breadth_first_order(rev, k, directed=True, return_predecessors=False)] = True
    corners = mesh.corners[kidx]
    in_range = (np.linalg.norm(corners[:, :, None, :] - obj[None, None], axis=3) <= rho).all((1, 2))
    front = ((corners - obj[0]) @ normal >= -tol).all(1)
    good = ~closed[:k] & in_range & front
    if connected and good.any():
        g_idx = np.flatnonzero(good)
        pos = np.full(k, -1, np.int64)
        pos[g_idx] = np.arange(len(g_idx))
        a, f = np.nonzero((nb_local[g_idx] >= 0))
        b = pos[nb_local[g_idx][a, f]]
        keep = b >= 0
        adj = sp.csr_matrix((np.ones(int(keep.sum())), (a[keep], b[keep])), shape=(len(g_idx),) * 2)
        _, label = connected_components(adj, directed=False)
        touching = ok_face[g_idx].any(1)
        good[g_idx[~np.isin(label, label[touching])]] = False
    return np.sort(kidx[good])


@dataclass(frozen=True, eq=False)
class CoveringSpaces:
    r"""The covering spaces of every object of a scene on a mesh, with ``O(1)`` coverage queries.

    Attributes
    ----------
    members : tuple of int arrays
        ``members[m]``: the tetrahedra of ``C_m`` (``O(k)`` "which tetrahedra cover m").
    table : (n, o) bool array
        ``table[e, m]``: does tetrahedron ``e`` cover object ``m`` (``O(1)``).
    visibility_range : float

    Examples
    --------
    >>> from formulations.inspection3d.scene import city_scene
    >>> from formulations.inspection3d.tetra import voxel_mesh
    >>> s = city_scene(size=(8, 8, 3), n_buildings=2, n_objects=3, seed=0)
    >>> cs = covering_spaces(voxel_mesh(s, 0.5), s, 2.5)
    >>> e = int(cs.members[0][0]); cs.covers(e, 0), len(cs.sizes)
    (True, 3)
    """

    members: tuple
    table: np.ndarray
    visibility_range: float

    def covers(self, tet: int, obj: int) -> bool:
        """Whether tetrahedron ``tet`` covers object ``obj`` (a table look-up)."""
        return bool(self.table[tet, obj])

    def covering(self, tet: int) -> np.ndarray:
        """The objects that tetrahedron ``tet`` covers."""
        return np.flatnonzero(self.table[tet])

    @property
    def sizes(self) -> list[int]:
        """``|C_m|`` per object."""
        return [len(m) for m in self.members]

    def uncoverable(self) -> list[int]:
        """Objects with an empty covering space."""
        return [i for i, m in enumerate(self.members) if len(m) == 0]


def covering_spaces(mesh: TetMesh, scene: Scene, visibility_range: float, connected: bool = True) -> CoveringSpaces:
    """:func:`covering_space` of every object of ``scene``, collected into :class:`CoveringSpaces`.

    The candidate tetrahedra of each object come from one kd-tree query over the centroids.
    """
    rho = float(visibility_range)
    if not (np.isfinite(rho) and rho > 0):
        raise ValueError(f"visibility_range must be a positive number of metres, got {visibility_range!r}")
    cent = mesh.centroids
    reach = float(np.linalg.norm(mesh.corners - cent[:, None], axis=2).max())
    tree = mesh.centroid_tree()
    members = []
    table = np.zeros((mesh.n_tets, len(scene.objects)), bool)
    for i, obj in enumerate(scene.object_points):
        near = np.asarray(tree.query_ball_point(obj.mean(0), rho + reach + np.linalg.norm(obj - obj.mean(0), axis=1).max()), np.int64)
        if len(near):
            d = np.linalg.norm(cent[near][:, None] - obj[None], axis=2).max(1)
            near = near[d <= rho + reach]
        c = covering_space(mesh, obj, rho, connected, candidates=near)
        members.append(c)
        table[c, i] = True
    return CoveringSpaces(tuple(members), table, rho)
