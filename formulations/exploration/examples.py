"""Generated exploration missions for :func:`solvers.compare` and ``navopt demo``."""

from __future__ import annotations

import numpy as np

from instances.grid_maps import GridMap

from .model import ExplorationMission

__all__ = ["two_rooms_grid", "suite_examples"]


def two_rooms_grid(height: int = 12, width: int = 18, resolution: float = 0.5) -> GridMap:
    """Two rooms joined by a door: a wall down the middle with a 2-cell gap.

    Examples
    --------
    >>> g = two_rooms_grid()
    >>> g.shape, g.free_cells
    ((12, 18), 152)
    """
    occ = np.zeros((height, width), dtype=bool)
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    occ[:, width // 2] = True
    occ[height // 2 - 1: height // 2 + 1, width // 2] = False
    return GridMap(occ, resolution=resolution, name="two-rooms")


def suite_examples(quick: bool) -> list[tuple[str, ExplorationMission]]:
    """One robot and a team of two in :func:`two_rooms_grid` (``quick``: the smaller map only)."""
    sizes = ((12, 18),) if quick else ((12, 18), (20, 30))
    out = []
    for h, w in sizes:
        g = two_rooms_grid(h, w)
        out.append((f"explore-{h}x{w}-m1", ExplorationMission(g, ((2, 2),), sensor_range=3.0)))
        out.append((f"explore-{h}x{w}-m2", ExplorationMission(g, ((2, 2), (h - 3, 2)), sensor_range=3.0,
                                                             replanning_period=3)))
    return out
