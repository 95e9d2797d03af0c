"""Generated instances of the 3D inspection family and mesh files as scenes."""

from __future__ import annotations

import numpy as np

from instances.meshes import read_mesh, write_mesh

from .model import Inspection3D
from .scene import Scene, city_scene

__all__ = ["suite_examples", "city_inspection", "scene_from_mesh_file", "scene_to_mesh_file"]


def scene_from_mesh_file(path, objects=(), bounds=None) -> Scene:
    """A validated :class:`Scene` from a mesh file (OBJ: objects from the ``g object`` groups and
    bounds from the ``# bounds`` comment; other formats through ``trimesh`` with ``objects`` given).

    Examples
    --------
    >>> import tempfile, os
    >>> s = city_scene(size=(6, 6, 3), n_buildings=1, n_objects=2, seed=0)
    >>> p = scene_to_mesh_file(s, os.path.join(tempfile.mkdtemp(), "city.obj"))
    >>> t = scene_from_mesh_file(p)
    >>> t.objects == s.objects, bool(np.array_equal(t.vertices, s.vertices))
    (True, True)
    """
    data = read_mesh(path, objects)
    b = data.bounds if bounds is None else np.asarray(bounds, float)
    return Scene(data.vertices, data.triangles, tuple(data.objects), b)


def scene_to_mesh_file(scene: Scene, path):
    """Write a scene to a mesh file (OBJ keeps objects and bounds)."""
    return write_mesh(path, scene.vertices, scene.triangles, scene.objects, scene.bounds)


def city_inspection(size=(12, 12, 4), n_buildings: int = 5, n_objects: int = 6, seed: int = 0,
                    visibility_range: float = 3.0, voxel_size=0.5, covering_samples: int | None = 8,
                    start=None) -> Inspection3D:
    """An :class:`Inspection3D` on :func:`~formulations.inspection3d.scene.city_scene`.

    Examples
    --------
    >>> p = city_inspection(size=(8, 8, 3), n_buildings=2, n_objects=3)
    >>> p.visibility_range, len(p.scene.objects)
    (3.0, 3)
    """
    scene = city_scene(size=size, n_buildings=n_buildings, n_objects=n_objects, seed=seed)
    return Inspection3D(scene, visibility_range, start=start, voxel_size=voxel_size,
                        covering_samples=covering_samples)


def suite_examples(quick: bool) -> list[tuple[str, object]]:
    """Seeded generated instances for :func:`solvers.compare` and ``navopt demo`` (``quick``: one
    small scene)."""
    out = [("inspection3d-8x8", city_inspection(size=(8, 8, 3), n_buildings=2, n_objects=3, seed=0))]
    if not quick:
        out.append(("inspection3d-12x12", city_inspection(size=(12, 12, 4), n_buildings=5, n_objects=6, seed=1)))
    return out
