"""The solution and certificate types of landmark selection: the schedule, the coverage gap."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..geometry.windows import path_points

TRACKING_MODES = ("length", "interval")


# ====================================================================== solution and certificate
@dataclass(frozen=True, eq=False)
class LandmarkSchedule:
    """The landmarks tracked over each primitive interval, with its cost.

    Attributes
    ----------
    endpoints : numpy.ndarray, shape (P + 1,)
        Sorted window endpoints ``x_0 = 0 < ... < x_P = L`` (distance from the origin).
    tracked : numpy.ndarray of int, shape (P, k)
        ``tracked[r]`` are the indices (into ``landmark_names``) of the landmarks tracked over
        ``[x_r, x_{r+1}]``; a landmark keeps its column while it is tracked.
    landmark_names : tuple
        Landmark labels.
    total_cost, detection_cost, tracking_cost : float
        Filled in by the model that built the schedule (``verify`` recomputes them).
    path, landmark_positions, obstacles : optional
        Scene geometry, for :meth:`plot`.
    """
    endpoints: np.ndarray
    tracked: np.ndarray
    landmark_names: tuple
    total_cost: float = math.nan
    detection_cost: float = math.nan
    tracking_cost: float = math.nan
    path: np.ndarray | None = field(default=None, repr=False)
    landmark_positions: np.ndarray | None = field(default=None, repr=False)
    obstacles: tuple = field(default=(), repr=False)

    @property
    def k(self) -> int:
        """Landmarks tracked at every point."""
        return int(self.tracked.shape[1])

    def rows(self) -> list[tuple[int, int, tuple]]:
        """``(from endpoint, to endpoint, landmark labels)`` per primitive interval (Fig. 8)."""
        names = self.landmark_names
        return [(r, r + 1, tuple(names[j] for j in row)) for r, row in enumerate(self.tracked.tolist())]

    def table(self) -> str:
        """The schedule as the paper's Fig. 8 table.

        Examples
        --------
        >>> s = LandmarkSchedule(np.array([0., 1., 2.]), np.array([[0, 1], [0, 2]]), ("L1", "L2", "L7"))
        >>> print(s.table())
        From      To        Track
        endpoint  endpoint  Landmarks
        0         1         (L1 L2)
        1         2         (L1 L7)
        """
        lines = ["From      To        Track", "endpoint  endpoint  Landmarks"]
        for a, b, lms in self.rows():
            lines.append(f"{a:<10d}{b:<10d}({' '.join(map(str, lms))})")
        return "\n".join(lines)

    def __str__(self) -> str:
        return (self.table() + f"\ncost {self.total_cost:.6g} = detection {self.detection_cost:.6g}"
                f" + tracking {self.tracking_cost:.6g}")

    def plot(self, ax=None, title: str | None = None):
        """Draw the schedule like the paper's Fig. 7: from each endpoint on the path, dotted lines to
        the landmarks tracked over the primitive interval that starts there.  Without scene geometry
        it draws a timeline (one row per landmark, tracked stretches bold)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 5))
        cmap = plt.get_cmap("tab10")
        names = self.landmark_names
        if self.path is None or self.landmark_positions is None:
            used = sorted(set(self.tracked.ravel().tolist()))
            row = {l: i for i, l in enumerate(used)}
            x = self.endpoints
            for r, sel in enumerate(self.tracked.tolist()):
                for l in sel:
                    ax.plot([x[r], x[r + 1]], [row[l]] * 2, color=cmap(l % 10), lw=6, solid_capstyle="butt")
            ax.set_yticks(range(len(used)))
            ax.set_yticklabels([str(names[l]) for l in used])
            ax.set_xlabel("distance along the path")
            ax.set_title(title or "tracked landmarks")
            return ax

        for ob in self.obstacles:
            xs, ys = ob.exterior.xy
            ax.fill(xs, ys, color="0.8", ec="0.4")
        P = np.asarray(self.path)
        ax.plot(P[:, 0], P[:, 1], "k-", lw=2)
        pts = path_points(P, self.endpoints)
        Q = np.asarray(self.landmark_positions)
        for r, sel in enumerate(self.tracked.tolist()):
            for l in sel:
                ax.plot([pts[r, 0], Q[l, 0]], [pts[r, 1], Q[l, 1]], ":", color=cmap(l % 10), lw=1)
        ax.plot(pts[:, 0], pts[:, 1], "k.", ms=6)
        for r, (px, py) in enumerate(pts[:, :2]):
            ax.annotate(str(r), (px, py), textcoords="offset points", xytext=(0, -11), fontsize=7, ha="center")
        used = set(self.tracked.ravel().tolist())
        for l, (qx, qy) in enumerate(Q[:, :2]):
            ax.plot(qx, qy, "^", color=cmap(l % 10) if l in used else "0.6", ms=8)
            ax.annotate(str(names[l]), (qx, qy), textcoords="offset points", xytext=(4, 4), fontsize=8)
        ax.set_aspect("equal")
        ax.set_title(title or f"landmark schedule, k = {self.k}, cost {self.total_cost:.4g}")
        return ax


@dataclass(frozen=True)
class CoverageGap:
    """Certificate of infeasibility: over ``[start, end]`` fewer than ``k`` landmarks are visible.

    Attributes
    ----------
    start, end : float
        The stretch of the path (distance from the origin).
    visible : tuple
        Labels of the landmarks that see the middle of the stretch (fewer than ``k``).
    k : int
        Landmarks required.
    """
    start: float
    end: float
    visible: tuple
    k: int


# ====================================================================== the model
def cost_vector(name: str, value: Any, labels: tuple) -> np.ndarray:
    n = len(labels)
    if isinstance(value, dict):
        missing = [l for l in labels if l not in value]
        if missing:
            raise ValueError(f"{name} has no entry for landmark {missing[0]!r}")
        arr = np.array([value[l] for l in labels], dtype=float)
    else:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be numbers (one per landmark, or a dict), got {value!r}") from None
        if arr.ndim == 0:
            arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} must have one entry per landmark ({n}), got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr) | (arr < 0))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{name}[{labels[i]!r}] = {arr[i]} must be finite and non-negative")
    arr.setflags(write=False)
    return arr
