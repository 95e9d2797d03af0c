r"""Triangle-mesh scenes for 3D inspection planning (thesis A5): :class:`Scene` and :func:`city_scene`.

A scene is a workspace box ``W = [lo, hi]`` with obstacles given as a triangle mesh
``T = (V_W, T_W)`` whose normals (right-hand rule on the vertex order) point into the free space
``W_f``, and a set ``M ⊆ T_W`` of object triangles to inspect.  Large objects are tessellated into
small triangles (:func:`tessellate`).

References
----------
J. Faigl, P. Váňa, M. Saska, T. Báča, V. Spurný, "On solution of the multi-goal inspection problem
in 3D" / "Covering spaces for 3D multi-goal inspection planning", ICRA 2013 (thesis paper A5) §II
(digest_003.md §6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Scene", "city_scene", "tessellate", "triangle_normals", "face_grid"]


def triangle_normals(points: np.ndarray) -> np.ndarray:
    """Unit normals of triangles given as a ``(k, 3, 3)`` array (right-hand rule on the vertex order).

    Examples
    --------
    >>> triangle_normals(np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], float)).tolist()
    [[0.0, 0.0, 1.0]]
    """
    n = np.cross(points[:, 1] - points[:, 0], points[:, 2] - points[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.where(length > 0, length, 1.0)


@dataclass(frozen=True, eq=False)
class Scene:
    r"""Obstacles as a triangle mesh in a workspace box, with object triangles to inspect.

    Parameters
    ----------
    vertices : (V, 3) array of float
        Mesh vertices in metres.
    triangles : (T, 3) array of int
        Vertex indices; the normal by the right-hand rule points into the free space.
    objects : sequence of int
        Indices of the triangles to inspect (``M ⊆ T_W``), distinct.
    bounds : (2, 3) array, optional
        The workspace box ``[lo, hi]`` (default: the vertices' bounding box, with the top raised so
        that the box has volume).

    Raises
    ------
    TypeError
        A field that is not array-like of numbers.
    ValueError
        Wrong shapes; NaN or infinite coordinates; a vertex index out of range; a degenerate
        (zero-area) or repeated triangle; a non-manifold edge (shared by more than two triangles);
        an object index that is not a triangle of the mesh or repeated; no objects; a box without
        volume or vertices outside it.

    Examples
    --------
    >>> s = city_scene(size=(6, 6, 3), n_buildings=1, n_objects=2, seed=0)
    >>> s.n_triangles > 50, len(s.objects)
    (True, 2)
    >>> Scene(np.zeros((3, 3)), np.array([[0, 1, 2]]), objects=[0])
    Traceback (most recent call last):
    ...
    ValueError: triangles: triangle 0 is degenerate (area 0 m²)

    References
    ----------
    A5 §II (the mesh ``T``, normals into free space, objects ``M ⊆ T_W``), digest_003.md §6.
    """

    vertices: np.ndarray
    triangles: np.ndarray
    objects: tuple
    bounds: np.ndarray | None = None

    def __post_init__(self) -> None:
        try:
            v = np.array(self.vertices, dtype=float)
            t = np.array(self.triangles)
        except (TypeError, ValueError):
            raise TypeError("vertices and triangles must be numeric arrays") from None
        if v.ndim != 2 or v.shape[1] != 3 or len(v) == 0:
            raise ValueError(f"vertices must be a (V, 3) array, got shape {v.shape}")
        if not np.isfinite(v).all():
            raise ValueError("vertices: a coordinate is NaN or infinite")
        if t.ndim != 2 or t.shape[1] != 3 or len(t) == 0:
            raise ValueError(f"triangles must be a (T, 3) array of vertex indices, got shape {t.shape}")
        if not np.issubdtype(t.dtype, np.integer):
            if not np.issubdtype(t.dtype, np.number) or not np.all(t == np.round(t)):
                raise TypeError("triangles must hold integer vertex indices")
        t = t.astype(np.int64)
        if t.min() < 0 or t.max() >= len(v):
            bad = int(np.flatnonzero((t < 0).any(1) | (t >= len(v)).any(1))[0])
            raise ValueError(f"triangles: triangle {bad} = {t[bad].tolist()} has a vertex index outside 0..{len(v) - 1}")
        scale = max(1.0, float(np.ptp(v, axis=0).max()))
        area = 0.5 * np.linalg.norm(np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]), axis=1)
        if (area <= 1e-12 * scale ** 2).any():
            bad = int(np.flatnonzero(area <= 1e-12 * scale ** 2)[0])
            raise ValueError(f"triangles: triangle {bad} is degenerate (area {area[bad]:.3g} m²)")
        key = np.sort(t, axis=1)
        _, first, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
        if (counts > 1).any():
            raise ValueError(f"triangles: triangle {int(first[counts > 1][0])} is repeated")
        edges = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
        uniq, counts = np.unique(edges, axis=0, return_counts=True)
        if (counts > 2).any():
            e = uniq[counts > 2][0]
            raise ValueError(f"triangles: the mesh is non-manifold: edge {e.tolist()} is shared by "
                             f"{int(counts[counts > 2][0])} triangles")
        try:
            obj = np.array(list(self.objects), dtype=float).ravel()
        except (TypeError, ValueError):
            raise TypeError(f"objects must be a sequence of triangle indices, got {self.objects!r}") from None
        if len(obj) == 0:
            raise ValueError("objects: at least one object triangle is needed")
        if not np.all(obj == np.round(obj)) or obj.min() < 0 or obj.max() >= len(t):
            bad = obj[(obj != np.round(obj)) | (obj < 0) | (obj >= len(t))][0]
            raise ValueError(f"objects: {bad:g} is not a face of the mesh (triangle indices 0..{len(t) - 1})")
        if len(np.unique(obj)) != len(obj):
            raise ValueError("objects: an object triangle is listed twice")
        if self.bounds is None:
            lo, hi = v.min(0), v.max(0)
            hi = np.where(hi - lo > 0, hi, lo + scale)
            b = np.stack([lo, hi])
        else:
            b = np.array(self.bounds, dtype=float)
            if b.shape != (2, 3) or not np.isfinite(b).all():
                raise ValueError(f"bounds must be a finite (2, 3) array [lo, hi], got {self.bounds!r}")
        if not (b[1] > b[0]).all():
            raise ValueError(f"bounds: the workspace box {b.tolist()} has no volume (empty free space)")
        tol = 1e-9 * scale
        if (v < b[0] - tol).any() or (v > b[1] + tol).any():
            raise ValueError("bounds: a vertex of the mesh lies outside the workspace box")
        v.setflags(write=False)
        t.setflags(write=False)
        b.setflags(write=False)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "triangles", t)
        object.__setattr__(self, "objects", tuple(int(i) for i in obj))
        object.__setattr__(self, "bounds", b)

    # ---- derived data ------------------------------------------------------------------------
    @property
    def n_triangles(self) -> int:
        """Number of mesh triangles ``|T_W|``."""
        return len(self.triangles)

    @property
    def triangle_points(self) -> np.ndarray:
        """The triangles as a ``(T, 3, 3)`` array of corner coordinates."""
        return self.vertices[self.triangles]

    @property
    def object_points(self) -> np.ndarray:
        """The object triangles as an ``(o, 3, 3)`` array."""
        return self.vertices[self.triangles[list(self.objects)]]

    @property
    def normals(self) -> np.ndarray:
        """Unit normals of all triangles (into the free space)."""
        return triangle_normals(self.triangle_points)

    @property
    def scale(self) -> float:
        """The longest side of the workspace box (for tolerances)."""
        return float(np.max(self.bounds[1] - self.bounds[0]))

    def with_objects(self, objects) -> "Scene":
        """The same mesh with other object triangles."""
        return Scene(self.vertices, self.triangles, tuple(objects), self.bounds)

    def to_dict(self) -> dict:
        """Plain JSON data."""
        return {"vertices": self.vertices.tolist(), "triangles": self.triangles.tolist(),
                "objects": list(self.objects), "bounds": self.bounds.tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> "Scene":
        """Inverse of :meth:`to_dict`."""
        return cls(np.array(data["vertices"], float), np.array(data["triangles"], int),
                   tuple(data["objects"]), np.array(data["bounds"], float))


def tessellate(vertices, triangles, index: int, max_edge: float):
    """Split triangle ``index`` into ``k²`` similar triangles with edges ≤ ``max_edge``.

    Returns ``(vertices, triangles, new_indices)``: the mesh with the triangle replaced (new vertices
    appended; shared edges with neighbours get new vertices too, so the caller tessellates the
    neighbours alike or keeps objects away from them) and the indices of its pieces.

    Examples
    --------
    >>> v, t, new = tessellate(np.eye(3), np.array([[0, 1, 2]]), 0, 0.8)
    >>> len(t), new.tolist()
    (4, [0, 1, 2, 3])
    """
    v = np.asarray(vertices, float)
    t = np.asarray(triangles, np.int64)
    a, b, c = v[t[index]]
    longest = max(np.linalg.norm(b - a), np.linalg.norm(c - b), np.linalg.norm(a - c))
    k = max(1, int(np.ceil(longest / max_edge)))
    ij = [(i, j) for i in range(k + 1) for j in range(k + 1 - i)]
    ids = {p: n for n, p in enumerate(ij)}
    pts = np.array([a + (b - a) * i / k + (c - a) * j / k for i, j in ij])
    tris = []
    for i in range(k):
        for j in range(k - i):
            tris.append((ids[i, j], ids[i + 1, j], ids[i, j + 1]))
            if i + j < k - 1:
                tris.append((ids[i + 1, j], ids[i + 1, j + 1], ids[i, j + 1]))
    tris = np.array(tris) + len(v)
    keep = np.delete(t, index, axis=0)
    new_t = np.concatenate([keep[:index], tris, keep[index:]])
    return np.concatenate([v, pts]), new_t, np.arange(index, index + len(tris))


def face_grid(axis: int, coord: float, u_range, v_range, outward: int) -> np.ndarray:
    """Unit squares of an axis-aligned rectangle, each split into two triangles along the diagonal
    from its (low, low) corner to its (high, high) corner (the Kuhn diagonal, so the triangles are
    unions of faces of :func:`~formulations.inspection3d.tetra.voxel_mesh` tetrahedra), oriented so
    that the normal points to ``outward`` (+1 or -1) along ``axis``.  Returns ``(k, 3, 3)`` corners.

    Examples
    --------
    >>> face_grid(2, 0.0, (0, 1), (0, 1), +1).shape
    (2, 3, 3)
    """
    u_ax, v_ax = [a for a in range(3) if a != axis]
    us, vs = np.arange(u_range[0], u_range[1]), np.arange(v_range[0], v_range[1])
    uu, vv = [g.ravel().astype(float) for g in np.meshgrid(us, vs, indexing="ij")]

    def corner(du, dv):
        p = np.zeros((len(uu), 3))
        p[:, axis] = coord
        p[:, u_ax] = uu + du
        p[:, v_ax] = vv + dv
        return p

    p00, p10, p11, p01 = corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)
    tri = np.concatenate([np.stack([p00, p10, p11], 1), np.stack([p00, p11, p01], 1)])
    sign = np.sign(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])[:, axis])
    flip = sign != outward
    tri[flip] = tri[flip][:, [0, 2, 1]]
    return tri


def city_scene(size=(24, 24, 6), n_buildings: int = 10, n_objects: int = 10, seed: int = 0,
               max_footprint: int = 5, max_height: int | None = None, cell: float = 1.0,
               street: int = 1) -> Scene:
    r"""A seeded city-like scene: box buildings on a ground plane, unit-square tessellation.

    Buildings are axis-aligned boxes with integer footprints and heights (in units of ``cell``
    metres), at least ``street`` cells apart and from the border.  The mesh is the ground (without
    the footprints) plus every building's walls and roof, all split into unit squares of two
    triangles (:func:`face_grid`), so the mesh is manifold with normals into the free space.  The
    object triangles are ``n_objects`` wall or roof triangles drawn at random.  The workspace box is
    ``[0, size]·cell``.

    Parameters
    ----------
    size : (nx, ny, nz)
        The workspace in cells; buildings are at most ``nz - 1`` cells high (room to fly over them).
    n_buildings, n_objects, seed : int
        Buildings placed (fewer if they do not fit), objects drawn, random seed.
    max_footprint, max_height : int
        Largest footprint side and height in cells.
    cell : float
        Metres per cell.

    Examples
    --------
    >>> s = city_scene(seed=1)
    >>> s.n_triangles, len(s.objects)
    (1756, 10)

    References
    ----------
    A5 §IV (the city-like scenes of 1,280 and 2,444 triangles; ours is an analogue: the thesis does
    not publish its scenes).
    """
    nx, ny, nz = (int(x) for x in size)
    if min(nx, ny) < 2 * street + 1 or nz < 2:
        raise ValueError(f"size = {size!r} leaves no room for a building")
    if n_objects < 1:
        raise ValueError(f"n_objects must be >= 1, got {n_objects!r}")
    rng = np.random.default_rng(seed)
    max_height = nz - 1 if max_height is None else min(int(max_height), nz - 1)
    occupied = np.zeros((nx, ny), bool)
    boxes = []
    for _ in range(50 * n_buildings):
        if len(boxes) == n_buildings:
            break
        w, d = rng.integers(1, max_footprint + 1, size=2)
        x0 = rng.integers(street, max(street + 1, nx - street - w + 1))
        y0 = rng.integers(street, max(street + 1, ny - street - d + 1))
        if x0 + w > nx - street or y0 + d > ny - street:
            continue
        if occupied[max(0, x0 - street):x0 + w + street, max(0, y0 - street):y0 + d + street].any():
            continue
        occupied[x0:x0 + w, y0:y0 + d] = True
        boxes.append((x0, y0, w, d, int(rng.integers(1, max_height + 1))))
    parts, kinds = [], []
    gx, gy = np.nonzero(~occupied)
    ground = np.concatenate([face_grid(2, 0.0, (x, x + 1), (y, y + 1), +1) for x, y in zip(gx, gy)])
    parts.append(ground)
    kinds.append(np.zeros(len(ground), int))
    for x0, y0, w, d, h in boxes:
        faces = [face_grid(0, x0, (y0, y0 + d), (0, h), -1), face_grid(0, x0 + w, (y0, y0 + d), (0, h), +1),
                 face_grid(1, y0, (x0, x0 + w), (0, h), -1), face_grid(1, y0 + d, (x0, x0 + w), (0, h), +1)]
        walls = np.concatenate(faces)
        roof = face_grid(2, h, (x0, x0 + w), (y0, y0 + d), +1)
        parts += [walls, roof]
        kinds += [np.ones(len(walls), int), np.full(len(roof), 2)]
    tri = np.concatenate(parts) * cell
    kind = np.concatenate(kinds)
    verts, inverse = np.unique(np.round(tri.reshape(-1, 3), 9), axis=0, return_inverse=True)
    triangles = inverse.reshape(-1, 3)
    candidates = np.flatnonzero(kind > 0)
    if len(candidates) < n_objects:
        raise ValueError(f"n_objects = {n_objects} exceeds the {len(candidates)} building triangles")
    objects = np.sort(rng.choice(candidates, size=n_objects, replace=False))
    bounds = np.array([[0.0, 0.0, 0.0], [nx * cell, ny * cell, nz * cell]])
    return Scene(verts, triangles, tuple(int(i) for i in objects), bounds)
