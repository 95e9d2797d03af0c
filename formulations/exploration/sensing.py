"""An omnidirectional range sensor on a grid: every cell within range ``ρ`` (in cells) whose line of
sight from the robot's cell crosses no obstacle is observed.

The rays are precomputed once per range as the cells a straight line from the centre of the
robot's cell to the centre of each target cell passes (sampled at a quarter cell), so sensing is a
few vectorised look-ups per step.

References
----------
Faigl, thesis, A9 §IV (a fixed-range distance sensor) and A10 §IV (a laser scanner; we model a
360° field of view), digest §10–§11.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = ["RangeSensor"]


@lru_cache(maxsize=16)
def _rays(radius: float):
    R = int(np.floor(radius))
    dr, dc = np.mgrid[-R:R + 1, -R:R + 1]
    keep = (dr ** 2 + dc ** 2 <= radius ** 2) & ~((dr == 0) & (dc == 0))
    targets = np.stack([dr[keep], dc[keep]], axis=1)
    samples = int(np.ceil(4 * radius)) + 1
    t = np.linspace(0.0, 1.0, samples)[1:-1]
    inter = np.rint(targets[:, None, :] * t[None, :, None]).astype(np.int64)  # (T, S, 2)
    # cells equal to the target are not blockers (the target itself is observed even if occupied)
    same = (inter == targets[:, None, :]).all(axis=2)
    inter[same] = 0  # the robot's own cell: free, never blocks
    return targets, inter


class RangeSensor:
    """Cells visible within ``radius`` cells by line of sight.

    Examples
    --------
    >>> occ = np.zeros((5, 5), dtype=bool); occ[2, 3] = True
    >>> seen = RangeSensor(2.0).observe(occ, (2, 1))
    >>> bool(seen[2, 3]), bool(seen[2, 4])     # the wall cell is seen, the cell behind it is not
    (True, False)
    """

    def __init__(self, radius: float):
        if not (np.isfinite(radius) and radius > 0):
            raise ValueError(f"sensor_range must be a positive number of cells, got {radius!r}")
        self.radius = float(radius)
        self.targets, self.intermediate = _rays(self.radius)

    def observe(self, occupied: np.ndarray, cell) -> np.ndarray:
        """Boolean mask of the cells seen from ``cell`` (row, col) in the true map ``occupied``."""
        H, W = occupied.shape
        r, c = int(cell[0]), int(cell[1])
        tr = self.targets[:, 0] + r
        tc = self.targets[:, 1] + c
        inside = (tr >= 0) & (tr < H) & (tc >= 0) & (tc < W)
        ir = self.intermediate[:, :, 0] + r
        ic = self.intermediate[:, :, 1] + c
        iin = (ir >= 0) & (ir < H) & (ic >= 0) & (ic < W)
        blocked = np.where(iin, occupied[np.clip(ir, 0, H - 1), np.clip(ic, 0, W - 1)], True).any(axis=1)
        vis = inside & ~blocked
        seen = np.zeros((H, W), dtype=bool)
        seen[tr[vis], tc[vis]] = True
        seen[r, c] = True
        return seen
