"""Regions to visit: disks and convex polygons, convexity, random samples inside a region."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Disk", "is_convex", "sample_region"]


@dataclass(frozen=True)
class Disk:
    """A closed disk region: ``center`` (x, y) and ``radius`` > 0.

    Examples
    --------
    >>> Disk((0, 0), 2).area > 12
    True
    """
    center: tuple
    radius: float

    @property
    def area(self) -> float:
        """π r²."""
        return math.pi * self.radius ** 2

    @property
    def centroid(self) -> np.ndarray:
        """The centre."""
        return np.asarray(self.center, dtype=float)

    def to_shapely(self, resolution: int = 64):
        """A polygon approximating the disk (for drawing only)."""
        from shapely.geometry import Point

        return Point(self.center).buffer(self.radius, resolution)


def is_convex(poly) -> bool:
    return len(poly.interiors) == 0 and poly.convex_hull.area - poly.area <= 1e-9 * max(poly.area, 1.0)


def sample_region(region, resolution: float, interior: bool = True) -> np.ndarray:
    """Sample points of a region: its boundary every ``resolution`` (vertices included) and, with
    ``interior``, the grid of spacing ``resolution`` inside it.

    Raises
    ------
    ValueError
        ``resolution`` is not positive.

    Examples
    --------
    >>> sample_region(Disk((0, 0), 1), 0.5, interior=False).shape
    (13, 2)
    """
    if not resolution > 0:
        raise ValueError(f"resolution must be positive, got {resolution}")
    if isinstance(region, Disk):
        k = max(4, int(math.ceil(2 * math.pi * region.radius / resolution)))
        a = np.linspace(0, 2 * math.pi, k, endpoint=False)
        pts = [region.centroid + region.radius * np.column_stack([np.cos(a), np.sin(a)])]
        if interior:
            r = region.radius
            g = np.arange(-r, r + 1e-12, resolution)
            gx, gy = np.meshgrid(g, g)
            grid = np.column_stack([gx.ravel(), gy.ravel()])
            grid = grid[np.hypot(grid[:, 0], grid[:, 1]) < r] + region.centroid
            pts.append(grid)
        pts = np.vstack(pts)
    else:
        import shapely

        ring = np.asarray(region.exterior.coords)
        out = []
        for a, b in zip(ring[:-1], ring[1:]):
            seg = float(np.hypot(*(b - a)))
            k = max(1, int(math.ceil(seg / resolution)))
            t = np.arange(k) / k
            out.append(a + t[:, None] * (b - a))
        pts = np.vstack(out)
        if interior:
            x0, y0, x1, y1 = region.bounds
            gx, gy = np.meshgrid(np.arange(x0, x1 + 1e-12, resolution), np.arange(y0, y1 + 1e-12, resolution))
            grid = np.column_stack([gx.ravel(), gy.ravel()])
            if len(grid):
                inside = shapely.contains_xy(region, grid[:, 0], grid[:, 1])
                pts = np.vstack([pts, grid[inside]])
    return pts
