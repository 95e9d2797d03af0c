"""Solution type of 3D inspection planning and its plots: :class:`InspectionPath`, :func:`plot_scene`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .scene import Scene

__all__ = ["InspectionPath", "plot_scene"]


def plot_scene(scene: Scene, ax=None, seen=None, covering_points=None, path=None, title: str | None = None):
    """Draw a scene in 3D with matplotlib: obstacles in grey, object triangles green (seen) or red
    (unseen; all orange when ``seen`` is None), ``covering_points`` (a dict ``{object: (k, 3)
    points}``, e.g. the centroids of covering tetrahedra) as dots, ``path`` as a blue polyline.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from formulations.inspection3d.scene import city_scene
    >>> ax = plot_scene(city_scene(size=(6, 6, 3), n_buildings=1, n_objects=1, seed=0))
    >>> ax.get_xlabel()
    'x [m]'
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if ax is None:
        fig = plt.figure(figsize=(7, 6))
        ax = fig.add_subplot(111, projection="3d")
    tri = scene.triangle_points
    is_obj = np.zeros(len(tri), bool)
    is_obj[list(scene.objects)] = True
    normals = scene.normals
    walls = ~is_obj & (np.abs(normals[:, 2]) < 0.9)
    roofs = ~is_obj & ~walls & (tri[:, :, 2].max(1) > scene.bounds[0, 2] + 1e-9)
    ground = ~is_obj & ~walls & ~roofs
    ax.add_collection3d(Poly3DCollection(tri[ground], facecolor="0.9", edgecolor="none", alpha=0.3))
    ax.add_collection3d(Poly3DCollection(tri[walls | roofs], facecolor="0.6", edgecolor="0.4",
                                         linewidth=0.1, alpha=0.35))
    handles = [Patch(facecolor="0.6", alpha=0.5, label="obstacles")]
    obj_tris = tri[list(scene.objects)]
    if seen is None:
        colours = ["tab:orange"] * len(obj_tris)
        handles.append(Patch(facecolor="tab:orange", label="objects"))
    else:
        colours = ["tab:green" if s else "tab:red" for s in seen]
        handles += [Patch(facecolor="tab:green", label="object seen"),
                    Patch(facecolor="tab:red", label="object unseen")]
    ax.add_collection3d(Poly3DCollection(obj_tris, facecolor=colours, edgecolor="k", linewidth=0.8))
    if covering_points:
        cmap = plt.get_cmap("tab10")
        for k, (obj, pts) in enumerate(covering_points.items()):
            pts = np.asarray(pts)
            if len(pts):
                ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=3, color=cmap(k % 10), alpha=0.5)
                handles.append(Line2D([], [], marker="o", linestyle="", color=cmap(k % 10),
                                      label=f"covering space of object {obj}"))
    if path is not None and len(path):
        path = np.asarray(path)
        ax.plot(path[:, 0], path[:, 1], path[:, 2], color="tab:blue", linewidth=1.8)
        ax.scatter(*path[0], color="tab:blue", s=30, marker="s")
        handles.append(Line2D([], [], color="tab:blue", label="inspection path"))
    lo, hi = scene.bounds
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    try:
        ax.set_box_aspect(hi - lo)
    except (AttributeError, TypeError, ValueError):  # pragma: no cover - old matplotlib
        pass
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(handles=handles, loc="upper left", fontsize=7)
    if title:
        ax.set_title(title)
    return ax


@dataclass(eq=False)
class InspectionPath:
    """A closed inspection path on the roadmap.

    Attributes
    ----------
    points : (k, 3) array
        The polyline, first point = last point (one point is a closed path too).
    nodes : (k,) int array or None
        The roadmap nodes of the polyline's points.
    scene : Scene or None
        For plotting.
    visibility_range : float
    seen : bool array or None
        Filled in by :meth:`Inspection3D.verify`: which objects the exact occlusion test sees from
        the path's points.
    """

    points: np.ndarray
    nodes: np.ndarray | None = None
    scene: Scene | None = None
    visibility_range: float = float("nan")
    seen: np.ndarray | None = field(default=None)

    @property
    def length(self) -> float:
        """Polyline length in metres."""
        p = np.asarray(self.points, float)
        return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0

    def plot(self, ax=None, covering_points=None):
        """Draw the scene, the path and the objects coloured seen/unseen (after ``verify``)."""
        if self.scene is None:
            raise ValueError("this path carries no scene to draw")
        n_seen = None if self.seen is None else int(np.sum(self.seen))
        what = "" if n_seen is None else f", {n_seen}/{len(self.scene.objects)} objects seen"
        title = f"Inspection path, length {self.length:.2f} m{what} (ρ = {self.visibility_range:g} m)"
        return plot_scene(self.scene, ax, seen=self.seen, covering_points=covering_points,
                          path=self.points, title=title)
