"""The solution types of the watchman route problem: the route with its coverage, and the witness lower bound."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
import shapely.affinity

from ..common.polylines import polyline_length, samples_along
from ..geometry.mesh import covered_region
from ..geometry.polygon_map import PolygonMap
from ..som.wrp_coverage import default_spacing


@dataclass
class WatchmanTour:
    """A watchman route: a closed polyline in the free space.

    Attributes
    ----------
    polyline : ndarray, shape (k, 2)
        The route; first and last points coincide (a single point is the degenerate closed route
        of a robot that sees everything from where it stands).
    map : PolygonMap
    visibility_range : float
        The sensing range ``d`` the route was planned for (used to draw its covered area).
    nodes : ndarray, optional
        Points to draw on the route (sensing locations of ``"decoupled"``, SOM ring nodes, ...).
    coverage : shapely geometry, optional
        The covered area measured by :meth:`WatchmanRoute.verify` (filled in by it).
    """
    polyline: np.ndarray
    map: PolygonMap | None = field(default=None, repr=False)
    visibility_range: float = math.inf
    nodes: np.ndarray | None = field(default=None, repr=False)
    coverage: Any = field(default=None, repr=False)

    @property
    def length(self) -> float:
        """Euclidean length of the polyline."""
        return polyline_length(self.polyline)

    def plot(self, ax=None, coverage: bool = True, *, color="C0"):
        """Draw the map, the covered area (translucent, when ``coverage``) and the route; returns
        the axes."""
        import matplotlib.pyplot as plt

        if self.map is not None:
            ax = self.map.plot(ax)
        elif ax is None:
            _, ax = plt.subplots(figsize=(5, 5))
            ax.set_aspect("equal")
        if coverage and self.map is not None:
            cov = self.coverage
            if cov is None:

                spacing = default_spacing(self.map, self.visibility_range)
                cov = covered_region(self.map, samples_along(self.polyline, spacing), self.visibility_range)
            from matplotlib.patches import Patch

            uncovered = shapely.difference(self.map.free_space, cov)
            _fill(ax, cov, color="C2", alpha=0.3, zorder=1.5)
            _fill(ax, uncovered, color="C3", alpha=0.55, zorder=1.6, hatch="//")
            share = float(uncovered.area / max(self.map.free_space.area, 1e-12))
            extra = [Patch(color="C2", alpha=0.3, label="covered"),
                     Patch(color="C3", alpha=0.55, hatch="//", label=f"uncovered ({share:.1%} of free space)")]
        else:
            extra = []
        p = np.asarray(self.polyline)
        ax.plot(p[:, 0], p[:, 1], "-" if len(p) > 1 else "o", color=color, lw=1.5, zorder=3, label="route")
        if self.nodes is not None and len(self.nodes):
            ax.plot(self.nodes[:, 0], self.nodes[:, 1], ".", color="C3", ms=3, zorder=4, label="ring nodes")
        d = "∞" if not math.isfinite(self.visibility_range) else f"{self.visibility_range:g} m"
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        handles = ax.get_legend_handles_labels()[0] + extra
        ax.legend(handles=handles, fontsize=8, loc="upper right", framealpha=0.85)
        ax.set_title(f"watchman route, d = {d}: length {self.length:.4g} m")
        return ax


def _fill(ax, geom, **kw) -> None:
    """Fill a shapely (multi)polygon with its holes left open."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    for g in getattr(geom, "geoms", [geom]):
        if g.is_empty or g.geom_type != "Polygon" or g.area <= 0:
            continue
        g = shapely.geometry.polygon.orient(g, 1.0)
        rings = [np.asarray(g.exterior.coords)] + [np.asarray(r.coords) for r in g.interiors]
        path = Path.make_compound_path(*[Path(r, closed=True) for r in rings])
        ax.add_patch(PathPatch(path, lw=0, **kw))


@dataclass
class WatchmanBound:
    """A proven lower bound on the d-WRP optimum (see :meth:`WatchmanRoute.lower_bound`).

    Attributes
    ----------
    value : float
        Every feasible route is at least this long.
    status : str
        Status of the exact TSPN behind it (``"OPTIMAL"``: the witness TSPN was solved exactly;
        ``"FEASIBLE"``: its time limit stopped it and ``value`` is its proven bound).
    witnesses : ndarray, shape (k, 2)
    regions : tuple of shapely.Polygon
        The (enlarged) convex hulls of the witnesses' d-visibility regions.
    message : str
    """
    value: float
    status: str
    witnesses: np.ndarray
    regions: tuple = field(repr=False)
    message: str = ""

    def plot(self, ax=None, map: PolygonMap | None = None):
        """Draw the witness points and their hulls (over ``map`` when given); returns the axes."""
        import matplotlib.pyplot as plt

        if map is not None:
            ax = map.plot(ax)
        elif ax is None:
            _, ax = plt.subplots(figsize=(5, 5))
        for g in self.regions:
            x, y = g.exterior.xy
            ax.fill(x, y, color="C1", alpha=0.25, lw=0.8, ec="C1", zorder=2)
        if len(self.witnesses):
            ax.plot(self.witnesses[:, 0], self.witnesses[:, 1], "x", color="C1", ms=5, zorder=4)
        ax.set_aspect("equal")
        ax.set_title(f"lower bound {self.value:.2f} from {len(self.regions)} witnesses")
        return ax
