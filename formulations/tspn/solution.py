"""The solution type of the TSP with neighbourhoods: the region order and the visiting points."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..common.regions import Disk


@dataclass
class TSPNTour:
    """A TSPN solution.

    Attributes
    ----------
    order : tuple of int
        Region indices in visiting order.
    points : numpy.ndarray, shape (n, 2)
        ``points[i]`` is the visiting point of region ``i``.
    start : numpy.ndarray or None
        The start point the closed path leaves from and returns to.
    """
    order: tuple
    points: np.ndarray
    start: np.ndarray | None = None
    regions: tuple = field(default=(), repr=False)
    polyline: np.ndarray | None = field(default=None, repr=False)
    map: object = field(default=None, repr=False)

    @property
    def path(self) -> np.ndarray:
        """The closed polyline: start (if any), the visiting points in order, back to the first
        (in a map: the shortest paths among obstacles between them)."""
        if self.polyline is not None:
            return np.asarray(self.polyline, dtype=float)
        pts = [self.points[i] for i in self.order]
        if self.start is not None:
            pts = [self.start] + pts
        pts = np.asarray(pts, dtype=float).reshape(-1, 2)
        return np.vstack([pts, pts[:1]]) if len(pts) else pts

    @property
    def length(self) -> float:
        """Length of :attr:`path`."""
        p = self.path
        return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0

    def plot(self, ax=None, title: str | None = None):
        """Draw the regions, the path and the visiting points; returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(5, 5))
        if self.map is not None:
            self.map.plot(ax=ax)
        for i, reg in enumerate(self.regions):
            geom = reg.to_shapely() if isinstance(reg, Disk) else reg
            xs, ys = geom.exterior.xy
            ax.fill(xs, ys, alpha=0.25, color="tab:orange", lw=0.8, ec="tab:orange",
                    label="neighbourhoods" if i == 0 else None)
        p = self.path
        ax.plot(p[:, 0], p[:, 1], "-", color="tab:blue", lw=1.2, label="tour")
        ax.plot(self.points[:, 0], self.points[:, 1], ".", color="tab:blue", ms=5, label="visiting points")
        if self.start is not None:
            ax.plot(*self.start, "k^", ms=7, label="start")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.legend(fontsize=8, loc="best", framealpha=0.85)
        ax.set_title(title or f"TSP with neighbourhoods: length {self.length:.4g} m", fontsize=9 if title else None)
        return ax
