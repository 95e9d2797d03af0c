r"""Tetrahedral meshes of the free space (thesis A5's ``E``): :class:`TetMesh`, :func:`voxel_mesh`
(dependency-free, the default) and :func:`tetgen_mesh` (TetGen through the optional ``tetgen``
package, AGPL-licensed).

``voxel_mesh`` cuts the workspace box into voxels, removes the voxels inside the obstacles (ray
parity at the voxel centre) or crossed by a mesh triangle (separating-axis test; touching is
allowed), and splits each free voxel into the six Kuhn (Freudenthal) tetrahedra around its main
diagonal.  The Kuhn split is consistent across voxels, every tetrahedron is a well-shaped
path-simplex (for cubes: volume ``h³/6``, radius-edge ratio ≈ 0.87), and a scene whose faces lie on
voxel faces split along the same diagonal (:func:`~formulations.inspection3d.scene.face_grid`,
:func:`~formulations.inspection3d.scene.city_scene`) is matched exactly: its object triangles are
unions of boundary faces of the mesh, which the covering spaces need.

References
----------
A5 §II–§III (TetGen meshes, well-shaped tetrahedra with the centroid inside), digest_003.md §6;
H. W. Kuhn, "Some combinatorial lemmas in topology", IBM J. Res. Dev. 4(5), 1960 (the Kuhn split);
H. Si, "TetGen, a Delaunay-based quality tetrahedral mesh generator", ACM TOMS 41(2), 2015.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from .occlusion import triangle_box_overlap
from .scene import Scene

__all__ = ["TetMesh", "voxel_mesh", "tetgen_mesh", "tetgen_available", "FACE_VERTICES"]

#: vertices of face ``f`` of a tetrahedron (face ``f`` is opposite vertex ``f``)
FACE_VERTICES = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]])


@dataclass(frozen=True, eq=False)
class TetMesh:
    r"""A tetrahedral mesh with face adjacency, outward face planes and a point locator.

    Parameters
    ----------
    points : (P, 3) array
    tets : (n, 4) array of int
        Positively oriented tetrahedra (fixed on construction).

    Attributes (computed)
    ---------------------
    corners, centroids : (n, 4, 3), (n, 3)
        Corner coordinates and centroids (always inside their tetrahedron).
    neighbours : (n, 4) int
        The tetrahedron across face ``f`` (opposite vertex ``f``), −1 on the boundary.
    normals, offsets : (n, 4, 3), (n, 4)
        Outward unit normal and offset of each face plane: ``x`` is beyond face ``f`` of ``e`` when
        ``normals[e, f] · x > offsets[e, f]``.

    Examples
    --------
    >>> m = TetMesh(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], float),
    ...             np.array([[0, 1, 2, 3], [1, 2, 3, 4]]))
    >>> m.neighbours.tolist()
    [[1, -1, -1, -1], [-1, -1, -1, 0]]
    >>> m.locate(np.array([[.1, .1, .1], [.6, .6, .6], [5, 5, 5]])).tolist()
    [0, 1, -1]
    """

    points: np.ndarray
    tets: np.ndarray
    neighbours: np.ndarray = field(init=False, repr=False)
    normals: np.ndarray = field(init=False, repr=False)
    offsets: np.ndarray = field(init=False, repr=False)
    corners: np.ndarray = field(init=False, repr=False)
    centroids: np.ndarray = field(init=False, repr=False)
    _tree: list = field(default_factory=list, init=False, repr=False)

    def __post_init__(self) -> None:
        p = np.asarray(self.points, float)
        t = np.array(self.tets, np.int64)
        if p.ndim != 2 or p.shape[1] != 3 or t.ndim != 2 or t.shape[1] != 4:
            raise ValueError(f"points must be (P, 3) and tets (n, 4), got {p.shape} and {t.shape}")
        vol = self._signed_volumes(p, t)
        neg = vol < 0
        t[neg] = t[neg][:, [1, 0, 2, 3]]
        if (np.abs(vol) <= 1e-15 * max(1.0, float(np.ptp(p, axis=0).max())) ** 3).any():
            raise ValueError("tets: a tetrahedron has no volume")
        object.__setattr__(self, "points", p)
        object.__setattr__(self, "tets", t)
        object.__setattr__(self, "neighbours", self._adjacency(t))
        corners = p[t[:, FACE_VERTICES]]                       # (n, 4, 3, 3)
        n = np.cross(corners[:, :, 1] - corners[:, :, 0], corners[:, :, 2] - corners[:, :, 0])
        opposite = p[t]                                         # vertex f is opposite face f
        off = np.einsum("nfk,nfk->nf", n, corners[:, :, 0])
        flip = np.einsum("nfk,nfk->nf", n, opposite) > off
        n[flip] *= -1
        n /= np.linalg.norm(n, axis=2, keepdims=True)
        object.__setattr__(self, "normals", n)
        object.__setattr__(self, "offsets", np.einsum("nfk,nfk->nf", n, corners[:, :, 0]))
        object.__setattr__(self, "corners", opposite)
        object.__setattr__(self, "centroids", opposite.mean(axis=1))
        be, bf = np.nonzero(self.neighbours < 0)
        object.__setattr__(self, "_boundary", (be, bf))

    @staticmethod
    def _signed_volumes(p, t):
        a = p[t[:, 0]]
        return np.einsum("ij,ij->i", np.cross(p[t[:, 1]] - a, p[t[:, 2]] - a), p[t[:, 3]] - a) / 6.0

    @staticmethod
    def _adjacency(t):
        n = len(t)
        faces = np.sort(t[:, FACE_VERTICES].reshape(-1, 3), axis=1)
        order = np.lexsort(faces.T[::-1])
        fs = faces[order]
        same = (fs[1:] == fs[:-1]).all(1)
        a, b = order[:-1][same], order[1:][same]
        nb = np.full(4 * n, -1, np.int64)
        nb[a] = b // 4
        nb[b] = a // 4
        return nb.reshape(n, 4)

    # ---- derived -----------------------------------------------------------------------------
    @property
    def n_tets(self) -> int:
        """Number of tetrahedra ``n = |E|``."""
        return len(self.tets)

    @property
    def volumes(self) -> np.ndarray:
        """Volumes (positive)."""
        return self._signed_volumes(self.points, self.tets)

    def quality(self) -> np.ndarray:
        r"""Normalised shape quality :math:`6\sqrt{2}\,V / \ell_{rms}^3` (1 for the regular
        tetrahedron, → 0 for slivers)."""
        c = self.corners
        pairs = list(itertools.combinations(range(4), 2))
        edges = np.stack([np.linalg.norm(c[:, i] - c[:, j], axis=1) for i, j in pairs], 1)
        rms = np.sqrt((edges ** 2).mean(1))
        return 6 * np.sqrt(2) * self.volumes / rms ** 3

    def boundary_faces(self) -> tuple[np.ndarray, np.ndarray]:
        """``(tet, face)`` index arrays of the faces on the boundary of the mesh."""
        return self._boundary

    def barycentric(self, points, tet_ids) -> np.ndarray:
        """Barycentric coordinates of ``points[i]`` in tetrahedron ``tet_ids[i]`` (``(k, 4)``)."""
        c = self.points[self.tets[tet_ids]]
        m = np.transpose(c[:, 1:] - c[:, :1], (0, 2, 1))
        lam = np.linalg.solve(m, (points - c[:, 0])[..., None])[..., 0]
        return np.concatenate([1 - lam.sum(1, keepdims=True), lam], axis=1)

    def centroid_tree(self) -> cKDTree:
        """The kd-tree over the centroids (built once)."""
        if not self._tree:
            self._tree.append(cKDTree(self.centroids))
        return self._tree[0]

    def locate(self, points, max_steps: int = 200, tol: float = 1e-9) -> np.ndarray:
        """The tetrahedron containing each point (−1 outside the mesh): the kd-tree over the
        centroids gives a start, then a walk moves across the face with the most negative barycentric
        coordinate until all are ≥ −tol (A5's "kd-tree plus local search"), vectorised over the
        points.  A walk blocked by the boundary tries the 8 nearest centroids before giving up."""
        pts = np.atleast_2d(np.asarray(points, float))
        k = min(8, self.n_tets)
        _, near = self.centroid_tree().query(pts, k=k)
        near = near.reshape(len(pts), k)
        found = np.full(len(pts), -1, np.int64)
        for start in range(k):
            todo = np.flatnonzero(found < 0)
            if len(todo) == 0:
                break
            cur = near[todo, start].copy()
            alive = np.ones(len(todo), bool)
            for _ in range(max_steps):
                idx = np.flatnonzero(alive)
                if len(idx) == 0:
                    break
                lam = self.barycentric(pts[todo[idx]], cur[idx])
                inside = (lam >= -tol).all(1)
                found[todo[idx[inside]]] = cur[idx[inside]]
                alive[idx[inside]] = False
                out = idx[~inside]
                nxt = self.neighbours[cur[out], np.argmin(lam[~inside], axis=1)]
                alive[out[nxt < 0]] = False
                cur[out[nxt >= 0]] = nxt[nxt >= 0]
        return found

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_tree"] = []
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)


def _grid(scene: Scene, voxel_size):
    lo, hi = scene.bounds
    h = np.broadcast_to(np.asarray(voxel_size, float), (3,)).copy()
    if not (np.isfinite(h).all() and (h > 0).all()):
        raise ValueError(f"voxel_size must be positive, got {voxel_size!r}")
    shape = np.maximum(1, np.round((hi - lo) / h)).astype(int)
    return lo, (hi - lo) / shape, shape


def _inside_voxels(scene: Scene, lo, h, shape) -> np.ndarray:
    """Ray parity at (slightly jittered) voxel centres, one vertical ray per column of voxels."""
    tri = scene.triangle_points
    nx, ny, nz = shape
    jitter = np.array([0.0137, 0.0291]) * h[:2]
    tlo = np.floor((tri[..., :2].min(1) - lo[:2] - jitter) / h[:2] - 0.5).astype(int)
    thi = np.ceil((tri[..., :2].max(1) - lo[:2] - jitter) / h[:2] - 0.5).astype(int)
    tlo = np.clip(tlo, 0, [nx - 1, ny - 1])
    thi = np.clip(thi, 0, [nx - 1, ny - 1])
    cx, cy = thi[:, 0] - tlo[:, 0] + 1, thi[:, 1] - tlo[:, 1] + 1
    count = cx * cy
    ti = np.repeat(np.arange(len(tri)), count)
    local = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    ix = tlo[ti, 0] + local // cy[ti]
    iy = tlo[ti, 1] + local % cy[ti]
    xy = lo[:2] + (np.stack([ix, iy], 1) + 0.5) * h[:2] + jitter
    a, b, c = tri[ti, 0], tri[ti, 1], tri[ti, 2]
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
    ok = np.abs(det) > 1e-14
    det = np.where(ok, det, 1.0)
    u = ((xy[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (xy[:, 1] - a[:, 1])) / det
    v = ((b[:, 0] - a[:, 0]) * (xy[:, 1] - a[:, 1]) - (xy[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])) / det
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1)
    z = a[:, 2] + u * (b[:, 2] - a[:, 2]) + v * (c[:, 2] - a[:, 2])
    ix, iy, z = ix[hit], iy[hit], z[hit]
    layers = np.clip(np.ceil((z - lo[2]) / h[2] - 0.5), 0, nz).astype(int)   # centres below z
    diff = np.zeros((nx, ny, nz + 1), int)
    np.add.at(diff, (ix, iy, np.zeros_like(ix)), 1)
    np.add.at(diff, (ix, iy, layers), -1)
    return np.cumsum(diff, axis=2)[:, :, :nz] % 2 == 1


def _crossed_voxels(scene: Scene, lo, h, shape) -> np.ndarray:
    """Voxels that a mesh triangle crosses (more than touching)."""
    tri = scene.triangle_points
    tlo = np.clip(np.floor((tri.min(1) - lo) / h - 1e-6).astype(int), 0, shape - 1)
    thi = np.clip(np.floor((tri.max(1) - lo) / h + 1e-6).astype(int), 0, shape - 1)
    ext = thi - tlo + 1
    count = ext.prod(1)
    ti = np.repeat(np.arange(len(tri)), count)
    local = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    e = ext[ti]
    ijk = tlo[ti] + np.stack([local // (e[:, 1] * e[:, 2]), (local // e[:, 2]) % e[:, 1], local % e[:, 2]], 1)
    blo = lo + ijk * h
    tol = 1e-9 * scene.scale
    # the box axes first (cheap): triangles lying in a voxel face only touch the voxel
    strict = ((tri.max(1)[ti] > blo + tol) & (tri.min(1)[ti] < blo + h - tol)).all(1)
    ti, ijk, blo = ti[strict], ijk[strict], blo[strict]
    over = triangle_box_overlap(tri[ti], blo, blo + h, tol=tol)
    crossed = np.zeros(tuple(shape), bool)
    crossed[tuple(ijk[over].T)] = True
    return crossed


def voxel_mesh(scene: Scene, voxel_size=1.0) -> TetMesh:
    """The Kuhn tetrahedral mesh of the free voxels of ``scene`` (see the module docstring).

    ``voxel_size`` is a number or three (metres); it is adjusted to divide the workspace box.

    Raises
    ------
    ValueError
        No free voxel (an empty free space) or a non-positive voxel size.

    Examples
    --------
    >>> from formulations.inspection3d.scene import city_scene
    >>> s = city_scene(size=(6, 6, 3), n_buildings=1, n_objects=1, seed=0)
    >>> m = voxel_mesh(s, 1.0)
    >>> m.n_tets, round(float(m.volumes.sum()), 6), round(float(m.quality().min()), 3)
    (612, 102.0, 0.657)
    """
    lo, h, shape = _grid(scene, voxel_size)
    blocked = _inside_voxels(scene, lo, h, shape) | _crossed_voxels(scene, lo, h, shape)
    free = np.argwhere(~blocked)
    if len(free) == 0:
        raise ValueError("the free space is empty: every voxel is inside an obstacle or crossed by the mesh")
    ny1, nz1 = shape[1] + 1, shape[2] + 1

    def vid(ijk):
        return (ijk[..., 0] * ny1 + ijk[..., 1]) * nz1 + ijk[..., 2]

    tets = []
    unit = np.eye(3, dtype=int)
    for perm in itertools.permutations(range(3)):
        c0 = free
        c1 = c0 + unit[perm[0]]
        c2 = c1 + unit[perm[1]]
        c3 = c2 + unit[perm[2]]
        tets.append(np.stack([vid(c0), vid(c1), vid(c2), vid(c3)], 1))
    tets = np.concatenate(tets)
    used, inverse = np.unique(tets, return_inverse=True)
    k = used % nz1
    j = (used // nz1) % ny1
    i = used // (nz1 * ny1)
    points = lo + np.stack([i, j, k], 1) * h
    return TetMesh(points, inverse.reshape(-1, 4))


def tetgen_available() -> bool:
    """Whether the optional ``tetgen`` package is installed."""
    try:
        import tetgen  # noqa: F401
    except ImportError:
        return False
    return True


def tetgen_mesh(scene: Scene, max_volume: float, voxel_size=1.0, min_ratio: float = 1.5,
                min_dihedral: float = 10.0) -> TetMesh:
    """A quality tetrahedral mesh by TetGen (optional ``tetgen`` package, AGPL-3.0) of the free space.

    The boundary of the free space is taken from the boundary faces of :func:`voxel_mesh` at
    ``voxel_size`` (a closed manifold surface that matches the scene's faces where they lie on voxel
    faces, as in :func:`~formulations.inspection3d.scene.city_scene`); TetGen meshes its inside with
    radius-edge ratio ≤ ``min_ratio``, dihedral angles ≥ ``min_dihedral`` degrees (against slivers) and
    volumes ≤ ``max_volume`` (switches ``pq…a…``).  Steiner points
    split the boundary faces but keep them in their planes, so the scene's object triangles stay
    unions of boundary faces.

    Raises
    ------
    ImportError
        ``tetgen`` is not installed (``pip install tetgen``).
    """
    try:
        import tetgen
    except ImportError:
        raise ImportError("tetgen_mesh needs the optional package tetgen (pip install tetgen; AGPL-3.0); "
                          "voxel_mesh needs nothing") from None
    base = voxel_mesh(scene, voxel_size)
    e, f = base.boundary_faces()
    faces = base.tets[e[:, None], FACE_VERTICES[f]]
    used, inverse = np.unique(faces, return_inverse=True)
    gen = tetgen.TetGen(base.points[used], inverse.reshape(-1, 3).astype(np.int32))
    nodes, elems = gen.tetrahedralize(plc=True, quality=True, minratio=float(min_ratio),
                                      mindihedral=float(min_dihedral), maxvolume=float(max_volume), quiet=True)[:2]
    return TetMesh(np.asarray(nodes, float), np.asarray(elems, np.int64)[:, :4])
