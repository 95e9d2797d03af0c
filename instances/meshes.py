"""Triangle meshes in files: Wavefront OBJ read and written by our own code; STL, PLY and the other
formats of ``trimesh`` (an optional extra) read through it.

Object triangles (the faces to inspect, thesis A5) are stored in OBJ as the faces of groups whose
name starts with ``object`` (``g object``); the workspace box, when given, as a comment line
``# bounds lo_x lo_y lo_z hi_x hi_y hi_z``.  Polygons with more than three vertices are split into
a fan of triangles.  Plain data comes back (:class:`MeshData`); ``formulations.inspection3d`` turns
it into a validated ``Scene``.

References
----------
Wavefront Technologies, "Object Files (.obj)", Advanced Visualizer manual, Appendix B.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import ParseError

__all__ = ["MeshData", "read_obj", "write_obj", "read_mesh", "write_mesh"]


@dataclass
class MeshData:
    """A triangle mesh as plain arrays: ``vertices`` (V, 3), ``triangles`` (T, 3) int, the indices of
    the object triangles, and the workspace box ``bounds`` ((2, 3) or None)."""
    vertices: np.ndarray
    triangles: np.ndarray
    objects: list = field(default_factory=list)
    bounds: np.ndarray | None = None


def _index(token: str, n_vertices: int, path, line_no: int) -> int:
    text = token.split("/")[0]
    try:
        i = int(text)
    except ValueError:
        raise ParseError(path, line_no, f"face vertex {token!r} is not an integer index") from None
    j = i - 1 if i > 0 else n_vertices + i
    if i == 0 or not 0 <= j < n_vertices:
        raise ParseError(path, line_no, f"face vertex index {i} refers to no vertex (have {n_vertices})")
    return j


def read_obj(path) -> MeshData:
    """Read a Wavefront OBJ file (``v`` and ``f`` records; groups ``g object…`` mark object faces).

    Raises
    ------
    ParseError
        A malformed record (the message names the file and line); no faces.

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "t.obj")
    >>> _ = open(p, "w").write("v 0 0 0\\nv 1 0 0\\nv 0 1 0\\nv 1 1 0\\ng object\\nf 1 2 4 3\\n")
    >>> m = read_obj(p)
    >>> m.triangles.tolist(), m.objects
    ([[0, 1, 3], [0, 3, 2]], [0, 1])
    """
    verts, tris, objects, bounds = [], [], [], None
    in_object = False
    with open(path, encoding="utf-8") as fh:
        for line_no, raw in enumerate(fh, 1):
            line = raw.strip()
            if line.startswith("# bounds"):
                try:
                    b = np.array([float(x) for x in line.split()[2:]])
                except ValueError:
                    raise ParseError(path, line_no, "bounds must be six numbers") from None
                if b.shape != (6,):
                    raise ParseError(path, line_no, "bounds must be six numbers")
                bounds = b.reshape(2, 3)
                continue
            if not line or line.startswith("#"):
                continue
            key, *rest = line.split()
            if key == "v":
                try:
                    xyz = [float(x) for x in rest[:3]]
                except ValueError:
                    raise ParseError(path, line_no, f"vertex {rest!r} has a non-numeric coordinate") from None
                if len(xyz) != 3:
                    raise ParseError(path, line_no, "a vertex needs three coordinates")
                verts.append(xyz)
            elif key == "f":
                if len(rest) < 3:
                    raise ParseError(path, line_no, "a face needs at least three vertices")
                ids = [_index(tok, len(verts), path, line_no) for tok in rest]
                for k in range(1, len(ids) - 1):
                    if in_object:
                        objects.append(len(tris))
                    tris.append([ids[0], ids[k], ids[k + 1]])
            elif key in ("g", "o"):
                in_object = bool(rest) and rest[0].lower().startswith("object")
    if not tris:
        raise ParseError(path, None, "the file holds no faces")
    return MeshData(np.array(verts, float), np.array(tris, np.int64), objects, bounds)


def write_obj(path, vertices, triangles, objects=(), bounds=None) -> Path:
    """Write a triangle mesh as Wavefront OBJ (object faces in group ``object``); returns the path.

    Examples
    --------
    >>> import tempfile, os
    >>> p = write_obj(os.path.join(tempfile.mkdtemp(), "t.obj"), np.eye(3), [[0, 1, 2]], [0], [[0, 0, 0], [1, 1, 1]])
    >>> m = read_obj(p)
    >>> m.objects, m.bounds.tolist()
    ([0], [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    """
    path = Path(path)
    v = np.asarray(vertices, float)
    t = np.asarray(triangles, np.int64)
    is_obj = np.zeros(len(t), bool)
    is_obj[list(objects)] = True
    lines = ["# navopt triangle mesh"]
    if bounds is not None:
        lines.append("# bounds " + " ".join(repr(float(x)) for x in np.asarray(bounds, float).ravel()))
    lines += [f"v {x!r} {y!r} {z!r}" for x, y, z in v.tolist()]
    current = None
    for i, (a, b, c) in enumerate(t.tolist()):
        group = "object" if is_obj[i] else "scene"
        if group != current:
            lines.append(f"g {group}")
            current = group
        lines.append(f"f {a + 1} {b + 1} {c + 1}")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def read_mesh(path, objects=()) -> MeshData:
    """Read a triangle mesh: OBJ by :func:`read_obj`; STL, PLY, OFF, GLB … through ``trimesh`` (the
    optional extra ``navopt[mesh]``), with ``objects`` the indices of the faces to inspect.

    Raises
    ------
    ImportError
        A format other than OBJ without ``trimesh`` installed.
    """
    path = Path(path)
    if path.suffix.lower() == ".obj":
        data = read_obj(path)
        if objects:
            data.objects = list(objects)
        return data
    try:
        import trimesh
    except ImportError:
        raise ImportError(f"reading {path.suffix} files needs the optional package trimesh "
                          f"(pip install trimesh); OBJ files are read without it") from None
    mesh = trimesh.load_mesh(str(path), process=False)
    return MeshData(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64), list(objects), None)


def write_mesh(path, vertices, triangles, objects=(), bounds=None) -> Path:
    """Write a triangle mesh: OBJ by :func:`write_obj` (keeps objects and bounds); STL, PLY … through
    ``trimesh`` (geometry only)."""
    path = Path(path)
    if path.suffix.lower() == ".obj":
        return write_obj(path, vertices, triangles, objects, bounds)
    try:
        import trimesh
    except ImportError:
        raise ImportError(f"writing {path.suffix} files needs the optional package trimesh "
                          f"(pip install trimesh); OBJ files are written without it") from None
    trimesh.Trimesh(np.asarray(vertices, float), np.asarray(triangles), process=False).export(str(path))
    return path
